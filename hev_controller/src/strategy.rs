//! The operating strategy (strategy 0 of SPEC §5, thesis §3.2): the pedal map, the braking
//! strategy, the component controller units and the eCVT series control combined into every
//! HCU output of SPEC §3; with [`Strategy::with_driveability`] the driveability controller
//! (strategy 1, thesis §3.3, docs/driveability.md): the classifier's style adapts the pedal
//! (Fig. 3.37), sets the series engine speed f(v, style) with the ICE torque on the eCVT line
//! at that speed, and the EM request is limited in advance by the feed-forward (3.73)–(3.78).
//! It also switches the mode map's high-SOC borders from the initial layout's to its own
//! (on TC1; [`crate::pedal_map::PedalMap::for_initial_layout`]). Strategy 0 is otherwise
//! unchanged by it (the classifier runs in both and only reports `style`).
//!
//! Each step, from the inputs at the start of the step:
//!
//! 1. pedal interpretation: EM torque demand p·T_EM,max(ω_EM), brake torque demand;
//! 2. mode map (with hysteresis and SOC variant): electric / series / parallel;
//! 3. battery window (Table 3.1, SOC tapers, margin);
//! 4. ICE start/stop machine (TC1–TC6, SOC guards, map requests);
//! 5. ICE and EG: start routine, series control on the eCVT line, parallel (speed
//!    synchronisation to the clutch speed, then clutch closed, ICE torque to the wheels),
//!    stop routine;
//! 6. EM torque: traction demand (minus the ICE's share in parallel) or recuperation,
//!    held inside the battery window given the EG's power; friction brakes take the rest.
//!
//! ICE power demand in series: (the electrical power of the EM demand plus the auxiliary
//! load plus a charge-sustaining term k·(SOC_target − SOC) (limited to
//! [−discharge_support_max, charge_power_max], no charging above `soc_charge_taper`)) divided
//! by the EG efficiency at the line's operating point, filtered, at least `ice_power_min` (0 while braking: the ICE idles), and never less than
//! what keeps the battery inside its discharge limit.

use hev_data::VehicleData;

use crate::machine::Machine;
use serde::{Deserialize, Serialize};

use crate::braking::Braking;
use crate::ccu::{BatteryLimits, IceMachine, IceMachineState, IceState, PowerWindow, Requests, Signals};
use crate::classifier::{Classifier, ClassifierState};
use crate::ecvt::{pedal_for_torque, Ecvt, EcvtState};
use crate::engine_speed::EngineSpeed;
use crate::pedal_map::{MapMode, PedalMap, PedalMapState};
use crate::pedal_response::{feed_forward_torque, FeedForwardLimits, PedalResponse};
use crate::{finite_or, NominalLag};

/// The HCU inputs of SPEC §3 that strategy 0 uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub pedal_acc: f64,
    pub pedal_brake: f64,
    /// Vehicle speed [m/s].
    pub v_veh: f64,
    /// Vehicle acceleration [m/s²].
    pub a_veh: f64,
    /// ICE speed [rad/s].
    pub w_ice: f64,
    /// Traction machine speed [rad/s].
    pub w_em: f64,
    pub soc: f64,
    /// Battery terminal voltage [V].
    pub u_bat: f64,
    /// Battery current [A], > 0 discharging.
    pub i_bat: f64,
    /// Battery power [W], > 0 discharging.
    pub p_bat: f64,
    /// Battery temperature [°C].
    pub temp_bat: f64,
    /// Legal speed limit [m/s] (classifier input; ≤ 0: unknown).
    pub v_limit: f64,
}

/// Operating mode (the `mode` output).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    Standstill = 0,
    Electric = 1,
    Series = 2,
    Parallel = 3,
    Recuperation = 4,
}

/// Every HCU output of SPEC §3 that strategy 0 sets, and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    pub ice_on: bool,
    pub ice_pedal: f64,
    /// EG torque demand [N·m], > 0 motoring the ICE.
    pub eg_torque_dem: f64,
    /// EM torque demand [N·m], > 0 motoring.
    pub em_torque_dem: f64,
    pub clutch_cmd: f64,
    /// Friction brake torque at the wheels [N·m], ≥ 0.
    pub brake_torque_dem: f64,
    pub mode: Mode,
    pub ice_state: IceState,
    /// ICE target speed [rad/s] (0 while the ICE is off).
    pub w_ice_target: f64,
    /// The driver's EM torque demand before any limit [N·m].
    pub em_torque_request: f64,
    /// ICE power demand [W].
    pub p_ice_dem: f64,
    /// The battery window used [W].
    pub window: PowerWindow,
    /// Driving style (classifier or fixed) [1].
    pub style: f64,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs {
            ice_on: false,
            ice_pedal: 0.0,
            eg_torque_dem: 0.0,
            em_torque_dem: 0.0,
            clutch_cmd: 0.0,
            brake_torque_dem: 0.0,
            mode: Mode::Standstill,
            ice_state: IceState::Off,
            w_ice_target: 0.0,
            em_torque_request: 0.0,
            p_ice_dem: 0.0,
            window: PowerWindow::default(),
            style: 0.5,
        }
    }
}

/// Phase of the lock-up clutch control.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ClutchPhase {
    Open,
    /// The EG brings the ICE to the clutch speed.
    Synchronising,
    /// Clutch commanded closed, waiting for lock-up.
    Closing,
    Locked,
}

/// The strategy's complete memory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrategyState {
    pub map: PedalMapState,
    pub ice: IceMachineState,
    pub ecvt: EcvtState,
    pub clutch: ClutchPhase,
    /// Time the clutch slip has stayed below `clutch_lock_slip` [s].
    pub lock_timer: f64,
    /// Filtered ICE power demand [W].
    pub p_ice_filtered: f64,
    /// Estimates of the delivered EM and EG torques (first-order lags of the commands) [N·m].
    pub em_torque_estimate: f64,
    pub eg_torque_estimate: f64,
    /// The outputs of the last step.
    pub last: Outputs,
    /// The driving-style classifier's memory.
    pub classifier: ClassifierState,
}

/// The configured strategy.
#[derive(Clone, Debug, PartialEq)]
pub struct Strategy {
    pub map: PedalMap,
    pub braking: Braking,
    pub ice: IceMachine,
    pub limits: BatteryLimits,
    pub ecvt: Ecvt,
    pub em: Machine,
    pub eg: Machine,
    pub auxiliary_power: f64,
    /// ω_CL / ω_EM = i_ICE / i_EM: clutch-side speed from the EM speed.
    pub clutch_per_em: f64,
    pub soc_max: f64,
    pub soc_charge_taper: f64,
    pub soc_target: f64,
    pub charge_gain: f64,
    pub charge_power_max: f64,
    pub discharge_support_max: f64,
    /// Charge depleting / charge sustaining (`[strategy].charge_depleting`): above
    /// `soc_target` the mode map asks for no ICE.
    pub charge_depleting: bool,
    pub ice_power_min: f64,
    pub power_filter: f64,
    pub standstill_speed: f64,
    pub pedal_deadband: f64,
    pub brake_threshold: f64,
    pub start_torque: f64,
    pub stop_torque: f64,
    pub sync_tolerance: f64,
    pub lock_slip: f64,
    pub lock_time: f64,
    /// The initial layout (strategy 0) or the driveability controller (strategies 1 and 2).
    pub layout: StrategyLayout,
    /// The initial layout's ICE power rule (`[strategy].initial_layout_rule`).
    pub initial_rule: InitialRule,
    /// The free eCVT engine charges up to the charge window less this [W].
    pub initial_charge_margin: f64,
    /// Minimum off time of the map's ICE request: initial layout, driveability controller [s].
    pub min_off_time_initial: f64,
    pub min_off_time_driveability: f64,
    /// `initial_ice_min_off_time` (the free eCVT engine's) [s].
    pub min_off_time_free: f64,
    /// `Some(style)`: the style is fixed (`style_mode` = 1), else the classifier's.
    pub style_fixed: Option<f64>,
    pub classifier: Classifier,
    pub engine_speed: EngineSpeed,
    pub pedal_response: PedalResponse,
    /// The lag factors of every step at the nominal step: the EM's torque estimate, the
    /// EG's torque estimate and the ICE power demand filter.
    em_torque_lag: NominalLag,
    eg_torque_lag: NominalLag,
    power_filter_lag: NominalLag,
}

