//! `hev_vehicle`: the plant FMU — the dynamic HEV drivetrain, hub-pitch chassis and driver
//! model of thesis §3.1, behind the interface of SPEC §3.
//!
//! The physics live in the crate `hev_plant` (one file per component, assembled in
//! `hev_plant::Plant`), which is plain Rust usable without FMI; this crate maps the FMU's
//! variables onto it.

pub mod variables;

use fmi_shell::{Environment, FmuInfo, Logger, Model, ModelError, Values};
use hev_data::{Quantity, VehicleData};

use hev_plant::{DriverMode, Plant, PlantState};

use crate::variables::*;

/// The plant configured from its parameters and data file.
#[derive(Clone, Debug)]
pub struct VehiclePlant {
    /// Vehicle data with the FMU's parameter overrides applied.
    pub data: VehicleData,
    pub plant: Plant,
    pub soc_init: f64,
    pub v_init: f64,
}

/// Replaces `q` by the parameter `value` unless it is 0 ("take the data file's value").
fn override_quantity(q: &mut Quantity, value: f64, parameter: &str) {
    if value != 0.0 {
        q.value = value;
        q.source = format!("FMU parameter {parameter}");
    }
}

impl VehiclePlant {
    /// Builds the plant from parameter values and an already loaded data set.
    pub fn from_parameters(values: &Values, mut data: VehicleData, origin: &str) -> Result<Self, ModelError> {
        override_quantity(&mut data.vehicle.mass, values[MASS], "mass");
        let b = &mut data.battery;
        override_quantity(&mut b.capacity, values[BAT_CAPACITY], "bat_capacity");
        override_quantity(&mut b.power_charge_max, values[BAT_POWER_CHARGE_MAX], "bat_power_charge_max");
        override_quantity(&mut b.power_discharge_max, values[BAT_POWER_DISCHARGE_MAX], "bat_power_discharge_max");
        override_quantity(&mut b.current_charge_max, values[BAT_CURRENT_CHARGE_MAX], "bat_current_charge_max");
        override_quantity(&mut b.current_discharge_max, values[BAT_CURRENT_DISCHARGE_MAX], "bat_current_discharge_max");
        data.check(&format!("{origin} with the FMU's parameter overrides")).map_err(|e| ModelError(e.0))?;
        let soc_init = values[SOC_INIT];
        let (soc_min, soc_max) = (data.battery.soc_min.value, data.battery.soc_max.value);
        if !(soc_min..=soc_max).contains(&soc_init) {
            return Err(ModelError(format!(
                "soc_init {soc_init} is outside the battery's usable range [{soc_min}, {soc_max}] \
                 (battery.soc_min / battery.soc_max of {origin})"
            )));
        }
        let driver_mode = if values[DRIVER_MODE] == 1 { DriverMode::OpenLoop } else { DriverMode::FollowCycle };
        let plant = Plant::from_data(&data, driver_mode, values[H_INTERNAL], values[TEMP_AMBIENT]);
        Ok(VehiclePlant { data, plant, soc_init, v_init: values[V_INIT] })
    }
}

impl VehiclePlant {
    /// Writes every output variable: the plant's outputs after the step that had the
    /// ignition command `io[ICE_ON]`.
    fn write_outputs(&self, s: &PlantState, io: &mut Values) {
        write_plant_outputs(io, &self.plant.outputs(s, io[ICE_ON]));
    }
}

const DOCUMENTATION: &str = "<h2>Model</h2>\n<p>A dynamic model of a combined series/parallel \
hybrid (thesis §3.1, Fig. 3.1): ICE mean-value model with ECU functions, generator EG on the ICE shaft, \
traction machine EM, 1-RC battery with thermal model, summation gear, final drive, lock-up clutch \
(stick/slip), TMsimple tyres, axle-load transfer, hub-pitch chassis with seat, and a driver \
(PI + inverse feed-forward + pedal rate limiter). The plant integrates internally with a fixed step \
of at most <code>h_internal</code> (default 1 ms): actuator lags exactly, the wheel–body subsystem \
linearly implicitly. Any communication step size works.</p>\n\
<p>With <code>driver_mode</code> = 0 the driver follows <code>v_cycle</code> and reports the pedals \
in <code>pedal_acc</code>/<code>pedal_brake</code>; the controller turns them into the torque \
demands. With <code>driver_mode</code> = 1 the pedals outputs repeat <code>pedal_acc_in</code>/\
<code>pedal_brake_in</code>. The plant applies whatever torque demands it receives, within each \
machine's limits; the battery limits are the controller's job.</p>\n\
<h2>Vehicle data</h2>\n<p><code>resources/hev_default.toml</code> holds every vehicle parameter \
with its unit and source. Set <code>param_file</code> to the path of your own file in the same \
format to use another vehicle; scalar parameters such as <code>mass</code> override single \
entries when not 0.</p>\n";

impl Model for VehiclePlant {
    type State = PlantState;

    const INFO: FmuInfo = FmuInfo {
        model_identifier: "hev_vehicle",
        model_name: "hev_vehicle",
        description:
            "HEV plant: combined series/parallel hybrid drivetrain, hub-pitch chassis and driver (thesis \u{a7}3.1)",
        version: env!("CARGO_PKG_VERSION"),
        author: "hev-fmu developers",
        license: "MIT OR Apache-2.0",
        variables: VARIABLES,
        default_experiment: (0.0, 10.0, hev_data::DEFAULT_STEP),
        resources: &[(hev_data::DEFAULT_FILE_NAME, "data/hev_default.toml")],
        documentation_html: DOCUMENTATION,
    };

    fn configure(values: &Values, env: &Environment<'_>) -> Result<Self, ModelError> {
        let param_file = &values[PARAM_FILE];
        let default = env.resource(hev_data::DEFAULT_FILE_NAME).map_err(|e| e.0);
        let data = hev_data::load_for_fmu(param_file, default).map_err(|e| ModelError(e.0))?;
        let origin = if param_file.is_empty() { hev_data::DEFAULT_FILE_NAME } else { param_file.as_str() };
        env.log.event(&format!("vehicle data loaded from {origin}: {}", data.name));
        VehiclePlant::from_parameters(values, data, origin)
    }

    fn initialize(&self, _t0: f64, io: &mut Values, _log: &Logger) -> Result<PlantState, ModelError> {
        let state = self.plant.initial_state(self.soc_init, self.v_init, io[V_CYCLE]);
        io[BAT_ENERGY_NOMINAL] = self.data.battery_energy_nominal();
        self.write_outputs(&state, io);
        Ok(state)
    }

    fn do_step(
        &self,
        state: &mut PlantState,
        _t: f64,
        h: f64,
        io: &mut Values,
        _log: &Logger,
    ) -> Result<(), ModelError> {
        self.plant.communication_step(state, &read_inputs(io), h);
        if !(state.v.is_finite() && state.omega_ice.is_finite() && state.battery.soc.is_finite()) {
            return Err(ModelError::new("the plant state became non-finite (numerical failure)"));
        }
        self.write_outputs(state, io);
        Ok(())
    }
}

fmi_shell::export_fmu!(VehiclePlant);
fmi_shell::export_fmi3!(VehiclePlant);
