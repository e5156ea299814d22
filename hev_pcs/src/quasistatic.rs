//! The quasistatic vehicle model of the PCS (thesis §3.4.4, (3.89)–(3.102)), built only
//! from [`hev_data::VehicleData`].
//!
//! Per step k of length Δt over a drive cycle (speed v_k, acceleration a_k, grade α_k, taken
//! as the mean speed and the speed difference over the step):
//!
//! - wheel torque (3.89) with the rotating inertias of wheels, EM and summation gear
//!   reflected to the wheels (3.92), EM speed (3.90)/(3.91) and torque with the gear and
//!   final-drive losses (3.93);
//! - traction: EM electrical power through its efficiency map (3.95); the EM full-load
//!   torque must cover the demand, else the cycle is infeasible;
//! - braking: the EM recuperates up to the braking strategy's limit (Fig. 3.18, the same
//!   `[strategy]` data the controller uses) and its own generator torque, the friction brakes
//!   take the rest; the battery's charge power limit caps the recuperation;
//! - ICE on (ζ = 1): the requested ICE power is the electrical drive demand (EM + auxiliary,
//!   ≥ 0) plus `[pcs].charge_power`, divided by the generator efficiency, at least
//!   `[strategy].ice_power_min`, at most the rated power. The engine speed comes from an
//!   [`EngineSpeedLine`] (the style's engine-speed relation, or the default
//!   [`EcvtOptimal`] line: the speed of minimum BSFC for the requested power), the torque
//!   from the eCVT target line at that speed (3.94: the shaft's inertia power is booked
//!   against the generator), the generator power through the EG efficiency map (3.97), fuel
//!   from the BSFC map. The generator is cut back first (recuperation has priority) when the
//!   battery's charge power limit would be crossed;
//! - battery power (3.98) = EM + auxiliary − generator; current from (3.101) with U_oc(SOC)
//!   and R_i(SOC) (steady state, U = U_oc − R_i·I); limits of Table 3.1; SOC update (3.102)
//!   with coulombic efficiency 1 (the plant counts coulombs the same way).
//!
//! Everything that does not depend on the SOC is precalculated once per cycle into a
//! [`CycleProfile`] (§3.4.3): per step and control, the battery power and the fuel mass.

use hev_controller::ccu::{SCHEDULED_STOP_POWER_MARGIN, TC1_POWER_MARGIN};
use hev_controller::engine_speed::EngineSpeed;
use hev_controller::pedal_map::PedalMap;
use hev_cycle::Cycle;
use hev_data::engine::EcvtLine;
use hev_data::{Battery, ElectricMachine, Engine, VehicleData};

use crate::error::PcsError;

/// The engine speed the ICE runs at while on: ω_ICE(v, style), optionally depending on the
/// ICE power the step requests (the default eCVT-optimal line does).
pub trait EngineSpeedLine {
    /// Engine speed [rad/s] at vehicle speed `v` [m/s], driving style `style` (0 eco, 0.5
    /// normal, 1 sporty), for the requested ICE brake power `p_request` [W].
    fn engine_speed(&self, v: f64, style: f64, p_request: f64) -> f64;
}

impl<F: Fn(f64, f64, f64) -> f64> EngineSpeedLine for F {
    fn engine_speed(&self, v: f64, style: f64, p_request: f64) -> f64 {
        self(v, style, p_request)
    }
}

/// The default engine-speed line: the speed of minimum BSFC for the requested power (the
/// eCVT target line of `Engine::ecvt_line`, thesis Fig. 3.36), whatever the style.
#[derive(Clone, Debug, PartialEq)]
pub struct EcvtOptimal {
    line: EcvtLine,
}

impl EcvtOptimal {
    pub fn from_data(data: &VehicleData) -> Self {
        EcvtOptimal { line: data.engine.ecvt_line(data.strategy.ecvt_line_points.value as usize) }
    }
}

impl EngineSpeedLine for EcvtOptimal {
    fn engine_speed(&self, _v: f64, _style: f64, p_request: f64) -> f64 {
        self.line.speed_at_power(p_request)
    }
}

