//! `[traction_machine]`, `[generator_machine]`: the two electric motor/generators (thesis §3.1.5,
//! (3.19)–(3.20), Fig. 3.7).
//!
//! ```toml
//! [traction_machine.efficiency]   # η(|ω|, |T|), motor and generator mode
//! x_unit = "rad/s"
//! y_unit = "N.m"
//! z_unit = "1"                    # z[i][j] at speed x[i], torque y[j]
//! ```

use serde::Deserialize;

/// Fraction of ω_max over which the torque limit falls linearly to zero at ω_max (so that
/// the speed limit is approached without chatter).
pub const SPEED_LIMIT_BAND: f64 = 0.02;

/// The speed–torque characteristic (thesis Fig. 3.7): T_max up to the corner speed
/// P_max/T_max, then P_max/|ω|, falling linearly to zero over the last
/// [`SPEED_LIMIT_BAND`] of ω_max, zero beyond; symmetric in both directions [N.m] (≥ 0).
pub fn full_load_torque(power_max: f64, torque_max: f64, speed_max: f64, omega: f64) -> f64 {
    if !omega.is_finite() {
        return 0.0;
    }
    let w = omega.abs();
    if w >= speed_max {
        return 0.0;
    }
    let limit = if w * torque_max <= power_max { torque_max } else { power_max / w };
    let band_start = speed_max * (1.0 - SPEED_LIMIT_BAND);
    if w > band_start {
        limit * (speed_max - w) / (speed_max - band_start)
    } else {
        limit
    }
}

use crate::tables::Map2;
use crate::{DataError, Quantity};

/// An electric machine (with its inverter): rating, rotor, torque response, efficiency.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElectricMachine {
    /// Maximum mechanical power, constant above the corner speed [W].
    pub power_max: Quantity,
    /// Maximum torque, constant up to the corner speed power_max / torque_max [N.m].
    pub torque_max: Quantity,
    /// Maximum speed: no torque beyond it [rad/s].
    pub speed_max: Quantity,
    /// Rotor inertia Θ_EMG of (3.19) [kg.m2].
    pub rotor_inertia: Quantity,
    /// Time constant of the first-order torque lag [s].
    pub torque_time_constant: Quantity,
    /// Efficiency η_EMG(|ω|, |T|) of (3.20), the same map in motor and generator mode [1].
    /// Its axes start at 0 and reach speed_max and torque_max.
    pub efficiency: Map2,
}

impl ElectricMachine {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        self.power_max.check(&format!("{section}.power_max"), "W", 1e3, 500e3)?;
        self.torque_max.check(&format!("{section}.torque_max"), "N.m", 10.0, 2000.0)?;
        self.speed_max.check(&format!("{section}.speed_max"), "rad/s", 100.0, 3000.0)?;
        self.rotor_inertia.check(&format!("{section}.rotor_inertia"), "kg.m2", 1e-4, 2.0)?;
        self.torque_time_constant.check(&format!("{section}.torque_time_constant"), "s", 1e-4, 0.5)?;
        let corner = self.power_max.value / self.torque_max.value;
        if corner >= self.speed_max.value {
            return Err(DataError(format!(
                "{section}: corner speed power_max / torque_max = {corner} rad/s must be below speed_max {} rad/s",
                self.speed_max.value
            )));
        }
        let key = format!("{section}.efficiency");
        let eta = &self.efficiency;
        eta.check(&key, "rad/s", "N.m", "1", 0.5, 0.99)?;
        let (x_last, y_last) = (eta.x[eta.x.len() - 1], eta.y[eta.y.len() - 1]);
        if eta.x[0] != 0.0 || x_last < self.speed_max.value {
            return Err(DataError(format!(
                "{key}: speed axis x must run from 0 to at least speed_max {} rad/s (has {} .. {x_last})",
                self.speed_max.value, eta.x[0]
            )));
        }
        if eta.y[0] != 0.0 || y_last < self.torque_max.value {
            return Err(DataError(format!(
                "{key}: torque axis y must run from 0 to at least torque_max {} N.m (has {} .. {y_last})",
                self.torque_max.value, eta.y[0]
            )));
        }
        Ok(())
    }

    /// Full-load torque magnitude of this machine at `omega` ([`full_load_torque`]) [N.m].
    pub fn torque_limit(&self, omega: f64) -> f64 {
        full_load_torque(self.power_max.value, self.torque_max.value, self.speed_max.value, omega)
    }

    /// Corner speed ω_c = P_max / T_max [rad/s].
    pub fn corner_speed(&self) -> f64 {
        self.power_max.value / self.torque_max.value
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    #[test]
    fn default_machines_are_plausible() {
        let d = VehicleData::default_data().unwrap();
        for m in [&d.traction_machine, &d.generator_machine] {
            // Peak efficiency inside the operating envelope of a PMSM + inverter: 0.95-0.965;
            // lower at low speed and low torque.
            let mut peak: f64 = 0.0;
            for (i, &w) in m.efficiency.x.iter().enumerate() {
                for (j, &t) in m.efficiency.y.iter().enumerate() {
                    if t * w <= m.power_max.value && t <= m.torque_max.value {
                        peak = peak.max(m.efficiency.z[i][j]);
                    }
                }
            }
            assert!((0.95..=0.965).contains(&peak), "{peak}");
            let mid = m.efficiency.eval(0.5 * m.corner_speed(), 0.5 * m.torque_max.value);
            assert!(m.efficiency.eval(50.0, 10.0) < mid - 0.1, "low load less efficient");
            assert!(m.efficiency.eval(50.0, m.torque_max.value) < mid - 0.1, "low speed less efficient");
        }
        // Traction corner speed 124 kW / 307 N.m = 403.9 rad/s = 3857 rpm (SPEC §6: ~3860).
        let rpm = d.traction_machine.corner_speed() * 30.0 / std::f64::consts::PI;
        assert!((rpm - 3857.0).abs() < 1.0, "{rpm}");
    }

    #[test]
    fn errors_name_the_key() {
        let e = VehicleData::from_toml(&replace("unit = \"kg.m2\"", "unit = \"kg.m\""), "x.toml").unwrap_err();
        assert_eq!(e.0, "x.toml: traction_machine.rotor_inertia: unit 'kg.m' given, 'kg.m2' expected");
        let e = VehicleData::from_toml(&replace("[0.5861, 0.5861", "[1.5861, 0.5861"), "x.toml").unwrap_err();
        assert!(e.0.contains("traction_machine.efficiency: z[0][0] = 1.5861 1 is outside [0.5, 0.99]"), "{e}");
        let e = VehicleData::from_toml(&replace("1000.0, 1256.6]", "1000.0, 1200.0]"), "x.toml").unwrap_err();
        assert!(e.0.contains("traction_machine.efficiency: speed axis x must run from 0 to at least"), "{e}");
        let e = VehicleData::from_toml(&replace("value = 733.0", "value = 500.0"), "x.toml").unwrap_err();
        assert!(e.0.contains("generator_machine: corner speed power_max / torque_max = 525 rad/s"), "{e}");
    }
}