/// Which operating strategy of the thesis runs: its initial rule-based layout (§3.2,
/// SPEC §5 strategy 0) or the driveability controller on top of it (§3.3, strategies 1 and
/// 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrategyLayout {
    Initial,
    Driveability,
}

/// The initial layout's ICE power rule in series and parallel mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialRule {
    /// Thesis §4.3 (default): the engine runs free on the eCVT line at the electrical demand
    /// plus what the battery's charge window takes (less `initial_charge_margin`), not bound
    /// to the wheel demand; its on/off decision may change every second.
    FreeEcvt,
    /// Load following and charge sustaining: the demand plus `charge_gain`·(`soc_target` −
    /// SOC) within [−`discharge_support_max`, `charge_power_max`] (a stronger reference).
    LoadFollowing,
}

/// Electrical power of a machine [W] (> 0 drawn), as the plant computes it (3.20).
pub(crate) fn electrical_power(m: &Machine, omega: f64, torque: f64) -> f64 {
    let p = torque * omega;
    let eta = m.efficiency.eval(omega.abs(), torque.abs()).max(0.01);
    if p >= 0.0 {
        p / eta
    } else {
        p * eta
    }
}

/// The torque closest to `wanted` (towards zero) whose electrical power lies in
/// [p_min, p_max] (p_min ≤ 0 ≤ p_max): P_el = T·ω·η^(−sgn(Tω)) is monotonic in T at fixed ω,
/// so the bound is solved for T by a fixed-point iteration on the efficiency,
/// T = P·η(ω, T)/ω (motoring) or P/(ω·η(ω, T)) (generating), which converges in a few steps
/// because η changes slowly with T; a last proportional correction keeps the result inside.
pub(crate) fn torque_within_power(m: &Machine, omega: f64, wanted: f64, p_min: f64, p_max: f64) -> f64 {
    let p = electrical_power(m, omega, wanted);
    let bound = if p > p_max {
        p_max
    } else if p < p_min {
        p_min
    } else {
        return wanted;
    };
    if omega.abs() < 1e-6 || bound == 0.0 || !bound.is_finite() {
        return 0.0;
    }
    let mut t = wanted;
    for _ in 0..4 {
        let eta = m.efficiency.eval(omega.abs(), t.abs()).max(0.01);
        let mech = if bound > 0.0 { bound * eta } else { bound / eta };
        t = mech / omega;
    }
    // Proportional corrections until inside (P is close to linear in T), then, should the
    // efficiency map still defeat them, bisection between 0 (inside) and t.
    let outside = |t: f64| {
        let pt = electrical_power(m, omega, t);
        (pt > p_max || pt < p_min, pt)
    };
    for _ in 0..8 {
        let (out, pt) = outside(t);
        if !out || pt == 0.0 {
            break;
        }
        t *= bound / pt * (1.0 - 1e-9);
    }
    let close = |t: f64| (electrical_power(m, omega, t) - bound).abs() <= 1e-4 * bound.abs();
    if outside(t).0 || !close(t) {
        let (mut inside, mut out) = if outside(t).0 { (0.0, t) } else { (t, wanted) };
        for _ in 0..40 {
            let mid = 0.5 * (inside + out);
            if outside(mid).0 {
                out = mid;
            } else {
                inside = mid;
            }
        }
        t = inside;
    }
    // Never beyond the wanted torque, never past zero.
    if wanted >= 0.0 {
        t.clamp(0.0, wanted)
    } else {
        t.clamp(wanted, 0.0)
    }
}

impl Strategy {
    /// Builds the strategy from checked vehicle data (computes the eCVT line: allocates).
    pub fn from_data(data: &VehicleData) -> Self {
        let s = &data.strategy;
        let d = &data.driveline;
        let initial_rule =
            if s.initial_layout_rule.value == 1.0 { InitialRule::LoadFollowing } else { InitialRule::FreeEcvt };
        let min_off_time_initial = match initial_rule {
            InitialRule::FreeEcvt => s.initial_ice_min_off_time.value,
            InitialRule::LoadFollowing => s.ice_min_off_time.value,
        };
        let ice = IceMachine::from_data(data);
        Strategy {
            map: PedalMap::from_data(data),
            braking: Braking::from_data(data),
            ice,
            limits: BatteryLimits::from_data(data),
            ecvt: Ecvt::from_data(data),
            em: Machine::new(&data.traction_machine),
            eg: Machine::new(&data.generator_machine),
            auxiliary_power: data.vehicle.auxiliary_power.value,
            clutch_per_em: d.ice_ratio.value / d.em_ratio.value,
            soc_max: data.battery.soc_max.value,
            soc_charge_taper: s.soc_charge_taper.value,
            soc_target: s.soc_target.value,
            charge_gain: s.charge_gain.value,
            charge_power_max: s.charge_power_max.value,
            discharge_support_max: s.discharge_support_max.value,
            charge_depleting: s.charge_depleting.value == 1.0,
            ice_power_min: s.ice_power_min.value,
            power_filter: s.power_demand_filter.value,
            standstill_speed: s.standstill_speed.value,
            pedal_deadband: s.pedal_deadband.value,
            brake_threshold: s.brake_pedal_threshold.value,
            start_torque: s.start_torque.value,
            stop_torque: s.stop_torque.value,
            sync_tolerance: s.clutch_sync_tolerance.value,
            lock_slip: s.clutch_lock_slip.value,
            lock_time: s.clutch_lock_time.value,
            layout: StrategyLayout::Initial,
            initial_rule,
            initial_charge_margin: s.initial_charge_margin.value,
            min_off_time_initial,
            min_off_time_driveability: s.ice_min_off_time.value,
            min_off_time_free: s.initial_ice_min_off_time.value,
            style_fixed: None,
            classifier: Classifier::from_data(data),
            engine_speed: EngineSpeed::from_data(data),
            pedal_response: PedalResponse::from_data(data),
            em_torque_lag: NominalLag::new(data.traction_machine.torque_time_constant.value),
            eg_torque_lag: NominalLag::new(data.generator_machine.torque_time_constant.value),
            power_filter_lag: NominalLag::new(s.power_demand_filter.value),
        }
        // The layout's minimum off time and high-SOC map, set in one place.
        .with_driveability(false)
    }

    /// The same strategy with the driveability controller (strategy 1 of SPEC §5) on or off.
    pub fn with_driveability(mut self, on: bool) -> Self {
        self.layout = if on { StrategyLayout::Driveability } else { StrategyLayout::Initial };
        self.ice.min_off_time = if on { self.min_off_time_driveability } else { self.min_off_time_initial };
        // The initial layout's own high-SOC map belongs to its free eCVT engine; the
        // load-following reference keeps the driveability controller's (as before).
        self.map = self.map.for_initial_layout(!on && self.initial_rule == InitialRule::FreeEcvt);
        self
    }

