//! The assembled plant (thesis §3.1, Fig. 3.1): components coupled into one set of equations
//! of motion and integrated with a fixed internal step.
//!
//! ## Degrees of freedom
//!
//! | state | inertia on it |
//! |---|---|
//! | ω_ICE: ICE shaft | Θ_ICE + Θ_EG·i_EG² + Θ_CL,in |
//! | ω_f: front (driven) wheels, with EM, summation gear and clutch output rigidly on them | 2Θ_T + i_FD²·((Θ_EM + Θ_in,1)·i₁² + Θ_in,2·i₂² + Θ_out) |
//! | ω_r: rear wheels | 2Θ_T |
//! | v: body | m |
//!
//! plus the lags of the actuators (EM, EG, ICE with dead time, clutch force, brake torque),
//! the battery (SOC, RC voltage, temperature), the hub-pitch chassis and the driver.
//!
//! ## Integration scheme
//!
//! Each internal step of length h (≤ `h_internal`, the communication step split into equal
//! parts):
//!
//! 1. the actuator lags advance exactly over h (first-order lags integrate in closed form);
//! 2. the battery current follows from the DC-link power of both machines (both machines'
//!    electrical powers summed, then `Battery::current_for_power`), and the battery advances
//!    exactly over h;
//! 3. the stiff wheel–body subsystem (ω_f, ω_r, v), in which the tyre slip couples wheel and
//!    body with time constants far below 1 ms near standstill, advances with one
//!    linearly-implicit (Rosenbrock–Euler) step, (I − h·J)·Δx = h·f(x), J the exact
//!    Jacobian of the tyre forces, rolling torques and drag. This is A-stable, so no slip
//!    regularisation has to be tuned to the step;
//! 4. friction brakes act as a Coulomb element in a separate fractional step: they remove up
//!    to h·T_B/Θ of wheel speed and hold a wheel at zero rather than reverse it; the chassis
//!    is given the torque they passed (all of T_B on a turning wheel, only the holding torque
//!    on a wheel held at rest);
//! 5. the ICE shaft advances with the clutch torque (slipping, explicit Euler; the ICE side is
//!    not stiff), or rigidly with the wheels (locked: the ICE inertia and torque are added to
//!    the front-wheel equation, reduced order (3.28)). Slip crossing zero with a locking
//!    torque within the static capacity locks the clutch, conserving angular momentum;
//! 6. the hub-pitch chassis advances with the new acceleration, tyre forces and wheel
//!    torques (drive through the one final drive, η_FD on the net torque of both paths,
//!    (3.24)) and gives the wheel loads of the next step.
//!
//! Every energy flow is booked per step in [`EnergyAudit`] with the torques actually used
//! and the mid-step speeds, so the audit closes to rounding if and only if no flow is
//! missing.

use serde::{Deserialize, Serialize};

use crate::components::axle_load::AxleLoad;
use crate::components::battery::{Battery, BatteryState};
use crate::components::chassis::{Chassis, ChassisInputs, ChassisState};
use crate::components::clutch::{self, Clutch, ClutchPair, ClutchState};
use crate::components::driver::{Driver, DriverState, PedalScale, Situation};
use crate::components::emg::{Emg, EmgState};
use crate::components::final_drive::FinalDrive;
use crate::components::ice::{EngineState, Ice};
use crate::components::road_load::RoadLoad;
use crate::components::summation_gear::SummationGear;
use crate::components::tyre::Tyre;
use hev_data::lag::Decay;
use hev_data::VehicleData;

/// What the plant is told each communication step (SPEC §3 inputs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInputs {
    pub v_cycle: f64,
    pub grade: f64,
    pub pedal_acc_in: f64,
    pub pedal_brake_in: f64,
    pub ice_on: bool,
    pub ice_pedal: f64,
    pub eg_torque_dem: f64,
    pub em_torque_dem: f64,
    pub clutch_cmd: f64,
    pub brake_torque_dem: f64,
}

/// How the pedals are produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriverMode {
    /// The built-in driver follows `v_cycle`.
    FollowCycle,
    /// Open loop: the pedals are `pedal_acc_in` / `pedal_brake_in`.
    OpenLoop,
}

