//! `[driveline]`: summation gear, final drive, clutch and friction brakes (thesis §3.1.6–§3.1.8).
//!
//! Layout (thesis Fig. 3.1/3.8, i-MMD): the generator EG sits on the ICE shaft through the
//! ratio `eg_ratio`; the summation gear joins the traction machine EM (ratio `em_ratio`) and,
//! through the clutch, the ICE (ratio `ice_ratio`, the direct-drive "overdrive" gear) on its
//! output shaft, which drives the front wheels through the final drive.

use serde::Deserialize;

use crate::{DataError, Quantity};

/// Gear ratios, inertias, efficiencies, clutch and brake data.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driveline {
    /// Final-drive ratio i_FD [1].
    pub final_drive_ratio: Quantity,
    /// Final-drive efficiency η_FD when driving (3.26) [1].
    pub final_drive_efficiency: Quantity,
    /// Summation-gear ratio EM shaft : output shaft, i_1 in (3.21) [1].
    pub em_ratio: Quantity,
    /// Summation-gear ratio clutch output : output shaft, i_2 in (3.21) [1].
    pub ice_ratio: Quantity,
    /// Ratio EG shaft : ICE shaft [1].
    pub eg_ratio: Quantity,
    /// Summation-gear efficiency η_GBX when driving [1].
    pub gearbox_efficiency: Quantity,
    /// Inertia of the EM input shaft of the summation gear, Θ_in,1 [kg.m2].
    pub inertia_input_em: Quantity,
    /// Inertia of the clutch-side input shaft (clutch output plate included), Θ_in,2 [kg.m2].
    pub inertia_input_ice: Quantity,
    /// Inertia of the summation gear's output shaft, Θ_out [kg.m2].
    pub inertia_output: Quantity,
    /// Inertia of the clutch input plate on the ICE shaft [kg.m2].
    pub inertia_clutch_input: Quantity,
    /// Friction surfaces N_plates of the clutch (3.27) [1].
    pub clutch_plates: Quantity,
    /// Mean friction radius r_m (3.27) [m].
    pub clutch_radius: Quantity,
    /// Static friction coefficient μ_0 [1].
    pub clutch_mu_static: Quantity,
    /// Sliding friction coefficient μ_sl [1].
    pub clutch_mu_sliding: Quantity,
    /// Slip speed over which μ falls from μ_0 towards μ_sl (e-folding) [rad/s].
    pub clutch_slip_speed: Quantity,
    /// Axial force at clutch_cmd = 1 [N].
    pub clutch_force_max: Quantity,
    /// Time constant of the clutch actuator (axial force) [s].
    pub clutch_time_constant: Quantity,
    /// Share of the friction brake torque on the front axle [1].
    pub brake_front_share: Quantity,
    /// Time constant of the friction brake (pressure build-up) [s].
    pub brake_time_constant: Quantity,
}

impl Driveline {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.final_drive_ratio.check(&k("final_drive_ratio"), "1", 1.0, 20.0)?;
        self.final_drive_efficiency.check(&k("final_drive_efficiency"), "1", 0.8, 1.0)?;
        self.em_ratio.check(&k("em_ratio"), "1", 0.5, 20.0)?;
        self.ice_ratio.check(&k("ice_ratio"), "1", 0.2, 5.0)?;
        self.eg_ratio.check(&k("eg_ratio"), "1", 0.2, 5.0)?;
        self.gearbox_efficiency.check(&k("gearbox_efficiency"), "1", 0.8, 1.0)?;
        self.inertia_input_em.check(&k("inertia_input_em"), "kg.m2", 0.0, 1.0)?;
        self.inertia_input_ice.check(&k("inertia_input_ice"), "kg.m2", 0.0, 1.0)?;
        self.inertia_output.check(&k("inertia_output"), "kg.m2", 0.0, 1.0)?;
        self.inertia_clutch_input.check(&k("inertia_clutch_input"), "kg.m2", 0.0, 1.0)?;
        self.clutch_plates.check(&k("clutch_plates"), "1", 1.0, 20.0)?;
        self.clutch_radius.check(&k("clutch_radius"), "m", 0.03, 0.3)?;
        self.clutch_mu_static.check(&k("clutch_mu_static"), "1", 0.05, 1.0)?;
        self.clutch_mu_sliding.check(&k("clutch_mu_sliding"), "1", 0.05, 1.0)?;
        self.clutch_slip_speed.check(&k("clutch_slip_speed"), "rad/s", 0.01, 100.0)?;
        self.clutch_force_max.check(&k("clutch_force_max"), "N", 100.0, 1e5)?;
        self.clutch_time_constant.check(&k("clutch_time_constant"), "s", 1e-3, 1.0)?;
        self.brake_front_share.check(&k("brake_front_share"), "1", 0.0, 1.0)?;
        self.brake_time_constant.check(&k("brake_time_constant"), "s", 1e-3, 1.0)?;
        if self.clutch_mu_sliding.value > self.clutch_mu_static.value {
            return Err(DataError(format!(
                "{section}.clutch_mu_sliding {} exceeds {section}.clutch_mu_static {}",
                self.clutch_mu_sliding.value, self.clutch_mu_static.value
            )));
        }
        if self.inertia_input_ice.value + self.inertia_output.value + self.inertia_input_em.value <= 0.0 {
            return Err(DataError(format!("{section}: the summation gear needs a positive inertia")));
        }
        Ok(())
    }

    /// Overall ratio traction machine : wheel, i_EM · i_FD [1].
    pub fn em_to_wheel_ratio(&self) -> f64 {
        self.em_ratio.value * self.final_drive_ratio.value
    }

    /// Overall ratio ICE (clutch locked) : wheel, i_ICE · i_FD [1].
    pub fn ice_to_wheel_ratio(&self) -> f64 {
        self.ice_ratio.value * self.final_drive_ratio.value
    }
}
