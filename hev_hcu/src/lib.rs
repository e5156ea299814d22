//! `hev_hcu`: the controller FMU — the hybrid control unit of thesis §3.2–§3.4 (operating
//! strategy, driveability controller, predictive charging strategy), behind the interface
//! of SPEC §3.
//!
//! Strategy 0 (the rule-based initial layout) and strategy 1 (the driveability controller)
//! are the operating strategy of the plain-Rust crate `hev_controller`, which this crate
//! maps onto the FMU variables. Strategy 2 adds the predictive charging strategy of crate
//! `hev_pcs` (`hev_pcs::Follower`): the DP over `pcs_cycle_file` is solved when the FMU is configured
//! and initialised, and its policy gives the ICE request at run time (`pcs_ice_on`,
//! `pcs_soc_plan`). `style` = `style_fixed` when `style_mode` = 1, else the classifier's
//! (0.5 for the first 60 s; reported in every strategy, used by strategies 1 and 2).

pub mod variables;

use fmi_shell::{Environment, FmuInfo, Logger, Model, ModelError, Values};
use hev_controller::{Strategy, StrategyState};
use hev_data::VehicleData;
use serde::{Deserialize, Serialize};

use hev_pcs::{Follower, FollowerState};

use crate::variables::*;

/// The controller configured from its parameters and data file.
#[derive(Clone, Debug)]
pub struct Hcu {
    pub data: VehicleData,
    pub strategy: i32,
    /// `Some(style)` when the style is fixed (`style_mode` = 1).
    pub style_fixed: Option<f64>,
    pub pcs_cycle_file: String,
    pub pcs_soc_grid: i32,
    pub pcs_soc_final: f64,
    pub pcs_dt: f64,
    /// The operating strategy (strategy 0, or 1 and 2 with the driveability controller).
    pub controller: Strategy,
    /// The solved predictive charging strategy (strategy 2).
    pub pcs: Option<Follower>,
}

/// The controller's dynamic state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HcuState {
    /// Communication steps taken so far.
    pub steps: u64,
    /// The operating strategy's memory.
    pub strategy: StrategyState,
    /// The PCS schedule's memory (strategy 2).
    pub pcs: Option<FollowerState>,
}

/// Style the classifier reports before its first evaluation (thesis §3.3.1: 0.5 for the
/// first 60 s).
pub const STYLE_DEFAULT: f64 = 0.5;

const DOCUMENTATION: &str = "<h2>Strategy</h2>\n<p><code>strategy</code> = 0 runs the rule-based \
operating strategy of the thesis (§3.2): accelerator pedal &rarr; EM torque along its full-load curve, \
a quasistatic mode map (electric / series / parallel) with hysteresis and high/low-SOC variants, \
braking split into EM recuperation (constant torque below 50 km/h, then power-limited) and friction, \
the ICE start/stop state machine with the transition conditions TC1&ndash;TC6 (kickdown, hysteresis, \
1 s delay), ICE start by the generator and stop with recuperation of the shaft's kinetic energy, \
SOC guards (ICE forced on near SOC_min, forbidden at SOC_max), battery power/current limits (Table 3.1) \
on every torque demand, and in series mode the ICE on the eCVT target line (minimum BSFC per power) \
held by an EG speed controller. Parallel mode synchronises the ICE to the clutch speed before closing \
the clutch.</p>\n<p><code>strategy</code> = 1 adds the driveability controller (§3.3): a fuzzy driving-style \
classifier (2 s moving average, evaluated every 60 s over a weighted 180 s window, acceleration or \
relative speed-limit excess), the engine speed as a function of vehicle speed and style (eco / normal / \
sporty lines, interpolated; ICE torque on the eCVT line at that speed, the EG holds the speed), the \
style-dependent pedal response and a feed-forward limit of the EM torque from the battery limits. \
<code>strategy</code> = 2 adds the predictive charging strategy (§3.4): the drive cycle \
<code>pcs_cycle_file</code> is precalculated with a quasistatic vehicle model (3.89)&ndash;(3.102) and the style's \
engine-speed line, and a dynamic programme over the SOC (<code>pcs_soc_grid</code> points, step <code>pcs_dt</code>) \
finds the ICE on/off schedule of least fuel that ends at <code>pcs_soc_final</code>; this is solved during \
initialisation (a missing or unreadable cycle, or a cycle the vehicle cannot follow, fails \
<code>fmi2ExitInitializationMode</code> with the reason logged; a target the cycle cannot reach is a warning). \
At run time, once per PCS step, the DP's policy at the measured SOC gives <code>pcs_ice_on</code>, which replaces the \
mode map's ICE request; kickdown, the battery limits and the SOC guards still start the ICE. \
<code>pcs_soc_plan</code> is the planned SOC. <code>style</code> = <code>style_fixed</code> when \
<code>style_mode</code> = 1, else the classifier's (0.5 for the first 60 s; the PCS plans with 0.5 then); \
<code>w_ice_target</code> is the ICE target speed.</p>\n<p>The outputs are computed in each <code>fmi2DoStep</code> from the inputs at its \
start (no direct feed-through); before the first step they are zero (false), except <code>style</code> and, with \
strategy 2, <code>pcs_ice_on</code> / <code>pcs_soc_plan</code> (the plan's first step).</p>\n";

