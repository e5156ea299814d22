//! Friction clutch between the ICE shaft and the summation gear (thesis §3.1.8): torque
//! capacity (3.27) with a slip-dependent friction coefficient (Fig. 3.10b), and the
//! stick/slip dynamics of two inertias in the generalised coordinates of Zanasi et al.
//! (3.28)–(3.32): z₁ is the momentum-weighted mean speed, z₂ the slip speed.
//!
//! The sliding-mode chattering the thesis mentions for z₂ = 0 is avoided by switching
//! explicitly: while locked the reduced-order system (3.28) is integrated and the torque
//! needed to stay locked is compared with the static capacity; while slipping (3.32) is
//! integrated and the clutch locks when z₂ crosses zero with a locking torque within the
//! static capacity. Locking keeps z₁, i.e. it conserves angular momentum.

use hev_data::Driveline;

use hev_data::lag::Decay;
use serde::{Deserialize, Serialize};

/// Clutch parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Clutch {
    pub plates: f64,
    pub radius: f64,
    pub mu_static: f64,
    pub mu_sliding: f64,
    pub slip_speed: f64,
    pub force_max: f64,
    pub time_constant: f64,
    /// e^(−h/τ) of the actuator lag for the internal step.
    pub decay: Decay,
}

/// Clutch state: actuator force and whether the plates stick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClutchState {
    /// Axial force F_x,CL [N].
    pub force: f64,
    pub locked: bool,
}

impl Clutch {
    pub fn from_data(d: &Driveline) -> Self {
        Clutch {
            plates: d.clutch_plates.value,
            radius: d.clutch_radius.value,
            mu_static: d.clutch_mu_static.value,
            mu_sliding: d.clutch_mu_sliding.value,
            slip_speed: d.clutch_slip_speed.value,
            force_max: d.clutch_force_max.value,
            time_constant: d.clutch_time_constant.value,
            decay: Decay::new(d.clutch_time_constant.value, f64::NAN),
        }
    }

    /// The same clutch with its actuator lag's decay precomputed for the internal step `h`.
    pub fn with_step(mut self, h: f64) -> Self {
        self.decay = Decay::new(self.time_constant, h);
        self
    }

    /// μ(Δω): μ₀ without slip, falling exponentially to μ_sl with the slip speed (Fig. 3.10b).
    pub fn friction_coefficient(&self, slip: f64) -> f64 {
        // Without slip the exponent is ±0 and e^(±0) = 1 exactly (the static capacity is
        // asked for every step): skip the exponential there, same bits.
        let decay = if slip == 0.0 && self.slip_speed != 0.0 && !self.slip_speed.is_nan() {
            1.0
        } else {
            (-slip.abs() / self.slip_speed).exp()
        };
        self.mu_sliding + (self.mu_static - self.mu_sliding) * decay
    }

    /// Transmissible torque T_CL = N·r_m·μ·F (3.27) at a slip speed.
    pub fn capacity(&self, force: f64, slip: f64) -> f64 {
        self.plates * self.radius * self.friction_coefficient(slip) * force.max(0.0)
    }

    /// Static capacity (no slip) at a force.
    pub fn static_capacity(&self, force: f64) -> f64 {
        self.capacity(force, 0.0)
    }

    /// Actuator: the axial force follows `command`·F_max with a first-order lag, integrated
    /// exactly over `h`. Non-finite commands count as open.
    pub fn step_actuator(&self, state: &mut ClutchState, command: f64, h: f64) {
        let command = if command.is_finite() { command.clamp(0.0, 1.0) } else { 0.0 };
        let target = command * self.force_max;
        let decay = self.decay.over(self.time_constant, h);
        state.force = target + (state.force - target) * decay;
    }
}

/// Two inertias coupled by the clutch: Θ_in (ICE side) and Θ_out (drivetrain side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClutchPair {
    pub theta_in: f64,
    pub theta_out: f64,
}

impl ClutchPair {
    /// Θ_Σ = Θ_in + Θ_out.
    pub fn theta_sum(&self) -> f64 {
        self.theta_in + self.theta_out
    }

    /// Θ_Π = Θ_in·Θ_out.
    pub fn theta_product(&self) -> f64 {
        self.theta_in * self.theta_out
    }

    /// z = K⁻¹·ω: (z₁, z₂) = (momentum-weighted mean speed, slip speed), inverse of (3.30)–(3.31).
    pub fn to_generalised(&self, omega_in: f64, omega_out: f64) -> (f64, f64) {
        ((self.theta_in * omega_in + self.theta_out * omega_out) / self.theta_sum(), omega_in - omega_out)
    }

