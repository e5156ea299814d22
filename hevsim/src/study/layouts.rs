//! The operating-strategy layouts the study compares (strategy and fixed style, colour and
//! line in the figures) and the FMU settings of a layout on a manoeuvre or a cycle.

use super::*;

/// An operating-strategy configuration of the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Short name used in file names.
    pub key: &'static str,
    pub label: &'static str,
    pub strategy: i32,
    /// Fixed driving style (`hcu.style_mode = 1`, `hcu.style_fixed`); `None`: not set.
    pub style: Option<f64>,
    pub color: &'static str,
    pub dashed: bool,
}

pub const INITIAL: Layout =
    Layout { key: "initial", label: "initial layout", strategy: 0, style: None, color: "#000000", dashed: false };
pub const ECO: Layout =
    Layout { key: "eco", label: "driveability eco", strategy: 1, style: Some(0.0), color: "#2ca02c", dashed: false };
pub const NORMAL: Layout = Layout {
    key: "normal",
    label: "driveability normal",
    strategy: 1,
    style: Some(0.5),
    color: "#1f77b4",
    dashed: false,
};
pub const SPORTY: Layout = Layout {
    key: "sporty",
    label: "driveability sporty",
    strategy: 1,
    style: Some(1.0),
    color: "#d62728",
    dashed: false,
};
pub const PCS_ECO: Layout =
    Layout { key: "pcs-eco", label: "PCS eco", strategy: 2, style: Some(0.0), color: "#2ca02c", dashed: true };
pub const PCS_NORMAL: Layout =
    Layout { key: "pcs-normal", label: "PCS normal", strategy: 2, style: Some(0.5), color: "#1f77b4", dashed: true };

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

/// The parameters of a layout (and the stimulus).
/// The HCU settings of a fixed driving style `style` (0 eco, 0.5 normal, 1 sporty):
/// `hcu.style_mode = 1`, `hcu.style_fixed` — a layout's style and `hevsim run --style`.
pub fn fixed_style(style: f64) -> [Setting; 2] {
    [setting("hcu.style_mode", 1), setting("hcu.style_fixed", style)]
}

/// `drive`: a cycle file is also the PCS's `pcs_cycle_file`.
pub(super) fn layout_settings(layout: &Layout, drive: &CaseDrive) -> Result<Vec<Setting>, String> {
    let mut s = vec![setting("hcu.strategy", layout.strategy)];
    if let Some(style) = layout.style {
        s.extend(fixed_style(style));
    }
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
