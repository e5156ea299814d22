//! Internal combustion engine: mean-value model with its ECU functions (thesis §3.1.3,
//! (3.8)–(3.14); start by the EG, §3.2.3).
//!
//! Torque. The brake torque at the crankshaft is T_ICE = T_drag(ω) + T_comb: the drag torque
//! (friction and pumping of the motored engine, < 0, linear in speed) acts instantly; the
//! combustion torque follows the demand T_comb,dem = p_eff (T_max(ω) − T_drag(ω)) — which makes
//! the steady torque the map interpolation (3.9) — through the dead time (3.12) and the
//! first-order lag (3.11) (gain K_l = 1). p_eff is the pedal from the HCU plus the idle-speed
//! controller's output, within [0, 1].
//!
//! ECU (thesis §3.1.3):
//! - speed limiter: the full-load curve is zero at `speed_max`; the delivered combustion torque
//!   is also capped at the current T_max(ω) − T_drag(ω) (the limiter acts through injection at
//!   once, not through the intake lag), so at and above `speed_max` the brake torque is ≤ 0;
//! - idle-speed PID on the relative error (ω_idle − ω)/ω_idle (derivative on the measured
//!   speed, filtered; conditional-integration anti-windup), adding a pedal in
//!   [0, `idle_pedal_max`] to the HCU's; at each start its integral begins at the feed-forward
//!   pedal that idles the unloaded engine, −T_drag/(T_max − T_drag) at ω_idle (0.115), so the
//!   engine catches when the EG lets go;
//! - deceleration fuel cut-off (DFCO): no fuel while the HCU pedal is ≤ `fuel_cut_pedal` (the
//!   demand is at or below the drag torque); it may start above `fuel_cut_speed` and ends when
//!   the pedal rises or the speed falls below `fuel_reengage_speed`; the idle controller is
//!   off (output 0, integral held) during the cut;
//! - start/stop: combustion and fuel only while `ice_on` and ω ≥ ω_tow. Below ω_tow only the
//!   drag acts; the EG motors the engine up (the plant's integrator does that).
//!
//! Whenever the engine is not fuelled (off, below ω_tow, or in fuel cut) the combustion torque
//! is zero at once and the lag and dead-time states are cleared: combustion torque and fuel
//! flow exist together or not at all. The fuel flow is the engine's (3.13)/(3.14) at the
//! delivered brake torque (`hev_data::engine::Engine::fuel_rate`, with the Willans-type
//! fuelled-idle model below the map), so it follows the torque's dead time and lag.
//!
//! Integration. [`Ice::step`] advances the torque states by h exactly (zero-order-hold
//! discretisation of the lag, stable for any h; the dead time is a ring buffer of
//! round(T_d/h) samples) and returns the torque for the step (the lag's state at the end of
//! the step, with the drag at the given ω); the integrator advances the
//! shaft speed with (3.10) Θ ω̇ = T_ICE − T_out. The torque depends on ω instantly only through
//! the drag; [`Ice::drag_slope`] gives that slope for a linearly-implicit step
//! (|∂T/∂ω| ≤ T_drag(0)/ω_reg = 5.5 N.m·s/rad near standstill, 0.05 elsewhere: with
//! Θ = 0.12 kg.m² explicit treatment is stable for h < 2Θ/5.5 = 44 ms).

use hev_data::{Engine, Fuel};
use serde::{Deserialize, Serialize};

/// Speed below which the drag torque is scaled to zero (linearly in ω, so that a stopped
/// engine stays stopped and a reversing one is braked) [rad/s].
pub const DRAG_SPEED_REGULARISATION: f64 = 2.0;

/// Largest dead-time ring buffer [samples]: 1024 × 8 bytes = 8 KiB of the FMU state. With
/// T_d/h beyond it (h below 39 µs at T_d = 40 ms) the dead time is 1024 steps.
pub const MAX_DEAD_TIME_SAMPLES: usize = 1024;

/// Step used when `from_data` is given an unusable one [s].
const DEFAULT_STEP: f64 = 1e-3;

