//! `[tyre]`: TMsimple tyre parameters (thesis (3.39)–(3.50)), one wheel.
//!
//! TMsimple describes the longitudinal force by three figures at a wheel load: the maximum
//! force F_x,max, the sliding (saturation) force F_x,inf and the initial slip stiffness
//! dF_x0. Each is given at the nominal load F_z,nom and at 2·F_z,nom; (3.46)–(3.50) turn the
//! two values into a quadratic in F_z/F_z,nom. The dynamic radius and the rolling-resistance
//! coefficient a_R of (3.39) are `[vehicle].wheel_radius` and `[vehicle].rolling_resistance`.

use serde::Deserialize;

use crate::{DataError, Quantity};

/// Largest wheel load, in multiples of F_z,nom, for which the load quadratics (3.46)–(3.48)
/// are checked here and used by the tyre model (which clamps F_z to it).
pub const LOAD_RANGE: f64 = 3.0;

/// Parameters of the `tyre` section (per wheel).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tyre {
    /// Nominal wheel load F_z,nom [N].
    pub fz_nom: Quantity,
    /// Maximum longitudinal force F_x,max at F_z,nom [N].
    pub fx_max_nom: Quantity,
    /// Maximum longitudinal force F_x,max at 2·F_z,nom [N].
    pub fx_max_2nom: Quantity,
    /// Sliding (saturation) force F_x,inf at F_z,nom [N].
    pub fx_inf_nom: Quantity,
    /// Sliding (saturation) force F_x,inf at 2·F_z,nom [N].
    pub fx_inf_2nom: Quantity,
    /// Initial slip stiffness dF_x0 = dF_x/ds at s = 0, at F_z,nom [N] (N per unit slip).
    pub dfx0_nom: Quantity,
    /// Initial slip stiffness dF_x0 at 2·F_z,nom [N].
    pub dfx0_2nom: Quantity,
    /// Rotational inertia Θ_T of one wheel (tyre, rim, hub, brake disc) (3.39) [kg.m2].
    pub wheel_inertia: Quantity,
    /// Regularisation speed v_min of the slip denominator (and of the rolling-resistance
    /// sign) near standstill [m/s].
    pub slip_speed_min: Quantity,
}

/// c₁, c₂ of a load quadratic y(F_z) = c₁·x + c₂·x², x = F_z/F_z,nom, from the values at
/// F_z,nom and 2·F_z,nom ((3.49)–(3.50)).
pub fn load_coefficients(at_nom: f64, at_2nom: f64) -> (f64, f64) {
    (2.0 * at_nom - 0.5 * at_2nom, 0.5 * at_2nom - at_nom)
}

