//! The controller's interface against SPEC §3 and the committed modelDescription.xml.

use fmi_shell::{Causality, Model};
use hev_hcu::{variables::VARIABLES, Hcu};

#[test]
fn committed_model_description_matches_the_table() {
    let generated = fmi_shell::description::model_description(&Hcu::INFO).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../modelDescription/hev_hcu.xml");
    let committed = std::fs::read_to_string(path).unwrap();
    assert!(generated == committed, "{path} is stale: run scripts/update-model-description");
}

#[test]
fn guid_differs_from_the_plant() {
    let plant =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../modelDescription/hev_vehicle.xml")).unwrap();
    let guid = fmi_shell::description::guid(&Hcu::INFO);
    assert!(plant.contains("guid=\"{"), "plant description has a GUID");
    assert!(!plant.contains(&guid), "both FMUs would share the GUID {guid}");
}

#[test]
fn table_is_valid() {
    assert_eq!(fmi_shell::variables::check_table(VARIABLES), Vec::<String>::new());
}

/// SPEC §3, controller FMU: every contract name with its causality.
#[test]
fn spec_interface_is_complete() {
    let expect = |names: &[&str], causality: Causality| {
        for name in names {
            let v = VARIABLES.iter().find(|v| v.name == *name);
            assert_eq!(v.map(|v| v.causality), Some(causality), "{name}");
        }
    };
    expect(
        &[
            "param_file",
            "strategy",
            "style_mode",
            "style_fixed",
            "pcs_cycle_file",
            "pcs_soc_grid",
            "pcs_soc_final",
            "pcs_dt",
        ],
        Causality::Parameter,
    );
    expect(
        &[
            "pedal_acc",
            "pedal_brake",
            "v_veh",
            "a_veh",
            "w_ice",
            "w_eg",
            "w_em",
            "soc",
            "u_bat",
            "i_bat",
            "p_bat",
            "temp_bat",
            "v_limit",
        ],
        Causality::Input,
    );
    expect(
        &[
            "ice_on",
            "ice_pedal",
            "eg_torque_dem",
            "em_torque_dem",
            "clutch_cmd",
            "brake_torque_dem",
            "mode",
            "ice_state",
            "style",
            "w_ice_target",
            "pcs_ice_on",
            "pcs_soc_plan",
        ],
        Causality::Output,
    );
}

/// The enumerated outputs (SPEC §3: every enumeration's values documented in the variable
/// table) list each value of the controller's enum with its integer, as `results.csv` users
/// read them.
#[test]
fn enumerated_outputs_document_every_value() {
    use hev_controller::{IceState, Mode};
    let documents = |name: &str, values: &[(i32, &str)]| {
        let description = VARIABLES.iter().find(|v| v.name == name).map_or("", |v| v.description);
        for (value, label) in values {
            let text = format!("{value} {label}");
            assert!(description.contains(&text), "{name}: '{text}' missing from '{description}'");
        }
    };
    documents(
        "ice_state",
        &[
            (IceState::Off as i32, "off"),
            (IceState::Starting as i32, "starting"),
            (IceState::On as i32, "on"),
            (IceState::Hysteresis as i32, "hysteresis"),
            (IceState::Stopping as i32, "stopping"),
        ],
    );
    documents(
        "mode",
        &[
            (Mode::Standstill as i32, "standstill"),
            (Mode::Electric as i32, "electric"),
            (Mode::Series as i32, "series"),
            (Mode::Parallel as i32, "parallel"),
            (Mode::Recuperation as i32, "recuperation"),
        ],
    );
}