/// The largest ICE torque in [0, `t_max`] (to 40 halvings) for which `too_much` is false,
/// `too_much` being monotone in the torque (the battery's charge limit crossed).
fn largest_torque_below(t_max: f64, too_much: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.0, t_max);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if too_much(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

/// The driveability controller's engine-speed relation ω_ICE = f(v, style) (thesis §3.3.2,
/// Fig. 3.42; [`hev_controller::engine_speed::EngineSpeed`], the same lines the HCU runs in
/// strategies 1 and 2), whatever the requested power: the PCS plans with the speeds the
/// ICE will actually run at.
#[derive(Clone, Debug, PartialEq)]
pub struct StyleLine(pub EngineSpeed);

impl StyleLine {
    pub fn from_data(data: &VehicleData) -> Self {
        StyleLine(EngineSpeed::from_data(data))
    }
}

impl EngineSpeedLine for StyleLine {
    fn engine_speed(&self, v: f64, style: f64, _p_request: f64) -> f64 {
        self.0.target(v, style)
    }
}

/// One precalculated step of a cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepPoint {
    /// Start time of the step [s].
    pub t: f64,
    /// Mean speed over the step [m/s].
    pub v: f64,
    /// Acceleration over the step [m/s²].
    pub a: f64,
    /// Wheel torque demand (3.89) + (3.92) at the wheels [N·m] (< 0 braking).
    pub wheel_torque: f64,
    /// EM speed (3.91) [rad/s].
    pub w_em: f64,
    /// EM torque delivered (3.93), after the recuperation limits [N·m].
    pub t_em: f64,
    /// EM electrical power (3.95) [W].
    pub p_em: f64,
    /// Battery power with the ICE off [W] (> 0 discharging).
    pub p_bat_off: f64,
    /// Battery power with the ICE on [W].
    pub p_bat_on: f64,
    /// ICE speed while on [rad/s].
    pub w_ice: f64,
    /// ICE brake torque while on [N·m].
    pub t_ice: f64,
    /// Generator electrical power while on [W].
    pub p_eg: f64,
    /// Fuel mass over the step while on [kg].
    pub fuel_on: f64,
    /// Battery power in a step in which the ICE starts (it delivers only after
    /// `[pcs].start_time`) [W].
    pub p_bat_start: f64,
    /// Fuel mass of a step in which the ICE starts (it burns only after
    /// `[pcs].start_fuel_time`) [kg].
    pub fuel_start: f64,
    /// The mode map asks for parallel drive (clutch closed) in this step: the ICE, if on,
    /// runs at the clutch speed and drives the wheels (strategy 1/2's parallel mode).
    pub parallel: bool,
    /// The HCU's TC1 (3.64) starts the ICE in this step whatever the schedule says (EM
    /// electrical power above P_dchg − 30 kW): ICE off is not a control the vehicle can
    /// follow here, so the DP treats it as infeasible.
    pub ice_required: bool,
    /// The HCU does not stop a running ICE in this step although the schedule asks for it
    /// (`hev_controller::ccu::scheduled_stop`: the EM electrical power at or above
    /// P_dchg − `SCHEDULED_STOP_POWER_MARGIN`, TC3's 30 kW plus the 10 kW TC3/TC5 band): after a
    /// step with the ICE on, off is not a control the vehicle can follow here, the ICE keeps
    /// running (fuelled) until the demand falls below it.
    pub stop_refused: bool,
}

impl StepPoint {
    /// Battery power [W] and fuel mass [kg] of the step with the ICE off (`on` false),
    /// running since an earlier step, or starting in this one (`was_on` false).
    #[inline]
    pub fn with_ice(&self, on: bool, was_on: bool) -> (f64, f64) {
        match (on, was_on) {
            (false, _) => (self.p_bat_off, 0.0),
            (true, true) => (self.p_bat_on, self.fuel_on),
            (true, false) => (self.p_bat_start, self.fuel_start),
        }
    }
}

/// Everything of a cycle that does not depend on the SOC, per step of length `dt`.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleProfile {
    pub dt: f64,
    pub style: f64,
    pub steps: Vec<StepPoint>,
}

impl CycleProfile {
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The first `n` steps (for small test problems).
    pub fn truncated(&self, n: usize) -> CycleProfile {
        CycleProfile { dt: self.dt, style: self.style, steps: self.steps.iter().take(n).copied().collect() }
    }

