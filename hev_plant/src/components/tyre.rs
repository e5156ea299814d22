//! TMsimple tyre, longitudinal only (thesis §3.1.9, (3.39)–(3.50)), one wheel.
//!
//! - Wheel (3.39): Θ_T·ω̇_T = T_T − F_x·r_dyn − F_z·a_R·r_dyn, the rolling-resistance torque
//!   with a smooth sign near standstill ([`Tyre::rolling_torque`]).
//! - Slip velocity (3.40) v_s = ω·r_dyn − v_x and slip (3.41). The thesis switches the
//!   denominator on the sign of the wheel torque (ω·r when driving, v when braking); this
//!   model uses the larger of the two speeds, which is the same in steady driving/braking
//!   but continuous, and bounds it below by v_min (`[tyre].slip_speed_min`):
//!   s = (ω·r − v) / max(|ω·r|, |v|, v_min). Nothing divides by zero at v = 0; below v_min
//!   the tyre acts as a stiff linear damper F_x ≈ dF_x0·v_s/v_min, so the wheel–vehicle
//!   system creeps to rest exponentially instead of chattering — provided it is integrated
//!   (linearly) implicitly: its time constant Θ_T·v_min/(r²·dF_x0) is ~30 µs, far below a
//!   1 ms step. [`Tyre::force_linearised`] gives the partial derivatives that needs (the
//!   plant assembles the wheel equations of both axles from it and [`Tyre::rolling_torque`]).
//!   Known artefact: a braked wheel on a grade creeps at v_s = F_x·v_min/dF_x0 (a few mm/s).
//! - Force (3.42)–(3.45): F_x = K·sin[B·(1 − e^(−|s|/A))·sign s], K = F_x,max,
//!   B = π − arcsin(F_x,inf/F_x,max), A = K·B/dF_x0, with the degressive load dependence
//!   (3.46)–(3.50) of F_x,max, F_x,inf and dF_x0.
//!
//! Signs: F_x > 0 drives the vehicle forward, s > 0 when the wheel spins faster than it rolls.
//! Non-finite inputs count as 0; F_z is clamped to [0, LOAD_RANGE·F_z,nom] (a lifted wheel
//! transmits nothing; the load quadratics are checked up to LOAD_RANGE). Every function is
//! allocation-free and deterministic.

use hev_data::tyre::{load_coefficients, LOAD_RANGE};
use hev_data::{Tyre as TyreData, Vehicle};

/// A load quadratic y = c₁·x + c₂·x², x = F_z/F_z,nom ((3.46)–(3.48)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadQuadratic {
    pub c1: f64,
    pub c2: f64,
}

impl LoadQuadratic {
    /// From the values at F_z,nom and 2·F_z,nom ((3.49)–(3.50)).
    pub fn from_two_loads(at_nom: f64, at_2nom: f64) -> Self {
        let (c1, c2) = load_coefficients(at_nom, at_2nom);
        LoadQuadratic { c1, c2 }
    }

    /// y(x) = c₁·x + c₂·x².
    pub fn eval(&self, x: f64) -> f64 {
        x * self.per_unit(x)
    }

    /// y(x)/x = c₁ + c₂·x (finite at x = 0).
    fn per_unit(&self, x: f64) -> f64 {
        self.c1 + self.c2 * x
    }
}

/// TMsimple coefficients at one wheel load ((3.43)–(3.45)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// K = F_x,max [N].
    pub k: f64,
    /// B = π − arcsin(F_x,inf/F_x,max) [1].
    pub b: f64,
    /// A = K·B/dF_x0 [1].
    pub a: f64,
}

/// Slip and its partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slip {
    /// s [1].
    pub slip: f64,
    /// ∂s/∂ω [s/rad].
    pub d_omega: f64,
    /// ∂s/∂v [s/m].
    pub d_v: f64,
}