    /// The same strategy with the initial layout's ICE power rule `rule`.
    pub fn with_initial_rule(mut self, rule: InitialRule) -> Self {
        self.initial_rule = rule;
        self.min_off_time_initial = match rule {
            InitialRule::FreeEcvt => self.min_off_time_free,
            InitialRule::LoadFollowing => self.min_off_time_driveability,
        };
        let on = self.layout == StrategyLayout::Driveability;
        self.with_driveability(on)
    }

    /// The same strategy with the charge-sustaining SOC target `soc_target` (the
    /// load-following rule and strategy 1; at `pcs_soc_final` it is the charge-depleting /
    /// charge-sustaining reference of docs/pcs.md). Non-finite values leave it unchanged.
    pub fn with_soc_target(mut self, soc_target: f64) -> Self {
        if soc_target.is_finite() {
            self.soc_target = soc_target.clamp(0.0, 1.0);
        }
        self
    }

    /// The same strategy for a discharge planned down to SOC_min: when `follows_a_plan` (strategy
    /// 2 following the PCS schedule) or under the CD-CS reference (`charge_depleting`, which
    /// sustains its own target below the guard's default), the CCU's low-SOC guard (ICE forced
    /// on) moves down to the battery's SOC_min with the same hysteresis band. The plan (or the
    /// reference's target) decides when the ICE charges; the guard stays a safety net, not a
    /// second plan.
    pub fn with_planned_discharge(mut self, follows_a_plan: bool) -> Self {
        if follows_a_plan || self.charge_depleting {
            let band = self.ice.soc_force_release - self.ice.soc_force_on;
            self.ice.soc_force_on = self.limits.soc_min;
            self.ice.soc_force_release = self.limits.soc_min + band;
        }
        self
    }

    /// Charging power the ICE adds to the electrical demand in series and parallel mode [W]
    /// (< 0: the battery supports): the free eCVT engine of the initial layout charges up to
    /// the battery's charge window `window_charge` (< 0) less `initial_charge_margin` (none
    /// while braking or standing); the load-following rule and strategies 1/2 sustain the
    /// SOC ([`Self::charge_power`]).
    pub fn charge_request(&self, soc: f64, window_charge: f64, driving: bool) -> f64 {
        if self.layout == StrategyLayout::Initial && self.initial_rule == InitialRule::FreeEcvt {
            if driving {
                (-window_charge - self.initial_charge_margin).max(0.0)
            } else {
                0.0
            }
        } else {
            self.charge_power(soc).min(if soc >= self.soc_max { 0.0 } else { f64::INFINITY })
        }
    }

    /// The same strategy with the style fixed to `style` (`style_mode` = 1), or from the
    /// classifier (`None`).
    pub fn with_style(mut self, style: Option<f64>) -> Self {
        self.style_fixed = style.map(|x| finite_or(x, 0.5).clamp(0.0, 1.0));
        self
    }

    /// The state at the start, at SOC `soc`, ICE at rest.
    pub fn initial_state(&self, soc: f64) -> StrategyState {
        StrategyState {
            map: self.map.initial_state(soc),
            ice: self.ice.initial_state(),
            ecvt: EcvtState::default(),
            clutch: ClutchPhase::Open,
            lock_timer: 0.0,
            p_ice_filtered: 0.0,
            em_torque_estimate: 0.0,
            eg_torque_estimate: 0.0,
            last: Outputs { style: self.style_fixed.unwrap_or(self.classifier.style_default), ..Outputs::default() },
            classifier: self.classifier.initial_state(),
        }
    }

    /// Charge-sustaining power the ICE adds to the demand at `soc` [W] (< 0: the battery
    /// supports).
    pub fn charge_power(&self, soc: f64) -> f64 {
        let p = (self.charge_gain * (self.soc_target - soc)).clamp(-self.discharge_support_max, self.charge_power_max);
        if soc >= self.soc_charge_taper {
            p.min(0.0)
        } else {
            p
        }
    }

    /// One step of length `h` from the inputs at its start.
    pub fn step(&self, st: &mut StrategyState, input: &Inputs, h: f64) -> Outputs {
        self.step_planned(st, input, h, None)
    }

    /// One step with the ICE schedule of the predictive charging strategy (strategy 2,
    /// thesis §3.4): `plan` = `Some(ζ)` replaces the mode map's ICE request (ζ = on keeps
    /// the ICE running on its engine-speed line also while braking or at standstill, as the
    /// quasistatic model plans it; ζ = off stops a running ICE once the EM demand allows,
    /// TC3, without the braking hysteresis of TC6); the CCU's rules stay on top — TC1
    /// (battery limit, kickdown) starts, TC5 keeps it on under high demand, the SOC guards
    /// (forced on near SOC_min, no ICE at SOC_max) and the minimum off time.
    /// `None` is [`Self::step`].
    pub fn step_planned(&self, st: &mut StrategyState, input: &Inputs, h: f64, plan: Option<bool>) -> Outputs {
        let d = self.demand(st, input, h);
        let ice_state = self.ice_machine_step(st, &d, input, plan);
        self.clutch_step(st, &d, ice_state);
        let power = self.ice_power(st, &d, ice_state);
        let mut out = Outputs { window: d.window, em_torque_request: d.em_request, ice_state, ..Outputs::default() };
        let ice_torque_to_wheels = self.ice_and_eg_commands(st, &d, ice_state, &power, plan, &mut out);
        self.within_battery_window(st, &d, ice_state, ice_torque_to_wheels, &mut out);
        // Torque estimates (the machines' first-order lags).
        st.em_torque_estimate += self.em_torque_lag.factor(d.h, self.em.torque_time_constant.value)
            * (out.em_torque_dem - st.em_torque_estimate);
        st.eg_torque_estimate += self.eg_torque_lag.factor(d.h, self.eg.torque_time_constant.value)
            * (out.eg_torque_dem - st.eg_torque_estimate);
        out.mode = self.mode(st, &d, ice_state, &out);
        out.style = d.style;
        st.last = out;
        out
    }

    /// Stages 0–3 of a step: the inputs made finite, the driving style (every strategy
    /// reports it; strategies 1 and 2 use it), the pedal interpreted (adapted by the pedal
    /// response, Fig. 3.37, under the driveability controller), the mode map and the
    /// battery's power window.
    fn demand(&self, st: &mut StrategyState, input: &Inputs, h: f64) -> Demand {
        let h = finite_or(h, 0.0).max(0.0);
        let pedal_acc = finite_or(input.pedal_acc, 0.0).clamp(0.0, 1.0);
        let pedal_brake = finite_or(input.pedal_brake, 0.0).clamp(0.0, 1.0);
        let v = finite_or(input.v_veh, 0.0);
        let w_em = finite_or(input.w_em, 0.0);
        let w_ice = finite_or(input.w_ice, 0.0);
        let soc = finite_or(input.soc, 0.5);
        let u_bat = finite_or(input.u_bat, 0.0).max(1.0);
        let w_eg = self.ecvt.eg_ratio * w_ice;

        // 0. Driving style.
        let style_classified =
            self.classifier.step(&mut st.classifier, v, finite_or(input.a_veh, 0.0), finite_or(input.v_limit, 0.0), h);
        let style = self.style_fixed.unwrap_or(style_classified);
        let driveability = self.layout == StrategyLayout::Driveability;
        // Full load (the driver's pedal at the kickdown switch): the same for every style —
        // the ICE runs free on the eCVT line for the most power, as in strategy 0.
        let full_load = pedal_acc > self.ice.p_kickdown;
        // Pedal response adaptation (Fig. 3.37): the adapted pedal replaces the driver's.
        let pedal_acc = if driveability { self.pedal_response.adapt(pedal_acc, w_em, style) } else { pedal_acc };

        // 1. Pedal interpretation.
        let braking = pedal_brake > self.brake_threshold;
        // Brake override: while the brake pedal is pressed the accelerator asks for nothing.
        let em_request = if braking { 0.0 } else { self.map.em_torque_demand(pedal_acc, w_em) };
        let standstill = v.abs() < self.standstill_speed && pedal_acc <= self.pedal_deadband;

        // 2. Mode map.
        let map_mode = self.map.update(&mut st.map, v, pedal_acc, finite_or(input.a_veh, 0.0), soc);

        // 3. Battery window.
        let window = self.limits.window(soc, finite_or(input.temp_bat, 25.0));
        let p_em_request = electrical_power(&self.em, w_em, em_request);
        Demand {
            h,
            pedal_acc,
            pedal_brake,
            v,
            w_em,
            w_ice,
            w_eg,
            soc,
            u_bat,
            style,
            driveability,
            full_load,
            braking,
            standstill,
            em_request,
            p_em_request,
            map_mode,
            window,
        }
    }