    /// This profile followed by `other` (same step; times of `other` shifted).
    pub fn concatenated(&self, other: &CycleProfile) -> Result<CycleProfile, PcsError> {
        if other.dt != self.dt {
            return Err(PcsError::InvalidArgument(format!("profiles with steps {} s and {} s", self.dt, other.dt)));
        }
        let offset = self.steps.len() as f64 * self.dt;
        let mut steps = self.steps.clone();
        steps.extend(other.steps.iter().map(|s| StepPoint { t: s.t + offset, ..*s }));
        Ok(CycleProfile { dt: self.dt, style: self.style, steps })
    }
}

/// Outcome of one battery step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BatteryStep {
    /// Battery current [A] and the next SOC.
    Ok { current: f64, soc: f64 },
    /// A limit is crossed (which one).
    Infeasible(&'static str),
}

/// Result of a forward pass with a given schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// SOC at the start of each step and after the last (len = steps + 1).
    pub soc: Vec<f64>,
    /// Battery current per step [A].
    pub current: Vec<f64>,
    /// Fuel over the cycle [kg].
    pub fuel: f64,
    /// SOC at the end.
    pub final_soc: f64,
}

/// The quasistatic model: constants derived from the data once.
#[derive(Clone, Debug)]
pub struct QuasistaticModel {
    mass: f64,
    gravity: f64,
    rolling: f64,
    drag: f64,
    radius: f64,
    /// Rotating inertia reflected to the wheels [kg·m²].
    wheel_inertia: f64,
    em_to_wheel: f64,
    gear_efficiency: f64,
    em: ElectricMachine,
    eg: ElectricMachine,
    eg_ratio: f64,
    engine: Engine,
    line: EcvtLine,
    shaft_inertia: f64,
    aux: f64,
    recup_torque_max: f64,
    recup_corner: f64,
    recup_fade: f64,
    charge_power: f64,
    /// Start transient of the generator power [s] (`[pcs].start_time`).
    pub start_time: f64,
    /// Start transient of the fuel [s] (`[pcs].start_fuel_time`, else `start_time`).
    pub start_fuel_time: f64,
    ice_power_min: f64,
    ice_power_max: f64,
    battery: Battery,
    battery_temp: f64,
    /// The HCU's mode map (its parallel window decides the clutch).
    map: PedalMap,
    /// Parallel mode modelled (`[pcs].parallel_mode` = 1), else series only (§3.4.4.2).
    pub parallel_mode: bool,
    /// ω_clutch / ω_EM = i_ICE / i_EM.
    clutch_per_em: f64,
    /// Capacity [A·s].
    capacity: f64,
    /// Battery limits (Table 3.1).
    pub p_charge_max: f64,
    pub p_discharge_max: f64,
    pub i_charge_max: f64,
    pub i_discharge_max: f64,
    pub soc_min: f64,
    pub soc_max: f64,
}

impl QuasistaticModel {
    /// The model of the vehicle in `data` (battery temperature and charging power from `[pcs]`).
    pub fn from_data(data: &VehicleData) -> Self {
        Self::with_ecvt_line(data, data.engine.ecvt_line(data.strategy.ecvt_line_points.value as usize))
    }

