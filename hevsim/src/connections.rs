//! The connection list between the two FMUs, as data (`data/connections.txt`), validated
//! against both model descriptions.
//!
//! Format: one connection per line, `plant.<output> -> hcu.<input>` or
//! `hcu.<output> -> plant.<input>`; `#` starts a comment.

use crate::model_description::{ModelDescription, VarType};

/// Which FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Plant,
    Hcu,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Plant => "plant",
            Side::Hcu => "hcu",
        }
    }
}

/// One validated connection.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub from: Side,
    pub output: String,
    pub to: Side,
    pub input: String,
    pub var_type: VarType,
    pub from_vr: u32,
    pub to_vr: u32,
}

/// The connection list shipped with the project (SPEC §3).
pub const DEFAULT_CONNECTIONS: &str = include_str!("../../data/connections.txt");

fn side(text: &str) -> Option<(Side, &str)> {
    let (fmu, var) = text.trim().split_once('.')?;
    let side = match fmu {
        "plant" => Side::Plant,
        "hcu" => Side::Hcu,
        _ => return None,
    };
    Some((side, var.trim()))
}

/// Parses and validates a connection list: unknown FMUs or names, a source that is not an
/// output, a target that is not an input, a type mismatch, or an input fed twice are errors
/// naming the line.
pub fn parse(
    text: &str,
    origin: &str,
    plant: &ModelDescription,
    hcu: &ModelDescription,
) -> Result<Vec<Connection>, String> {
    let mut out: Vec<Connection> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = format!("{origin}:{}", n + 1);
        let (from, to) = line.split_once("->").ok_or_else(|| format!("{at}: expected 'fmu.output -> fmu.input'"))?;
        let (from_side, output) =
            side(from).ok_or_else(|| format!("{at}: '{}' is not plant.<name> or hcu.<name>", from.trim()))?;
        let (to_side, input) =
            side(to).ok_or_else(|| format!("{at}: '{}' is not plant.<name> or hcu.<name>", to.trim()))?;
        if from_side == to_side {
            return Err(format!("{at}: a connection must go from one FMU to the other"));
        }
        let md = |s: Side| if s == Side::Plant { plant } else { hcu };
        let src = md(from_side)
            .variable(output)
            .ok_or_else(|| format!("{at}: {} has no variable '{output}'", from_side.name()))?;
        let dst =
            md(to_side).variable(input).ok_or_else(|| format!("{at}: {} has no variable '{input}'", to_side.name()))?;
        if src.causality != "output" {
            return Err(format!("{at}: {}.{output} is a {} variable, not an output", from_side.name(), src.causality));
        }
        if dst.causality != "input" {
            return Err(format!("{at}: {}.{input} is a {} variable, not an input", to_side.name(), dst.causality));
        }
        if src.var_type != dst.var_type {
            return Err(format!(
                "{at}: type mismatch: {}.{output} is {:?}, {}.{input} is {:?}",
                from_side.name(),
                src.var_type,
                to_side.name(),
                dst.var_type
            ));
        }
        if out.iter().any(|c| c.to == to_side && c.input == input) {
            return Err(format!("{at}: {}.{input} is connected twice", to_side.name()));
        }
        out.push(Connection {
            from: from_side,
            output: output.to_owned(),
            to: to_side,
            input: input.to_owned(),
            var_type: src.var_type,
            from_vr: src.value_reference,
            to_vr: dst.value_reference,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn descriptions() -> (ModelDescription, ModelDescription) {
        let p = ModelDescription::parse(include_str!("../../modelDescription/hev_vehicle.xml"), "p").unwrap();
        let h = ModelDescription::parse(include_str!("../../modelDescription/hev_hcu.xml"), "h").unwrap();
        (p, h)
    }

    #[test]
    fn default_list_is_valid_and_covers_every_controller_command() {
        let (p, h) = descriptions();
        let list = parse(DEFAULT_CONNECTIONS, "connections.txt", &p, &h).unwrap();
        for name in ["ice_on", "ice_pedal", "eg_torque_dem", "em_torque_dem", "clutch_cmd", "brake_torque_dem"] {
            assert!(list.iter().any(|c| c.from == Side::Hcu && c.output == name && c.input == name), "{name}");
        }
        for name in ["pedal_acc", "pedal_brake", "v_veh", "soc", "u_bat", "i_bat", "p_bat", "w_em", "w_ice"] {
            assert!(list.iter().any(|c| c.from == Side::Plant && c.output == name), "{name}");
        }
    }

    #[test]
    fn bad_lists_name_the_line_and_the_problem() {
        let (p, h) = descriptions();
        let check = |text: &str, needle: &str| {
            let e = parse(text, "c.txt", &p, &h).unwrap_err();
            assert!(e.contains(needle), "{e}");
        };
        check("plant.v_veh -> hcu.nothing", "c.txt:1: hcu has no variable 'nothing'");
        check("# comment\nplant.soc_init -> hcu.soc", "c.txt:2: plant.soc_init is a parameter variable, not an output");
        check("plant.v_veh -> hcu.style", "hcu.style is a output variable, not an input");
        check("plant.clutch_locked -> hcu.v_veh", "type mismatch");
        check("plant.v_veh -> plant.v_cycle", "from one FMU to the other");
        check("plant.v_veh -> hcu.v_veh\nplant.a_veh -> hcu.v_veh", "c.txt:2: hcu.v_veh is connected twice");
        check("plant.v_veh hcu.v_veh", "expected");
        check("car.v_veh -> hcu.v_veh", "not plant.<name>");
    }
}
