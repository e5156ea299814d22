//! Electric motor/generator, EM (traction) and EG (generator) alike (thesis §3.1.5,
//! (3.19)–(3.20), Fig. 3.7).
//!
//! - Rotor: Θ_EMG·dω/dt = T_EMG − T_EMG,out (3.19). The speed is the driveline's state; this
//!   component gives Θ_EMG ([`Emg::inertia`]) and the delivered air-gap torque T_EMG.
//! - Torque response: first-order lag with time constant τ (thesis: "first-order lag
//!   element"), dT/dt = (T_dem − T)/τ, integrated exactly; state: the delivered torque.
//! - Speed–torque limit, the same in motor and generator mode and for both directions of
//!   rotation: |T| ≤ T_max up to the corner speed ω_c = P_max / T_max, |T| ≤ P_max / |ω| above
//!   it (constant power), 0 at and beyond ω_max. To avoid a torque step at ω_max (which would
//!   make a speed-limited machine chatter) the limit falls linearly to 0 over the last
//!   [`SPEED_LIMIT_BAND`] of ω_max; below that band the constant-power curve is exact.
//! - Efficiency η(|ω|, |T|) from the data map (bilinear, held at the edges), the same map in
//!   both modes. Electrical power (3.20): P_el = T·ω·η^(−sgn(T·ω)): motoring divides by η,
//!   generating multiplies. Current I = P_el / U_bat (3.20), > 0 drawn from the battery.
//!   At T·ω = 0 the model has no loss (a limitation of the η form of (3.20)).
//!
//! Per-step functions do not allocate and never return NaN: a non-finite speed gives zero
//! torque limits, a non-finite torque or demand counts as 0, U_bat is taken as at least
//! [`U_BAT_MIN`].

use serde::{Deserialize, Serialize};

use hev_data::tables::Grid2;

use hev_data::lag::Decay;

pub use hev_data::machine::SPEED_LIMIT_BAND;

/// Smallest battery voltage used in [`Emg::current`] [V] (no division by zero).
pub const U_BAT_MIN: f64 = 1.0;

/// The machine's dynamic state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EmgState {
    /// Delivered (air-gap) torque T_EMG [N.m], > 0 driving the rotor forward.
    pub torque: f64,
}

/// An electric machine with its inverter.
#[derive(Clone, Debug, PartialEq)]
pub struct Emg {
    power_max: f64,
    torque_max: f64,
    speed_max: f64,
    inertia: f64,
    time_constant: f64,
    /// η(|ω|, |T|), prepared for look-ups.
    efficiency: Grid2,
    /// e^(−h/τ) of the torque lag for the internal step.
    decay: Decay,
    /// Every value of the efficiency map is finite and positive, so that P_el is ±0 exactly
    /// when T·ω is (±0 divided or multiplied by any η of the map).
    efficiency_positive: bool,
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

impl Emg {
    /// Builds the machine from its (checked) data section.
    pub fn from_data(d: &hev_data::ElectricMachine) -> Self {
        Emg {
            power_max: d.power_max.value,
            torque_max: d.torque_max.value,
            speed_max: d.speed_max.value,
            inertia: d.rotor_inertia.value,
            time_constant: d.torque_time_constant.value,
            efficiency: Grid2::new(&d.efficiency),
            decay: Decay::new(d.torque_time_constant.value, f64::NAN),
            // Checked on the map as `Grid2` reads it (a missing value reads 0).
            efficiency_positive: Grid2::new(&d.efficiency).values().iter().all(|&e| e.is_finite() && e > 0.0),
        }
    }

    /// The same machine with its torque lag's decay precomputed for the internal step `h`.
    pub fn with_step(mut self, h: f64) -> Self {
        self.decay = Decay::new(self.time_constant, h);
        self
    }

    /// The state at rest: no torque.
    pub fn initial_state(&self) -> EmgState {
        EmgState { torque: 0.0 }
    }

    /// Rotor inertia Θ_EMG of (3.19) [kg.m2].
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// Time constant of the torque lag τ [s].
    pub fn time_constant(&self) -> f64 {
        self.time_constant
    }

    /// Corner speed ω_c = P_max / T_max [rad/s].
    pub fn corner_speed(&self) -> f64 {
        self.power_max / self.torque_max
    }