impl Tyre {
    /// Checks units, plausible ranges, sources, and that the load quadratics give a valid
    /// TMsimple curve (0 < F_x,inf < F_x,max, dF_x0 > 0) for every load in
    /// (0, LOAD_RANGE·F_z,nom]; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.fz_nom.check(&k("fz_nom"), "N", 1000.0, 20000.0)?;
        let fz = self.fz_nom.value;
        // Friction coefficients 0.3-1.5 cover wet to dry asphalt on passenger-car tyres.
        self.fx_max_nom.check(&k("fx_max_nom"), "N", 0.3 * fz, 1.5 * fz)?;
        self.fx_max_2nom.check(&k("fx_max_2nom"), "N", 0.6 * fz, 3.0 * fz)?;
        self.fx_inf_nom.check(&k("fx_inf_nom"), "N", 0.2 * fz, 1.5 * fz)?;
        self.fx_inf_2nom.check(&k("fx_inf_2nom"), "N", 0.4 * fz, 3.0 * fz)?;
        self.dfx0_nom.check(&k("dfx0_nom"), "N", 5.0 * fz, 60.0 * fz)?;
        self.dfx0_2nom.check(&k("dfx0_2nom"), "N", 10.0 * fz, 120.0 * fz)?;
        self.wheel_inertia.check(&k("wheel_inertia"), "kg.m2", 0.1, 10.0)?;
        self.slip_speed_min.check(&k("slip_speed_min"), "m/s", 0.01, 2.0)?;
        for (name, at_nom, at_2nom) in
            [("fx_inf", &self.fx_inf_nom, &self.fx_inf_2nom), ("fx_max", &self.fx_max_nom, &self.fx_max_2nom)]
        {
            if at_2nom.value > 2.0 * at_nom.value {
                return Err(DataError(format!(
                    "{section}.{name}_2nom {} must not exceed twice {section}.{name}_nom {} (degressive load influence)",
                    at_2nom.value, at_nom.value
                )));
            }
        }
        if self.fx_inf_nom.value >= self.fx_max_nom.value {
            return Err(DataError(format!(
                "{section}.fx_inf_nom {} must be below {section}.fx_max_nom {}",
                self.fx_inf_nom.value, self.fx_max_nom.value
            )));
        }
        if self.fx_inf_2nom.value >= self.fx_max_2nom.value {
            return Err(DataError(format!(
                "{section}.fx_inf_2nom {} must be below {section}.fx_max_2nom {}",
                self.fx_inf_2nom.value, self.fx_max_2nom.value
            )));
        }
        // y(x)/x = c1 + c2·x is linear in x: positive on (0, LOAD_RANGE] iff positive at both
        // ends. The same holds for F_x,max − F_x,inf.
        let (a1, a2) = load_coefficients(self.fx_max_nom.value, self.fx_max_2nom.value);
        let (b1, b2) = load_coefficients(self.fx_inf_nom.value, self.fx_inf_2nom.value);
        let (c1, c2) = load_coefficients(self.dfx0_nom.value, self.dfx0_2nom.value);
        for (what, p1, p2) in
            [("F_x,max", a1, a2), ("F_x,inf", b1, b2), ("dF_x0", c1, c2), ("F_x,max - F_x,inf", a1 - b1, a2 - b2)]
        {
            if !(p1 > 0.0 && p1 + p2 * LOAD_RANGE > 0.0) {
                return Err(DataError(format!(
                    "{section}: the load quadratic (3.46)-(3.50) of {what} is not positive for every load up to \
                     {LOAD_RANGE} x fz_nom"
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    #[test]
    fn default_tyre_is_valid_and_plausible() {
        let t = VehicleData::default_data().unwrap().tyre;
        // Dry asphalt: mu_max = F_x,max/F_z about 1.0-1.1 at both loads.
        let mu1 = t.fx_max_nom.value / t.fz_nom.value;
        let mu2 = t.fx_max_2nom.value / (2.0 * t.fz_nom.value);
        assert!((1.0..=1.1).contains(&mu1) && (1.0..=1.1).contains(&mu2), "{mu1} {mu2}");
        assert!(mu2 < mu1, "degressive");
    }

    #[test]
    fn coefficients_reproduce_both_loads() {
        let (c1, c2) = super::load_coefficients(4950.0, 9450.0);
        // Hand calculation: c1 = 9900 - 4725 = 5175, c2 = 4725 - 4950 = -225.
        assert_eq!((c1, c2), (5175.0, -225.0));
        assert_eq!(c1 + c2, 4950.0);
        assert_eq!(2.0 * c1 + 4.0 * c2, 9450.0);
    }

    #[test]
    fn sliding_above_maximum_is_rejected_with_its_key() {
        let text = replace("fx_inf_nom = { value = 3940.0", "fx_inf_nom = { value = 5000.0");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("tyre.fx_inf_nom 5000 must be below tyre.fx_max_nom"), "{e}");
    }

    #[test]
    fn progressive_maximum_is_rejected() {
        let text = replace("fx_max_2nom = { value = 9450.0", "fx_max_2nom = { value = 9950.0");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("tyre.fx_max_2nom 9950 must not exceed twice"), "{e}");
    }

    #[test]
    fn quadratic_that_crosses_the_maximum_is_rejected() {
        // F_x,inf nearly linear in load while F_x,max is strongly degressive: F_x,inf
        // overtakes F_x,max below 3 x F_z,nom.
        let text = replace("fx_max_2nom = { value = 9450.0", "fx_max_2nom = { value = 8000.0");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("tyre: the load quadratic (3.46)-(3.50) of F_x,max - F_x,inf"), "{e}");
    }

    #[test]
    fn wrong_unit_is_named() {
        let text =
            replace("wheel_inertia = { value = 1.0, unit = \"kg.m2\"", "wheel_inertia = { value = 1.0, unit = \"kg\"");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("tyre.wheel_inertia: unit 'kg' given, 'kg.m2' expected"), "{e}");
    }
}
