//! The driver (thesis §3.1.10): a PI controller on the speed error with separate gains for
//! v < v_cycle and v ≥ v_cycle, plus an inverse feed-forward of the wheel force the cycle
//! demands (resistances, translational and rotational inertia), split into accelerator and
//! brake pedal through the same pedal scaling the controller interprets, and a pedal rate
//! limiter for the finite speed of a human foot.
//!
//! The PI acts in force units (N per m/s, N per m), so its gains have a physical meaning
//! independent of the pedal scaling.

use hev_data::Driver as DriverData;
use serde::{Deserialize, Serialize};

use super::road_load::RoadLoad;
use hev_data::lag::Decay;

/// Driver parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Driver {
    pub kp_accelerate: f64,
    pub ki_accelerate: f64,
    pub kp_decelerate: f64,
    pub ki_decelerate: f64,
    pub pedal_rate_max: f64,
    pub brake_torque_at_full_pedal: f64,
    pub standstill_brake_pedal: f64,
    pub preview_time_constant: f64,
    /// e^(−h/τ) of the cycle-acceleration filter for the communication step it was
    /// prepared for ([`Driver::with_step`]).
    pub preview_decay: Decay,
}

/// What the driver remembers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriverState {
    /// ∫(v_cycle − v) dt [m].
    pub error_integral: f64,
    pub pedal_acc: f64,
    pub pedal_brake: f64,
    /// Cycle speed at the previous update [m/s].
    pub v_cycle_previous: f64,
    /// Filtered estimate of dv_cycle/dt [m/s²].
    pub a_cycle: f64,
}

/// The vehicle knowledge of the feed-forward: how a wheel force turns into pedals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PedalScale {
    /// Equivalent mass m + ΣΘ/r² of the vehicle with its rotating parts [kg].
    pub mass_equivalent: f64,
    pub wheel_radius: f64,
    /// Traction machine : wheel ratio times the drivetrain efficiency.
    pub em_to_wheel: f64,
}

/// What the driver sees now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Situation {
    /// Cycle speed [m/s].
    pub v_cycle: f64,
    /// Vehicle speed [m/s].
    pub v: f64,
    /// Road grade [rad].
    pub grade: f64,
    /// Full-load torque of the traction machine at its present speed [N·m].
    pub em_torque_max: f64,
}

/// The pedals the driver applies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pedals {
    pub accelerator: f64,
    pub brake: f64,
}

impl Driver {
    pub fn from_data(d: &DriverData) -> Self {
        Driver {
            kp_accelerate: d.kp_accelerate.value,
            ki_accelerate: d.ki_accelerate.value,
            kp_decelerate: d.kp_decelerate.value,
            ki_decelerate: d.ki_decelerate.value,
            pedal_rate_max: d.pedal_rate_max.value,
            brake_torque_at_full_pedal: d.brake_torque_at_full_pedal.value,
            standstill_brake_pedal: d.standstill_brake_pedal.value,
            preview_time_constant: d.preview_time_constant.value,
            preview_decay: Decay::new(d.preview_time_constant.value, f64::NAN),
        }
    }

    /// The same driver with the filter decay of [`Self::observe_cycle`] precomputed for the
    /// communication step `h`.
    pub fn with_step(mut self, h: f64) -> Self {
        self.preview_decay = Decay::new(self.preview_time_constant, h);
        self
    }

    /// The state at the start: at rest on the brake, or cruising at `v`.
    pub fn initial_state(&self, v_cycle: f64) -> DriverState {
        DriverState {
            error_integral: 0.0,
            pedal_acc: 0.0,
            pedal_brake: if v_cycle <= 0.0 { self.standstill_brake_pedal } else { 0.0 },
            v_cycle_previous: v_cycle,
            a_cycle: 0.0,
        }
    }