    /// Stage 4: the ICE start/stop machine (TC1–TC6) on the demand, with the mode map's ICE
    /// request or the PCS's plan ζ; a start resets the eCVT's speed controller.
    fn ice_machine_step(&self, st: &mut StrategyState, d: &Demand, input: &Inputs, plan: Option<bool>) -> IceState {
        let Demand { pedal_acc, pedal_brake, w_ice, soc, u_bat, braking, standstill, map_mode, p_em_request, .. } = *d;
        let signals = Signals {
            p_em: p_em_request,
            i_em: p_em_request / u_bat,
            p_bat: finite_or(input.p_bat, 0.0),
            i_bat: finite_or(input.i_bat, 0.0),
            p_em_pedal: pedal_acc,
            p_driver: pedal_acc - pedal_brake,
            w_ice,
        };
        // Charge depleting (the CD-CS reference of docs/pcs.md): above the SOC target the
        // battery drives alone; TC1, TC5 and the SOC guard still run the ICE.
        let depleting = self.charge_depleting && soc > self.soc_target;
        let map_request = match plan {
            Some(on) => on,
            None => map_mode != MapMode::Electric && !braking && !standstill && !depleting,
        };
        let requests =
            Requests { map: map_request, forbidden: soc >= self.soc_max, scheduled_off: plan == Some(false) };
        let previous = st.ice.state;
        let ice_state = self.ice.step(&mut st.ice, &signals, &requests, soc, d.h);
        if ice_state != previous && ice_state.running() && !previous.running() {
            self.ecvt.reset(&mut st.ecvt, w_ice);
        }
        ice_state
    }

    /// Stage 5a: the lock-up clutch's phase (open, synchronising, closing, locked) for
    /// parallel mode, its lock timer, and the eCVT's speed reference taken over when
    /// parallel mode ends.
    fn clutch_step(&self, st: &mut StrategyState, d: &Demand, ice_state: IceState) {
        let Demand { w_em, w_ice, braking, map_mode, h, .. } = *d;
        let w_clutch = self.clutch_per_em * w_em;
        let want_parallel = map_mode == MapMode::Parallel && !braking && ice_state.running();
        st.clutch = if !want_parallel {
            ClutchPhase::Open
        } else {
            match st.clutch {
                ClutchPhase::Open => ClutchPhase::Synchronising,
                ClutchPhase::Synchronising if (w_ice - w_clutch).abs() < self.sync_tolerance => ClutchPhase::Closing,
                ClutchPhase::Closing if st.lock_timer >= self.lock_time => ClutchPhase::Locked,
                ClutchPhase::Locked if (w_ice - w_clutch).abs() > self.sync_tolerance => ClutchPhase::Closing,
                c => c,
            }
        };
        if (w_ice - w_clutch).abs() < self.lock_slip && st.clutch == ClutchPhase::Closing {
            st.lock_timer += h;
        } else {
            st.lock_timer = 0.0;
        }
        if st.clutch != ClutchPhase::Locked && st.last.clutch_cmd > 0.0 && st.clutch != ClutchPhase::Closing {
            // Leaving parallel: the EG takes the speed over from the current speed.
            self.ecvt.reset(&mut st.ecvt, w_ice);
        }
    }

    /// Stage 5b: the ICE power demand in series mode — EM + auxiliaries + charging, through
    /// the EG's efficiency at that point of the eCVT line, filtered, between the floor that
    /// keeps the battery within its discharge limit and the ceiling of its charge limit and
    /// the rated power.
    fn ice_power(&self, st: &mut StrategyState, d: &Demand, ice_state: IceState) -> IcePower {
        let Demand { soc, braking, standstill, window, p_em_request, h, .. } = *d;
        let p_em_drive = if braking || standstill { 0.0 } else { p_em_request.max(0.0) };
        let p_charge_request = self.charge_request(soc, window.charge, !braking && !standstill);
        let p_el_demand = p_em_drive + self.auxiliary_power + p_charge_request;
        // EG efficiency at the operating point of that power on the eCVT line (two
        // fixed-point passes from the electrical power; the map is flat near its optimum).
        // Only needed while the ICE runs (otherwise the filter is reset below).
        let passes = if ice_state.running() { 2 } else { 0 };
        let mut eta_eg = 1.0;
        for _ in 0..passes {
            let (w, t) = self.ecvt.target(p_el_demand.max(0.0) / eta_eg);
            eta_eg = self.eg.efficiency.eval(self.ecvt.eg_ratio * w, t / self.ecvt.eg_ratio).max(0.5);
        }
        let p_mech = p_el_demand / eta_eg;
        let k = self.power_filter_lag.factor(h, self.power_filter);
        if !ice_state.running() {
            st.p_ice_filtered = self.ice_power_min;
        }
        st.p_ice_filtered += k * (p_mech - st.p_ice_filtered);
        // Floor: what keeps the battery within its discharge limit; ceiling: rated power and
        // the charge limit.
        let p_floor = (p_em_drive + self.auxiliary_power - window.discharge).max(0.0) / eta_eg;
        let p_ceiling = (p_em_drive + self.auxiliary_power - window.charge).max(0.0) / eta_eg;
        let p_rated = self.ecvt.rated_power();
        let p_min_running = if braking || standstill { 0.0 } else { self.ice_power_min };
        let p_ice = st.p_ice_filtered.max(p_min_running).min(p_ceiling).max(p_floor).min(p_rated);
        IcePower { p_charge_request, p_floor, p_ceiling, p_ice }
    }