/// The engine model: parameters from `[engine]` and `[fuel]` plus what is derived from them.
#[derive(Clone, Debug, PartialEq)]
pub struct Ice {
    engine: Engine,
    lower_heating_value: f64,
    h_nominal: f64,
    lag_factor_nominal: f64,
    dead_samples: usize,
    idle_pedal_feedforward: f64,
}

/// The engine model's state (saved and restored with the FMU state; the HCU's start/stop
/// state machine is `hev_controller::IceState`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EngineState {
    /// Output of the first-order lag (3.11): combustion torque before the speed-limiter cap [N.m].
    pub torque_lag: f64,
    /// Dead-time (3.12) ring buffer of demanded combustion torque [N.m]; its length is fixed
    /// at construction (round(T_d/h)).
    pub dead_buffer: Vec<f64>,
    /// Next position to read (oldest sample) and overwrite in `dead_buffer`.
    pub dead_index: u32,
    /// Integral part of the idle controller's output [1, pedal].
    pub pid_integral: f64,
    /// Filtered speed derivative for the idle controller's D part [rad/s²].
    pub pid_speed_rate: f64,
    /// Speed at the previous step, for the derivative [rad/s].
    pub omega_prev: f64,
    /// Deceleration fuel cut-off active.
    pub fuel_cut: bool,
    /// Ignition enabled and ω ≥ ω_tow at the last step (fuelled unless `fuel_cut`).
    pub running: bool,
}

/// What one step of the engine gives the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IceOutput {
    /// Brake torque at the crankshaft T_ICE = T_drag + T_comb, the right side of (3.10)
    /// before the load [N.m].
    pub torque: f64,
    /// Combustion torque T_comb ≥ 0 after dead time, lag and speed limiter [N.m].
    pub combustion_torque: f64,
    /// Drag torque T_drag(ω) (regularised at standstill) [N.m], ≤ 0 for ω ≥ 0.
    pub drag_torque: f64,
    /// Fuel mass flow ṁ_f [kg/s].
    pub fuel_rate: f64,
    /// Fuel power ṁ_f · H_u [W].
    pub fuel_power: f64,
    /// Friction loss power −T_drag · ω ≥ 0 [W] (for the energy audit: fuel power =
    /// T_comb · ω + heat; brake power = T_comb · ω − friction loss).
    pub friction_power: f64,
    /// Pedal acting on the map: HCU pedal + idle controller, in [0, 1].
    pub pedal_effective: f64,
    /// Idle controller's contribution to the pedal.
    pub pedal_idle: f64,
    /// Fuel injected (ignition on, ω ≥ ω_tow, no fuel cut).
    pub fuelled: bool,
    /// Deceleration fuel cut-off active.
    pub fuel_cut: bool,
}

impl Ice {
    /// The model from checked data; `h` is the plant's internal step [s], used to size the
    /// dead-time buffer (round(T_d/h) samples, at most [`MAX_DEAD_TIME_SAMPLES`]) and for the
    /// precomputed lag factor. A non-finite or non-positive `h` is taken as 1 ms.
    pub fn from_data(engine: &Engine, fuel: &Fuel, h: f64) -> Ice {
        let h = if h.is_finite() && h > 0.0 { h } else { DEFAULT_STEP };
        let samples = (engine.dead_time.value / h).round();
        let dead_samples =
            if samples.is_finite() && samples > 0.0 { (samples as usize).min(MAX_DEAD_TIME_SAMPLES) } else { 0 };
        Ice {
            engine: engine.clone(),
            lower_heating_value: fuel.lower_heating_value.value,
            h_nominal: h,
            lag_factor_nominal: lag_factor(h, engine.lag_time_constant.value),
            dead_samples,
            idle_pedal_feedforward: {
                let w = engine.speed_idle.value;
                let drag = engine.drag_torque(w);
                let span = engine.full_load_torque(w) - drag;
                if span > 0.0 {
                    (-drag / span).clamp(0.0, 1.0)
                } else {
                    0.0
                }
            },
        }
    }

    /// The state of a stopped engine (ω = 0, no fuel, empty delays).
    pub fn initial_state(&self) -> EngineState {
        EngineState {
            torque_lag: 0.0,
            dead_buffer: vec![0.0; self.dead_samples],
            dead_index: 0,
            pid_integral: 0.0,
            pid_speed_rate: 0.0,
            omega_prev: 0.0,
            fuel_cut: false,
            running: false,
        }
    }