/// The longitudinal tyre force at a wheel speed, vehicle speed and load, with the partial
/// derivatives the plant's linearly implicit step of (ω, v) uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TyreForce {
    /// Slip s (3.41) [1].
    pub slip: f64,
    /// Longitudinal tyre force F_x [N].
    pub fx: f64,
    /// ∂F_x/∂ω [N.s/rad] and ∂F_x/∂v [N.s/m], through the slope dF_x/ds clamped at 0: beyond
    /// the force peak the TMsimple slope is negative, and linearising there would make the
    /// implicit step anti-damped, so the falling branch is treated explicitly.
    pub fx_d_omega: f64,
    pub fx_d_v: f64,
}

/// TMsimple parameters of one wheel.
#[derive(Clone, Debug, PartialEq)]
pub struct Tyre {
    /// F_z,nom [N].
    pub fz_nom: f64,
    pub fx_max: LoadQuadratic,
    pub fx_inf: LoadQuadratic,
    pub dfx0: LoadQuadratic,
    /// Dynamic radius r_dyn [m].
    pub radius: f64,
    /// Wheel inertia Θ_T [kg.m2].
    pub inertia: f64,
    /// Rolling-resistance coefficient a_R [1].
    pub rolling_coefficient: f64,
    /// v_min of the slip denominator and of the rolling-resistance sign [m/s].
    pub slip_speed_min: f64,
}