    /// Stage 5c: the ICE pedal, the EG torque and the clutch command for the ICE's state —
    /// cranking, stopping, and running: parallel (clutch locked), synchronising, series on
    /// the driveability controller's engine-speed line (§3.3.2) or the initial layout's
    /// eCVT point. Returns the ICE torque at the clutch in parallel mode [N·m].
    fn ice_and_eg_commands(
        &self,
        st: &mut StrategyState,
        d: &Demand,
        ice_state: IceState,
        power: &IcePower,
        plan: Option<bool>,
        out: &mut Outputs,
    ) -> f64 {
        let Demand {
            v,
            w_em,
            w_ice,
            w_eg,
            style,
            driveability,
            full_load,
            braking,
            standstill,
            em_request,
            window,
            h,
            ..
        } = *d;
        let IcePower { p_charge_request, p_floor, p_ceiling, p_ice } = *power;
        let planned_on = plan == Some(true);
        let w_clutch = self.clutch_per_em * w_em;
        let mut ice_torque_to_wheels = 0.0; // ICE torque at the clutch in parallel [N·m]
        match ice_state {
            IceState::Off => {
                self.ecvt.reset(&mut st.ecvt, w_ice);
                self.ecvt.track_torque(&mut st.ecvt, 0.0, w_ice, false, h);
            }
            IceState::Starting => {
                out.ice_on = true;
                out.eg_torque_dem = self.start_torque.min(self.eg.torque_limit(w_eg));
                out.w_ice_target = self.ice.w_idle;
                self.ecvt.reset(&mut st.ecvt, w_ice);
                self.ecvt.track_torque(&mut st.ecvt, 0.0, w_ice, true, h);
            }
            IceState::Stopping => {
                let brake = self.stop_torque * (w_ice / self.ice.w_idle).clamp(0.0, 1.0);
                out.eg_torque_dem = -brake.min(self.eg.torque_limit(w_eg));
                self.ecvt.reset(&mut st.ecvt, w_ice);
                self.ecvt.track_torque(&mut st.ecvt, 0.0, w_ice, false, h);
            }
            IceState::On | IceState::Hysteresis => {
                out.ice_on = true;
                match st.clutch {
                    ClutchPhase::Locked => {
                        // Parallel: the ICE drives the wheels with the demand (+ charging).
                        let w = w_ice.max(1.0);
                        let p_wheel = em_request * w_em;
                        let p_charge = p_charge_request.max(0.0);
                        let t = ((p_wheel + p_charge) / w).clamp(0.0, self.ecvt.engine.full_load_torque(w_ice));
                        // Strategy 1: the ICE torque stays on the eCVT line at the clutch speed
                        // (thesis §3.3.2), the EM generates the surplus into the battery as far
                        // as its charge window takes it (docs/driveability.md).
                        let t = if driveability {
                            let surplus = (self.auxiliary_power - window.charge).max(0.0);
                            // The CD-CS reference charges only what sustaining its target asks.
                            let surplus = if self.charge_depleting {
                                surplus.min(self.auxiliary_power + p_charge_request.max(0.0))
                            } else {
                                surplus
                            };
                            self.ecvt.line_torque_at_speed(w).min((p_wheel.max(0.0) + surplus) / w).max(0.0)
                        } else {
                            t
                        };
                        out.ice_pedal = pedal_for_torque(&self.ecvt.engine, w_ice, t);
                        self.ecvt.track_torque(&mut st.ecvt, out.ice_pedal, w_ice, true, h);
                        self.ecvt.reset(&mut st.ecvt, w_ice);
                        out.clutch_cmd = 1.0;
                        out.w_ice_target = w_clutch;
                        out.p_ice_dem = t * w;
                        ice_torque_to_wheels = st.ecvt.torque_estimate;
                    }
                    ClutchPhase::Synchronising | ClutchPhase::Closing => {
                        // The line's torque at the clutch speed, at most what the EG can take
                        // at the actual speed within the charge ceiling less the torque that
                        // brings the shaft down to the clutch speed at the reference rate. So
                        // the ICE keeps the line's torque (and the EG charges) while the
                        // battery takes it, and gives way only by what the EG cannot brake.
                        // Without that an ICE still fast from a hard acceleration, with the EG
                        // held back by a full battery, kept its full pedal and never came down
                        // to the clutch speed: it stayed at the speed limiter in a steady cruise.
                        let above = (w_ice - w_clutch).max(0.0);
                        let decelerate = self.ecvt.inertia * self.ecvt.speed_rate_max.min(above / h.max(1e-9));
                        let t = self
                            .ecvt
                            .line_torque_at_speed(w_clutch)
                            .min(p_ceiling / w_clutch.max(w_ice).max(1.0) - decelerate)
                            .max(0.0);
                        let c = self.ecvt.step(&mut st.ecvt, w_clutch, t, w_ice, h);
                        out.ice_pedal = c.ice_pedal;
                        out.eg_torque_dem = c.eg_torque;
                        out.clutch_cmd = if st.clutch == ClutchPhase::Closing { 1.0 } else { 0.0 };
                        out.w_ice_target = w_clutch;
                        out.p_ice_dem = t * w_clutch;
                    }
                    ClutchPhase::Open if driveability && !full_load => {
                        // Strategy 1 (thesis §3.3.2): ICE torque from the eCVT line for the
                        // requested power, engine speed capped at f(v, style) by the EG, which
                        // only brakes (one-sided, (3.72)): below the line's speed for that
                        // power the ICE delivers less than requested, the battery the rest.
                        // Strategy 2 (the PCS's plan, §3.4.4): the line's torque at f(v, style).
                        // Less only when the battery's charge limit or braking / standstill
                        // ask for it (then the EG holds the speed both ways), more only when
                        // its discharge limit needs it.
                        let e = &self.ecvt.engine;
                        let w_target =
                            self.engine_speed.target(v, style).clamp(e.speed_idle.value, e.speed_max.value).max(1.0);
                        let t_line = self.ecvt.line_torque_at_speed(w_target);
                        let idle_down = (braking || standstill) && !planned_on;
                        // The charge ceiling holds at the actual speed too, and above the target
                        // speed the ICE gives way by the speed controller's proportional torque:
                        // the EG, held at the battery's charge limit, cannot brake the shaft
                        // down itself.
                        let overspeed = self.ecvt.kp * (w_ice - w_target).max(0.0);
                        let t_request = if idle_down {
                            p_ice / w_target
                        } else if plan.is_some() {
                            t_line
                        } else {
                            self.ecvt.target(p_ice).1
                        };
                        let t = t_request
                            .min(p_ceiling / w_target.max(w_ice) - overspeed)
                            .max(p_floor / w_target)
                            .clamp(0.0, e.full_load_torque(w_target));
                        let c = if idle_down || plan.is_some() {
                            self.ecvt.step(&mut st.ecvt, w_target, t, w_ice, h)
                        } else {
                            self.ecvt.step_capped(&mut st.ecvt, w_target, t, w_ice, h)
                        };
                        out.ice_pedal = c.ice_pedal;
                        out.eg_torque_dem = c.eg_torque;
                        out.w_ice_target = w_target;
                        out.p_ice_dem = t * w_target;
                    }
                    ClutchPhase::Open => {
                        // Strategy 0: the eCVT line's point for the demanded power. As in
                        // strategy 1, the charge ceiling holds at the actual speed too and
                        // above the target the ICE gives way by the speed controller's
                        // proportional torque: when the battery window holds the EG back it
                        // cannot brake the shaft down itself (else the ICE would stay at the
                        // speed limiter with a light load).
                        let (w_target, t_line) = self.ecvt.target(p_ice);
                        let overspeed = self.ecvt.kp * (w_ice - w_target).max(0.0);
                        let t = t_line.min(p_ceiling / w_target.max(w_ice).max(1.0) - overspeed).max(0.0);
                        let c = self.ecvt.step(&mut st.ecvt, w_target, t, w_ice, h);
                        out.ice_pedal = c.ice_pedal;
                        out.eg_torque_dem = c.eg_torque;
                        out.w_ice_target = w_target;
                        out.p_ice_dem = p_ice;
                    }
                }
            }
        }
        ice_torque_to_wheels
    }