    /// The engine data the model was built from.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// Rotating inertia Θ_ICE of (3.10) [kg.m²].
    pub fn inertia(&self) -> f64 {
        self.engine.inertia.value
    }

    /// Dead time as realised: buffer length × the nominal step [s].
    pub fn dead_time_effective(&self) -> f64 {
        self.dead_samples as f64 * self.h_nominal
    }

    /// Drag torque T_drag(ω) [N.m] for the energy audit: the data's linear curve, scaled by
    /// clamp(ω / [`DRAG_SPEED_REGULARISATION`], −1, 1) so that it opposes the motion and
    /// vanishes at standstill. Non-finite ω gives 0.
    pub fn drag_torque(&self, omega: f64) -> f64 {
        if !omega.is_finite() {
            return 0.0;
        }
        self.engine.drag_torque(omega.abs()) * (omega / DRAG_SPEED_REGULARISATION).clamp(-1.0, 1.0)
    }

    /// ∂T_drag/∂ω [N.m·s/rad] of [`Ice::drag_torque`] (for a linearly-implicit integrator):
    /// D'(|ω|) for |ω| ≥ ω_reg, (D(|ω|) + |ω| D'(|ω|)) / ω_reg below, with D the data's curve
    /// and D' its slope (one-sided difference within the linear segment).
    pub fn drag_slope(&self, omega: f64) -> f64 {
        if !omega.is_finite() {
            return 0.0;
        }
        let a = omega.abs();
        let d = 1e-3;
        let curve_slope = (self.engine.drag_torque(a + d) - self.engine.drag_torque(a)) / d;
        if a < DRAG_SPEED_REGULARISATION {
            (self.engine.drag_torque(a) + a * curve_slope) / DRAG_SPEED_REGULARISATION
        } else {
            curve_slope
        }
    }

    /// Friction loss power −T_drag(ω) · ω ≥ 0 [W].
    pub fn friction_power(&self, omega: f64) -> f64 {
        -self.drag_torque(omega) * omega
    }

    /// The demanded (steady-state) brake torque of the map (3.9) at pedal `pedal`:
    /// T_drag + p (T_max − T_drag) [N.m].
    pub fn demanded_torque(&self, omega: f64, pedal: f64) -> f64 {
        self.engine.map_torque(omega, pedal)
    }