/// A sign function that is C¹ and exact outside |x| < 1: x·(3 − x²)/2 inside. Returns the
/// value and its derivative. NaN gives 0.
pub fn smooth_sign(x: f64) -> (f64, f64) {
    if x.is_nan() {
        (0.0, 0.0)
    } else if x >= 1.0 {
        (1.0, 0.0)
    } else if x <= -1.0 {
        (-1.0, 0.0)
    } else {
        (0.5 * x * (3.0 - x * x), 1.5 * (1.0 - x * x))
    }
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

impl Tyre {
    /// From `[tyre]`; r_dyn and a_R from `[vehicle]`.
    pub fn from_data(t: &TyreData, v: &Vehicle) -> Self {
        Tyre {
            fz_nom: t.fz_nom.value,
            fx_max: LoadQuadratic::from_two_loads(t.fx_max_nom.value, t.fx_max_2nom.value),
            fx_inf: LoadQuadratic::from_two_loads(t.fx_inf_nom.value, t.fx_inf_2nom.value),
            dfx0: LoadQuadratic::from_two_loads(t.dfx0_nom.value, t.dfx0_2nom.value),
            radius: v.wheel_radius.value,
            inertia: t.wheel_inertia.value,
            rolling_coefficient: v.rolling_resistance.value,
            slip_speed_min: t.slip_speed_min.value,
        }
    }

    /// The wheel load the model uses: non-finite or negative → 0, at most LOAD_RANGE·F_z,nom.
    pub fn clamp_load(&self, fz: f64) -> f64 {
        if fz.is_finite() {
            fz.clamp(0.0, LOAD_RANGE * self.fz_nom)
        } else {
            0.0
        }
    }

    /// K, B, A at wheel load `fz` ((3.43)–(3.48)). A is computed from the per-unit-load
    /// values so it stays finite at F_z = 0 (where K = 0).
    pub fn coefficients(&self, fz: f64) -> Coefficients {
        let x = self.clamp_load(fz) / self.fz_nom;
        let max_pu = self.fx_max.per_unit(x).max(f64::MIN_POSITIVE);
        let inf_pu = self.fx_inf.per_unit(x);
        let dfx0_pu = self.dfx0.per_unit(x).max(f64::MIN_POSITIVE);
        let b = std::f64::consts::PI - (inf_pu / max_pu).clamp(0.0, 1.0).asin();
        Coefficients { k: x * max_pu, b, a: max_pu * b / dfx0_pu }
    }

    /// Longitudinal force F_x(s, F_z) (3.42) [N].
    pub fn force(&self, slip: f64, fz: f64) -> f64 {
        self.force_and_slope(slip, fz).0
    }

    /// F_x and dF_x/ds at (s, F_z) [N, N].
    pub fn force_and_slope(&self, slip: f64, fz: f64) -> (f64, f64) {
        let c = self.coefficients(fz);
        let s = finite_or_zero(slip);
        let e = (-s.abs() / c.a).exp();
        let arg = c.b * (1.0 - e);
        let fx = c.k * arg.sin();
        let slope = c.k * arg.cos() * c.b * e / c.a;
        (if s < 0.0 { -fx } else { fx }, slope)
    }

    /// The largest force K and the slip where it occurs, from B·(1 − e^(−s/A)) = π/2:
    /// s_max = −A·ln(1 − π/(2B)) (infinite if F_x,inf = F_x,max).
    pub fn max_force(&self, fz: f64) -> (f64, f64) {
        let c = self.coefficients(fz);
        let q = 1.0 - std::f64::consts::FRAC_PI_2 / c.b;
        let s_max = if q > 0.0 { -c.a * q.ln() } else { f64::INFINITY };
        (c.k, s_max)
    }

    /// Slip (3.40)–(3.41) regularised: s = (ω·r − v)/max(|ω·r|, |v|, v_min).
    pub fn slip(&self, omega: f64, v: f64) -> f64 {
        self.slip_and_partials(omega, v).slip
    }

    /// Slip and ∂s/∂ω, ∂s/∂v (one-sided at the kinks of the max, taking the branch named
    /// first: |ω·r|, then |v|, then v_min).
    pub fn slip_and_partials(&self, omega: f64, v: f64) -> Slip {
        let (omega, v) = (finite_or_zero(omega), finite_or_zero(v));
        let u = omega * self.radius;
        let v_slip = u - v;
        let (du, dv, den) = if u.abs() >= v.abs() && u.abs() >= self.slip_speed_min {
            // s = (u − v)/|u|: ∂s/∂u = v·sgn(u)/u², ∂s/∂v = −1/|u|.
            (v * u.signum() / (u * u), -1.0 / u.abs(), u.abs())
        } else if v.abs() >= self.slip_speed_min {
            // s = (u − v)/|v|: ∂s/∂u = 1/|v|, ∂s/∂v = −u·sgn(v)/v².
            (1.0 / v.abs(), -u * v.signum() / (v * v), v.abs())
        } else {
            (1.0 / self.slip_speed_min, -1.0 / self.slip_speed_min, self.slip_speed_min)
        };
        Slip { slip: v_slip / den, d_omega: du * self.radius, d_v: dv }
    }

    /// Rolling-resistance torque F_z·a_R·r_dyn·sgn(ω) of (3.39), with the sign smoothed
    /// over |ω·r| < v_min ([`smooth_sign`]); it opposes the rotation. Returns the torque and
    /// its derivative with respect to ω.
    pub fn rolling_torque(&self, omega: f64, fz: f64) -> (f64, f64) {
        let scale = self.clamp_load(fz) * self.rolling_coefficient * self.radius;
        let (sign, d_sign) = smooth_sign(finite_or_zero(omega) * self.radius / self.slip_speed_min);
        (scale * sign, scale * d_sign * self.radius / self.slip_speed_min)
    }

    /// The tyre force at wheel speed `omega`, vehicle speed `v` and wheel load `fz`, linearised
    /// for the plant's implicit step of the wheel equation (3.39) ([`TyreForce`]).
    pub fn force_linearised(&self, omega: f64, v: f64, fz: f64) -> TyreForce {
        let s = self.slip_and_partials(omega, v);
        let (fx, slope) = self.force_and_slope(s.slip, fz);
        let slope = slope.max(0.0);
        TyreForce { slip: s.slip, fx, fx_d_omega: slope * s.d_omega, fx_d_v: slope * s.d_v }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hev_data::VehicleData;
    use std::f64::consts::PI;

    /// The wheel equation (3.39) of one free wheel and its partials, from the functions the
    /// plant uses: ω̇ = (T_T − F_x·r − T_roll)/Θ_T with the slope not clamped.
    struct WheelDerivative {
        fx: f64,
        fx_d_omega: f64,
        fx_d_v: f64,
        omega_dot: f64,
        omega_dot_d_omega: f64,
        omega_dot_d_v: f64,
    }

    fn wheel_derivative(t: &Tyre, torque: f64, omega: f64, v: f64, fz: f64) -> WheelDerivative {
        let s = t.slip_and_partials(omega, v);
        let (fx, slope) = t.force_and_slope(s.slip, fz);
        let (roll, roll_d_omega) = t.rolling_torque(omega, fz);
        let (fx_d_omega, fx_d_v) = (slope * s.d_omega, slope * s.d_v);
        WheelDerivative {
            fx,
            fx_d_omega,
            fx_d_v,
            omega_dot: (finite_or_zero(torque) - fx * t.radius - roll) / t.inertia,
            omega_dot_d_omega: -(fx_d_omega * t.radius + roll_d_omega) / t.inertia,
            omega_dot_d_v: -fx_d_v * t.radius / t.inertia,
        }
    }

    fn tyre() -> (Tyre, TyreData) {
        let d = VehicleData::default_data().unwrap();
        (Tyre::from_data(&d.tyre, &d.vehicle), d.tyre)
    }

    /// (3.42)–(3.45) evaluated directly from the data values at one of the two loads.
    fn hand(fmax: f64, finf: f64, dfx0: f64, s: f64) -> f64 {
        let k = fmax;
        let b = PI - (finf / fmax).asin();
        let a = k * b / dfx0;
        k * (b * (1.0 - (-s.abs() / a).exp()) * s.signum()).sin()
    }

    #[test]
    fn curve_matches_hand_evaluation_at_both_loads() {
        let (t, d) = tyre();
        let fz = d.fz_nom.value;
        let loads = [
            (fz, d.fx_max_nom.value, d.fx_inf_nom.value, d.dfx0_nom.value),
            (2.0 * fz, d.fx_max_2nom.value, d.fx_inf_2nom.value, d.dfx0_2nom.value),
        ];
        for (load, fmax, finf, dfx0) in loads {
            for s in [-1.0, -0.3, -0.12, -0.01, 1e-4, 0.02, 0.05, 0.1, 0.15, 0.25, 0.5, 0.9] {
                let (got, want) = (t.force(s, load), hand(fmax, finf, dfx0, s));
                assert!((got - want).abs() <= 1e-9 * want.abs(), "Fz {load} s {s}: {got} vs {want}");
            }
        }
        // One point by hand: at F_z,nom, s = 0.05: B = pi - asin(3940/4950) = 2.221002,
        // A = 4950 B/110000 = 0.0999451, B (1 - e^(-0.500275)) = 0.87422 rad,
        // F = 4950 sin(0.87422) = 3797.01 N.
        let f = t.force(0.05, fz);
        assert!((f - 3797.01).abs() < 0.01, "{f}");
    }

    #[test]
    fn initial_slope_is_dfx0() {
        let (t, d) = tyre();
        for (load, dfx0) in [(d.fz_nom.value, d.dfx0_nom.value), (2.0 * d.fz_nom.value, d.dfx0_2nom.value)] {
            let h = 1e-7;
            let fd = (t.force(h, load) - t.force(-h, load)) / (2.0 * h);
            assert!((fd / dfx0 - 1.0).abs() < 1e-4, "{fd} vs {dfx0}");
            let (_, slope) = t.force_and_slope(0.0, load);
            assert!((slope / dfx0 - 1.0).abs() < 1e-12, "{slope}");
        }
    }

    #[test]
    fn slope_matches_finite_difference() {
        let (t, _) = tyre();
        for fz in [1000.0, 4500.0, 7000.0] {
            for s in [-0.4, -0.08, 0.01, 0.1, 0.2, 0.6] {
                let h = 1e-6;
                let fd = (t.force(s + h, fz) - t.force(s - h, fz)) / (2.0 * h);
                let (_, slope) = t.force_and_slope(s, fz);
                assert!((fd - slope).abs() < 1e-6 * t.fz_nom * 10.0, "Fz {fz} s {s}: {fd} vs {slope}");
            }
        }
    }

    #[test]
    fn maximum_force_and_its_slip() {
        let (t, d) = tyre();
        for (load, fmax) in [(d.fz_nom.value, d.fx_max_nom.value), (2.0 * d.fz_nom.value, d.fx_max_2nom.value)] {
            let (k, s_max) = t.max_force(load);
            // Analytic s_max from (3.42): B(1 - e^(-s/A)) = pi/2, with B, A computed here.
            let finf = if load == d.fz_nom.value { d.fx_inf_nom.value } else { d.fx_inf_2nom.value };
            let dfx0 = if load == d.fz_nom.value { d.dfx0_nom.value } else { d.dfx0_2nom.value };
            let b = PI - (finf / fmax).asin();
            let a = fmax * b / dfx0;
            let s_hand = -a * (1.0 - PI / (2.0 * b)).ln();
            assert!((s_max / s_hand - 1.0).abs() < 1e-9, "{s_max} {s_hand}");
            assert!((k / fmax - 1.0).abs() < 1e-12);
            // Numerical maximum: the slope changes sign at s_max (bisection on dF/ds).
            let (mut lo, mut hi) = (0.01, 0.5);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if t.force_and_slope(mid, load).1 > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            assert!((lo / s_hand - 1.0).abs() < 1e-6, "{lo} vs {s_hand}");
            let f_peak = t.force(lo, load);
            assert!((f_peak / fmax - 1.0).abs() < 1e-6, "{f_peak} vs {fmax}");
            // No slip on a fine grid gives more than F_x,max.
            assert!((0..=2000).all(|i| t.force(i as f64 * 5e-4, load) <= fmax * (1.0 + 1e-12)));
        }
        // Default tyre: peak at s = 0.123 (F_z,nom) and 0.128 (2 F_z,nom).
        assert!((t.max_force(4500.0).1 - 0.1228).abs() < 5e-4, "{}", t.max_force(4500.0).1);
        assert!((t.max_force(9000.0).1 - 0.1280).abs() < 5e-4, "{}", t.max_force(9000.0).1);
    }

    #[test]
    fn saturates_at_sliding_force() {
        let (t, d) = tyre();
        for (load, finf) in [(d.fz_nom.value, d.fx_inf_nom.value), (2.0 * d.fz_nom.value, d.fx_inf_2nom.value)] {
            for s in [1.0, 2.0] {
                let f = t.force(s, load);
                assert!((f / finf - 1.0).abs() < 1e-3, "s {s}: {f} vs {finf}");
            }
        }
    }

    #[test]
    fn odd_in_slip() {
        let (t, _) = tyre();
        for fz in [0.0, 2000.0, 4500.0, 9000.0] {
            for s in [0.0, 1e-3, 0.05, 0.13, 0.7, 2.0] {
                let (f, d) = t.force_and_slope(s, fz);
                let (fm, dm) = t.force_and_slope(-s, fz);
                assert_eq!(f, -fm, "F(-s) = -F(s) at s {s}");
                assert_eq!(d, dm, "dF/ds even at s {s}");
            }
        }
    }

    #[test]
    fn load_dependence_is_degressive() {
        let (t, _) = tyre();
        let fz = t.fz_nom;
        assert!(t.max_force(2.0 * fz).0 < 2.0 * t.max_force(fz).0);
        assert!(t.fx_max.c2 < 0.0 && t.fx_inf.c2 < 0.0);
        // Quadratics reproduce both data points (3.46)-(3.50).
        assert!((t.fx_max.eval(1.0) - 4950.0).abs() < 1e-9 && (t.fx_max.eval(2.0) - 9450.0).abs() < 1e-9);
        // Force grows with load, less than proportionally, at any slip.
        for s in [0.02, 0.1, 0.5] {
            let (f1, f2) = (t.force(s, fz), t.force(s, 2.0 * fz));
            assert!(f2 > f1 && f2 < 2.0 * f1 * 1.05, "s {s}: {f1} {f2}");
        }
    }

    #[test]
    fn zero_and_absurd_loads_are_safe() {
        let (t, _) = tyre();
        assert_eq!(t.force(0.1, 0.0), 0.0);
        assert_eq!(t.force(0.1, -500.0), 0.0, "lifted wheel");
        assert_eq!(t.force(0.1, f64::NAN), 0.0);
        assert_eq!(t.force(f64::NAN, 4500.0), 0.0);
        assert_eq!(t.force(0.1, 1e9), t.force(0.1, LOAD_RANGE * t.fz_nom), "clamped");
        assert!(t.force(f64::INFINITY, 4500.0).is_finite());
        let (f, d) = t.force_and_slope(0.1, 0.0);
        assert!(f == 0.0 && d.is_finite());
    }

    #[test]
    fn slip_is_regularised_at_standstill() {
        let (t, _) = tyre();
        let r = t.radius;
        assert_eq!(t.slip(0.0, 0.0), 0.0);
        // Driving: denominator omega r; braking: denominator v (3.41).
        assert!((t.slip(10.0 / r * 1.1, 10.0) - 0.1 / 1.1).abs() < 1e-12);
        assert!((t.slip(10.0 / r * 0.9, 10.0) + 0.1).abs() < 1e-12);
        // Below v_min: (omega r - v)/v_min, bounded.
        assert!((t.slip(0.1 / r, 0.05) - 0.05 / 0.3).abs() < 1e-12);
        // Locked wheel: s = -1; spinning at standstill: s = +1.
        assert_eq!(t.slip(0.0, 5.0), -1.0);
        assert_eq!(t.slip(20.0, 0.0), 1.0);
        assert!(t.slip(f64::NAN, 3.0).is_finite());
    }

    #[test]
    fn slip_partials_match_finite_differences() {
        let (t, _) = tyre();
        let r = t.radius;
        // One point in each branch of the max: |omega r| largest, |v| largest, v_min, reverse.
        for (omega, v) in [(22.0 / r, 20.0), (18.0 / r, 20.0), (0.1 / r, 0.05), (-5.0 / r, -5.5), (-6.0 / r, -5.5)] {
            let p = t.slip_and_partials(omega, v);
            let (hw, hv) = (1e-6 * (omega.abs() + 1.0), 1e-6 * (v.abs() + 1.0));
            let dw = (t.slip(omega + hw, v) - t.slip(omega - hw, v)) / (2.0 * hw);
            let dv = (t.slip(omega, v + hv) - t.slip(omega, v - hv)) / (2.0 * hv);
            assert!((dw - p.d_omega).abs() < 1e-6 * (1.0 + p.d_omega.abs()), "({omega},{v}) {dw} {}", p.d_omega);
            assert!((dv - p.d_v).abs() < 1e-6 * (1.0 + p.d_v.abs()), "({omega},{v}) {dv} {}", p.d_v);
        }
        // Wheel-equation partials: dFx/domega = dFx/ds ds/domega.
        let (omega, v, fz) = (21.0 / r, 20.0, 5000.0);
        let w = wheel_derivative(&t, 100.0, omega, v, fz);
        let h = 1e-5;
        let fd = (wheel_derivative(&t, 100.0, omega + h, v, fz).omega_dot
            - wheel_derivative(&t, 100.0, omega - h, v, fz).omega_dot)
            / (2.0 * h);
        assert!((fd / w.omega_dot_d_omega - 1.0).abs() < 1e-5, "{fd} {}", w.omega_dot_d_omega);
        let fd = (wheel_derivative(&t, 100.0, omega, v + h, fz).fx - wheel_derivative(&t, 100.0, omega, v - h, fz).fx)
            / (2.0 * h);
        assert!((fd / w.fx_d_v - 1.0).abs() < 1e-5, "{fd} {}", w.fx_d_v);
        // The plant's linearisation: these partials on the rising branch, none beyond the
        // force peak (s = 0.5 here), where the slope is negative.
        let lin = t.force_linearised(omega, v, fz);
        assert_eq!((lin.fx, lin.fx_d_v), (w.fx, w.fx_d_v));
        let beyond = t.force_linearised(40.0 / r, 20.0, fz);
        assert!(t.force_and_slope(beyond.slip, fz).1 < 0.0, "beyond the peak at s = {}", beyond.slip);
        assert_eq!((beyond.fx_d_omega, beyond.fx_d_v), (0.0, 0.0));
        assert_eq!(beyond.fx, t.force(beyond.slip, fz));
    }

    #[test]
    fn rolling_torque_has_a_smooth_sign() {
        let (t, _) = tyre();
        let fz = 5000.0;
        let full = fz * t.rolling_coefficient * t.radius;
        // Hand: 5000 N x 0.009 x 0.317 m = 14.265 N.m.
        assert!((full - 14.265).abs() < 1e-9);
        assert!((t.rolling_torque(10.0, fz).0 - full).abs() < 1e-12);
        assert!((t.rolling_torque(-10.0, fz).0 + full).abs() < 1e-12);
        assert_eq!(t.rolling_torque(0.0, fz).0, 0.0);
        // Continuous at |omega r| = v_min, derivative 1.5/v_min·r·scale at 0.
        let w_min = t.slip_speed_min / t.radius;
        assert!((t.rolling_torque(w_min * (1.0 - 1e-9), fz).0 - full).abs() < 1e-6);
        let (_, d0) = t.rolling_torque(0.0, fz);
        assert!((d0 - 1.5 * full / w_min).abs() < 1e-9);
    }

    /// A quarter vehicle (one wheel carrying m/4) coasting and braking to rest, integrated
    /// with linearly implicit Euler on (ω, v): the speed must fall monotonically, never
    /// change sign, and come to rest without chatter at 1 ms and at 10 ms.
    #[test]
    fn creeps_to_rest_without_chatter() {
        let (t, _) = tyre();
        let mass = 450.0;
        let fz = mass * 9.80665;
        let brake = 300.0; // N.m, about 2.1 m/s² on the quarter vehicle
        for h in [1e-3, 1e-2] {
            let (mut omega, mut v) = (3.0 / t.radius, 3.0);
            let mut v_prev = v;
            let steps = (20.0 / h) as usize;
            for _ in 0..steps {
                let (sb, dsb) = smooth_sign(omega * t.radius / t.slip_speed_min);
                let torque = -brake * sb;
                let d_torque = -brake * dsb * t.radius / t.slip_speed_min;
                let w = wheel_derivative(&t, torque, omega, v, fz);
                // J = [[dw/dw, dw/dv], [dv/dw, dv/dv]], f = [omega_dot, Fx/m].
                let j11 = w.omega_dot_d_omega + d_torque / t.inertia;
                let (j12, j21, j22) = (w.omega_dot_d_v, w.fx_d_omega / mass, w.fx_d_v / mass);
                let (f1, f2) = (w.omega_dot, w.fx / mass);
                let (a11, a12, a21, a22) = (1.0 - h * j11, -h * j12, -h * j21, 1.0 - h * j22);
                let det = a11 * a22 - a12 * a21;
                let d_omega = h * (a22 * f1 - a12 * f2) / det;
                let d_v = h * (a11 * f2 - a21 * f1) / det;
                omega += d_omega;
                v += d_v;
                assert!(v <= v_prev + 1e-12, "h {h}: speed rose {v_prev} -> {v}");
                assert!(v >= -1e-9 && omega >= -1e-9, "h {h}: reversed: v {v} omega {omega}");
                v_prev = v;
            }
            assert!(v < 1e-3 && omega * t.radius < 1e-3, "h {h}: not at rest: v {v}, omega r {}", omega * t.radius);
        }
    }
}