    /// Stage 6: the EM torque (recuperation split while braking, the request less the ICE's
    /// share in parallel, the feed-forward p_EM limit (3.73)–(3.78) under the driveability
    /// controller) and the EG torque within the battery window P_EM + P_EG + P_aux ∈
    /// [charge, discharge], on the commands; then the friction brake's share.
    fn within_battery_window(
        &self,
        st: &mut StrategyState,
        d: &Demand,
        ice_state: IceState,
        ice_torque_to_wheels: f64,
        out: &mut Outputs,
    ) {
        let Demand {
            pedal_brake,
            v,
            w_em,
            w_eg,
            u_bat,
            driveability,
            braking,
            standstill,
            em_request,
            window,
            w_ice,
            ..
        } = *d;
        let em_limit = self.em.torque_limit(w_em);
        let total_brake = self.braking.total_torque(pedal_brake);
        let em_wanted = if braking {
            self.braking.split(pedal_brake, v, if v > 0.0 { -em_limit } else { 0.0 }).em_torque
        } else if standstill {
            0.0
        } else {
            (em_request - ice_torque_to_wheels * self.clutch_per_em).clamp(-em_limit, em_limit)
        };
        let em_wanted = if driveability && !braking && !standstill {
            // Feed-forward p_EM control (3.73)-(3.78): the EM request is limited in advance
            // to what the battery can give beside the EG and the auxiliaries.
            // 1 W inside the window so that the exact bound below never sees the EM over it
            // by a rounding error (which would override the EG's speed control).
            let k = 1.0 - self.limits.margin;
            let lim = FeedForwardLimits {
                p_dchg: (window.discharge - 1.0).max(0.0),
                p_chg: (window.charge + 1.0).min(0.0),
                i_dchg: self.limits.limits.i_dchg * k,
                i_chg: self.limits.limits.i_chg * k,
            };
            let p_eg = electrical_power(&self.eg, w_eg, out.eg_torque_dem);
            feed_forward_torque(&self.em, w_em, em_wanted, u_bat, p_eg, self.auxiliary_power, &lim)
        } else {
            em_wanted
        };
        let (lo, hi) = (window.charge - self.auxiliary_power, window.discharge - self.auxiliary_power);
        let (mut em_t, mut eg_t) = (em_wanted, out.eg_torque_dem);
        let mut p_em = electrical_power(&self.em, w_em, em_t);
        let mut p_eg = electrical_power(&self.eg, w_eg, eg_t);
        // Cranking is exempt from the SOC taper of the discharge window: the taper keeps the
        // EM from driving the battery below SOC_min, but the start is what recharges it, so
        // the EG's cranking power (a few kW for well under a second) is the start reserve a
        // battery management keeps. Without it a start at SOC_min never completes.
        let hi_eg = if ice_state == IceState::Starting { hi.max(p_eg) } else { hi };
        if p_em + p_eg > hi {
            // Too much discharge: less EM motoring first, then less EG motoring.
            if p_em > 0.0 {
                em_t = torque_within_power(&self.em, w_em, em_t, f64::NEG_INFINITY, (hi - p_eg).max(0.0));
                p_em = electrical_power(&self.em, w_em, em_t);
            }
            if p_em + p_eg > hi_eg && p_eg > 0.0 {
                eg_t = torque_within_power(&self.eg, w_eg, eg_t, f64::NEG_INFINITY, (hi_eg - p_em).max(0.0));
            }
        } else if p_em + p_eg < lo {
            // Too much charge: less EG generation first (the recuperation has priority over
            // the ICE's power), then less EM recuperation.
            if p_eg < 0.0 {
                eg_t = torque_within_power(&self.eg, w_eg, eg_t, (lo - p_em).min(0.0), f64::INFINITY);
                p_eg = electrical_power(&self.eg, w_eg, eg_t);
            }
            if p_em + p_eg < lo && p_em < 0.0 {
                em_t = torque_within_power(&self.em, w_em, em_t, (lo - p_eg).min(0.0), f64::INFINITY);
            }
        }
        if eg_t != out.eg_torque_dem && ice_state.running() {
            // The battery window overrides the speed controller: its reference restarts from
            // the measured speed (no wind-up).
            st.ecvt.omega_ref = w_ice;
        }
        out.eg_torque_dem = eg_t;
        out.em_torque_dem = em_t;
        out.brake_torque_dem = if braking && v > 0.0 {
            (total_brake - self.braking.wheel_torque_of_em(em_t)).max(0.0)
        } else {
            total_brake
        };
    }

    /// The operating mode reported for the step (standstill, recuperation, parallel, series,
    /// electric).
    fn mode(&self, st: &StrategyState, d: &Demand, ice_state: IceState, out: &Outputs) -> Mode {
        let Demand { v, braking, standstill, .. } = *d;
        if standstill && !out.ice_on {
            Mode::Standstill
        } else if braking && v > self.standstill_speed {
            Mode::Recuperation
        } else if st.clutch == ClutchPhase::Locked || st.clutch == ClutchPhase::Closing {
            Mode::Parallel
        } else if ice_state.fuelled() {
            Mode::Series
        } else if standstill {
            Mode::Standstill
        } else {
            Mode::Electric
        }
    }
}

/// The driver's demand and the vehicle's state as one step of the strategy sees them: the
/// inputs made finite, the pedal interpreted, the mode map's mode and the battery window
/// (stages 0–3 of [`Strategy::step_planned`]).
#[derive(Clone, Copy, Debug)]
struct Demand {
    /// Step length [s].
    h: f64,
    /// Accelerator pedal after the pedal response adaptation, brake pedal [1].
    pedal_acc: f64,
    pedal_brake: f64,
    /// Vehicle speed [m/s]; EM, ICE and EG speeds [rad/s].
    v: f64,
    w_em: f64,
    w_ice: f64,
    w_eg: f64,
    soc: f64,
    /// Battery voltage [V] (at least 1 V).
    u_bat: f64,
    /// Driving style used (fixed or classified), 0 eco … 1 sporty.
    style: f64,
    /// The driveability controller runs (strategies 1 and 2).
    driveability: bool,
    /// The pedal is beyond the kickdown point.
    full_load: bool,
    braking: bool,
    standstill: bool,
    /// EM torque the pedal map asks for [N·m] and its electrical power [W].
    em_request: f64,
    p_em_request: f64,
    map_mode: MapMode,
    window: PowerWindow,
}

/// The ICE power demand of a step (stage 5b) [W].
#[derive(Clone, Copy, Debug)]
struct IcePower {
    /// Charging power the ICE adds to the electrical demand (< 0: the battery supports).
    p_charge_request: f64,
    /// Least ICE power that keeps the battery within its discharge limit.
    p_floor: f64,
    /// Most ICE power the battery's charge limit takes.
    p_ceiling: f64,
    /// The filtered power demand within floor, ceiling and rated power.
    p_ice: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_within_power_meets_the_bound_from_inside() {
        let s = Strategy::from_data(&crate::default_data());
        for m in [&s.em, &s.eg] {
            for &w in &[5.0, 50.0, 200.0, 400.0, 700.0, -300.0] {
                for &t in &[-300.0, -150.0, -20.0, 0.0, 20.0, 150.0, 300.0] {
                    for &(lo, hi) in &[(-50e3, 80e3), (-10e3, 10e3), (0.0, 0.0), (-1e3, 30e3)] {
                        let r = torque_within_power(m, w, t, lo, hi);
                        let p = electrical_power(m, w, r);
                        assert!(p <= hi + 1e-6 && p >= lo - 1e-6, "w {w} t {t}: {r} gives {p}");
                        assert!(r * t >= 0.0 && r.abs() <= t.abs() + 1e-12);
                        let p_wanted = electrical_power(m, w, t);
                        if p_wanted > hi {
                            assert!((p - hi).abs() < 1e-3 * hi.abs().max(1.0), "on the bound: {p} vs {hi}");
                        } else if p_wanted < lo {
                            assert!((p - lo).abs() < 1e-3 * lo.abs().max(1.0), "on the bound: {p} vs {lo}");
                        } else {
                            assert_eq!(r, t);
                        }
                    }
                }
            }
        }
    }

    /// The accelerator pedal at which TC1's power clause (3.64) fires at speed `v` (EM
    /// electrical power of p·T_EM,max = P_dchg − 30 kW; > 1 when even full pedal does not).
    /// The traction machine's speed at vehicle speed `v` [rad/s].
    fn em_speed(data: &VehicleData, v: f64) -> f64 {
        v * data.driveline.em_to_wheel_ratio() / data.vehicle.wheel_radius.value
    }

