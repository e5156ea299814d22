//! Series mode with the free eCVT engine speed (strategy 0, thesis §3.2 and Fig. 3.36).
//!
//! The ICE runs on the eCVT target line — for each power the speed and torque of minimum
//! BSFC, derived from the BSFC map by `hev_data::Engine::ecvt_line` — at the speed that
//! gives the demanded generator power; the engine speed is decoupled from the vehicle speed.
//!
//! - **ICE load pedal**: the pedal for a desired torque T at speed ω inverts the torque map
//!   (3.9) T = T_drag(ω) + p·(T_max(ω) − T_drag(ω)): p = (T − T_drag)/(T_max − T_drag),
//!   clamped to [0, 1].
//! - **EG speed controller**: the generator holds the ICE at a reference speed that follows
//!   the target with a rate limit: T_EG = −T̂_ICE + Θ·ω̇_ref + K_p·e + K_i·∫e, e = ω_ref − ω,
//!   with T̂_ICE the ICE torque the pedal gives, delayed by a first-order lag of
//!   T_d + T_l (the engine's dead time and lag, (3.11)/(3.12)), and Θ the ICE-shaft inertia
//!   (ICE, EG, clutch input plate). The integrator is frozen while the EG torque saturates.

use hev_data::engine::EcvtLine;
use hev_data::{ElectricMachine, Engine, VehicleData};
use serde::{Deserialize, Serialize};

use crate::{finite_or, NominalLag};

/// Parameters of the series-mode control.
#[derive(Clone, Debug, PartialEq)]
pub struct Ecvt {
    pub engine: Engine,
    pub eg: ElectricMachine,
    pub line: EcvtLine,
    /// Θ_ICE + Θ_EG·i_EG² + Θ_CL,in [kg·m²].
    pub inertia: f64,
    /// EG : ICE speed ratio.
    pub eg_ratio: f64,
    /// Time constant of the ICE torque estimate, T_d + T_l [s].
    pub torque_time: f64,
    pub speed_rate_max: f64,
    pub kp: f64,
    pub ki: f64,
    /// The torque estimate's factor at the nominal step.
    torque_lag: NominalLag,
}

/// The controller's memory.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EcvtState {
    /// Rate-limited speed reference [rad/s].
    pub omega_ref: f64,
    /// ∫(ω_ref − ω) dt [rad].
    pub integral: f64,
    /// Estimate of the ICE's delivered torque [N·m].
    pub torque_estimate: f64,
}

/// What the controller commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EcvtCommand {
    pub ice_pedal: f64,
    /// EG torque at the EG shaft [N·m], > 0 motoring the ICE.
    pub eg_torque: f64,
}

/// The ICE load pedal giving torque `torque` at speed `omega` by the map (3.9), in [0, 1].
pub fn pedal_for_torque(engine: &Engine, omega: f64, torque: f64) -> f64 {
    let (w, t) = (finite_or(omega, 0.0), finite_or(torque, 0.0));
    let drag = engine.drag_torque(w);
    let span = engine.full_load_torque(w) - drag;
    if span <= 0.0 {
        return 0.0;
    }
    ((t - drag) / span).clamp(0.0, 1.0)
}

impl Ecvt {
    pub fn from_data(data: &VehicleData) -> Self {
        let e = &data.engine;
        let d = &data.driveline;
        let s = &data.strategy;
        let eg_ratio = d.eg_ratio.value;
        let torque_time = e.dead_time.value + e.lag_time_constant.value;
        Ecvt {
            engine: e.clone(),
            eg: data.generator_machine.clone(),
            line: e.ecvt_line(s.ecvt_line_points.value as usize),
            inertia: e.inertia.value
                + data.generator_machine.rotor_inertia.value * eg_ratio * eg_ratio
                + d.inertia_clutch_input.value,
            eg_ratio,
            torque_time,
            speed_rate_max: s.speed_rate_max.value,
            kp: s.eg_speed_gain.value,
            ki: s.eg_speed_integral_gain.value,
            torque_lag: NominalLag::new(torque_time),
        }
    }