/// Energy booked since the start [J]. Sources: fuel and battery chemistry. Sinks: every
/// loss, the aerodynamic work, the potential energy gained, and the kinetic energy stored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyAudit {
    /// ∫ṁ_f·H_u dt.
    pub fuel: f64,
    /// ∫U_oc·I dt (< 0 when the battery was charged on balance).
    pub battery_chemical: f64,
    /// Fuel energy not delivered as combustion work, and the ICE's friction.
    pub ice_loss: f64,
    pub em_loss: f64,
    pub eg_loss: f64,
    /// Battery heat and the energy stored in its RC capacitance.
    pub battery_loss: f64,
    pub gear_loss: f64,
    pub final_drive_loss: f64,
    pub clutch_loss: f64,
    pub brake_loss: f64,
    /// Longitudinal tyre slip F_x·(ω·r − v).
    pub tyre_slip_loss: f64,
    /// Rolling resistance.
    pub rolling_loss: f64,
    /// Aerodynamic drag work.
    pub aero_work: f64,
    /// m·g·Δh.
    pub potential: f64,
    /// Auxiliary electrical consumers.
    pub auxiliary: f64,
    /// Electrical energy the machines and auxiliaries drew beyond what the battery
    /// terminals delivered (the battery's current is set at the start of a step while its
    /// RC voltage moves within it; also any power beyond the battery's maximum).
    pub electrical_mismatch: f64,
}

impl EnergyAudit {
    /// Everything the sources delivered minus everything booked as going somewhere, given
    /// the kinetic energy stored now minus at the start [J]. Zero when the audit closes.
    pub fn residual(&self, kinetic_gain: f64) -> f64 {
        self.fuel + self.battery_chemical + self.electrical_mismatch
            - (self.ice_loss
                + self.em_loss
                + self.eg_loss
                + self.battery_loss
                + self.gear_loss
                + self.final_drive_loss
                + self.clutch_loss
                + self.brake_loss
                + self.tyre_slip_loss
                + self.rolling_loss
                + self.aero_work
                + self.potential
                + self.auxiliary
                + kinetic_gain)
    }

    /// The larger of the energy delivered by the sources and the energy booked in the
    /// sinks, as the scale of [`Self::residual`] [J].
    pub fn throughput(&self) -> f64 {
        self.fuel + self.battery_chemical.abs() + self.brake_loss + self.aero_work + self.rolling_loss
    }
}

/// The plant's complete dynamic state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    pub omega_ice: f64,
    pub omega_front: f64,
    pub omega_rear: f64,
    pub v: f64,
    pub distance: f64,
    pub em: EmgState,
    pub eg: EmgState,
    pub ice: EngineState,
    pub clutch: ClutchState,
    /// Friction brake torque at the wheels after its lag [N·m].
    pub brake_torque: f64,
    pub battery: BatteryState,
    pub chassis: ChassisState,
    pub driver: DriverState,
    pub fuel_mass: f64,
    pub audit: EnergyAudit,
    /// Kinetic energy of the body and all rotating parts at the start [J].
    pub kinetic_initial: f64,
    /// Values of the last step, reported as outputs.
    pub last: StepReport,
}

/// Quantities of the last internal step that are outputs but not states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    pub pedal_acc: f64,
    pub pedal_brake: f64,
    pub a_veh: f64,
    pub t_ice: f64,
    pub t_eg: f64,
    pub t_em: f64,
    pub u_bat: f64,
    pub i_bat: f64,
    pub p_bat: f64,
    pub fuel_rate: f64,
    pub a_seat_x: f64,
    pub a_seat_z: f64,
    pub slip_front: f64,
    pub slip_rear: f64,
    pub fz_front: f64,
    pub fz_rear: f64,
    /// The battery could not deliver the requested power in this step.
    pub battery_overloaded: bool,
}

/// The configured plant.
#[derive(Clone, Debug)]
pub struct Plant {
    pub road: RoadLoad,
    pub gear: SummationGear,
    pub final_drive: FinalDrive,
    pub clutch: Clutch,
    pub driver: Driver,
    pub battery: Battery,
    pub em: Emg,
    pub eg: Emg,
    pub ice: Ice,
    pub tyre: Tyre,
    pub axle: AxleLoad,
    pub chassis: Chassis,
    pub eg_ratio: f64,
    /// Wheel-side inertia on the front axle (see the module table) [kg·m²].
    pub inertia_front: f64,
    pub inertia_rear: f64,
    pub inertia_ice_shaft: f64,
    /// ω_EM / ω_f = i₁·i_FD.
    pub em_to_wheel: f64,
    /// ω_CL,out / ω_f = i₂·i_FD.
    pub clutch_to_wheel: f64,
    pub brake_front_share: f64,
    pub brake_time_constant: f64,
    /// e^(−h/τ) of the brake lag for the internal step.
    pub brake_decay: Decay,
    pub auxiliary_power: f64,
    pub pedal_scale: PedalScale,
    pub driver_mode: DriverMode,
    pub h_internal: f64,
    pub temp_ambient: f64,
}