    /// One step of length `h` at shaft speed `omega` (held over the step): updates the ECU,
    /// the dead time and the lag, and returns the torque for the step and the fuel flow.
    ///
    /// Inputs are sanitised, never trusted: `pedal` NaN → 0, clamped to [0, 1]; `omega`
    /// non-finite → 0, clamped to ±2 `speed_max`; `h` non-finite or ≤ 0 → no state advance.
    /// No allocation, no panics; same inputs and state give bit-identical results.
    pub fn step(&self, s: &mut EngineState, ice_on: bool, pedal: f64, omega: f64, h: f64) -> IceOutput {
        let e = &self.engine;
        let pedal = if pedal.is_nan() { 0.0 } else { pedal.clamp(0.0, 1.0) };
        let w_cap = 2.0 * e.speed_max.value;
        let omega = if omega.is_finite() { omega.clamp(-w_cap, w_cap) } else { 0.0 };
        let h = if h.is_finite() && h > 0.0 { h } else { 0.0 };

        let was_fuelled = s.running && !s.fuel_cut;
        let running = ice_on && omega >= e.speed_tow.value;

        // Deceleration fuel cut-off with hysteresis between the two speeds: the demand from
        // the HCU at or below drag (the idle controller is off while the fuel is cut).
        let overrun = pedal <= e.fuel_cut_pedal.value;
        s.fuel_cut = running
            && overrun
            && if s.fuel_cut { omega > e.fuel_reengage_speed.value } else { omega > e.fuel_cut_speed.value };

        // Idle-speed PID on the relative speed error, derivative on the measured speed.
        let w_idle = e.speed_idle.value;
        let err = (w_idle - omega) / w_idle;
        let u_max = e.idle_pedal_max.value;
        let kp = e.idle_gain.value;
        let pedal_idle = if running {
            if !s.running {
                // Bumpless start: the integral starts at the feed-forward pedal that holds
                // idle speed unloaded (brake torque zero at ω_idle).
                s.pid_integral = self.idle_pedal_feedforward.min(u_max);
                s.pid_speed_rate = 0.0;
            }
            if h > 0.0 {
                let raw = if s.running { (omega - s.omega_prev) / h } else { 0.0 };
                let tf = e.idle_derivative_filter.value;
                s.pid_speed_rate += h / (tf + h) * (raw - s.pid_speed_rate);
            }
            let d = -e.idle_derivative_time.value * s.pid_speed_rate / w_idle;
            let unsat = kp * (err + d) + s.pid_integral;
            // Conditional integration (anti-windup); held during the fuel cut.
            let saturating = (unsat >= u_max && err > 0.0) || (unsat <= 0.0 && err < 0.0);
            if h > 0.0 && !saturating && !s.fuel_cut {
                s.pid_integral = (s.pid_integral + kp * h / e.idle_integral_time.value * err).clamp(0.0, u_max);
            }
            if s.fuel_cut {
                0.0
            } else {
                unsat.clamp(0.0, u_max)
            }
        } else {
            s.pid_integral = 0.0;
            s.pid_speed_rate = 0.0;
            0.0
        };
        let pedal_effective = (pedal + pedal_idle).clamp(0.0, 1.0);

        s.running = running;
        if h > 0.0 {
            s.omega_prev = omega;
        }
        let fuelled = running && !s.fuel_cut;

        // The data's drag curve at |ω|, looked up once: the regularised drag
        // (`Self::drag_torque`, ω is finite here) and the combustion span both use it.
        let drag_curve = e.drag_torque(omega.abs());
        let drag = drag_curve * (omega / DRAG_SPEED_REGULARISATION).clamp(-1.0, 1.0);
        let combustion = if fuelled {
            let span = (e.full_load_torque(omega) - drag_curve).max(0.0);
            let demand = pedal_effective * span;
            if h > 0.0 {
                let delayed = self.dead_time_push(s, demand);
                let a = if h == self.h_nominal {
                    self.lag_factor_nominal
                } else {
                    lag_factor(h, e.lag_time_constant.value)
                };
                s.torque_lag += a * (delayed - s.torque_lag);
            }
            s.torque_lag.clamp(0.0, span)
        } else {
            if was_fuelled || s.torque_lag != 0.0 {
                s.torque_lag = 0.0;
                s.dead_buffer.iter_mut().for_each(|v| *v = 0.0);
                s.dead_index = 0;
            }
            0.0
        };
        let torque = drag + combustion;
        let fuel_rate = if fuelled { e.fuel_rate(omega, torque) } else { 0.0 };
        IceOutput {
            torque,
            combustion_torque: combustion,
            drag_torque: drag,
            fuel_rate,
            fuel_power: fuel_rate * self.lower_heating_value,
            friction_power: -drag * omega,
            pedal_effective,
            pedal_idle,
            fuelled,
            fuel_cut: s.fuel_cut,
        }
    }

    /// Writes `demand` into the ring buffer and returns the sample written n steps ago
    /// (the demand itself when there is no dead time).
    fn dead_time_push(&self, s: &mut EngineState, demand: f64) -> f64 {
        let n = s.dead_buffer.len();
        if n == 0 {
            return demand;
        }
        let i = s.dead_index as usize % n;
        let delayed = s.dead_buffer[i];
        s.dead_buffer[i] = demand;
        s.dead_index = ((i + 1) % n) as u32;
        delayed
    }
}