    /// Updates the estimate of the cycle acceleration from the cycle speed at the end of a
    /// communication step of length `h` (first-order filter, exact over `h`).
    pub fn observe_cycle(&self, state: &mut DriverState, v_cycle: f64, h: f64) {
        if h > 0.0 {
            let raw = (v_cycle - state.v_cycle_previous) / h;
            let k = if self.preview_time_constant > 0.0 {
                1.0 - self.preview_decay.over(self.preview_time_constant, h)
            } else {
                1.0
            };
            state.a_cycle += k * (raw - state.a_cycle);
        }
        state.v_cycle_previous = v_cycle;
    }

    /// The wheel force the driver asks for: inverse feed-forward of the cycle plus the PI
    /// correction (two gain branches), with the integrator frozen while the pedals saturate.
    pub fn wheel_force(
        &self,
        state: &mut DriverState,
        road: &RoadLoad,
        scale: &PedalScale,
        now: &Situation,
        h: f64,
    ) -> f64 {
        let Situation { v_cycle, v, grade, .. } = *now;
        let error = v_cycle - v;
        let (kp, ki) = if error > 0.0 {
            (self.kp_accelerate, self.ki_accelerate)
        } else {
            (self.kp_decelerate, self.ki_decelerate)
        };
        let resistance = road.rolling(grade) * v_cycle.min(v.max(0.0)).signum() + road.drag(v) + road.climbing(grade);
        let feed_forward = scale.mass_equivalent * state.a_cycle + resistance;
        let saturated = (state.pedal_acc >= 1.0 && error > 0.0) || (state.pedal_brake >= 1.0 && error < 0.0);
        if !saturated {
            state.error_integral += error * h;
        }
        feed_forward + kp * error + ki * state.error_integral
    }

    /// The pedals for a wheel force `force` and the traction machine's full-load torque now,
    /// rate limited from the previous pedals over `h`.
    pub fn pedals(&self, state: &mut DriverState, scale: &PedalScale, force: f64, now: &Situation, h: f64) -> Pedals {
        let Situation { v_cycle, v, em_torque_max, .. } = *now;
        let wheel_torque = force * scale.wheel_radius;
        let (mut acc, mut brake) = if wheel_torque >= 0.0 {
            let full = em_torque_max * scale.em_to_wheel;
            ((if full > 0.0 { wheel_torque / full } else { 1.0 }), 0.0)
        } else {
            (0.0, -wheel_torque / self.brake_torque_at_full_pedal)
        };
        if v_cycle <= 0.0 && v < 0.5 {
            // Standing or coming to rest at a stop: hold the car on the brake.
            acc = 0.0;
            brake = brake.max(self.standstill_brake_pedal);
            state.error_integral = 0.0;
        }
        let step = self.pedal_rate_max * h;
        let limit = |previous: f64, wanted: f64| {
            let wanted = if wanted.is_finite() { wanted.clamp(0.0, 1.0) } else { previous };
            previous + (wanted - previous).clamp(-step, step)
        };
        state.pedal_acc = limit(state.pedal_acc, acc);
        state.pedal_brake = limit(state.pedal_brake, brake);
        Pedals { accelerator: state.pedal_acc, brake: state.pedal_brake }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Driver, RoadLoad, PedalScale) {
        let data = hev_data::VehicleData::default_data().unwrap();
        let scale = PedalScale { mass_equivalent: 1850.0, wheel_radius: 0.317, em_to_wheel: 8.0 };
        (Driver::from_data(&data.driver), RoadLoad::from_data(&data.vehicle), scale)
    }

    #[test]
    fn feed_forward_alone_holds_a_steady_speed() {
        let (d, road, scale) = setup();
        let mut s = d.initial_state(20.0);
        // On the cycle speed with zero cycle acceleration, the demand is the road load.
        let f = d.wheel_force(
            &mut s,
            &road,
            &scale,
            &Situation { v_cycle: 20.0, v: 20.0, grade: 0.0, em_torque_max: 307.0 },
            1e-3,
        );
        assert!((f - road.steady_force(20.0, 0.0)).abs() < 1e-9);
        // That force becomes accelerator pedal = F·r / (T_max·i).
        let mut p = Pedals { accelerator: 0.0, brake: 0.0 };
        for _ in 0..1000 {
            p = d.pedals(
                &mut s,
                &scale,
                f,
                &Situation { v_cycle: 20.0, v: 20.0, grade: 0.0, em_torque_max: 307.0 },
                1e-3,
            );
        }
        assert!((p.accelerator - f * 0.317 / (307.0 * 8.0)).abs() < 1e-12);
        assert_eq!(p.brake, 0.0);
    }