    /// ω = K·z (3.30)–(3.31).
    pub fn to_speeds(&self, z1: f64, z2: f64) -> (f64, f64) {
        (z1 + self.theta_out / self.theta_sum() * z2, z1 - self.theta_in / self.theta_sum() * z2)
    }

    /// The clutch torque that keeps both sides at one speed when `t_in` drives the input and
    /// `t_out` loads the output: (Θ_out·T_in + Θ_in·T_out)/Θ_Σ, from (3.28)–(3.29).
    pub fn locking_torque(&self, t_in: f64, t_out: f64) -> f64 {
        (self.theta_out * t_in + self.theta_in * t_out) / self.theta_sum()
    }
}

/// The torque the clutch transmits in a step, and whether it stays locked (3.28)–(3.31), with
/// the input driven by `t_in` and the output loaded by `t_out`, at the slip speed `slip`:
/// a locked clutch stays locked while the locking torque is within the static capacity and
/// then transmits it; a slipping one transmits the sliding capacity against the slip; at
/// zero slip (just broken loose) the static capacity, at most the locking torque, in its
/// direction. The plant's step ([`crate::plant::Plant::step`]) decides with this.
pub fn transmitted_torque(
    clutch: &Clutch,
    state: &mut ClutchState,
    pair: &ClutchPair,
    t_in: f64,
    t_out: f64,
    slip: f64,
) -> f64 {
    let locking = pair.locking_torque(t_in, t_out);
    let static_capacity = clutch.static_capacity(state.force);
    if state.locked && locking.abs() > static_capacity {
        state.locked = false;
    }
    if state.locked {
        locking
    } else if slip == 0.0 {
        static_capacity.min(locking.abs()) * locking.signum()
    } else {
        clutch.capacity(state.force, slip) * slip.signum()
    }
}

