//! Longitudinal vehicle dynamics (thesis §3.1.2): the driving resistances (3.1)–(3.5) and
//! the equation of motion (3.6)/(3.38).

use hev_data::Vehicle;

/// Body and road-load parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadLoad {
    pub mass: f64,
    /// c_W·A_f [m²].
    pub drag_area: f64,
    pub air_density: f64,
    /// a_R.
    pub rolling_coefficient: f64,
    pub gravity: f64,
}

impl RoadLoad {
    pub fn from_data(v: &Vehicle) -> Self {
        RoadLoad {
            mass: v.mass.value,
            drag_area: v.drag_area.value,
            air_density: v.air_density.value,
            rolling_coefficient: v.rolling_resistance.value,
            gravity: v.gravity.value,
        }
    }

    /// Rolling resistance F_r = a_R·m·g·cos β (3.1), as a magnitude.
    pub fn rolling(&self, grade: f64) -> f64 {
        self.rolling_coefficient * self.mass * self.gravity * grade.cos()
    }

    /// Air drag F_d = ½·c_W·ρ_A·A_f·v·|v| (3.2), opposing the motion.
    pub fn drag(&self, v: f64) -> f64 {
        0.5 * self.drag_area * self.air_density * v * v.abs()
    }

    /// Climbing resistance F_g = m·g·sin β (3.3), positive uphill.
    pub fn climbing(&self, grade: f64) -> f64 {
        self.mass * self.gravity * grade.sin()
    }

    /// Acceleration of the body from the sum of the longitudinal tyre forces of all wheels
    /// (3.38): m·a = ΣF_x − F_d − F_g. Rolling resistance acts in the tyre model (3.39).
    pub fn acceleration(&self, tyre_forces: f64, v: f64, grade: f64) -> f64 {
        (tyre_forces - self.drag(v) - self.climbing(grade)) / self.mass
    }

    /// The steady wheel force that holds speed `v` on `grade` (all resistances of (3.6)).
    pub fn steady_force(&self, v: f64, grade: f64) -> f64 {
        self.rolling(grade) * v.signum() + self.drag(v) + self.climbing(grade)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resistances_match_hand_calculation() {
        let r = RoadLoad { mass: 1800.0, drag_area: 0.61, air_density: 1.2, rolling_coefficient: 0.009, gravity: 9.81 };
        let v = 100.0 / 3.6;
        // F_d = 0.5·0.61·1.2·27.78² = 282.4 N; F_r = 0.009·1800·9.81 = 158.9 N
        assert!((r.drag(v) - 0.5 * 0.61 * 1.2 * v * v).abs() < 1e-9);
        assert!((r.drag(v) - 282.41).abs() < 0.01);
        assert!((r.rolling(0.0) - 158.922).abs() < 1e-9);
        assert_eq!(r.drag(-v), -r.drag(v), "drag opposes the motion");
        // 5 % grade: F_g = m·g·sin(atan 0.05)
        let beta = 0.05f64.atan();
        assert!((r.climbing(beta) - 1800.0 * 9.81 * beta.sin()).abs() < 1e-9);
        assert!((r.acceleration(1000.0, v, 0.0) - (1000.0 - r.drag(v)) / 1800.0).abs() < 1e-12);
        assert!((r.steady_force(v, 0.0) - (158.922 + r.drag(v))).abs() < 1e-9);
    }
}