    /// Maximum torque magnitude at speed `omega` [N.m] (≥ 0): the speed–torque
    /// characteristic of the data crate (shared with the controller).
    pub fn torque_limit(&self, omega: f64) -> f64 {
        hev_data::machine::full_load_torque(self.power_max, self.torque_max, self.speed_max, omega)
    }

    /// Torque limits (min, max) at speed `omega` [N.m]: symmetric, (−T_lim(ω), T_lim(ω)).
    pub fn torque_limits(&self, omega: f64) -> (f64, f64) {
        let t = self.torque_limit(omega);
        (-t, t)
    }

    /// Advances the torque by `h` [s] towards `demand` [N.m] at speed `omega` and returns it.
    ///
    /// The demand is first limited to [`Self::torque_limits`] (the inverter's torque reference
    /// is), then the first-order lag is integrated exactly,
    /// T(h) = T_dem + (T − T_dem)·e^(−h/τ) (stable for any h), and the result limited again
    /// (the limit may have fallen with ω).
    pub fn step_torque(&self, s: &mut EmgState, demand: f64, omega: f64, h: f64) -> f64 {
        let (lo, hi) = self.torque_limits(omega);
        let demand = finite_or_zero(demand).clamp(lo, hi);
        let t = finite_or_zero(s.torque);
        let lagged =
            if h.is_finite() && h > 0.0 { demand + (t - demand) * self.decay.over(self.time_constant, h) } else { t };
        s.torque = lagged.clamp(lo, hi);
        s.torque
    }

    /// Efficiency η(|ω|, |T|) from the map [1].
    pub fn efficiency(&self, omega: f64, torque: f64) -> f64 {
        self.efficiency.eval(finite_or_zero(omega).abs(), finite_or_zero(torque).abs())
    }

    /// Electrical power P_el = T·ω·η^(−sgn(T·ω)) [W] (numerator of (3.20)): > 0 drawn from the
    /// DC link (motoring), < 0 fed into it (generating).
    pub fn electrical_power(&self, omega: f64, torque: f64) -> f64 {
        let (w, t) = (finite_or_zero(omega), finite_or_zero(torque));
        let p_mech = t * w;
        if p_mech == 0.0 && self.efficiency_positive {
            // At rest or without torque (the EG whenever the ICE is off): the map look-up
            // would give ±0 as well.
            return p_mech;
        }
        let eta = self.efficiency(w, t);
        if p_mech >= 0.0 {
            p_mech / eta
        } else {
            p_mech * eta
        }
    }

    /// Current I_EMG = P_el / U_bat (3.20) [A], > 0 drawn from the battery. `u_bat` below
    /// [`U_BAT_MIN`] (or not finite) is taken as [`U_BAT_MIN`].
    ///
    /// With both machines and a battery whose voltage depends on the current, the plant
    /// should rather sum the electrical powers and solve for the battery current with
    /// `Battery::current_for_power`; this is the per-machine form of (3.20).
    pub fn current(&self, omega: f64, torque: f64, u_bat: f64) -> f64 {
        let u = if u_bat.is_finite() { u_bat.max(U_BAT_MIN) } else { U_BAT_MIN };
        self.electrical_power(omega, torque) / u
    }