    #[test]
    fn two_gain_branches_and_brake_side() {
        let (d, road, scale) = setup();
        let mut s = d.initial_state(20.0);
        // h = 0: no integral action, so F − feed-forward is the proportional term alone.
        let slow = d.wheel_force(
            &mut s,
            &road,
            &scale,
            &Situation { v_cycle: 20.0, v: 19.0, grade: 0.0, em_torque_max: 307.0 },
            0.0,
        ) - road.steady_force(19.0, 0.0);
        let fast = d.wheel_force(
            &mut s,
            &road,
            &scale,
            &Situation { v_cycle: 20.0, v: 21.0, grade: 0.0, em_torque_max: 307.0 },
            0.0,
        ) - road.steady_force(21.0, 0.0);
        assert!((slow - d.kp_accelerate).abs() < 1e-9, "{slow}");
        assert!((fast + d.kp_decelerate).abs() < 1e-9, "{fast}");
        // A braking force maps to the brake pedal on its own scale.
        let p = (0..1000).fold(Pedals { accelerator: 0.0, brake: 0.0 }, |_, _| {
            d.pedals(
                &mut s,
                &scale,
                -3000.0 / 0.317,
                &Situation { v_cycle: 20.0, v: 20.0, grade: 0.0, em_torque_max: 307.0 },
                1e-3,
            )
        });
        assert!((p.brake - 3000.0 / d.brake_torque_at_full_pedal).abs() < 1e-9);
        assert_eq!(p.accelerator, 0.0);
    }

    #[test]
    fn pedal_rate_is_limited() {
        let (d, _, scale) = setup();
        let mut s = d.initial_state(10.0);
        let p =
            d.pedals(&mut s, &scale, 1e6, &Situation { v_cycle: 10.0, v: 0.0, grade: 0.0, em_torque_max: 307.0 }, 0.01);
        assert!((p.accelerator - d.pedal_rate_max * 0.01).abs() < 1e-12);
        let p = d.pedals(
            &mut s,
            &scale,
            f64::NAN,
            &Situation { v_cycle: 10.0, v: 0.0, grade: 0.0, em_torque_max: 307.0 },
            0.01,
        );
        assert!(p.accelerator.is_finite());
    }

    #[test]
    fn standstill_holds_the_brake_and_cycle_acceleration_is_estimated() {
        let (d, road, scale) = setup();
        let mut s = d.initial_state(0.0);
        assert_eq!(s.pedal_brake, d.standstill_brake_pedal);
        let f = d.wheel_force(
            &mut s,
            &road,
            &scale,
            &Situation { v_cycle: 0.0, v: 0.0, grade: 0.0, em_torque_max: 307.0 },
            1e-3,
        );
        let p =
            d.pedals(&mut s, &scale, f, &Situation { v_cycle: 0.0, v: 0.0, grade: 0.0, em_torque_max: 307.0 }, 1e-3);
        assert_eq!(p.accelerator, 0.0);
        assert!(p.brake >= d.standstill_brake_pedal);
        // A ramp of 1 m/s² seen at 1 ms steps: the filtered estimate reaches 1 − e^(−t/τ).
        let mut v = 0.0;
        for _ in 0..100 {
            v += 1e-3;
            d.observe_cycle(&mut s, v, 1e-3);
        }
        assert!((s.a_cycle - (1.0 - (-0.1f64 / d.preview_time_constant).exp())).abs() < 1e-6, "{}", s.a_cycle);
    }
}
