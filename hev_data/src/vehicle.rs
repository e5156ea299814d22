//! `[vehicle]`: body and road-load data (longitudinal dynamics, thesis (3.1)–(3.6)).

use serde::Deserialize;

use crate::{DataError, Quantity};

/// Vehicle body and road-load data.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Test mass: curb mass plus driver [kg].
    pub mass: Quantity,
    /// Drag area c_w·A_f [m²].
    pub drag_area: Quantity,
    /// Rolling-resistance coefficient f_r [1].
    pub rolling_resistance: Quantity,
    /// Wheelbase [m].
    pub wheelbase: Quantity,
    /// Dynamic tyre rolling radius r_dyn [m].
    pub wheel_radius: Quantity,
    /// Air density ρ_A (3.2) [kg/m3].
    pub air_density: Quantity,
    /// Gravitational acceleration g [m/s2].
    pub gravity: Quantity,
    /// Power of the auxiliary consumers on the high-voltage bus (DC/DC to 12 V) [W].
    pub auxiliary_power: Quantity,
}

impl Vehicle {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        self.mass.check(&format!("{section}.mass"), "kg", 500.0, 5000.0)?;
        self.drag_area.check(&format!("{section}.drag_area"), "m2", 0.2, 2.0)?;
        self.rolling_resistance.check(&format!("{section}.rolling_resistance"), "1", 0.002, 0.05)?;
        self.wheelbase.check(&format!("{section}.wheelbase"), "m", 1.5, 4.5)?;
        self.wheel_radius.check(&format!("{section}.wheel_radius"), "m", 0.2, 0.5)?;
        self.air_density.check(&format!("{section}.air_density"), "kg/m3", 0.9, 1.4)?;
        self.gravity.check(&format!("{section}.gravity"), "m/s2", 9.7, 9.9)?;
        self.auxiliary_power.check(&format!("{section}.auxiliary_power"), "W", 0.0, 10e3)?;
        Ok(())
    }
}