impl Model for Hcu {
    type State = HcuState;

    const INFO: FmuInfo = FmuInfo {
        model_identifier: "hev_hcu",
        model_name: "hev_hcu",
        description: "HEV hybrid control unit: operating strategy, driveability controller, predictive charging strategy (thesis \u{a7}3.2-3.4)",
        version: env!("CARGO_PKG_VERSION"),
        author: "hev-fmu developers",
        license: "MIT OR Apache-2.0",
        variables: VARIABLES,
        default_experiment: (0.0, 10.0, hev_data::DEFAULT_STEP),
        resources: &[(hev_data::DEFAULT_FILE_NAME, "data/hev_default.toml")],
        documentation_html: DOCUMENTATION,
    };

    /// 2: the state carries the PCS schedule's memory.
    const STATE_VERSION: u32 = 2;

    fn configure(values: &Values, env: &Environment<'_>) -> Result<Self, ModelError> {
        let param_file = &values[PARAM_FILE];
        let default = env.resource(hev_data::DEFAULT_FILE_NAME).map_err(|e| e.0);
        let data = hev_data::load_for_fmu(param_file, default).map_err(|e| ModelError(e.0))?;
        env.log.event(&format!("vehicle data loaded: {}", data.name));
        let pcs_soc_final = values[PCS_SOC_FINAL];
        let (soc_min, soc_max) = (data.battery.soc_min.value, data.battery.soc_max.value);
        if !(soc_min..=soc_max).contains(&pcs_soc_final) {
            return Err(ModelError(format!(
                "pcs_soc_final {pcs_soc_final} is outside the battery's usable range [{soc_min}, {soc_max}]"
            )));
        }
        let style_fixed = (values[STYLE_MODE] == 1).then_some(values[STYLE_FIXED]);
        let strategy = values[STRATEGY];
        let mut controller = Strategy::from_data(&data).with_driveability(strategy >= 1).with_style(style_fixed);
        if values[SOC_TARGET] > 0.0 {
            controller = controller.with_soc_target(values[SOC_TARGET]);
        }
        let pcs = if strategy == 2 {
            let style = style_fixed.unwrap_or(STYLE_DEFAULT);
            let p = Follower::configure(
                &data,
                &controller.ecvt.line,
                &values[PCS_CYCLE_FILE],
                values[PCS_SOC_GRID],
                pcs_soc_final,
                values[PCS_DT],
                style,
            )
            .map_err(|e| ModelError(e.to_string()))?;
            env.log.event(&format!(
                "PCS: cycle '{}' precalculated ({} steps of {} s, style {style}), cost-to-go on {} SOC points",
                p.cycle_name,
                p.profile.len(),
                p.profile.dt,
                values[PCS_SOC_GRID]
            ));
            Some(p)
        } else {
            None
        };
        let controller = controller.with_planned_discharge(pcs.is_some());
        Ok(Hcu {
            pcs,
            controller,
            strategy,
            style_fixed,
            pcs_cycle_file: values[PCS_CYCLE_FILE].clone(),
            pcs_soc_grid: values[PCS_SOC_GRID],
            pcs_soc_final,
            pcs_dt: values[PCS_DT],
            data,
        })
    }

    fn initialize(&self, t0: f64, io: &mut Values, log: &Logger) -> Result<HcuState, ModelError> {
        io[STYLE] = self.style_fixed.unwrap_or(STYLE_DEFAULT);
        let pcs = match &self.pcs {
            Some(p) => {
                let (run, first_on, warning) = p.plan(io[SOC], t0).map_err(|e| ModelError(e.to_string()))?;
                if let Some(w) = warning {
                    log.warning(&w);
                }
                let end = run.plan_soc.last().copied().unwrap_or(io[SOC]);
                log.event(&format!("PCS: planned from SOC {} to {end:.4}", io[SOC]));
                io[PCS_ICE_ON] = first_on;
                io[PCS_SOC_PLAN] = io[SOC];
                Some(run)
            }
            None => None,
        };
        Ok(HcuState { steps: 0, strategy: self.controller.initial_state(io[SOC]), pcs })
    }

    fn do_step(&self, state: &mut HcuState, t: f64, h: f64, io: &mut Values, _log: &Logger) -> Result<(), ModelError> {
        let plan = match (&self.pcs, state.pcs.as_mut()) {
            (Some(p), Some(run)) => {
                let (on, soc_plan) = p.follow(run, t, io[SOC]);
                io[PCS_ICE_ON] = on;
                io[PCS_SOC_PLAN] = soc_plan;
                Some(on)
            }
            _ => None,
        };
        let out = self.controller.step_planned(&mut state.strategy, &read_inputs(io), h, plan);
        write_outputs(io, &out, state.strategy.ice.starts);
        state.steps += 1;
        Ok(())
    }
}

fmi_shell::export_fmu!(Hcu);
fmi_shell::export_fmi3!(Hcu);