    /// [`Self::from_data`] with the eCVT line already computed from the same data (the
    /// controller's, `Engine::ecvt_line` with `[strategy].ecvt_line_points`), so that an HCU
    /// computes it once.
    pub fn with_ecvt_line(data: &VehicleData, line: EcvtLine) -> Self {
        let d = &data.driveline;
        let v = &data.vehicle;
        let em = &data.traction_machine;
        let (i1, i2, ifd) = (d.em_ratio.value, d.ice_ratio.value, d.final_drive_ratio.value);
        // Same inertias as the plant's front-wheel equation (docs/plant.md), plus the rear wheels.
        let wheel_inertia = 4.0 * data.tyre.wheel_inertia.value
            + ifd
                * ifd
                * ((em.rotor_inertia.value + d.inertia_input_em.value) * i1 * i1
                    + d.inertia_input_ice.value * i2 * i2
                    + d.inertia_output.value);
        let eg_ratio = d.eg_ratio.value;
        let ice_power_max = line.power.last().copied().unwrap_or(data.engine.power_max.value);
        let b = &data.battery;
        QuasistaticModel {
            mass: v.mass.value,
            gravity: v.gravity.value,
            rolling: v.rolling_resistance.value,
            drag: 0.5 * v.air_density.value * v.drag_area.value,
            radius: v.wheel_radius.value,
            wheel_inertia,
            em_to_wheel: d.em_to_wheel_ratio(),
            gear_efficiency: d.gearbox_efficiency.value * d.final_drive_efficiency.value,
            em: em.clone(),
            eg: data.generator_machine.clone(),
            eg_ratio,
            engine: data.engine.clone(),
            line,
            shaft_inertia: data.engine.inertia.value
                + data.generator_machine.rotor_inertia.value * eg_ratio * eg_ratio
                + d.inertia_clutch_input.value,
            aux: v.auxiliary_power.value,
            recup_torque_max: data.strategy.recuperation_torque_max.value,
            recup_corner: data.strategy.recuperation_corner_speed.value,
            recup_fade: data.strategy.recuperation_fade_speed.value,
            charge_power: data.pcs.charge_power.value,
            start_time: data.pcs.start_time.value,
            start_fuel_time: data.pcs.fuel_start_time(),
            ice_power_min: data.strategy.ice_power_min.value,
            ice_power_max,
            battery: b.clone(),
            battery_temp: data.pcs.battery_temperature.value,
            // Only its parallel window is read; the borders are the driveability controller's.
            map: PedalMap::from_data(data).for_initial_layout(false),
            parallel_mode: data.pcs.parallel_mode.value == 1.0,
            clutch_per_em: i2 / i1,
            capacity: b.capacity.value * 3600.0,
            p_charge_max: b.power_charge_max.value,
            p_discharge_max: b.power_discharge_max.value,
            i_charge_max: b.current_charge_max.value,
            i_discharge_max: b.current_discharge_max.value,
            soc_min: b.soc_min.value,
            soc_max: b.soc_max.value,
        }
    }

    /// Open-circuit voltage [V] and internal resistance [Ω] at `soc` (at the `[pcs]` battery
    /// temperature).
    pub fn circuit(&self, soc: f64) -> (f64, f64) {
        (
            self.battery.open_circuit_voltage(soc, self.battery_temp),
            self.battery.internal_resistance(soc, self.battery_temp),
        )
    }

    /// Capacity Q_nom [A·s].
    pub fn capacity(&self) -> f64 {
        self.capacity
    }

    /// Recuperation wheel-torque limit of the braking strategy (Fig. 3.18) at `v` [N·m].
    fn recuperation_limit(&self, v: f64) -> f64 {
        let v = v.abs();
        let base =
            if v <= self.recup_corner { self.recup_torque_max } else { self.recup_torque_max * self.recup_corner / v };
        if v < self.recup_fade {
            base * v / self.recup_fade
        } else {
            base
        }
    }

    fn em_electrical(machine: &ElectricMachine, omega: f64, torque: f64) -> f64 {
        let p = omega * torque;
        if p == 0.0 {
            return 0.0;
        }
        let eta = machine.efficiency.eval(omega.abs(), torque.abs()).max(1e-3);
        if p > 0.0 {
            p / eta
        } else {
            p * eta
        }
    }