    fn tc1_pedal(s: &Strategy, v: f64) -> f64 {
        let w_em = em_speed(&crate::default_data(), v);
        let p_start = s.ice.limits.p_dchg - crate::ccu::TC1_POWER_MARGIN;
        let p_el = |p: f64| electrical_power(&s.em, w_em, s.map.em_torque_demand(p, w_em));
        if p_el(1.0) <= p_start {
            return 2.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if p_el(mid) > p_start {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// Issue #12 / thesis §4.2 (50 % load: eco starts the ICE where TC1 does): at pedals up
    /// to 0.5 the driveability controller's high-SOC rising border never asks for series
    /// before TC1 would.
    #[test]
    fn high_soc_map_starts_no_earlier_than_tc1_up_to_half_pedal() {
        let s = Strategy::from_data(&crate::default_data()).with_driveability(true);
        for i in 0..=450 {
            let v = 0.1 * i as f64;
            let p_tc1 = tc1_pedal(&s, v);
            let border = s.map.series_borders(v, false).0;
            if std::env::var("PRINT_TC1").is_ok() && i % 25 == 0 {
                println!("v {v:.1}: TC1 pedal {p_tc1:.4}, border {border:.4}");
            }
            if std::env::var("PRINT_TC1").is_err() {
                assert!(border >= p_tc1.min(0.5), "{v} m/s: border {border} below TC1's pedal {p_tc1}");
            }
        }
    }

    /// The initial layout's high-SOC map: the rising border lies where the pedal's EM power
    /// p·T_EM,max·ω_EM reaches 20 kW, the falling one where it falls to 10 kW, at every
    /// breakpoint within the data file's rounding (0.001 of pedal; 1.0 / 0.9 where the
    /// power is out of reach), and every 0.1 m/s in between within the chord's overshoot of
    /// the 1/v curve (≤ 23 kW rising, ≤ 11.5 kW falling, never below 20 / 9 kW). The
    /// driveability controller and the load-following initial layout keep the TC1 borders,
    /// and a data file without the initial-layout map gives every layout the same.
    #[test]
    fn initial_layout_high_soc_map_is_series_from_20_kw() {
        let data = crate::default_data();
        let initial = Strategy::from_data(&data);
        let power = |p: f64, v: f64| {
            let w_em = em_speed(&data, v);
            initial.map.em_torque_demand(p, w_em) * w_em
        };
        let rising = data.strategy.initial_series_pedal_rising_high_soc.clone().unwrap();
        for (&v, &p) in rising.x.iter().zip(&rising.y) {
            assert_eq!(initial.map.series_borders(v, false).0, p, "the initial layout uses its map at {v} m/s");
            if p < 1.0 {
                assert!(power(p, v) >= 20e3 && power(p - 0.001, v) < 20e3, "{v} m/s: {p} gives {} W", power(p, v));
            } else {
                assert!(power(1.0, v) <= 20e3 * 1.01, "{v} m/s: full pedal gives {} W", power(1.0, v));
            }
        }
        let falling = data.strategy.initial_series_pedal_falling_high_soc.clone().unwrap();
        for (&v, &p) in falling.x.iter().zip(&falling.y) {
            if p < 0.9 {
                assert!(power(p, v) <= 10e3 && power(p + 0.001, v) > 10e3, "{v} m/s: {p} gives {} W", power(p, v));
            } else {
                assert!(power(0.9, v) <= 10e3 * 1.01, "{v} m/s: 0.9 pedal gives {} W", power(0.9, v));
            }
        }
        for i in 25..=400 {
            let v = 0.1 * i as f64;
            let (rise, fall) = initial.map.series_borders(v, false);
            if rise < 1.0 {
                assert!((20e3..=23e3).contains(&power(rise, v)), "{v} m/s: rising {rise}, {} W", power(rise, v));
            }
            if v >= 2.5 {
                assert!((9e3..=11.5e3).contains(&power(fall, v)), "{v} m/s: falling {fall}, {} W", power(fall, v));
            }
        }
        // At 10 m/s and 30 % pedal (24 kW) the initial layout asks for series at high SOC,
        // the driveability controller does not (TC1: 50 kW).
        let drive = Strategy::from_data(&data).with_driveability(true);
        assert!(initial.map.series_borders(10.0, false).0 < 0.3);
        assert!(drive.map.series_borders(10.0, false).0 > 0.3);
        assert_eq!(drive.clone().with_driveability(false).map, initial.map, "back to the initial layout's map");
        let following = Strategy::from_data(&data).with_initial_rule(InitialRule::LoadFollowing);
        assert_eq!(following.map, drive.map, "the load-following reference keeps the TC1 borders");
        let mut old = data.clone();
        old.strategy.initial_series_pedal_rising_high_soc = None;
        old.strategy.initial_series_pedal_falling_high_soc = None;
        let (a, b) = (Strategy::from_data(&old), Strategy::from_data(&old).with_driveability(true));
        assert_eq!(a.map.series_borders(10.0, false), b.map.series_borders(10.0, false));
    }

    fn cruise(pedal_acc: f64, pedal_brake: f64, v: f64, soc: f64) -> Inputs {
        Inputs {
            pedal_acc,
            pedal_brake,
            v_veh: v,
            a_veh: 0.0,
            w_ice: 0.0,
            w_em: v / 0.317 * 8.379,
            soc,
            u_bat: 360.0,
            i_bat: 0.0,
            p_bat: 0.0,
            temp_bat: 25.0,
            v_limit: 20.0,
        }
    }

    #[test]
    fn open_loop_outputs() {
        let s = Strategy::from_data(&crate::default_data());
        // Standstill on the brake: no torque, all friction, mode 0.
        let mut st = s.initial_state(0.6);
        let o = s.step(&mut st, &cruise(0.0, 0.3, 0.0, 0.6), 1e-3);
        assert_eq!((o.mode, o.em_torque_dem, o.brake_torque_dem, o.ice_on), (Mode::Standstill, 0.0, 1800.0, false));
        // Light accelerator at 10 m/s, high SOC: electric, EM torque = pedal x full load.
        let o = s.step(&mut st, &cruise(0.2, 0.0, 10.0, 0.8), 1e-3);
        assert_eq!(o.mode, Mode::Electric);
        assert!((o.em_torque_dem - 0.2 * 307.0).abs() < 1e-9);
        // Braking at 10 m/s: recuperation 1000 N.m at the wheels, the rest friction.
        let mut st = s.initial_state(0.6);
        let o = s.step(&mut st, &cruise(0.0, 0.3, 10.0, 0.6), 1e-3);
        assert_eq!(o.mode, Mode::Recuperation);
        assert!((s.braking.wheel_torque_of_em(o.em_torque_dem) - 1000.0).abs() < 1e-6);
        assert!((o.brake_torque_dem - 800.0).abs() < 1e-6);
        // Brake override: both pedals pressed, no traction torque.
        let o = s.step(&mut st, &cruise(0.5, 0.3, 10.0, 0.6), 1e-3);
        assert!(o.em_torque_dem < 0.0 && o.em_torque_request == 0.0);
        // At SOC_max no recuperation at all.
        let mut st = s.initial_state(0.95);
        let o = s.step(&mut st, &cruise(0.0, 0.3, 10.0, 0.95), 1e-3);
        let p = electrical_power(&s.em, 10.0 / 0.317 * 8.379, o.em_torque_dem);
        assert!(p + s.auxiliary_power >= -1e-6, "only the auxiliaries' power is recuperated: {p}");
        assert!(o.brake_torque_dem > 1780.0);
        // Full pedal at 20 m/s, ICE off: EM limited to the battery's discharge window.
        let mut st = s.initial_state(0.6);
        let o = s.step(&mut st, &cruise(1.0, 0.0, 20.0, 0.6), 1e-3);
        let w_em = 20.0 / 0.317 * 8.379;
        let p = electrical_power(&s.em, w_em, o.em_torque_dem);
        assert!((p + s.auxiliary_power - o.window.discharge).abs() < 1.0, "{p}");
        assert_eq!(o.ice_state, IceState::Starting, "kickdown: TC1");
        // Non-finite inputs give finite outputs.
        let bad = Inputs {
            pedal_acc: f64::NAN,
            v_veh: f64::INFINITY,
            w_em: f64::NAN,
            soc: f64::NAN,
            ..cruise(0.0, 0.0, 0.0, 0.5)
        };
        let o = s.step(&mut st, &bad, 1e-3);
        for x in [
            o.ice_pedal,
            o.eg_torque_dem,
            o.em_torque_dem,
            o.clutch_cmd,
            o.brake_torque_dem,
            o.w_ice_target,
            o.p_ice_dem,
        ] {
            assert!(x.is_finite());
        }
    }

    #[test]
    fn a_start_at_soc_min_cranks_with_the_start_reserve_while_the_em_gets_nothing() {
        let s = Strategy::from_data(&crate::default_data());
        let soc = s.limits.soc_min;
        let mut st = s.initial_state(soc);
        // The crankshaft already turning a little (the step after the first crank torque).
        let input = Inputs { w_ice: 1.0, ..cruise(0.3, 0.0, 5.0, soc) };
        let o = (0..3000)
            .map(|_| s.step(&mut st, &input, 1e-3))
            .find(|o| o.ice_state == IceState::Starting)
            .unwrap_or_default();
        assert_eq!(o.ice_state, IceState::Starting, "the SOC guard starts the ICE at SOC_min");
        assert_eq!(o.window.discharge, 0.0, "no discharge window at SOC_min");
        assert!(
            (o.eg_torque_dem - s.start_torque.min(s.eg.torque_limit(1.0))).abs() < 1e-9 && o.eg_torque_dem > 0.0,
            "the EG cranks with its start torque: {}",
            o.eg_torque_dem
        );
        assert!(electrical_power(&s.em, input.w_em, o.em_torque_dem) <= 1e-9, "EM motoring: {}", o.em_torque_dem);
    }

    #[test]
    fn parallel_ice_torque_follows_the_demand_in_strategy_0_and_the_ecvt_line_in_strategy_1() {
        let v = 30.0;
        let locked = |s: &Strategy, soc: f64| {
            let mut st = s.initial_state(soc);
            st.map.mode = MapMode::Parallel;
            st.ice.state = IceState::On;
            st.ice.time_in_state = 10.0;
            st.clutch = ClutchPhase::Locked;
            let mut input = cruise(0.12, 0.0, v, soc);
            input.w_ice = s.clutch_per_em * input.w_em;
            let o = s.step(&mut st, &input, 1e-3);
            assert_eq!((st.clutch, o.clutch_cmd, o.ice_state), (ClutchPhase::Locked, 1.0, IceState::On));
            (o, input)
        };
        let s0 = Strategy::from_data(&crate::default_data()).with_initial_rule(InitialRule::LoadFollowing);
        let s1 = Strategy::from_data(&crate::default_data()).with_driveability(true).with_style(Some(0.5));
        // Strategy 0, load following: the wheel demand (no charging term above the SOC target).
        let (o, input) = locked(&s0, 0.6);
        assert!((o.p_ice_dem - o.em_torque_request * input.w_em).abs() < 1e-6, "{}", o.p_ice_dem);
        // Strategy 0, free eCVT engine (default): the demand plus the charge window less the
        // margin, within the full load.
        let free = Strategy::from_data(&crate::default_data());
        let (of, input) = locked(&free, 0.6);
        let wanted = of.em_torque_request * input.w_em - of.window.charge - free.initial_charge_margin;
        let full = free.ecvt.engine.full_load_torque(input.w_ice) * input.w_ice;
        assert!((of.p_ice_dem - wanted.min(full)).abs() < 1e-6, "{} {wanted} {full}", of.p_ice_dem);
        assert!(of.p_ice_dem > o.p_ice_dem + 20e3);
        // Strategy 1: the line's torque at the clutch speed (~30 kW at 2700 rpm), above the
        // 15 kW demand; the surplus fits the 49 kW the battery takes.
        let (o1, input) = locked(&s1, 0.6);
        let w = input.w_ice;
        assert!((o1.p_ice_dem - s1.ecvt.line_torque_at_speed(w) * w).abs() < 1e-6, "{}", o1.p_ice_dem);
        assert!(o1.p_ice_dem > 1.5 * o.p_ice_dem);
        // Near SOC_max the charge window tapers (≈ 5 kW at SOC 0.948): the demand plus what
        // the battery takes, at most.
        let (o, input) = locked(&s1, 0.948);
        let cap = o.em_torque_request * input.w_em + s1.auxiliary_power - o.window.charge;
        assert!(o.window.charge > -10e3 && o.p_ice_dem <= cap + 1e-6, "{} {cap}", o.p_ice_dem);
        assert!(o.p_ice_dem < o1.p_ice_dem);
    }
    /// The CD-CS reference (`charge_depleting`): above the SOC target the mode map's series
    /// request does not start the ICE, at or below it it does, as without the option.
    #[test]
    fn charge_depleting_keeps_the_ice_off_above_the_soc_target_only() {
        let base = Strategy::from_data(&crate::default_data())
            .with_driveability(true)
            .with_style(Some(0.0))
            .with_soc_target(0.42);
        let depleting = Strategy { charge_depleting: true, ..base.clone() };
        // 15 m/s at pedal 0.2 (≈ 20 kW of EM power, below TC1's P_dchg − 30 kW), SOC under the
        // low-SOC map's entry (0.45): its rising border (0.11) asks for series.
        let first_state = |s: &Strategy, soc: f64| {
            let mut st = s.initial_state(soc);
            let o = s.step(&mut st, &cruise(0.2, 0.0, 15.0, soc), 1e-3);
            assert_eq!(st.map.mode, MapMode::Series);
            o.ice_state
        };
        assert_eq!(first_state(&base, 0.43), IceState::Starting);
        assert_eq!(first_state(&depleting, 0.43), IceState::Off);
        assert_eq!(first_state(&depleting, 0.41), IceState::Starting);
        assert_eq!(first_state(&base, 0.41), IceState::Starting);
    }

    /// A planned discharge (PCS followed, or the CD-CS reference) moves the low-SOC guard
    /// down to SOC_min with its hysteresis band; otherwise the guard stays where the data
    /// put it.
    #[test]
    fn a_planned_discharge_moves_the_low_soc_guard_to_soc_min() {
        let base = Strategy::from_data(&crate::default_data());
        let (on, release) = (base.ice.soc_force_on, base.ice.soc_force_release);
        assert!(on > base.limits.soc_min, "the default guard lies above SOC_min");
        let unplanned = base.clone().with_planned_discharge(false);
        assert_eq!((unplanned.ice.soc_force_on, unplanned.ice.soc_force_release), (on, release));
        for planned in [
            base.clone().with_planned_discharge(true),
            Strategy { charge_depleting: true, ..base.clone() }.with_planned_discharge(false),
        ] {
            assert_eq!(planned.ice.soc_force_on, base.limits.soc_min);
            assert!((planned.ice.soc_force_release - planned.ice.soc_force_on - (release - on)).abs() < 1e-15);
        }
    }
}
