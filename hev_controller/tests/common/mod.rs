//! Shared by the closed-loop test benches: the controller's commands as the plant's inputs,
//! the plant's sensors as the controller's inputs, and the committed cycles.

#![allow(dead_code, clippy::unwrap_used)]

use std::path::PathBuf;

pub mod survey;

use hev_controller::{Inputs, Outputs, Strategy, StrategyState};
use hev_cycle::Cycle;
use hev_plant::{Plant, PlantInputs, PlantState};

/// Communication step of the benches [s].
pub const H: f64 = 1e-3;
/// rpm → rad/s.
pub const RPM: f64 = std::f64::consts::PI / 30.0;

/// A cycle of `cycles/` by file name.
pub fn cycle(file: &str) -> Cycle {
    Cycle::from_csv_file(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cycles").join(file)).unwrap()
}

/// The controller's inputs from the plant's state after its last step (the driver model's
/// pedals, the sensors) and the legal speed limit `v_limit`.
pub fn controller_inputs(plant: &Plant, ps: &PlantState, v_limit: f64) -> Inputs {
    // The ignition only sets `ice_phase`, which the controller does not read.
    let o = plant.outputs(ps, false);
    Inputs {
        pedal_acc: o.pedal_acc,
        pedal_brake: o.pedal_brake,
        v_veh: o.v_veh,
        a_veh: o.a_veh,
        w_ice: o.w_ice,
        w_em: o.w_em,
        soc: o.soc,
        u_bat: o.u_bat,
        i_bat: o.i_bat,
        p_bat: o.p_bat,
        temp_bat: o.temp_bat,
        v_limit,
    }
}

/// The plant inputs for the controller's outputs `o` and the cycle's speed and grade (the
/// open-loop pedals stay 0; a test that drives them overrides the fields).
pub fn plant_inputs(o: &Outputs, v_cycle: f64, grade: f64) -> PlantInputs {
    PlantInputs {
        v_cycle,
        grade,
        pedal_acc_in: 0.0,
        pedal_brake_in: 0.0,
        ice_on: o.ice_on,
        ice_pedal: o.ice_pedal,
        eg_torque_dem: o.eg_torque_dem,
        em_torque_dem: o.em_torque_dem,
        clutch_cmd: o.clutch_cmd,
        brake_torque_dem: o.brake_torque_dem,
    }
}

/// One communication step of length [`H`] at `t` on the cycle `c`, coupled as the master
/// couples the FMUs (Jacobi): the controller's last commands drive the plant, the plant's
/// sensors before the step are the controller's inputs. `out` becomes the new commands.
pub fn closed_loop_step(
    plant: &Plant,
    ps: &mut PlantState,
    strategy: &Strategy,
    hs: &mut StrategyState,
    out: &mut Outputs,
    c: &Cycle,
    t: f64,
) {
    let s = c.sample(t);
    let hin = controller_inputs(plant, ps, s.speed_limit);
    let pin = plant_inputs(out, s.speed, s.grade);
    plant.communication_step(ps, &pin, H);
    *out = strategy.step(hs, &hin, H);
}