    /// Power lost in machine and inverter, P_el − T·ω [W] (≥ 0 in both modes), for the
    /// energy audit.
    pub fn loss_power(&self, omega: f64, torque: f64) -> f64 {
        let (w, t) = (finite_or_zero(omega), finite_or_zero(torque));
        self.electrical_power(w, t) - t * w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> hev_data::VehicleData {
        hev_data::VehicleData::default_data().unwrap()
    }

    fn em() -> Emg {
        Emg::from_data(&data().traction_machine)
    }

    fn eg() -> Emg {
        Emg::from_data(&data().generator_machine)
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Without mechanical power the shortcut gives what dividing or multiplying by the map's
    /// η gives, sign of zero included.
    #[test]
    fn zero_mechanical_power_is_the_map_formula_bit_for_bit() {
        for m in [em(), eg()] {
            assert!(m.efficiency_positive);
            for (w, t) in [(0.0, 0.0), (300.0, 0.0), (300.0, -0.0), (-0.0, 150.0), (0.0, -150.0), (-500.0, 0.0)] {
                let p_mech: f64 = t * w;
                let eta = m.efficiency(w, t);
                let by_map = if p_mech >= 0.0 { p_mech / eta } else { p_mech * eta };
                assert_eq!(m.electrical_power(w, t).to_bits(), by_map.to_bits(), "({w}, {t})");
            }
        }
        let mut d = data().traction_machine;
        d.efficiency.z[0][0] = 0.0;
        assert!(!Emg::from_data(&d).efficiency_positive, "a zero in the map: no shortcut");
    }

    /// (3.20) by hand at map grid points (values read from data/hev_default.toml).
    #[test]
    fn current_in_motor_and_generator_mode() {
        let m = em();
        // EM at 300 rad/s, 200 N.m: eta = z[5][7] = 0.9402; P_mech = 60 kW.
        let p_el = 60_000.0 / 0.9402;
        assert!(rel(m.electrical_power(300.0, 200.0), p_el) < 1e-9);
        assert!(rel(m.current(300.0, 200.0, 350.0), p_el / 350.0) < 1e-9); // 182.33 A
        assert!(m.current(300.0, 200.0, 350.0) > 0.0);
        // Generating (braking while driving forward): -200 N.m at 300 rad/s.
        let p_gen = -60_000.0 * 0.9402;
        assert!(rel(m.current(300.0, -200.0, 350.0), p_gen / 350.0) < 1e-9); // -161.18 A
                                                                             // Reversing and motoring: T < 0, w < 0 -> T*w > 0, motor mode.
        assert!(rel(m.current(-300.0, -200.0, 350.0), p_el / 350.0) < 1e-9);
        // Losses: P_el - P_mech in both modes.
        assert!(rel(m.loss_power(300.0, 200.0), p_el - 60_000.0) < 1e-9);
        assert!(rel(m.loss_power(300.0, -200.0), p_gen + 60_000.0) < 1e-9);
        // EG generating behind the ICE: 500 rad/s, -150 N.m, eta = z[7][7] = 0.9531.
        let g = eg();
        let p = -75_000.0 * 0.9531;
        assert!(rel(g.current(500.0, -150.0, 340.0), p / 340.0) < 1e-9); // -210.24 A
                                                                         // EG motoring the ICE for a start at 100 rad/s, 50 N.m: eta = z[2][3] = 0.8996.
        assert!(rel(g.current(100.0, 50.0, 340.0), 5_000.0 / 0.8996 / 340.0) < 1e-9);
        // No division by zero.
        assert!(m.current(300.0, 200.0, 0.0).is_finite());
        assert_eq!(m.current(300.0, 200.0, f64::NAN), p_el / U_BAT_MIN);
    }

    #[test]
    fn speed_torque_characteristic() {
        let m = em();
        let wc = m.corner_speed();
        // 124 kW / 307 N.m = 403.91 rad/s = 3857 rpm.
        assert!(rel(wc, 124_000.0 / 307.0) < 1e-15);
        assert!((wc * 30.0 / std::f64::consts::PI - 3857.1).abs() < 0.1);
        for w in [0.0, 10.0, 200.0, wc] {
            assert_eq!(m.torque_limits(w), (-307.0, 307.0), "{w}");
            assert_eq!(m.torque_limits(-w), (-307.0, 307.0), "{w}");
        }
        // Constant power from the corner to the derating band (0.98 w_max = 1231.5 rad/s).
        for w in [wc * 1.0001, 500.0, 800.0, 1000.0, 1200.0, 1231.0] {
            assert!(rel(m.torque_limit(w) * w, 124_000.0) < 1e-12, "{w}");
            assert!(rel(m.torque_limit(-w) * w, 124_000.0) < 1e-12, "{w}");
        }
        assert!(rel(m.torque_limit(2.0 * wc), 153.5) < 1e-12);
        // Zero at and beyond w_max, linear in the band, continuous at its start.
        assert_eq!(m.torque_limit(1256.6), 0.0);
        assert_eq!(m.torque_limit(2000.0), 0.0);
        let band_start = 1256.6 * 0.98;
        let at_start = 124_000.0 / band_start;
        assert!(rel(m.torque_limit(band_start), at_start) < 1e-12);
        let mid = 0.5 * (band_start + 1256.6);
        assert!(rel(m.torque_limit(mid), 0.5 * 124_000.0 / mid) < 1e-9);
        assert_eq!(m.torque_limits(f64::NAN), (0.0, 0.0));
        // EG: 105 kW / 200 N.m -> corner 525 rad/s.
        let g = eg();
        assert_eq!(g.torque_limit(525.0), 200.0);
        assert!(rel(g.torque_limit(600.0), 175.0) < 1e-12);
    }

    #[test]
    fn torque_lag_step_response() {
        let m = em();
        assert_eq!(m.time_constant(), 0.01);
        let target = 1.0 - (-1.0f64).exp();
        // 1 ms steps: after tau = 10 steps, 63.2 % of a 200 N.m step.
        let mut s = m.initial_state();
        for _ in 0..10 {
            m.step_torque(&mut s, 200.0, 100.0, 1e-3);
        }
        assert!(rel(s.torque / 200.0, target) < 1e-3, "{}", s.torque);
        // One 10 ms step gives the same (exact discretisation).
        let mut s1 = m.initial_state();
        m.step_torque(&mut s1, 200.0, 100.0, 0.01);
        assert!(rel(s1.torque, s.torque) < 1e-12);
        // Downwards, generator side.
        let mut s = EmgState { torque: 100.0 };
        for _ in 0..10 {
            m.step_torque(&mut s, -100.0, 100.0, 1e-3);
        }
        assert!(rel((100.0 - s.torque) / 200.0, target) < 1e-3, "{}", s.torque);
        // A demand beyond the limit: limited, and no faster than a demand at the limit.
        let (mut a, mut b) = (m.initial_state(), m.initial_state());
        for _ in 0..100 {
            m.step_torque(&mut a, 1000.0, 100.0, 1e-3);
            m.step_torque(&mut b, 307.0, 100.0, 1e-3);
        }
        assert_eq!(a, b);
        assert!(a.torque <= 307.0 && a.torque > 306.9);
        // The limit falls with speed: the delivered torque follows at once.
        assert_eq!(m.step_torque(&mut a, 307.0, 1000.0, 1e-3), 124.0);
        // Bad inputs.
        let mut s = m.initial_state();
        assert_eq!(m.step_torque(&mut s, f64::NAN, 100.0, 1e-3), 0.0);
        assert_eq!(m.step_torque(&mut s, 100.0, 100.0, f64::NAN), 0.0);
        assert_eq!(m.step_torque(&mut s, 100.0, f64::INFINITY, 1e-3), 0.0);
    }

    #[test]
    fn efficiency_map_is_exact_at_grid_points() {
        for d in [data().traction_machine, data().generator_machine] {
            let m = Emg::from_data(&d);
            for (i, &w) in d.efficiency.x.iter().enumerate() {
                for (j, &t) in d.efficiency.y.iter().enumerate() {
                    assert_eq!(m.efficiency(w, t), d.efficiency.z[i][j], "({w}, {t})");
                    assert_eq!(m.efficiency(-w, -t), d.efficiency.z[i][j], "symmetric ({w}, {t})");
                }
            }
            // Midway between four grid points: the mean (bilinear).
            let (x, y, z) = (&d.efficiency.x, &d.efficiency.y, &d.efficiency.z);
            let mean = 0.25 * (z[3][4] + z[3][5] + z[4][4] + z[4][5]);
            assert!((m.efficiency(0.5 * (x[3] + x[4]), 0.5 * (y[4] + y[5])) - mean).abs() < 1e-12);
        }
    }

    #[test]
    fn losses_are_never_negative_inside_the_envelope() {
        let m = em();
        for k in 0..=100 {
            let w = -1300.0 + 26.0 * k as f64;
            let (lo, hi) = m.torque_limits(w);
            for f in [-1.0, -0.5, -0.01, 0.0, 0.3, 1.0] {
                let t = if f < 0.0 { -f * lo } else { f * hi };
                let loss = m.loss_power(w, t);
                assert!(loss >= 0.0 && loss.is_finite(), "{w} {t}: {loss}");
                assert!(loss <= (t * w).abs() + 1e-9, "{w} {t}: {loss}");
            }
        }
        assert_eq!(m.electrical_power(f64::NAN, 100.0), 0.0);
    }
}