    /// Target (speed [rad/s], torque [N·m]) on the eCVT line for ICE power `power` [W].
    pub fn target(&self, power: f64) -> (f64, f64) {
        let p = finite_or(power, 0.0);
        (self.line.speed_at_power(p), self.line.torque_at_power(p))
    }

    /// Torque of the eCVT line at speed `omega` [N·m].
    pub fn line_torque_at_speed(&self, omega: f64) -> f64 {
        self.line.torque_at_speed(finite_or(omega, 0.0))
    }

    /// Rated (largest) power of the line [W].
    pub fn rated_power(&self) -> f64 {
        self.line.power.last().copied().unwrap_or(0.0)
    }

    /// Re-initialises the controller bumplessly at the measured speed.
    pub fn reset(&self, st: &mut EcvtState, omega: f64) {
        st.omega_ref = finite_or(omega, 0.0).max(0.0);
        st.integral = 0.0;
    }

    /// Advances the ICE torque estimate for the pedal `pedal` at `omega` over `h`; `fuelled`
    /// false means only the drag acts.
    pub fn track_torque(&self, st: &mut EcvtState, pedal: f64, omega: f64, fuelled: bool, h: f64) {
        let target = if fuelled && omega >= self.engine.speed_tow.value {
            self.engine.map_torque(omega, pedal)
        } else {
            self.engine.drag_torque(omega) * (omega / 2.0).clamp(-1.0, 1.0)
        };
        st.torque_estimate += self.torque_lag.factor(h, self.torque_time) * (target - st.torque_estimate);
    }

    /// One step of the series control: ICE at `torque` (a point of the line, or any torque),
    /// EG holding the speed reference that follows `omega_target`.
    pub fn step(&self, st: &mut EcvtState, omega_target: f64, torque: f64, omega: f64, h: f64) -> EcvtCommand {
        self.step_bounded(st, omega_target, torque, omega, h, false)
    }

    /// One step of the driveability controller's generator control (thesis §3.3.2, (3.72)):
    /// the EG acts as a one-sided speed cap — "the EG delivers power only if the actual speed
    /// is beyond the target" — so it brakes the ICE down to the target but never motors it
    /// above idle speed (below idle it may motor, so that a running ICE cannot stall); the ICE
    /// delivers `torque` and runs up to the target by itself.
    pub fn step_capped(&self, st: &mut EcvtState, omega_target: f64, torque: f64, omega: f64, h: f64) -> EcvtCommand {
        self.step_bounded(st, omega_target, torque, omega, h, true)
    }

