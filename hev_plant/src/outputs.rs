//! The plant's outputs (SPEC §3, plant FMU) from its state: what the FMU reports and what a
//! controller test bench reads, derived once here.

use crate::components::ice::DRAG_SPEED_REGULARISATION;
use crate::plant::{Plant, PlantState};

/// The state of the ICE as the plant reports it (`ice_phase`; named apart from the HCU's
/// `ice_state`, its start/stop state machine, so that results.csv has one column per name).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IcePhase {
    Off = 0,
    Starting = 1,
    Running = 2,
    Stopping = 3,
}

impl IcePhase {
    /// The ICE's phase from the ignition command, the engine's `running` flag (ignition on
    /// and ω ≥ ω_tow at the last step) and the crankshaft speed: at rest means below the
    /// speed under which the drag is regularised to zero ([`DRAG_SPEED_REGULARISATION`]).
    pub fn of(ignition: bool, running: bool, omega_ice: f64) -> Self {
        let turning = omega_ice.abs() >= DRAG_SPEED_REGULARISATION;
        match (ignition, running, turning) {
            (true, true, _) => IcePhase::Running,
            (true, false, _) => IcePhase::Starting,
            (false, _, true) => IcePhase::Stopping,
            (false, _, false) => IcePhase::Off,
        }
    }
}

/// Every output of the plant after a step, in SI units (the FMU's variables of the same names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantOutputs {
    /// Accelerator and brake pedal (the driver model's, or the open-loop inputs) [1].
    pub pedal_acc: f64,
    pub pedal_brake: f64,
    /// Vehicle speed [m/s], acceleration [m/s²], distance [m].
    pub v_veh: f64,
    pub a_veh: f64,
    pub distance: f64,
    /// ICE, generator EG and traction machine EM speeds [rad/s]: the EG on the ICE shaft
    /// through its gear ratio, the EM through its ratio to the front wheels.
    pub w_ice: f64,
    pub w_eg: f64,
    pub w_em: f64,
    /// Torques of the last step [N·m].
    pub t_ice: f64,
    pub t_eg: f64,
    pub t_em: f64,
    /// Battery: SOC [1], terminal voltage [V], current [A], terminal power [W], temperature [K].
    pub soc: f64,
    pub u_bat: f64,
    pub i_bat: f64,
    pub p_bat: f64,
    pub temp_bat: f64,
    /// Fuel mass flow [kg/s] and consumed fuel mass [kg].
    pub fuel_rate: f64,
    pub fuel_mass: f64,
    pub clutch_locked: bool,
    /// Seat accelerations [m/s²], body pitch [rad], tyre slips [1].
    pub a_seat_x: f64,
    pub a_seat_z: f64,
    pub pitch: f64,
    pub slip_front: f64,
    pub slip_rear: f64,
    pub ice_phase: IcePhase,
}

impl Plant {
    /// The outputs after a step from state `s`, the ignition command of that step being
    /// `ignition` (the `ice_on` input).
    pub fn outputs(&self, s: &PlantState, ignition: bool) -> PlantOutputs {
        let last = &s.last;
        PlantOutputs {
            pedal_acc: last.pedal_acc,
            pedal_brake: last.pedal_brake,
            v_veh: s.v,
            a_veh: last.a_veh,
            distance: s.distance,
            w_ice: s.omega_ice,
            w_eg: self.eg_ratio * s.omega_ice,
            w_em: self.em_to_wheel * s.omega_front,
            t_ice: last.t_ice,
            t_eg: last.t_eg,
            t_em: last.t_em,
            soc: s.battery.soc,
            u_bat: last.u_bat,
            i_bat: last.i_bat,
            p_bat: last.p_bat,
            temp_bat: s.battery.temp,
            fuel_rate: last.fuel_rate,
            fuel_mass: s.fuel_mass,
            clutch_locked: s.clutch.locked,
            a_seat_x: last.a_seat_x,
            a_seat_z: last.a_seat_z,
            pitch: s.chassis.pitch,
            slip_front: last.slip_front,
            slip_rear: last.slip_rear,
            ice_phase: IcePhase::of(ignition, s.ice.running, s.omega_ice),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::IcePhase::{self, *};

    #[test]
    fn ice_phase_from_ignition_running_and_speed() {
        // Ignition on: cranked below the tow speed, then running.
        assert_eq!(IcePhase::of(true, false, 0.0), Starting);
        assert_eq!(IcePhase::of(true, false, 50.0), Starting);
        assert_eq!(IcePhase::of(true, true, 120.0), Running);
        // Ignition off: spinning down until at rest (below the drag regularisation speed).
        assert_eq!(IcePhase::of(false, true, 100.0), Stopping);
        assert_eq!(IcePhase::of(false, false, 2.5), Stopping);
        assert_eq!(IcePhase::of(false, false, 1.0), Off);
        assert_eq!([Off as i32, Starting as i32, Running as i32, Stopping as i32], [0, 1, 2, 3]);
    }
}
