//! `[driveability]`: the driveability controller (thesis §3.3, strategy 1 of SPEC §5): the
//! driving-style classifier (§3.3.2), the style-dependent engine-speed lines (Fig. 3.22/3.42)
//! and the pedal response adaptation (Fig. 3.37).
//!
//! The thesis prints the shape of these functions but few numbers; each entry says how it
//! was chosen. The acceleration membership bounds are fractions of the vehicle's traction
//! and braking capability, which the controller computes from the machine, driveline,
//! chassis and driver data (thesis: "calculated by transforming the maximum traction and
//! braking torque into a force acting on the wheels").

use serde::Deserialize;

use crate::tables::Curve;
use crate::{DataError, Quantity};

/// Parameters of the driveability controller.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driveability {
    /// Length of the moving-average filter on the classifier inputs [s].
    pub filter_window: Quantity,
    /// Time between two classifications; the default style holds before the first [s].
    pub classify_period: Quantity,
    /// Length of the data window each classification looks at [s].
    pub classify_window: Quantity,
    /// Sampling period of the filtered signals in the window [s].
    pub window_sample_time: Quantity,
    /// Style reported before the first classification [1].
    pub style_default: Quantity,
    /// Weight of a sample over its age in the window (Fig. 3.25) [s → 1].
    pub window_weight: Curve,
    /// The acceleration branch is used when the weighted max |a| reaches this [m/s2].
    pub accel_branch_threshold: Quantity,
    /// Acceleration membership: "low" is full up to this fraction of the capability [1] ...
    pub accel_low_fraction: Quantity,
    /// ... "medium" peaks here (and "low"/"high" are zero) [1] ...
    pub accel_medium_fraction: Quantity,
    /// ... "high" is full from this fraction on [1].
    pub accel_high_fraction: Quantity,
    /// v_excess,rel membership: "low" full up to here [1] ...
    pub excess_low: Quantity,
    /// ... "medium" peaks here [1] ...
    pub excess_medium: Quantity,
    /// ... "high" full from here [1].
    pub excess_high: Quantity,
    /// v_excess,rel is only evaluated above this vehicle speed [m/s].
    pub excess_min_speed: Quantity,
    /// Engine-speed line, eco style (style 0) [m/s → rpm].
    pub ice_speed_eco: Curve,
    /// Engine-speed line, normal style (style 0.5) [m/s → rpm].
    pub ice_speed_normal: Curve,
    /// Engine-speed line, sporty style (style 1) [m/s → rpm].
    pub ice_speed_sporty: Curve,
    /// Accelerator amplification of the sporty style over the EM speed (Fig. 3.37); eco is 1,
    /// intermediate styles interpolate linearly [rpm → 1].
    pub pedal_gain_sporty: Curve,
}

impl Driveability {
    /// Checks units, plausible ranges, sources and the relations between entries; `section`
    /// is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.filter_window.check(&k("filter_window"), "s", 0.01, 60.0)?;
        self.classify_period.check(&k("classify_period"), "s", 1.0, 3600.0)?;
        self.classify_window.check(&k("classify_window"), "s", 1.0, 3600.0)?;
        self.window_sample_time.check(&k("window_sample_time"), "s", 0.01, 60.0)?;
        self.style_default.check(&k("style_default"), "1", 0.0, 1.0)?;
        self.window_weight.check(&k("window_weight"), "s", "1", 0.0, 1.0)?;
        self.accel_branch_threshold.check(&k("accel_branch_threshold"), "m/s2", 0.0, 20.0)?;
        for (name, q) in [
            ("accel_low_fraction", &self.accel_low_fraction),
            ("accel_medium_fraction", &self.accel_medium_fraction),
            ("accel_high_fraction", &self.accel_high_fraction),
        ] {
            q.check(&k(name), "1", 0.0, 1.0)?;
        }
        for (name, q) in [
            ("excess_low", &self.excess_low),
            ("excess_medium", &self.excess_medium),
            ("excess_high", &self.excess_high),
        ] {
            q.check(&k(name), "1", -1.0, 1.0)?;
        }
        self.excess_min_speed.check(&k("excess_min_speed"), "m/s", 0.0, 10.0)?;
        for (name, c) in [
            ("ice_speed_eco", &self.ice_speed_eco),
            ("ice_speed_normal", &self.ice_speed_normal),
            ("ice_speed_sporty", &self.ice_speed_sporty),
        ] {
            c.check(&k(name), "m/s", "rpm", 0.0, 10000.0)?;
        }
        self.pedal_gain_sporty.check(&k("pedal_gain_sporty"), "rpm", "1", 1.0, 3.0)?;
        let increasing = |a: f64, b: f64, c: f64, what: &str| {
            if a < b && b < c {
                Ok(())
            } else {
                Err(DataError(format!("{section}: {what} breakpoints must increase ({a}, {b}, {c})")))
            }
        };
        increasing(
            self.accel_low_fraction.value,
            self.accel_medium_fraction.value,
            self.accel_high_fraction.value,
            "accel_*_fraction",
        )?;
        increasing(self.excess_low.value, self.excess_medium.value, self.excess_high.value, "excess_*")?;
        if self.classify_window.value < self.classify_period.value {
            return Err(DataError(format!(
                "{section}.classify_window {} must not be shorter than {section}.classify_period {}",
                self.classify_window.value, self.classify_period.value
            )));
        }
        if self.window_sample_time.value > self.classify_period.value {
            return Err(DataError(format!(
                "{section}.window_sample_time {} must not exceed {section}.classify_period {}",
                self.window_sample_time.value, self.classify_period.value
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::{VehicleData, DEFAULT_TOML};

    #[test]
    fn default_driveability_loads_and_errors_name_the_key() {
        let d = VehicleData::default_data().unwrap();
        assert_eq!(d.driveability.classify_period.value, 60.0);
        assert_eq!(d.driveability.ice_speed_eco.eval(35.0), 5000.0);
        let text = DEFAULT_TOML.replacen("excess_medium = { value = -0.25", "excess_medium = { value = -0.5", 1);
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("driveability: excess_* breakpoints must increase"), "{e}");
    }
}
