//! The operating-strategy layouts the study compares ([`crate::layout`]) and the FMU
//! settings of a layout on a manoeuvre or a cycle.

use super::*;

pub use crate::layout::{fixed_style, Layout, ECO, INITIAL, NORMAL, PCS_ECO, PCS_NORMAL, SPORTY};

/// The layouts of the manoeuvre figures (Fig. 4.4–4.19).
pub const MANOEUVRE_LAYOUTS: [Layout; 4] = [INITIAL, ECO, NORMAL, SPORTY];
/// The layouts of the cycle figures in the thesis's order (Fig. 4.20 … 4.24).
pub const CYCLE_LAYOUTS: [Layout; 5] = [INITIAL, NORMAL, ECO, PCS_ECO, PCS_NORMAL];
/// The manoeuvres rerun with the proposed battery (Table 4.1): full load as in the thesis's
/// argument, and 80 % load, where the driveability controller does draw more than 80 kW.
pub const PROPOSAL_MANOEUVRES: [(&str, &str); 2] = [("full-load", "full load"), ("load-80", "80 % load")];
/// The manoeuvres in the thesis's order.
pub const MANOEUVRES: [&str; 4] = ["full-load", "load-80", "load-50", "pedal-kick"];

pub(super) fn setting(name: &str, value: impl ToString) -> Setting {
    Setting { name: name.to_owned(), value: value.to_string() }
}

/// `drive`: a cycle file is also the PCS's `pcs_cycle_file`.
pub(super) fn layout_settings(layout: &Layout, drive: &CaseDrive) -> Result<Vec<Setting>, String> {
    let mut s = layout.settings();
    match drive {
        CaseDrive::Manoeuvre(_) => s.push(setting("plant.driver_mode", 1)),
        CaseDrive::Cycle(path) => {
            s.push(setting("plant.soc_init", 0.9));
            if layout.strategy == 2 {
                let abs = std::fs::canonicalize(path).map_err(|e| format!("{}: {e}", path.display()))?;
                s.push(setting("hcu.pcs_cycle_file", abs.display()));
                // 256 SOC points: at the default 64 the plan keeps about a grid cell above
                // SOC_min and ends the long trip at 0.330 instead of 0.32 (docs/pcs.md).
                s.push(setting("hcu.pcs_soc_grid", 256));
            }
        }
    }
    Ok(s)
}
