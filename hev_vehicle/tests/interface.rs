//! The plant's interface against SPEC §3 and the committed modelDescription.xml.

use fmi_shell::{Causality, Model};
use hev_vehicle::{variables::VARIABLES, VehiclePlant};

#[test]
fn committed_model_description_matches_the_table() {
    let generated = fmi_shell::description::model_description(&VehiclePlant::INFO).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../modelDescription/hev_vehicle.xml");
    let committed = std::fs::read_to_string(path).unwrap();
    assert!(generated == committed, "{path} is stale: run scripts/update-model-description");
}

#[test]
fn table_is_valid() {
    assert_eq!(fmi_shell::variables::check_table(VARIABLES), Vec::<String>::new());
}

/// SPEC §3, plant FMU: every contract name with its causality.
#[test]
fn spec_interface_is_complete() {
    let expect = |names: &[&str], causality: Causality| {
        for name in names {
            let v = VARIABLES.iter().find(|v| v.name == *name);
            assert_eq!(v.map(|v| v.causality), Some(causality), "{name}");
        }
    };
    expect(&["param_file", "driver_mode", "soc_init", "v_init", "temp_ambient", "h_internal"], Causality::Parameter);
    expect(
        &[
            "v_cycle",
            "grade",
            "pedal_acc_in",
            "pedal_brake_in",
            "ice_on",
            "ice_pedal",
            "eg_torque_dem",
            "em_torque_dem",
            "clutch_cmd",
            "brake_torque_dem",
        ],
        Causality::Input,
    );
    expect(
        &[
            "pedal_acc",
            "pedal_brake",
            "v_veh",
            "a_veh",
            "distance",
            "w_ice",
            "w_eg",
            "w_em",
            "t_ice",
            "t_eg",
            "t_em",
            "soc",
            "u_bat",
            "i_bat",
            "p_bat",
            "temp_bat",
            "fuel_rate",
            "fuel_mass",
            "clutch_locked",
            "a_seat_x",
            "a_seat_z",
            "pitch",
            "slip_front",
            "slip_rear",
        ],
        Causality::Output,
    );
}

#[test]
fn default_soc_init_outside_the_usable_range_is_refused() {
    let data = hev_data::VehicleData::default_data().unwrap();
    let mut values = fmi_shell::Values::from_table(VARIABLES);
    values[hev_vehicle::variables::SOC_INIT] = 0.2;
    let e = VehiclePlant::from_parameters(&values, data.clone(), "test.toml").unwrap_err();
    assert!(e.0.contains("soc_init 0.2 is outside the battery's usable range [0.3, 0.95]"), "{e}");
    values[hev_vehicle::variables::SOC_INIT] = 0.9;
    values[hev_vehicle::variables::MASS] = 50.0;
    let e = VehiclePlant::from_parameters(&values, data, "test.toml").unwrap_err();
    assert!(e.0.contains("vehicle.mass: 50 kg is outside"), "{e}");
}