/// Whether a slipping clutch sticks at the end of a step: the slip speed crossed (or
/// reached) zero from `slip_before` to `slip_after`, the clutch is pressed, and the static
/// capacity holds the locking torque. The plant's step locks with this.
pub fn sticks(
    clutch: &Clutch,
    state: &ClutchState,
    pair: &ClutchPair,
    t_in: f64,
    t_out: f64,
    slip_before: f64,
    slip_after: f64,
) -> bool {
    slip_after * slip_before <= 0.0
        && state.force > 0.0
        && pair.locking_torque(t_in, t_out).abs() <= clutch.static_capacity(state.force)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (ż₁, ż₂) of (3.32) for a transmitted clutch torque `t_clutch` (signed: positive
    /// drives the output).
    fn derivatives(pair: &ClutchPair, t_in: f64, t_out: f64, t_clutch: f64) -> (f64, f64) {
        let dz1 = (t_in - t_out) / pair.theta_sum();
        let dz2 = (pair.theta_out * t_in + pair.theta_in * t_out - pair.theta_sum() * t_clutch) / pair.theta_product();
        (dz1, dz2)
    }

    /// One semi-implicit Euler step of a free two-inertia clutch system with external
    /// torques (input drive `t_in`, output load `t_out`) held over the step, in the
    /// generalised coordinates (3.30)–(3.32), deciding with the plant's functions
    /// ([`transmitted_torque`], [`sticks`]). Returns the transmitted torque.
    fn step_pair(
        clutch: &Clutch,
        state: &mut ClutchState,
        pair: &ClutchPair,
        omega: &mut (f64, f64),
        t_in: f64,
        t_out: f64,
        h: f64,
    ) -> f64 {
        let (z1, z2) = pair.to_generalised(omega.0, omega.1);
        let t_cl = transmitted_torque(clutch, state, pair, t_in, t_out, z2);
        let (dz1, dz2) = derivatives(pair, t_in, t_out, t_cl);
        let z1 = z1 + h * dz1;
        let z2 = if state.locked {
            0.0
        } else {
            let next = z2 + h * dz2;
            if sticks(clutch, state, pair, t_in, t_out, z2, next) {
                state.locked = true;
                0.0
            } else {
                next
            }
        };
        *omega = pair.to_speeds(z1, z2);
        t_cl
    }

    fn clutch() -> Clutch {
        Clutch::from_data(&hev_data::VehicleData::default_data().unwrap().driveline)
    }

    #[test]
    fn friction_without_slip_is_the_exponential_formula_bit_for_bit() {
        let c = clutch();
        for slip in [0.0, -0.0, 1e-300, -2.5, 40.0] {
            let formula = c.mu_sliding + (c.mu_static - c.mu_sliding) * (-f64::abs(slip) / c.slip_speed).exp();
            assert_eq!(c.friction_coefficient(slip).to_bits(), formula.to_bits(), "{slip}");
        }
        assert!(c.friction_coefficient(f64::NAN).is_nan());
    }

    const PAIR: ClutchPair = ClutchPair { theta_in: 0.2, theta_out: 0.8 };

    #[test]
    fn capacity_is_plates_radius_mu_force() {
        let c = clutch();
        // Default data: 4 · 0.075 m · 0.14 · 10 kN = 420 N·m static.
        assert!((c.static_capacity(c.force_max) - 420.0).abs() < 1e-9);
        // Far into slip μ → μ_sl: 4 · 0.075 · 0.12 · 10 kN = 360 N·m.
        assert!((c.capacity(c.force_max, 1e3) - 360.0).abs() < 1e-6);
        assert_eq!(c.capacity(-5.0, 0.0), 0.0, "a negative force transmits nothing");
    }

    #[test]
    fn generalised_coordinates_invert() {
        let (z1, z2) = PAIR.to_generalised(100.0, 40.0);
        assert!((z1 - 52.0).abs() < 1e-12, "momentum-weighted mean");
        assert_eq!(z2, 60.0);
        let (a, b) = PAIR.to_speeds(z1, z2);
        assert!((a - 100.0).abs() < 1e-12 && (b - 40.0).abs() < 1e-12);
    }

    #[test]
    fn locked_clutch_transfers_the_locking_torque() {
        let c = clutch();
        let mut s = ClutchState { force: c.force_max, locked: true };
        let mut w = (50.0, 50.0);
        let t = step_pair(&c, &mut s, &PAIR, &mut w, 100.0, 20.0, 1e-3);
        // (0.8·100 + 0.2·20)/1.0 = 84 N·m; both sides accelerate at (100 − 20)/1.0 = 80 rad/s².
        assert!((t - 84.0).abs() < 1e-12);
        assert!(s.locked);
        assert!((w.0 - 50.08).abs() < 1e-12 && (w.1 - 50.08).abs() < 1e-12);
    }

    #[test]
    fn slipping_clutch_transmits_capacity_against_the_slip() {
        let c = clutch();
        for slip in [30.0, -30.0] {
            let mut s = ClutchState { force: 0.5 * c.force_max, locked: false };
            let mut w = (100.0 + slip, 100.0);
            let t = step_pair(&c, &mut s, &PAIR, &mut w, 0.0, 0.0, 1e-3);
            assert!((t - c.capacity(0.5 * c.force_max, slip) * slip.signum()).abs() < 1e-12, "{slip}");
        }
        // An overload breaks a locked clutch loose.
        let mut s = ClutchState { force: 0.1 * c.force_max, locked: true };
        let mut w = (50.0, 50.0);
        step_pair(&c, &mut s, &PAIR, &mut w, 500.0, 0.0, 1e-3);
        assert!(!s.locked);
        assert!(w.0 > w.1);
    }

    #[test]
    fn lock_up_conserves_angular_momentum() {
        let c = clutch();
        let mut s = ClutchState { force: 0.3 * c.force_max, locked: false };
        let mut w = (300.0, 100.0);
        let momentum = PAIR.theta_in * w.0 + PAIR.theta_out * w.1;
        let mut steps = 0;
        while !s.locked && steps < 100_000 {
            step_pair(&c, &mut s, &PAIR, &mut w, 0.0, 0.0, 1e-4);
            steps += 1;
        }
        assert!(s.locked, "locks within 10 s");
        assert_eq!(w.0, w.1);
        // No external torque: the common speed is the initial momentum over Θ_Σ (1e-9 rel).
        assert!((w.0 * PAIR.theta_sum() - momentum).abs() < 1e-9 * momentum);
        // And it stays locked without chatter.
        for _ in 0..1000 {
            step_pair(&c, &mut s, &PAIR, &mut w, 0.0, 0.0, 1e-4);
            assert!(s.locked);
        }
    }

    #[test]
    fn actuator_lag_is_first_order() {
        let c = clutch();
        let mut s = ClutchState { force: 0.0, locked: false };
        let n = (c.time_constant / 1e-3).round() as usize;
        for _ in 0..n {
            c.step_actuator(&mut s, 1.0, 1e-3);
        }
        assert!((s.force / c.force_max - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
        c.step_actuator(&mut s, f64::NAN, 1e-3);
        assert!(s.force.is_finite());
    }
}