    fn step_bounded(
        &self,
        st: &mut EcvtState,
        omega_target: f64,
        torque: f64,
        omega: f64,
        h: f64,
        one_sided: bool,
    ) -> EcvtCommand {
        let h = finite_or(h, 0.0).max(0.0);
        let omega = finite_or(omega, 0.0);
        let target = finite_or(omega_target, self.engine.speed_idle.value)
            .clamp(self.engine.speed_idle.value, self.engine.speed_max.value);
        let dw = (target - st.omega_ref).clamp(-self.speed_rate_max * h, self.speed_rate_max * h);
        st.omega_ref += dw;
        let accel_ref = if h > 0.0 { dw / h } else { 0.0 };
        let ice_pedal = pedal_for_torque(&self.engine, omega, torque);
        self.track_torque(st, ice_pedal, omega, true, h);
        let e = st.omega_ref - omega;
        // Torque at the ICE shaft, then at the EG shaft.
        let shaft = -st.torque_estimate + self.inertia * accel_ref + self.kp * e + self.ki * (st.integral + e * h);
        let limit = self.eg.torque_limit(self.eg_ratio * omega);
        let upper = if one_sided && omega >= self.engine.speed_idle.value { 0.0 } else { limit };
        let wanted = shaft / self.eg_ratio;
        let eg_torque = wanted.clamp(-limit, upper);
        if wanted == eg_torque || (wanted > upper && e < 0.0) || (wanted < -limit && e > 0.0) {
            st.integral += e * h;
        }
        EcvtCommand { ice_pedal, eg_torque }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pedal_inverts_the_torque_map() {
        let e = Ecvt::from_data(&crate::default_data());
        for &w in &[90.0, 104.7, 200.0, 314.0, 450.0, 628.0] {
            for &p in &[0.0, 0.1, 0.37, 0.8, 1.0] {
                let t = e.engine.map_torque(w, p);
                assert!((pedal_for_torque(&e.engine, w, t) - p).abs() < 1e-12, "{w} {p}");
            }
            assert_eq!(pedal_for_torque(&e.engine, w, 1e4), 1.0);
            assert_eq!(pedal_for_torque(&e.engine, w, -1e4), 0.0);
        }
        // Above the speed limiter no pedal gives a positive torque.
        assert!(e.engine.map_torque(700.0, pedal_for_torque(&e.engine, 700.0, 50.0)) <= 0.0);
        assert_eq!(pedal_for_torque(&e.engine, f64::NAN, f64::NAN), pedal_for_torque(&e.engine, 0.0, 0.0));
    }

    /// The line's points are the BSFC minimum for their power: no speed at the same power
    /// (within the full-load curve and the map's torque range) has a lower BSFC.
    #[test]
    fn ecvt_line_points_are_the_bsfc_minimum_per_power() {
        let e = Ecvt::from_data(&crate::default_data());
        let eng = &e.engine;
        let t_low = eng.bsfc.y[0];
        let mut checked = 0;
        for k in (0..e.line.power.len() - 1).step_by(7) {
            let (p, w, t) = (e.line.power[k], e.line.speed[k], e.line.torque[k]);
            assert!((w * t - p).abs() < 1e-6 * p.max(1.0), "P = ω T");
            let best = eng.bsfc_at(w, t);
            let mut ws = eng.speed_idle.value;
            while ws <= eng.speed_max.value {
                let ts = p / ws;
                if ts >= t_low && ts <= eng.full_load_torque(ws) {
                    assert!(eng.bsfc_at(ws, ts) >= best - 1e-6, "P {p}: {ws} rad/s beats {w} rad/s");
                }
                ws += 0.5;
            }
            checked += 1;
        }
        assert!(checked > 20);
        // The binary-search lookups agree with the line's own.
        for i in 0..=1000 {
            let p = 120e3 * i as f64 / 1000.0 - 5e3;
            let (w, t) = e.target(p);
            assert!((w - e.line.speed_at_power(p)).abs() < 1e-9 && (t - e.line.torque_at_power(p)).abs() < 1e-9, "{p}");
            let ws = 80.0 + i as f64 * 0.6;
            assert!((e.line_torque_at_speed(ws) - e.line.torque_at_speed(ws)).abs() < 1e-9, "{ws}");
        }
        // The target of a power is on the line.
        let (w, t) = e.target(34e3);
        assert!((w * t - 34e3).abs() < 200.0, "{w} {t}");
        assert!((w * 30.0 / std::f64::consts::PI - 2950.0).abs() < 150.0, "{w}");
    }

    #[test]
    fn speed_controller_holds_the_ice_at_the_target_on_an_inertia_model() {
        // ICE shaft as inertia + the estimated ICE torque (ideal ICE): the EG holds the speed.
        let e = Ecvt::from_data(&crate::default_data());
        let mut st = EcvtState { omega_ref: 150.0, ..EcvtState::default() };
        let mut w = 150.0;
        let mut t_ice = 0.0;
        let (target, torque) = e.target(40e3);
        let h = 1e-3;
        for k in 0..5000 {
            let c = e.step(&mut st, target, torque, w, h);
            // ICE: the map torque through a lag of T_d + T_l (like the estimate, plus a 10 % error).
            t_ice += e.torque_lag.factor(h, e.torque_time) * (1.1 * e.engine.map_torque(w, c.ice_pedal) - t_ice);
            w += h * (t_ice + c.eg_torque * e.eg_ratio) / e.inertia;
            if k > 4000 {
                assert!((w - target).abs() < 2.0, "{k}: {w} vs {target}");
            }
        }
        assert!((w * torque - 40e3).abs() < 1e3);
    }
}