/// Zero-order-hold factor of the first-order lag (3.11): y += (1 − e^(−h/T_l)) (u − y).
fn lag_factor(h: f64, t_l: f64) -> f64 {
    if t_l > 0.0 {
        1.0 - (-h / t_l).exp()
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hev_data::VehicleData;

    const RPM: f64 = std::f64::consts::PI / 30.0;
    const H: f64 = 1e-3;

    fn model() -> Ice {
        let d = VehicleData::default_data().unwrap();
        Ice::from_data(&d.engine, &d.fuel, H)
    }

    /// Runs `steps` steps at constant inputs, returns the last output.
    fn run(ice: &Ice, s: &mut EngineState, on: bool, pedal: f64, omega: f64, steps: usize) -> IceOutput {
        let mut out = ice.step(s, on, pedal, omega, H);
        for _ in 1..steps {
            out = ice.step(s, on, pedal, omega, H);
        }
        out
    }

    #[test]
    fn step_response_dead_time_and_time_constant() {
        let ice = model();
        let (t_d, t_l) = (ice.engine().dead_time.value, ice.engine().lag_time_constant.value);
        assert_eq!(ice.initial_state().dead_buffer.len(), 40, "T_d / h = 0.04 / 0.001");
        let w = 3000.0 * RPM;
        let mut s = ice.initial_state();
        let before = run(&ice, &mut s, true, 0.2, w, 5000);
        let target = ice.demanded_torque(w, 0.6);
        // Output k is the torque over step k, i.e. at t = (k + 1) h after the pedal step.
        let mut changed_at = None;
        let mut at_63 = None;
        let k_63 = ((t_d + t_l) / H).round() as usize - 1;
        for k in 0..2000 {
            let out = ice.step(&mut s, true, 0.6, w, H);
            let t = (k + 1) as f64 * H;
            if changed_at.is_none() && (out.torque - before.torque).abs() > 1e-9 * (target - before.torque).abs() {
                changed_at = Some(t);
            }
            if k == k_63 {
                at_63 = Some((out.torque - before.torque) / (target - before.torque));
            }
        }
        let changed_at = changed_at.unwrap();
        assert!(changed_at > t_d - 1e-12 && changed_at <= t_d + H + 1e-12, "dead time: changed at {changed_at} s");
        let frac = at_63.unwrap();
        let ideal = 1.0 - (-1.0f64).exp();
        assert!((frac - ideal).abs() < 0.005 * ideal, "63.2 % at T_d + T_l: {frac}");
        let end = ice.step(&mut s, true, 0.6, w, H);
        assert!((end.torque - target).abs() < 1e-6 * target, "settles on (3.9) after 20 T_l");
    }

    #[test]
    fn step_response_is_exact_at_a_10_ms_step() {
        // The lag's zero-order-hold update is exact at any step (explicit Euler would give
        // 1 - 0.9^10 = 65.1 % here): 4 dead-time samples, 63.2 % at T_d + T_l = 14 steps.
        let d = VehicleData::default_data().unwrap();
        let h = 0.01;
        let ice = Ice::from_data(&d.engine, &d.fuel, h);
        assert_eq!(ice.initial_state().dead_buffer.len(), 4);
        assert!((ice.dead_time_effective() - 0.04).abs() < 1e-12);
        let w = 3000.0 * RPM;
        let mut s = ice.initial_state();
        let mut before = ice.step(&mut s, true, 0.2, w, h);
        for _ in 0..500 {
            before = ice.step(&mut s, true, 0.2, w, h);
        }
        let target = ice.demanded_torque(w, 0.6);
        let outs: Vec<f64> = (0..14).map(|_| ice.step(&mut s, true, 0.6, w, h).torque).collect();
        assert!(outs[..4].iter().all(|t| (t - before.torque).abs() < 1e-9), "{outs:?}");
        let frac = (outs[13] - before.torque) / (target - before.torque);
        let ideal = 1.0 - (-1.0f64).exp();
        assert!((frac - ideal).abs() < 1e-9, "{frac}");
    }

    #[test]
    fn steady_torque_is_the_map_interpolation() {
        let ice = model();
        let e = ice.engine();
        let w = 3500.0 * RPM;
        let (drag, tmax) = (-(11.0 + 0.05 * w), 165.0);
        // (3.9) exact at p = 0, 0.5, 1 (hand values from the data: T_max = 165 N.m, drag = -(11 + 0.05 ω)).
        assert!((ice.demanded_torque(w, 0.0) - drag).abs() < 1e-12);
        assert!((ice.demanded_torque(w, 0.5) - (drag + 0.5 * (tmax - drag))).abs() < 1e-12);
        assert!((ice.demanded_torque(w, 1.0) - tmax).abs() < 1e-12);
        // The dynamic model settles on them (p = 0 at 3500 rpm is a fuel cut: drag exactly).
        for p in [0.0, 0.5, 1.0] {
            let mut s = ice.initial_state();
            let out = run(&ice, &mut s, true, p, w, 5000);
            assert!((out.torque - ice.demanded_torque(w, p)).abs() < 1e-9, "p = {p}: {}", out.torque);
            assert_eq!(out.drag_torque, e.drag_torque(w));
        }
    }

    #[test]
    fn speed_limiter_gives_zero_torque_at_max_speed() {
        let ice = model();
        let w_max = ice.engine().speed_max.value;
        let mut s = ice.initial_state();
        let out = run(&ice, &mut s, true, 1.0, w_max, 3000);
        assert!(out.torque.abs() < 1e-9, "{}", out.torque);
        // Coming from below with full combustion torque, the cap acts at once.
        let mut s = ice.initial_state();
        run(&ice, &mut s, true, 1.0, 6000.0 * RPM, 3000);
        let out = ice.step(&mut s, true, 1.0, w_max, H);
        assert!(out.torque.abs() < 1e-9, "{}", out.torque);
        let out = ice.step(&mut s, true, 1.0, w_max + 20.0, H);
        assert!(out.torque <= 0.0, "above the limit: {}", out.torque);
    }

    #[test]
    fn no_fuel_or_combustion_below_tow_speed() {
        let ice = model();
        let w_tow = ice.engine().speed_tow.value;
        let mut s = ice.initial_state();
        for k in 0..2000 {
            let w = 0.999 * w_tow * k as f64 / 1999.0;
            let out = ice.step(&mut s, true, 1.0, w, H);
            assert_eq!(out.fuel_rate, 0.0);
            assert_eq!(out.combustion_torque, 0.0);
            assert_eq!(out.torque, ice.drag_torque(w));
            assert!(!out.fuelled);
        }
        // Ignition off at any speed: no fuel, no combustion.
        let out = run(&ice, &mut s, false, 1.0, 3000.0 * RPM, 500);
        assert_eq!((out.fuel_rate, out.combustion_torque), (0.0, 0.0));
    }

    #[test]
    fn fuel_starts_only_at_tow_speed() {
        // The EG motors the engine from 0 to 1.2 ω_tow in 1 s; fuel and torque appear only
        // once ω >= ω_tow (torque after the dead time).
        let ice = model();
        let w_tow = ice.engine().speed_tow.value;
        let mut s = ice.initial_state();
        let mut first_fuel = None;
        let mut first_torque = None;
        for k in 0..1000 {
            let w = 1.2 * w_tow * (k + 1) as f64 / 1000.0;
            let out = ice.step(&mut s, true, 0.0, w, H);
            if w < w_tow {
                assert!(!out.fuelled && out.fuel_rate == 0.0 && out.combustion_torque == 0.0, "{w}");
            }
            if first_fuel.is_none() && out.fuel_rate > 0.0 {
                first_fuel = Some(w);
            }
            if first_torque.is_none() && out.combustion_torque > 0.0 {
                first_torque = Some(k);
            }
        }
        let w = first_fuel.unwrap();
        assert!(w >= w_tow, "{w}");
        let k_tow = (w_tow / (1.2 * w_tow) * 1000.0).ceil() as usize - 1;
        let k = first_torque.unwrap();
        assert!(k >= k_tow + 40 && k <= k_tow + 42, "combustion torque after the 40-step dead time: {k} vs {k_tow}");
    }

    #[test]
    fn dfco_cuts_fuel_in_overrun() {
        let ice = model();
        let e = ice.engine();
        let w = 2500.0 * RPM;
        let mut s = ice.initial_state();
        let on = run(&ice, &mut s, true, 0.3, w, 2000);
        assert!(on.fuel_rate > 0.0 && !on.fuel_cut);
        // Pedal released at 2500 rpm (the EG holds the speed): fuel off at once, drag only.
        let cut = ice.step(&mut s, true, 0.0, w, H);
        assert!(cut.fuel_cut);
        assert_eq!(cut.fuel_rate, 0.0);
        assert_eq!(cut.torque, ice.drag_torque(w));
        // Stays cut while the speed falls (2000 rpm/s) to the re-engage speed (hysteresis),
        // then fuel is allowed again.
        let w_re = e.fuel_reengage_speed.value;
        let mut v = w;
        while v > w_re + 1.0 {
            v = (v - 2000.0 * RPM * H).max(w_re + 1.0);
            let still = ice.step(&mut s, true, 0.0, v, H);
            assert!(still.fuel_cut && still.fuel_rate == 0.0, "{v}");
        }
        let back = ice.step(&mut s, true, 0.0, e.fuel_reengage_speed.value - 1.0, H);
        assert!(!back.fuel_cut && back.fuelled);
        // Between the two speeds, a fuelled engine does not start cutting.
        let mut s = ice.initial_state();
        run(&ice, &mut s, true, 0.3, 1300.0 * RPM, 2000);
        assert!(!ice.step(&mut s, true, 0.0, 1300.0 * RPM, H).fuel_cut);
        // Any demand above the dead band ends the cut.
        let mut s = ice.initial_state();
        run(&ice, &mut s, true, 0.0, w, 100);
        assert!(s.fuel_cut);
        let out = run(&ice, &mut s, true, 0.05, w, 200);
        assert!(!out.fuel_cut && out.fuel_rate > 0.0);
    }

    /// Inertia-only plant Θ dω/dt = T_ICE + T_EG + T_load, semi-implicit Euler.
    fn idle_run(ice: &Ice, theta: f64, t_end: f64, load: impl Fn(f64) -> f64) -> Vec<(f64, f64, f64)> {
        let mut s = ice.initial_state();
        let w_idle = ice.engine().speed_idle.value;
        let mut w = 0.0;
        let mut out = Vec::new();
        let mut started = false;
        let steps = (t_end / H).round() as usize;
        for k in 0..steps {
            let t = k as f64 * H;
            let ice_out = ice.step(&mut s, true, 0.0, w, H);
            // Start routine: the EG motors with 40 N.m (fuel from ω_tow on) until the engine
            // reaches idle speed (thesis TC2 (3.65): ω_ICE >= ω_idle), then lets go.
            started |= w >= w_idle;
            let t_eg = if started { 0.0 } else { 40.0 };
            w += H * (ice_out.torque + t_eg + load(t)) / theta;
            out.push((t + H, w, ice_out.fuel_rate));
        }
        out
    }

    #[test]
    fn idle_pid_holds_idle_speed() {
        let ice = model();
        let w_idle = ice.engine().speed_idle.value;
        let tol = 20.0 * RPM;
        for theta in [ice.inertia(), 0.3] {
            // Unloaded, then a 10 N.m accessory load from t = 5 s.
            let trace = idle_run(&ice, theta, 10.0, |t| if t >= 5.0 { -10.0 } else { 0.0 });
            let dev = |from: f64, to: f64| {
                trace
                    .iter()
                    .filter(|(t, _, _)| *t >= from && *t <= to)
                    .fold(0.0_f64, |m, (_, w, _)| m.max((w - w_idle).abs()))
            };
            assert!(dev(3.0, 5.0) < tol, "Θ = {theta}: unloaded {} rpm", dev(3.0, 5.0) / RPM);
            assert!(dev(8.0, 10.0) < tol, "Θ = {theta}: loaded {} rpm", dev(8.0, 10.0) / RPM);
            assert!(dev(5.0, 8.0) < 150.0 * RPM, "Θ = {theta}: load-step dip {} rpm", dev(5.0, 8.0) / RPM);
        }
    }

    #[test]
    fn fuel_rate_is_the_engine_map_at_the_delivered_torque() {
        let d = VehicleData::default_data().unwrap();
        let ice = model();
        let e = ice.engine();
        // A BSFC grid point reached at steady state: 3000 rpm, 110 N.m → pedal from (3.9).
        let (i, j) = (8, 12);
        let (w, t) = (e.bsfc.x[i], e.bsfc.y[j]);
        assert_eq!((w, t), (314.16, 110.0));
        let drag = e.drag_torque(w);
        let p = (t - drag) / (e.full_load_torque(w) - drag);
        let mut s = ice.initial_state();
        let out = run(&ice, &mut s, true, p, w, 5000);
        let expected = e.bsfc.z[i][j] * w * out.torque / 3.6e9;
        assert!((out.torque - t).abs() < 1e-9);
        assert!((out.fuel_rate - expected).abs() < 1e-9 * expected, "{} vs {expected}", out.fuel_rate);
        assert!((out.fuel_power - out.fuel_rate * d.fuel.lower_heating_value.value).abs() < 1e-9);
        // Energy audit: fuel power > combustion power > brake power; friction = -drag ω.
        assert!(out.fuel_power > out.combustion_torque * w);
        assert!((out.friction_power + drag * w).abs() < 1e-9);
        assert!((out.combustion_torque * w - out.friction_power - out.torque * w).abs() < 1e-6);
    }

    #[test]
    fn idle_fuel_is_plausible() {
        // Idling unloaded under the PID (inertia-only plant): brake torque ≈ 0, fuel from the
        // fuelled-idle (Willans) model: 0.15-0.3 g/s.
        let ice = model();
        let trace = idle_run(&ice, ice.inertia(), 5.0, |_| 0.0);
        let tail: Vec<f64> = trace.iter().filter(|(t, _, _)| *t >= 3.0).map(|(_, _, f)| *f).collect();
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        assert!(mean > 0.15e-3 && mean < 0.3e-3, "{} g/s", mean * 1e3);
    }

    #[test]
    fn bad_inputs_do_not_make_nan_and_state_restores_bit_identically() {
        let ice = model();
        let mut s = ice.initial_state();
        for (on, p, w, h) in [
            (true, f64::NAN, 300.0, H),
            (true, 0.5, f64::NAN, H),
            (true, 0.5, f64::INFINITY, H),
            (true, 2.0, 300.0, f64::NAN),
            (true, -1.0, -300.0, -1.0),
            (true, 0.5, 300.0, 1e9),
        ] {
            let out = ice.step(&mut s, on, p, w, h);
            for v in [out.torque, out.fuel_rate, out.fuel_power, out.friction_power, ice.drag_slope(w)] {
                assert!(v.is_finite(), "{on} {p} {w} {h}: {out:?}");
            }
            assert!(s.torque_lag.is_finite() && s.pid_integral.is_finite());
        }
        // Save / restore: the clone continues bit-identically.
        let mut a = ice.initial_state();
        run(&ice, &mut a, true, 0.4, 2000.0 * RPM, 123);
        let mut b = a.clone();
        for k in 0..500 {
            let w = 150.0 + k as f64 * 0.3;
            let (oa, ob) = (ice.step(&mut a, true, 0.4, w, H), ice.step(&mut b, true, 0.4, w, H));
            assert_eq!(oa, ob);
        }
        assert_eq!(a, b);
        // A foreign buffer length (e.g. a state from another h) is used as it is, without panic.
        let mut c = a.clone();
        c.dead_buffer.truncate(3);
        c.dead_index = 99;
        assert!(ice.step(&mut c, true, 0.4, 300.0, H).torque.is_finite());
    }

    #[test]
    fn drag_is_regularised_at_standstill() {
        let ice = model();
        assert_eq!(ice.drag_torque(0.0), 0.0);
        assert!(ice.drag_torque(-1.0) > 0.0, "opposes reverse rotation");
        assert!((ice.drag_torque(10.0) + (11.0 + 0.05 * 10.0)).abs() < 1e-12);
        assert!((ice.drag_slope(1.0) - (-11.05 - 0.05) / 2.0).abs() < 1e-6);
        assert!((ice.drag_slope(-1.0) - ice.drag_slope(1.0)).abs() < 1e-12, "even in ω");
        assert!((ice.drag_slope(300.0) + 0.05).abs() < 1e-6);
        assert!((ice.friction_power(300.0) - 300.0 * 26.0).abs() < 1e-9);
    }
}