/// Solves the 3×3 system a·x = b by Gaussian elimination with partial pivoting; a singular
/// matrix gives x = b (an explicit step), never NaN.
fn solve3(mut a: [[f64; 3]; 3], rhs: [f64; 3]) -> [f64; 3] {
    let mut b = rhs;
    for col in 0..3 {
        let pivot = (col..3).fold(col, |p, r| if a[r][col].abs() > a[p][col].abs() { r } else { p });
        if a[pivot][col].abs() < 1e-300 || !a[pivot][col].is_finite() {
            // The right-hand side as given: b is swapped and reduced by now.
            return rhs;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for r in col + 1..3 {
            let f = a[r][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[r].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let sum: f64 = (r + 1..3).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - sum) / a[r][r];
    }
    x
}

/// First-order lag integrated exactly over `h`, its decay e^(−h/τ) from `decay`.
fn lag(value: f64, target: f64, decay: &Decay, tau: f64, h: f64) -> f64 {
    target + (value - target) * decay.over(tau, h)
}

fn finite_or(x: f64, fallback: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        fallback
    }
}

impl Plant {
    /// Builds the plant from checked vehicle data.
    pub fn from_data(data: &VehicleData, driver_mode: DriverMode, h_internal: f64, temp_ambient: f64) -> Self {
        let d = &data.driveline;
        let gear = SummationGear::from_data(d);
        let final_drive = FinalDrive::from_data(d);
        // The actuator lags' decays precomputed for the fixed internal step.
        let em = Emg::from_data(&data.traction_machine).with_step(h_internal);
        let eg = Emg::from_data(&data.generator_machine).with_step(h_internal);
        let ice = Ice::from_data(&data.engine, &data.fuel, h_internal);
        let tyre = Tyre::from_data(&data.tyre, &data.vehicle);
        let eg_ratio = d.eg_ratio.value;
        let i_fd = final_drive.ratio;
        let gear_reflected = gear.reflected_inertia() + em.inertia() * gear.ratio_em.powi(2);
        let inertia_front = 2.0 * tyre.inertia + i_fd * i_fd * gear_reflected;
        let inertia_rear = 2.0 * tyre.inertia;
        let inertia_ice_shaft = ice.inertia() + eg.inertia() * eg_ratio * eg_ratio + d.inertia_clutch_input.value;
        let em_to_wheel = gear.ratio_em * i_fd;
        let clutch_to_wheel = gear.ratio_ice * i_fd;
        let road = RoadLoad::from_data(&data.vehicle);
        let r = tyre.radius;
        let mass_equivalent = road.mass + (inertia_front + inertia_rear) / (r * r);
        let pedal_scale = PedalScale {
            mass_equivalent,
            wheel_radius: r,
            em_to_wheel: em_to_wheel * gear.efficiency * final_drive.efficiency,
        };
        Plant {
            axle: AxleLoad::from_data(&data.chassis, &data.vehicle),
            chassis: Chassis::from_data(&data.chassis, &data.vehicle),
            clutch: Clutch::from_data(d).with_step(h_internal),
            // Its filter decay for a communication step equal to the internal step (the
            // default); any other communication step computes it afresh, to the same bits.
            driver: Driver::from_data(&data.driver).with_step(h_internal),
            battery: Battery::from_data(&data.battery).with_step(h_internal),
            road,
            gear,
            final_drive,
            em,
            eg,
            ice,
            tyre,
            eg_ratio,
            inertia_front,
            inertia_rear,
            inertia_ice_shaft,
            em_to_wheel,
            clutch_to_wheel,
            brake_front_share: d.brake_front_share.value,
            brake_time_constant: d.brake_time_constant.value,
            brake_decay: Decay::new(d.brake_time_constant.value, h_internal),
            auxiliary_power: data.vehicle.auxiliary_power.value,
            pedal_scale,
            driver_mode,
            h_internal,
            temp_ambient,
        }
    }

    /// Kinetic energy of the body and every rotating part [J].
    pub fn kinetic_energy(&self, s: &PlantState) -> f64 {
        0.5 * (self.road.mass * s.v * s.v
            + self.inertia_front * s.omega_front * s.omega_front
            + self.inertia_rear * s.omega_rear * s.omega_rear
            + self.inertia_ice_shaft * s.omega_ice * s.omega_ice)
    }

    /// The state at rest or rolling at `v_init` (wheels rolling without slip, ICE stopped,
    /// clutch open, chassis in static equilibrium), battery at `soc_init`.
    pub fn initial_state(&self, soc_init: f64, v_init: f64, v_cycle: f64) -> PlantState {
        let r = self.tyre.radius;
        let loads = self.axle.static_loads(0.0);
        let mut s = PlantState {
            omega_ice: 0.0,
            omega_front: v_init / r,
            omega_rear: v_init / r,
            v: v_init,
            distance: 0.0,
            em: self.em.initial_state(),
            eg: self.eg.initial_state(),
            ice: self.ice.initial_state(),
            clutch: ClutchState { force: 0.0, locked: false },
            brake_torque: 0.0,
            battery: self.battery.initial_state(soc_init, self.temp_ambient),
            chassis: ChassisState::at_rest(&self.chassis),
            driver: self.driver.initial_state(v_cycle),
            fuel_mass: 0.0,
            audit: EnergyAudit::default(),
            kinetic_initial: 0.0,
            last: StepReport { fz_front: loads.front, fz_rear: loads.rear, ..StepReport::default() },
        };
        s.last.u_bat = self.battery.terminal_voltage(&s.battery, 0.0);
        s.last.pedal_brake = s.driver.pedal_brake;
        s.kinetic_initial = self.kinetic_energy(&s);
        s
    }

    /// Advances the plant over one communication step of length `h` in equal internal steps
    /// of at most `h_internal`. The cycle speed is observed once per communication step.
    pub fn communication_step(&self, s: &mut PlantState, inputs: &PlantInputs, h: f64) {
        let n = (h / self.h_internal * (1.0 - 1e-12)).ceil().max(1.0);
        let dt = h / n;
        for _ in 0..n as u64 {
            self.step(s, inputs, dt);
        }
        self.driver.observe_cycle(&mut s.driver, inputs.v_cycle, h);
    }

    /// The pedals of this step: the driver's, or the open-loop inputs.
    fn pedals(&self, s: &mut PlantState, inputs: &PlantInputs, h: f64) -> (f64, f64) {
        match self.driver_mode {
            DriverMode::OpenLoop => (inputs.pedal_acc_in.clamp(0.0, 1.0), inputs.pedal_brake_in.clamp(0.0, 1.0)),
            DriverMode::FollowCycle => {
                let omega_em = self.em_to_wheel * s.omega_front;
                let now = Situation {
                    v_cycle: inputs.v_cycle,
                    v: s.v,
                    grade: inputs.grade,
                    em_torque_max: self.em.torque_limits(omega_em).1,
                };
                let force = self.driver.wheel_force(&mut s.driver, &self.road, &self.pedal_scale, &now, h);
                let p = self.driver.pedals(&mut s.driver, &self.pedal_scale, force, &now, h);
                (p.accelerator, p.brake)
            }
        }
    }

    /// One internal step of length `h`.
    pub fn step(&self, s: &mut PlantState, inputs: &PlantInputs, h: f64) {
        let (pedal_acc, pedal_brake) = self.pedals(s, inputs, h);
        let r = self.tyre.radius;
        let grade = finite_or(inputs.grade, 0.0);
        let i_fd = self.final_drive.ratio;

        // 1. Actuators.
        let omega_em = self.em_to_wheel * s.omega_front;
        let omega_eg = self.eg_ratio * s.omega_ice;
        let t_em = self.em.step_torque(&mut s.em, inputs.em_torque_dem, omega_em, h);
        let t_eg = self.eg.step_torque(&mut s.eg, inputs.eg_torque_dem, omega_eg, h);
        let ice = self.ice.step(&mut s.ice, inputs.ice_on, inputs.ice_pedal, s.omega_ice, h);
        self.clutch.step_actuator(&mut s.clutch, inputs.clutch_cmd, h);
        let brake_target = finite_or(inputs.brake_torque_dem, 0.0).max(0.0);
        s.brake_torque = lag(s.brake_torque, brake_target, &self.brake_decay, self.brake_time_constant, h);

        // 2. DC link and battery.
        let p_em = self.em.electrical_power(omega_em, t_em);
        let p_eg = self.eg.electrical_power(omega_eg, t_eg);
        let p_link = p_em + p_eg + self.auxiliary_power;
        let (demand, u_bat, energy) = self.battery.step_at_power(&mut s.battery, p_link, self.temp_ambient, h);
        let i_bat = demand.current;

        // 3. Wheel–body subsystem, linearly implicit.
        let (fz_f, fz_r) = (0.5 * s.last.fz_front, 0.5 * s.last.fz_rear);
        // Tyre forces linearised for the implicit step (the falling branch beyond the force
        // peak explicitly, `Tyre::force_linearised`) and the rolling resistance, per wheel.
        let tyre_f = self.tyre.force_linearised(s.omega_front, s.v, fz_f);
        let tyre_r = self.tyre.force_linearised(s.omega_rear, s.v, fz_r);
        let (roll_f, droll_f) = self.tyre.rolling_torque(s.omega_front, fz_f);
        let (roll_r, droll_r) = self.tyre.rolling_torque(s.omega_rear, fz_r);
        // Axle values (two wheels each) and their partials.
        let (f_f, f_f_w, f_f_v) = (2.0 * tyre_f.fx, 2.0 * tyre_f.fx_d_omega, 2.0 * tyre_f.fx_d_v);
        let (f_r, f_r_w, f_r_v) = (2.0 * tyre_r.fx, 2.0 * tyre_r.fx_d_omega, 2.0 * tyre_r.fx_d_v);
        let (roll_f, droll_f, roll_r, droll_r) = (2.0 * roll_f, 2.0 * droll_f, 2.0 * roll_r, 2.0 * droll_r);
        let drag = self.road.drag(s.v);
        let drag_v = self.road.drag_area * self.road.air_density * s.v.abs();
        let climbing = self.road.climbing(grade);

        // EM torque at the final drive's input, through its gear mesh with its efficiency.
        let omega_out = i_fd * s.omega_front;
        let em_out = self.gear.transmitted(t_em, self.gear.ratio_em, omega_em);
        // The EM's own share at the wheels, for the torque that keeps the clutch locked (an
        // estimate; the wheel torque itself is below, from both paths).
        let em_wheels_alone = em_out * i_fd * self.final_drive.efficiency_factor(em_out, omega_out);
        // The ICE shaft's own torque: combustion + drag + EG.
        let t_ice_shaft = ice.torque + self.eg_ratio * t_eg;
        // Clutch: torque that keeps it locked, from the two sides' inertias and loads.
        let c = self.clutch_to_wheel;
        let pair = ClutchPair { theta_in: self.inertia_ice_shaft, theta_out: self.inertia_front / (c * c) };
        let wheel_load_on_clutch = -(em_wheels_alone - r * f_f - roll_f) / c;
        let slip_cl = s.omega_ice - c * s.omega_front;
        let transmitted =
            clutch::transmitted_torque(&self.clutch, &mut s.clutch, &pair, t_ice_shaft, wheel_load_on_clutch, slip_cl);
        let locked = s.clutch.locked;
        // Locked, the ICE joins the front-wheel equation below.
        let t_clutch = if locked { 0.0 } else { transmitted };
        // Clutch (or, locked, the whole ICE shaft) torque at the wheels.
        let ice_path_in = if locked { t_ice_shaft } else { t_clutch };
        let omega_ice_path = c * s.omega_front;
        let ice_path_out = self.gear.transmitted(ice_path_in, self.gear.ratio_ice, omega_ice_path);
        // One final drive carries both paths: η_FD of (3.24)/(3.26) applies to the net input
        // torque, so that an EM charging from a locked ICE loses η_FD only on the power that
        // reaches the wheels, not on both gross flows. (Each path with its own sign is the
        // same bits whenever the two paths agree in sign or one of them is zero.)
        let fd_factor = self.final_drive.efficiency_factor(em_out + ice_path_out, omega_out);
        let em_wheels = em_out * i_fd * fd_factor;
        let ice_path_wheels = ice_path_out * i_fd * fd_factor;
        let j_f = if locked { self.inertia_front + self.inertia_ice_shaft * c * c } else { self.inertia_front };
        let j_r = self.inertia_rear;
        let m = self.road.mass;
        let rhs = [
            (em_wheels + ice_path_wheels - r * f_f - roll_f) / j_f,
            (-r * f_r - roll_r) / j_r,
            (f_f + f_r - drag - climbing) / m,
        ];
        let jac = [
            [-(r * f_f_w + droll_f) / j_f, 0.0, -r * f_f_v / j_f],
            [0.0, -(r * f_r_w + droll_r) / j_r, -r * f_r_v / j_r],
            [f_f_w / m, f_r_w / m, (f_f_v + f_r_v - drag_v) / m],
        ];
        let mut a = [[0.0; 3]; 3];
        for (i, row) in a.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                *x = f64::from(u8::from(i == k)) - h * jac[i][k];
            }
        }
        let delta = solve3(a, [h * rhs[0], h * rhs[1], h * rhs[2]]);
        let (w_f0, w_r0, v0, w_ice0) = (s.omega_front, s.omega_rear, s.v, s.omega_ice);
        // The forces as the implicit step used them (linearised at the start of the step).
        let f_f_eff = f_f + f_f_w * delta[0] + f_f_v * delta[2];
        let f_r_eff = f_r + f_r_w * delta[1] + f_r_v * delta[2];
        let roll_f_eff = roll_f + droll_f * delta[0];
        let roll_r_eff = roll_r + droll_r * delta[1];
        let drag_eff = drag + drag_v * delta[2];
        s.omega_front += delta[0];
        s.omega_rear += delta[1];
        s.v += delta[2];
        // Mid-step speeds of the implicit part (the brakes act after it).
        let (w_f_mid, w_r_mid, v_mid) = (0.5 * (w_f0 + s.omega_front), 0.5 * (w_r0 + s.omega_rear), 0.5 * (v0 + s.v));

        // 4. Friction brakes: Coulomb, never reversing a wheel.
        let brake_f = self.brake_front_share * s.brake_torque;
        let brake_r = s.brake_torque - brake_f;
        let ke_before = 0.5 * (j_f * s.omega_front * s.omega_front + j_r * s.omega_rear * s.omega_rear);
        let coulomb = |omega: f64, torque: f64, inertia: f64| {
            let dw = h * torque / inertia;
            if omega.abs() <= dw {
                0.0
            } else {
                omega - dw * omega.signum()
            }
        };
        let (w_f_unbraked, w_r_unbraked) = (s.omega_front, s.omega_rear);
        s.omega_front = coulomb(s.omega_front, brake_f, j_f);
        s.omega_rear = coulomb(s.omega_rear, brake_r, j_r);
        // The torque each brake passed to its wheel (and reacted on the body, (3.54)): its
        // whole torque against the turning wheel, or, where it held the wheel at rest, only
        // the torque that held it (a car held at a standstill on the level is not pitched
        // by its brake torque).
        // (Against the speed the brake acted on, the one after the implicit step, as
        // `coulomb` does: a wheel at exactly 0 that rolls back under a weak brake gets +T_B.)
        let applied = |torque: f64, unbraked: f64, braked: f64, inertia: f64| {
            if braked == 0.0 {
                -inertia * unbraked / h
            } else {
                -torque * unbraked.signum()
            }
        };
        let brake_torque_front = applied(brake_f, w_f_unbraked, s.omega_front, j_f);
        let brake_torque_rear = applied(brake_r, w_r_unbraked, s.omega_rear, j_r);
        let ke_after = 0.5 * (j_f * s.omega_front * s.omega_front + j_r * s.omega_rear * s.omega_rear);

        // 5. ICE shaft and clutch.
        let mut clutch_loss = 0.0;
        let mut w_ice_mid = c * w_f_mid;
        if locked {
            s.omega_ice = c * s.omega_front;
        } else {
            s.omega_ice += h * (t_ice_shaft - t_clutch) / self.inertia_ice_shaft;
            w_ice_mid = 0.5 * (w_ice0 + s.omega_ice);
            clutch_loss = t_clutch * (w_ice_mid - c * w_f_mid) * h;
            let slip_new = s.omega_ice - c * s.omega_front;
            if clutch::sticks(&self.clutch, &s.clutch, &pair, t_ice_shaft, wheel_load_on_clutch, slip_cl, slip_new) {
                // Lock: both sides to the momentum-weighted mean speed (z₁ of (3.30)–(3.31)).
                let ke_split =
                    0.5 * (self.inertia_ice_shaft * s.omega_ice * s.omega_ice + j_f * s.omega_front * s.omega_front);
                let (z1, _) = pair.to_generalised(s.omega_ice, c * s.omega_front);
                s.omega_ice = z1;
                s.omega_front = z1 / c;
                s.clutch.locked = true;
                let ke_joint =
                    0.5 * (self.inertia_ice_shaft * s.omega_ice * s.omega_ice + j_f * s.omega_front * s.omega_front);
                clutch_loss += ke_split - ke_joint;
            }
        }

        // 6. Chassis and the loads of the next step.
        let a_veh = delta[2] / h;
        let chassis = self.chassis.step(
            &mut s.chassis,
            &ChassisInputs {
                accel: a_veh,
                grade,
                force_front: f_f_eff,
                force_rear: f_r_eff,
                torque_front: em_wheels + ice_path_wheels + brake_torque_front,
                torque_rear: brake_torque_rear,
            },
            h,
        );

        // Energy audit: mid-step speeds and the torques the step used.
        let a = &mut s.audit;
        a.fuel += ice.fuel_power * h;
        a.battery_chemical += energy.chemical;
        a.battery_loss += energy.chemical - energy.terminal;
        a.auxiliary += self.auxiliary_power * h;
        a.electrical_mismatch += p_link * h - energy.terminal;
        // ICE: fuel power minus the brake work of its torque on the shaft.
        a.ice_loss += ice.fuel_power * h - ice.torque * w_ice_mid * h;
        let omega_em_mid = self.em_to_wheel * w_f_mid;
        a.em_loss += (p_em - t_em * omega_em_mid) * h;
        a.eg_loss += (p_eg - t_eg * self.eg_ratio * w_ice_mid) * h;
        a.gear_loss += (t_em * omega_em_mid - em_out * i_fd * w_f_mid) * h
            + (ice_path_in * c * w_f_mid - ice_path_out * i_fd * w_f_mid) * h;
        a.final_drive_loss += ((em_out + ice_path_out) * i_fd * w_f_mid - (em_wheels + ice_path_wheels) * w_f_mid) * h;
        a.clutch_loss += clutch_loss;
        a.brake_loss += ke_before - ke_after;
        a.tyre_slip_loss += (f_f_eff * (r * w_f_mid - v_mid) + f_r_eff * (r * w_r_mid - v_mid)) * h;
        a.rolling_loss += (roll_f_eff * w_f_mid + roll_r_eff * w_r_mid) * h;
        a.aero_work += drag_eff * v_mid * h;
        a.potential += climbing * v_mid * h;

        s.distance += v_mid * h;
        s.fuel_mass += ice.fuel_rate * h;
        s.last = StepReport {
            pedal_acc,
            pedal_brake,
            a_veh,
            t_ice: ice.torque,
            t_eg,
            t_em,
            u_bat,
            i_bat,
            p_bat: u_bat * i_bat,
            fuel_rate: ice.fuel_rate,
            a_seat_x: chassis.a_seat_x,
            a_seat_z: chassis.a_seat_z,
            slip_front: tyre_f.slip,
            slip_rear: tyre_r.slip,
            fz_front: chassis.fz_front,
            fz_rear: chassis.fz_rear,
            battery_overloaded: !matches!(demand.status, crate::components::battery::PowerStatus::Exact),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::solve3;
    use nalgebra::{Matrix3, Vector3};

    /// SplitMix64 (Steele, Lea and Flood 2014): a seeded, deterministic stream of numbers
    /// uniform in [−1, 1).
    struct Stream(u64);

    impl Stream {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }

        /// ± 10^e with e uniform in [lo, hi].
        fn magnitude(&mut self, lo: f64, hi: f64) -> f64 {
            let e = lo + (hi - lo) * 0.5 * (self.uniform() + 1.0);
            10f64.powf(e) * self.uniform().signum()
        }
    }

    fn matrix(a: &[[f64; 3]; 3]) -> Matrix3<f64> {
        Matrix3::from_fn(|i, k| a[i][k])
    }

    /// The 2-norm condition number σ_max/σ_min (infinite for a singular matrix).
    fn condition(a: &[[f64; 3]; 3]) -> f64 {
        let s = matrix(a).singular_values();
        s.max() / s.min()
    }

    /// ‖x − y‖∞ / ‖y‖∞.
    fn relative_difference(x: [f64; 3], y: &Vector3<f64>) -> f64 {
        let scale = y.amax();
        (0..3).map(|i| (x[i] - y[i]).abs()).fold(0.0, f64::max) / scale
    }

    /// The plant's matrix I − h·J with h = 1 ms and J in the pattern of the wheel–body
    /// Jacobian (ω_f, ω_r, v; no coupling of the two wheels), entries of random sign and size
    /// 10⁻³ … 10⁶ (a tyre's slope over a wheel inertia at low speed reaches the upper end).
    fn plant_like(rng: &mut Stream) -> [[f64; 3]; 3] {
        let h = 1e-3;
        let mut jac = [[0.0; 3]; 3];
        for (i, k) in [(0, 0), (0, 2), (1, 1), (1, 2), (2, 0), (2, 1), (2, 2)] {
            jac[i][k] = rng.magnitude(-3.0, 6.0);
        }
        let mut a = [[0.0; 3]; 3];
        for (i, row) in a.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                *x = f64::from(u8::from(i == k)) - h * jac[i][k];
            }
        }
        a
    }

    /// A dense matrix with entries uniform in [−1, 1): pivoting matters here.
    fn dense(rng: &mut Stream) -> [[f64; 3]; 3] {
        let mut a = [[0.0; 3]; 3];
        for x in a.iter_mut().flatten() {
            *x = rng.uniform();
        }
        a
    }

    /// A strongly diagonal matrix (off-diagonal entries 10⁻⁸ … 10⁻¹) with its rows rotated
    /// by one or two: well-conditioned, but elimination without row exchanges would pivot on
    /// a tiny entry.
    fn rotated(rng: &mut Stream) -> [[f64; 3]; 3] {
        let mut d = [[0.0; 3]; 3];
        for (i, row) in d.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                *x = if i == k {
                    (1.5 + 0.5 * rng.uniform()) * rng.uniform().signum()
                } else {
                    rng.magnitude(-8.0, -1.0)
                };
            }
        }
        let shift = if rng.uniform() < 0.0 { 1 } else { 2 };
        [d[shift % 3], d[(shift + 1) % 3], d[(shift + 2) % 3]]
    }

    /// solve3 against nalgebra's LU (partial pivoting) on 4000 seeded random systems (the
    /// plant's pattern, dense, rotated rows) with a condition number ≤ 10³: the two agree to
    /// 1e-12 relative (‖·‖∞). Without its row exchanges solve3 fails this on the rotated
    /// rows. (The plant keeps its own solve3: nalgebra's gives other bits and more
    /// instructions, docs/plant.md.)
    #[test]
    fn solve3_agrees_with_nalgebras_lu_on_well_conditioned_systems() {
        let mut rng = Stream(20_241_222);
        let (mut tested, mut worst) = (0, 0.0f64);
        while tested < 4000 {
            let a = match tested % 3 {
                0 => plant_like(&mut rng),
                1 => dense(&mut rng),
                _ => rotated(&mut rng),
            };
            if condition(&a) > 1e3 {
                continue;
            }
            let b = [rng.magnitude(-3.0, 3.0), rng.magnitude(-3.0, 3.0), rng.magnitude(-3.0, 3.0)];
            let x = solve3(a, b);
            let reference = matrix(&a).lu().solve(&Vector3::from(b));
            let Some(reference) = reference else {
                panic!("nalgebra finds {a:?} singular, condition {}", condition(&a));
            };
            let d = relative_difference(x, &reference);
            assert!(d <= 1e-12, "{a:?} x = {b:?}: solve3 {x:?}, nalgebra {reference:?} ({d:e})");
            worst = worst.max(d);
            tested += 1;
        }
        println!("solve3 against nalgebra's LU: worst relative difference {worst:e}");
        // Not vacuous: the two eliminations round differently (and solve3 is not nalgebra).
        assert!(worst > 0.0, "solve3 matched nalgebra bit for bit on every system");
    }

    /// A singular matrix (an exactly zero pivot; also NaN and a zero matrix) gives x = b, the
    /// explicit step; nalgebra's LU finds the same matrices singular.
    #[test]
    fn solve3_of_a_singular_matrix_is_the_right_hand_side() {
        let b = [0.25, -3.0, 7.5];
        let singular = [
            [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]],
            [[1.0, 0.0, 2.0], [3.0, 0.0, 4.0], [5.0, 0.0, 6.0]],
            [[0.0; 3]; 3],
        ];
        for a in singular {
            assert_eq!(solve3(a, b), b, "{a:?}");
            assert!(matrix(&a).lu().solve(&Vector3::from(b)).is_none(), "nalgebra solved {a:?}");
        }
        let mut with_nan = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        with_nan[1][1] = f64::NAN;
        assert_eq!(solve3(with_nan, b), b);
        // Regular but close: solved, not replaced by b.
        let near = [[1.0, 2.0, 3.0], [2.0, 4.0 + 1e-9, 6.0], [0.0, 1.0, 1.0]];
        let x = solve3(near, b);
        assert_ne!(x, b);
        let reference = matrix(&near).lu().solve(&Vector3::from(b));
        assert!(reference.is_some_and(|r| relative_difference(x, &r) < 1e-6), "{x:?} {reference:?}");
    }
}
