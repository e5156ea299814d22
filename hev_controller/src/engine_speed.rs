//! Engine-speed relation of the driveability controller (thesis §3.3.2, Fig. 3.22/3.42,
//! SPEC §5 strategy 1): ω_ICE,target = f(v, style), piecewise linear in v for the eco
//! (style 0), normal (0.5) and sporty (1) lines of `[driveability]`, and linear in the style
//! between them (0 … 0.5 between eco and normal, 0.5 … 1 between normal and sporty). The
//! same relation holds for acceleration and deceleration. In series mode the ICE torque is
//! taken from the eCVT target line at the target speed and the generator holds the speed:
//! its proportional part is (3.72), p_EG = K_p·Δω_ICE (`[strategy].eg_speed_gain`), completed
//! by the ICE-torque feed-forward and the integral of the eCVT speed controller
//! ([`crate::ecvt::Ecvt::step`]) so that the speed is held without offset.

use hev_data::{tables::Curve, VehicleData};

use crate::finite_or;

const RPM: f64 = std::f64::consts::PI / 30.0;

/// The three engine-speed lines [m/s → rpm].
#[derive(Clone, Debug, PartialEq)]
pub struct EngineSpeed {
    pub eco: Curve,
    pub normal: Curve,
    pub sporty: Curve,
}

impl EngineSpeed {
    pub fn from_data(data: &VehicleData) -> Self {
        let d = &data.driveability;
        EngineSpeed {
            eco: d.ice_speed_eco.clone(),
            normal: d.ice_speed_normal.clone(),
            sporty: d.ice_speed_sporty.clone(),
        }
    }

    /// Target engine speed [rpm] at vehicle speed `v` [m/s] for `style` ∈ [0, 1].
    pub fn target_rpm(&self, v: f64, style: f64) -> f64 {
        let v = finite_or(v, 0.0).abs();
        let s = finite_or(style, 0.5).clamp(0.0, 1.0);
        if s <= 0.5 {
            let f = s / 0.5;
            let (a, b) = (self.eco.eval(v), self.normal.eval(v));
            a + f * (b - a)
        } else {
            let f = (s - 0.5) / 0.5;
            let (a, b) = (self.normal.eval(v), self.sporty.eval(v));
            a + f * (b - a)
        }
    }

    /// Target engine speed [rad/s].
    pub fn target(&self, v: f64, style: f64) -> f64 {
        self.target_rpm(v, style) * RPM
    }
}

/// The generator P-controller (3.72): EG pedal p_EG = K_p·Δω_ICE, Δω = ω_target − ω, limited
/// to [−1, 1] (> 0 motoring); the EG torque is p_EG times its torque limit.
pub fn eg_pedal(kp: f64, omega_target: f64, omega: f64) -> f64 {
    finite_or(kp * (omega_target - omega), 0.0).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ecvt::Ecvt;

    #[test]
    fn lines_at_their_defining_points() {
        let l = EngineSpeed::from_data(&crate::default_data());
        // Eco: 1900-3000 rpm at 10-20 m/s, 5000 rpm at 35 m/s.
        assert_eq!(l.target_rpm(10.0, 0.0), 1900.0);
        assert_eq!(l.target_rpm(20.0, 0.0), 3000.0);
        assert_eq!(l.target_rpm(35.0, 0.0), 5000.0);
        assert_eq!(l.target_rpm(15.0, 0.0), 2450.0);
        // Normal: one straight line (equal slopes), 6000 rpm at high speed.
        let slope = |a: f64, b: f64| (l.target_rpm(b, 0.5) - l.target_rpm(a, 0.5)) / (b - a);
        assert!((slope(0.0, 10.0) - slope(20.0, 42.0)).abs() < 1e-9);
        assert_eq!(l.target_rpm(42.0, 0.5), 6000.0);
        // Sporty: ~4000 rpm at 10 m/s, 6000 rpm at high speed.
        assert_eq!(l.target_rpm(10.0, 1.0), 4000.0);
        assert_eq!(l.target_rpm(35.0, 1.0), 6000.0);
        // Order eco < normal < sporty over the range.
        for k in 1..42 {
            let v = k as f64;
            assert!(l.target_rpm(v, 0.0) < l.target_rpm(v, 0.5) && l.target_rpm(v, 0.5) < l.target_rpm(v, 1.0), "{v}");
        }
        // ~100 kW at 6000 rpm on the eCVT line (normal and sporty at high speed).
        let e = Ecvt::from_data(&VehicleData::default_data().unwrap());
        let w = 6000.0 * RPM;
        let p = e.line_torque_at_speed(w) * w;
        assert!((p - 100e3).abs() < 10e3, "{p}");
    }

    #[test]
    fn interpolation_between_the_styles() {
        let l = EngineSpeed::from_data(&crate::default_data());
        for &v in &[0.0, 5.0, 10.0, 17.0, 35.0, 50.0] {
            let (e, n, s) = (l.target_rpm(v, 0.0), l.target_rpm(v, 0.5), l.target_rpm(v, 1.0));
            assert!((l.target_rpm(v, 0.25) - 0.5 * (e + n)).abs() < 1e-9);
            assert!((l.target_rpm(v, 0.75) - 0.5 * (n + s)).abs() < 1e-9);
            assert!((l.target_rpm(v, 0.1) - (e + 0.2 * (n - e))).abs() < 1e-9);
            // Outside [0, 1] clamped; the same for negative speeds (reverse).
            assert_eq!(l.target_rpm(v, -1.0), e);
            assert_eq!(l.target_rpm(v, 2.0), s);
            assert_eq!(l.target_rpm(-v, 0.3), l.target_rpm(v, 0.3));
        }
        assert!((l.target(10.0, 1.0) - 4000.0 * RPM).abs() < 1e-9);
        assert!(l.target_rpm(f64::NAN, f64::NAN).is_finite());
    }

    #[test]
    fn generator_p_controller() {
        assert_eq!(eg_pedal(0.01, 300.0, 250.0), 0.5);
        assert_eq!(eg_pedal(0.01, 300.0, 350.0), -0.5);
        assert_eq!(eg_pedal(0.01, 300.0, 500.0), -1.0);
        assert_eq!(eg_pedal(0.01, f64::NAN, 500.0), 0.0);
    }
}