    /// Precalculates the cycle at step `dt` [s] for driving style `style` with the engine
    /// speed line `line` (§3.4.3). Steps: ⌊duration / dt⌋. Errors if the vehicle cannot
    /// follow the cycle (EM full load exceeded).
    pub fn profile(
        &self,
        cycle: &Cycle,
        dt: f64,
        style: f64,
        line: &dyn EngineSpeedLine,
    ) -> Result<CycleProfile, PcsError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PcsError::InvalidArgument(format!("dt = {dt} s must be positive")));
        }
        let n = (cycle.duration() / dt + 1e-9).floor() as usize;
        if n == 0 {
            return Err(PcsError::InvalidArgument(format!(
                "the cycle '{}' ({} s) is shorter than one step of {dt} s",
                cycle.name(),
                cycle.duration()
            )));
        }
        let mut steps = Vec::with_capacity(n);
        let mut cursor = cycle.cursor();
        for k in 0..n {
            let t0 = k as f64 * dt;
            let s0 = cursor.sample(t0);
            let s_mid = cursor.sample(t0 + 0.5 * dt);
            let s1 = cursor.sample(t0 + dt);
            steps.push(self.demand(t0, 0.5 * (s0.speed + s1.speed), (s1.speed - s0.speed) / dt, s_mid.grade)?);
        }
        // The mode map's parallel window with its hysteresis (pedal = EM demand over the
        // EM's full load, as the map reads it).
        let mut parallel = false;
        for s in steps.iter_mut() {
            let limit = self.em.torque_limit(s.w_em);
            let pedal = if s.t_em > 0.0 && limit > 0.0 { s.t_em / limit } else { 0.0 };
            parallel = if parallel {
                !self.map.outside_parallel_exit(s.v, pedal)
            } else {
                self.map.in_parallel_entry(s.v, pedal, s.a)
            };
            s.parallel = parallel && self.parallel_mode;
        }
        // ICE while on: speeds first (3.94 needs the next step's speed), then the rest. In
        // parallel the ICE turns at the clutch speed.
        for s in steps.iter_mut() {
            let p_req = self.ice_request(s.p_em);
            let w = if s.parallel { s.w_em * self.clutch_per_em } else { line.engine_speed(s.v, style, p_req) };
            let w = w.clamp(self.engine.speed_idle.value, self.engine.speed_max.value);
            s.w_ice = if w.is_finite() { w } else { self.engine.speed_idle.value };
        }
        for k in 0..n {
            let w_next = if k + 1 < n { steps[k + 1].w_ice } else { steps[k].w_ice };
            self.ice_on(&mut steps[k], w_next, dt);
        }
        Ok(CycleProfile { dt, style, steps })
    }

    /// ICE brake power requested while on for EM electrical power `p_em` [W].
    fn ice_request(&self, p_em: f64) -> f64 {
        let p_el = (p_em + self.aux).max(0.0) + self.charge_power;
        // Generator efficiency near its good region; the exact value follows in `ice_on`.
        (p_el / 0.94).clamp(self.ice_power_min, self.ice_power_max)
    }

    /// Demand of one step: wheel, EM, battery with the ICE off.
    fn demand(&self, t: f64, v: f64, a: f64, grade: f64) -> Result<StepPoint, PcsError> {
        let moving = v > 1e-6;
        let f_roll = if moving { self.mass * self.gravity * self.rolling * grade.cos() } else { 0.0 };
        let f_air = self.drag * v * v;
        let f_grade = self.mass * self.gravity * grade.sin();
        let f_acc = self.mass * a;
        // (3.89) + the rotating inertias of (3.92), all at the wheels.
        let wheel_torque = (f_roll + f_air + f_grade + f_acc) * self.radius + self.wheel_inertia * a / self.radius;
        let w_em = v / self.radius * self.em_to_wheel;
        let raw = wheel_torque / self.em_to_wheel;
        let t_em = if !moving && wheel_torque <= 0.0 {
            0.0
        } else if raw >= 0.0 {
            // (3.93) traction: the gears lose torque.
            let tq = raw / self.gear_efficiency;
            let limit = self.em.torque_limit(w_em);
            if tq > limit * (1.0 + 1e-9) {
                return Err(PcsError::CycleInfeasible {
                    t,
                    reason: format!(
                        "the EM must deliver {tq:.1} N·m at {w_em:.1} rad/s, its full load is {limit:.1} N·m"
                    ),
                });
            }
            tq
        } else {
            // Braking: recuperation up to the strategy's limit and the EM's generator torque.
            let wheel_brake = -wheel_torque;
            let recup_wheel = wheel_brake.min(self.recuperation_limit(v));
            let tq = recup_wheel * self.gear_efficiency / self.em_to_wheel;
            -tq.min(self.em.torque_limit(w_em))
        };
        let mut p_em = Self::em_electrical(&self.em, w_em, t_em);
        // The battery's charge power limit caps the recuperation (friction brakes take the rest).
        if p_em + self.aux < self.p_charge_max {
            p_em = self.p_charge_max - self.aux;
        }
        let ice_required = p_em > self.p_discharge_max - TC1_POWER_MARGIN;
        let stop_refused = p_em >= self.p_discharge_max - SCHEDULED_STOP_POWER_MARGIN;
        Ok(StepPoint {
            t,
            v,
            a,
            wheel_torque,
            w_em,
            t_em,
            p_em,
            p_bat_off: p_em + self.aux,
            ice_required,
            stop_refused,
            ..StepPoint::default()
        })
    }

    /// Fills the ICE-on fields of a step whose engine speed `s.w_ice` is set; `w_next` is the
    /// speed in the next step (shaft inertia, 3.94).
    fn ice_on(&self, s: &mut StepPoint, w_next: f64, dt: f64) {
        if s.parallel {
            self.ice_on_parallel(s, dt);
        } else {
            self.ice_on_series(s, w_next, dt);
        }
        // Start step: generator power and fuel only for the part of the step after their
        // start transients (a transient longer than the step is cut at the step).
        let delivering = |transient: f64| (1.0 - transient / dt).clamp(0.0, 1.0);
        s.p_bat_start = s.p_bat_off + delivering(self.start_time) * (s.p_bat_on - s.p_bat_off);
        s.fuel_start = delivering(self.start_fuel_time) * s.fuel_on;
    }

    /// The ICE-on fields of a series step.
    fn ice_on_series(&self, s: &mut StepPoint, w_next: f64, dt: f64) {
        let w = s.w_ice;
        let t_line = self.line.torque_at_speed(w).min(self.engine.full_load_torque(w)).max(0.0);
        // (3.94): kinetic energy ½Θ(ω_next² − ω²) of the ICE/EG shaft over the step.
        let p_acc = 0.5 * self.shaft_inertia * (w_next * w_next - w * w) / dt;
        let mut t_ice = t_line;
        let eg_power = |t_ice: f64| {
            let p_mech = w * t_ice - p_acc;
            let w_eg = w * self.eg_ratio;
            if w_eg <= 0.0 {
                return 0.0;
            }
            let eta = self.eg_efficiency(w_eg, p_mech / w_eg);
            // Generating: P_el = η·P_mech (3.95); motoring (the shaft needs more than the
            // ICE gives while speeding up): P_el = P_mech / η.
            if p_mech >= 0.0 {
                p_mech * eta
            } else {
                p_mech / eta
            }
        };
        let mut p_eg = eg_power(t_ice);
        // Recuperation has priority: cut the generator back to the battery's charge limit.
        let p_bat = s.p_em + self.aux - p_eg;
        if p_bat < self.p_charge_max {
            let p_eg_max = s.p_em + self.aux - self.p_charge_max;
            // Generator power is monotone in the ICE torque.
            t_ice = largest_torque_below(t_ice, |t| eg_power(t) > p_eg_max);
            p_eg = eg_power(t_ice);
        }
        s.t_ice = t_ice;
        s.p_eg = p_eg;
        s.p_bat_on = s.p_em + self.aux - p_eg;
        s.fuel_on = self.engine.fuel_rate(w, t_ice) * dt;
    }

    /// The ICE-on fields of a parallel step: the ICE at the clutch speed with the eCVT line's
    /// torque at that speed, at most the wheel demand plus what the battery's charge limit
    /// takes (the HCU's rule, thesis §3.3.2); its torque replaces EM torque one for one at
    /// the EM shaft (ω_clutch·T_ICE = ω_EM·ΔT_EM), the EM covers the rest or generates the
    /// surplus; no generator power.
    fn ice_on_parallel(&self, s: &mut StepPoint, dt: f64) {
        let w = s.w_ice.max(1.0);
        let t_line = self.line.torque_at_speed(w).min(self.engine.full_load_torque(w)).max(0.0);
        let surplus = (self.aux - self.p_charge_max).max(0.0);
        let cap = ((s.t_em.max(0.0) * s.w_em).max(0.0) + surplus) / w;
        let p_bat = |t_ice: f64| {
            let t_em = s.t_em - t_ice * self.clutch_per_em;
            Self::em_electrical(&self.em, s.w_em, t_em) + self.aux
        };
        let mut t_ice = t_line.min(cap);
        if p_bat(t_ice) < self.p_charge_max {
            // Battery power falls monotonically with the ICE torque.
            t_ice = largest_torque_below(t_ice, |t| p_bat(t) < self.p_charge_max);
        }
        s.t_ice = t_ice;
        s.p_eg = 0.0;
        s.p_bat_on = p_bat(t_ice);
        s.fuel_on = self.engine.fuel_rate(w, t_ice) * dt;
    }

    fn eg_efficiency(&self, w_eg: f64, t_eg: f64) -> f64 {
        self.eg.efficiency.eval(w_eg.abs(), t_eg.abs()).max(1e-3)
    }

    /// One battery step at power `p_bat` [W] from `soc` with circuit (`u_oc`, `r_i`) over
    /// `dt`: current from (3.101), limits of Table 3.1, SOC update (3.102). With the ICE off
    /// (`ice_on` false) a SOC above SOC_max is held there (the braking strategy leaves the
    /// rest to the friction brakes); with the ICE on it is infeasible.
    #[inline]
    pub fn battery_step(&self, soc: f64, u_oc: f64, r_i: f64, p_bat: f64, dt: f64, ice_on: bool) -> BatteryStep {
        if p_bat > self.p_discharge_max {
            return BatteryStep::Infeasible("discharge power limit");
        }
        if p_bat < self.p_charge_max - 1e-6 {
            return BatteryStep::Infeasible("charge power limit");
        }
        let disc = u_oc * u_oc - 4.0 * r_i * p_bat;
        if disc < 0.0 {
            return BatteryStep::Infeasible("power beyond U_oc²/(4 R_i)");
        }
        // (3.101), written in the cancellation-free form 2P / (U + √(U² − 4 R P)).
        let current = 2.0 * p_bat / (u_oc + disc.sqrt());
        if current > self.i_discharge_max {
            return BatteryStep::Infeasible("discharge current limit");
        }
        if current < self.i_charge_max {
            return BatteryStep::Infeasible("charge current limit");
        }
        let mut next = soc - current * dt / self.capacity;
        if next < self.soc_min - 1e-12 {
            return BatteryStep::Infeasible("SOC below SOC_min");
        }
        if next > self.soc_max + 1e-12 {
            if ice_on {
                return BatteryStep::Infeasible("SOC above SOC_max");
            }
            next = self.soc_max;
        }
        BatteryStep::Ok { current, soc: next.max(self.soc_min) }
    }

    /// Forward pass over `profile` with the ICE schedule `schedule` from `soc_init` (the ICE
    /// off before the first step; a step in which it starts has the start transient),
    /// writing the SOC at each step start and at the end into `soc` (len = steps + 1). No
    /// allocation. Returns the fuel [kg].
    pub fn simulate_into(
        &self,
        profile: &CycleProfile,
        schedule: &[bool],
        soc_init: f64,
        soc: &mut [f64],
    ) -> Result<f64, PcsError> {
        let n = profile.len();
        if schedule.len() != n || soc.len() != n + 1 {
            return Err(PcsError::InvalidArgument(format!(
                "schedule has {} steps, SOC buffer {}, the profile {n} steps",
                schedule.len(),
                soc.len()
            )));
        }
        let mut x = soc_init;
        let mut fuel = 0.0;
        let mut was_on = false;
        for (k, (s, &on)) in profile.steps.iter().zip(schedule).enumerate() {
            soc[k] = x;
            let (u, r) = self.circuit(x);
            let (p, step_fuel) = s.with_ice(on, was_on);
            was_on = on;
            match self.battery_step(x, u, r, p, profile.dt, on) {
                BatteryStep::Ok { soc: next, .. } => x = next,
                BatteryStep::Infeasible(why) => {
                    return Err(PcsError::ScheduleInfeasible { step: k, t: s.t, reason: why.to_string() })
                }
            }
            fuel += step_fuel;
        }
        soc[n] = x;
        Ok(fuel)
    }

    /// Forward pass with a schedule, allocating the result.
    pub fn simulate(&self, profile: &CycleProfile, schedule: &[bool], soc_init: f64) -> Result<Trajectory, PcsError> {
        let mut soc = vec![0.0; profile.len() + 1];
        let fuel = self.simulate_into(profile, schedule, soc_init, &mut soc)?;
        let mut current = Vec::with_capacity(profile.len());
        let mut was_on = false;
        for (k, (s, &on)) in profile.steps.iter().zip(schedule).enumerate() {
            let (u, r) = self.circuit(soc[k]);
            let (p, _) = s.with_ice(on, was_on);
            was_on = on;
            if let BatteryStep::Ok { current: i, .. } = self.battery_step(soc[k], u, r, p, profile.dt, on) {
                current.push(i);
            }
        }
        let final_soc = soc[profile.len()];
        Ok(Trajectory { soc, current, fuel, final_soc })
    }
}
