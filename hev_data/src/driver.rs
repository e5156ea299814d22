//! `[driver]`: the driver model (thesis §3.1.10) and the pedal scaling the controller shares.

use serde::Deserialize;

use crate::{DataError, Quantity};

/// Driver PI gains (two branches), pedal rate limit and pedal scaling.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driver {
    /// Proportional gain while slower than the cycle (v < v_cycle) [N.s/m].
    pub kp_accelerate: Quantity,
    /// Integral gain while slower than the cycle [N/m].
    pub ki_accelerate: Quantity,
    /// Proportional gain while at or above the cycle speed [N.s/m].
    pub kp_decelerate: Quantity,
    /// Integral gain while at or above the cycle speed [N/m].
    pub ki_decelerate: Quantity,
    /// Largest pedal rate of a human foot [1/s].
    pub pedal_rate_max: Quantity,
    /// Total friction + recuperation brake torque at the wheels for brake pedal = 1; the
    /// controller's brake-pedal interpretation uses the same scale [N.m].
    pub brake_torque_at_full_pedal: Quantity,
    /// Brake pedal held at standstill when the cycle speed is zero [1].
    pub standstill_brake_pedal: Quantity,
    /// Time constant of the driver's estimate of the cycle's acceleration [s].
    pub preview_time_constant: Quantity,
}

impl Driver {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.kp_accelerate.check(&k("kp_accelerate"), "N.s/m", 0.0, 1e6)?;
        self.ki_accelerate.check(&k("ki_accelerate"), "N/m", 0.0, 1e6)?;
        self.kp_decelerate.check(&k("kp_decelerate"), "N.s/m", 0.0, 1e6)?;
        self.ki_decelerate.check(&k("ki_decelerate"), "N/m", 0.0, 1e6)?;
        self.pedal_rate_max.check(&k("pedal_rate_max"), "1/s", 0.1, 100.0)?;
        self.brake_torque_at_full_pedal.check(&k("brake_torque_at_full_pedal"), "N.m", 500.0, 20000.0)?;
        self.standstill_brake_pedal.check(&k("standstill_brake_pedal"), "1", 0.0, 1.0)?;
        self.preview_time_constant.check(&k("preview_time_constant"), "s", 0.0, 5.0)?;
        Ok(())
    }
}
