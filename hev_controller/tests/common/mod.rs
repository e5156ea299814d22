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

/// The battery's extremes over a closed-loop run: terminal power [W], current [A] (> 0
/// discharging) and SOC, from the plant's state after each step.
#[derive(Clone, Copy, Debug, Default)]
pub struct BatteryExtremes {
    pub p_bat_max: f64,
    pub p_bat_min: f64,
    pub i_bat_max: f64,
    pub i_bat_min: f64,
    pub soc_min: f64,
    pub soc_max: f64,
}

impl BatteryExtremes {
    /// Before the first step: power and current 0, the SOC at `soc0`.
    pub fn new(soc0: f64) -> Self {
        BatteryExtremes { soc_min: soc0, soc_max: soc0, ..BatteryExtremes::default() }
    }

    /// Takes in the state after a step.
    pub fn observe(&mut self, ps: &PlantState) {
        self.p_bat_max = self.p_bat_max.max(ps.last.p_bat);
        self.p_bat_min = self.p_bat_min.min(ps.last.p_bat);
        self.i_bat_max = self.i_bat_max.max(ps.last.i_bat);
        self.i_bat_min = self.i_bat_min.min(ps.last.i_bat);
        self.soc_min = self.soc_min.min(ps.battery.soc);
        self.soc_max = self.soc_max.max(ps.battery.soc);
    }

    /// The battery limits of thesis Table 3.1 (80 / −50 kW, 300 / −148 A) within 1 %, and the
    /// SOC within [0.3, 0.95]; `name` names the run in a failure.
    pub fn assert_within_table_3_1(&self, name: &str) {
        assert!(self.p_bat_max <= 80e3 * 1.01 && self.p_bat_min >= -50e3 * 1.01, "{name}: P_bat {self:?}");
        assert!(self.i_bat_max <= 300.0 * 1.01 && self.i_bat_min >= -148.0 * 1.01, "{name}: I_bat {self:?}");
        assert!(self.soc_min >= 0.3 && self.soc_max <= 0.95, "{name}: SOC {self:?}");
    }
}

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
