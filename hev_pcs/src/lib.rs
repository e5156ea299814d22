//! Predictive charging strategy (thesis §3.4; SPEC §5 `strategy = 2`): an ICE on/off
//! schedule that minimises the fuel over a known drive cycle and ends at a target SOC.
//!
//! - [`quasistatic`]: the quasistatic vehicle model (3.89)–(3.102) built from the vehicle
//!   data, its per-cycle precalculation ([`CycleProfile`]) and a forward pass with a given
//!   schedule;
//! - [`dp`]: the dynamic-programming solver (3.81)–(3.88);
//! - [`plan_cycle`]: both in one call, with the `[pcs]` defaults;
//! - [`follower`]: the solved DP followed at run time at the measured SOC, as the HCU does
//!   under strategy 2 ([`Follower`], [`FollowerState`]);
//! - [`verdict`], [`plan_cycle_verdict`], [`forward_with_verdict`]: the one verdict on a
//!   plan that `hevsim pcs` and the HCU give: a final SOC the cycle allows but outside the
//!   target window is a warning naming the reachable end and the option that would reach
//!   the target; only a cycle that cannot be driven within the limits is an error.
//!
//! ```no_run
//! let data = hev_data::VehicleData::default_data().unwrap();
//! let cycle = hev_cycle::Cycle::from_csv_file("cycles/wltc_3b.csv").unwrap();
//! let plan = hev_pcs::plan_cycle(&data, &cycle, &hev_pcs::PlanOptions::new(0.9), None).unwrap();
//! println!("{} kg, final SOC {}", plan.fuel, plan.final_soc);
//! ```

pub mod dp;
pub mod error;
pub mod follower;
pub mod quasistatic;

pub use dp::{solve, Decision, DpOptions, DpSolver, PcsPlan, MAX_COST_TO_GO};
pub use error::{FollowerError, PcsError};
pub use follower::{Follower, FollowerState};
pub use quasistatic::{CycleProfile, EcvtOptimal, EngineSpeedLine, QuasistaticModel, StepPoint, StyleLine, Trajectory};

use hev_cycle::Cycle;
use hev_data::VehicleData;

/// What [`plan_cycle`] may override of the `[pcs]` defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// Initial SOC.
    pub soc_init: f64,
    /// Final SOC target (default `[pcs].soc_final`).
    pub soc_final: Option<f64>,
    /// SOC grid points (default `[pcs].soc_grid`).
    pub grid: Option<usize>,
    /// Step [s] (default `[pcs].dt`).
    pub dt: Option<f64>,
    /// Start penalty [kg] (default `[pcs].start_penalty`).
    pub start_penalty: Option<f64>,
    /// Driving style passed to the engine-speed line (0 eco, 0.5 normal, 1 sporty).
    pub style: f64,
}

impl PlanOptions {
    /// The defaults, from `soc_init`, normal style.
    pub fn new(soc_init: f64) -> Self {
        PlanOptions { soc_init, soc_final: None, grid: None, dt: None, start_penalty: None, style: 0.5 }
    }
}

/// Plans the ICE schedule for `cycle`: builds the quasistatic model from `data`, the cycle
/// profile with the engine-speed line `line` (default: [`StyleLine`], the driveability
/// controller's f(v, style) that strategy 2 runs), and solves the DP.
pub fn plan_cycle(
    data: &VehicleData,
    cycle: &Cycle,
    options: &PlanOptions,
    line: Option<&dyn EngineSpeedLine>,
) -> Result<PcsPlan, PcsError> {
    let (model, profile, dp) = prepare(data, cycle, options, line)?;
    solve(&model, &profile, &dp)
}

/// The quasistatic model of `data`, the cycle profile with the engine-speed line `line`
/// (default [`StyleLine`]) and the DP options: `[pcs]` with the overrides of `options`.
fn prepare(
    data: &VehicleData,
    cycle: &Cycle,
    options: &PlanOptions,
    line: Option<&dyn EngineSpeedLine>,
) -> Result<(QuasistaticModel, CycleProfile, DpOptions), PcsError> {
    let model = QuasistaticModel::from_data(data);
    let default_line;
    let line: &dyn EngineSpeedLine = match line {
        Some(l) => l,
        None => {
            default_line = StyleLine::from_data(data);
            &default_line
        }
    };
    let dt = options.dt.unwrap_or(data.pcs.dt.value);
    let profile = model.profile(cycle, dt, options.style, line)?;
    let mut dp = DpOptions::from_data(data, options.soc_init);
    if let Some(x) = options.soc_final {
        dp.soc_final = x;
    }
    if let Some(g) = options.grid {
        dp.grid = g;
    }
    if let Some(p) = options.start_penalty {
        dp.start_penalty = p;
    }
    Ok((model, profile, dp))
}

/// The names under which a caller offers the options the verdict's advice names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OptionNames {
    /// SOC grid points.
    pub grid: &'static str,
    /// Final SOC target.
    pub soc_final: &'static str,
    /// Initial SOC.
    pub soc_init: &'static str,
}

/// The options of `hevsim pcs`.
pub const HEVSIM_PCS_OPTIONS: OptionNames =
    OptionNames { grid: "--grid", soc_final: "--soc-final", soc_init: "--soc-init" };

/// The parameters of the HCU (`hevsim run --set NAME=VALUE`) and the plant's initial SOC.
pub const HCU_OPTIONS: OptionNames =
    OptionNames { grid: "pcs_soc_grid", soc_final: "pcs_soc_final", soc_init: "the plant's soc_init" };

/// Tolerance the forward pass of the verdict runs with: every final SOC is accepted there
/// (SOC is within [0, 1]) and judged afterwards by [`verdict`].
const ANY_FINAL_SOC: f64 = 1.0;

/// The verdict on a plan's final SOC: `None` within `options.soc_final` ±
/// `options.final_tolerance`, else a warning that names the end the cycle allows and the
/// option (by `names`) that would reach the target.
pub fn verdict(
    model: &QuasistaticModel,
    profile: &CycleProfile,
    options: &DpOptions,
    plan: &PcsPlan,
    names: &OptionNames,
) -> Option<String> {
    let (x, target, tol) = (plan.final_soc, options.soc_final, options.final_tolerance);
    if (x - target).abs() <= tol {
        return None;
    }
    let side = if x > target { "above" } else { "below" };
    let window =
        format!("the planned SOC ends at {x:.4}, {side} the target {target} ± {tol} (from SOC {})", options.soc_init);
    let advice = if x > target {
        let all_electric = model.simulate(profile, &vec![false; profile.len()], options.soc_init).map(|t| t.final_soc);
        match all_electric {
            Ok(end) if end > target + tol => format!(
                "the cycle needs too little energy: even with the ICE never on the SOC ends at {end:.4}; \
                 set {} {:.2} or start lower ({})",
                names.soc_final,
                (end * 100.0).ceil() / 100.0,
                names.soc_init
            ),
            _ => {
                let cell = (model.soc_max - model.soc_min) / (plan.grid.max(2) - 1) as f64;
                format!(
                    "with {} SOC points (a cell is {cell:.4} SOC) the plan stays about a cell above SOC_min while \
                     the ICE is off; raise {} (e.g. {}) or accept the end with {} {:.2}",
                    plan.grid,
                    names.grid,
                    4 * plan.grid,
                    names.soc_final,
                    (x * 100.0).ceil() / 100.0
                )
            }
        }
    } else {
        format!(
            "the ICE cannot charge enough on this cycle to reach the target; lower {} to {:.2} or raise {}",
            names.soc_final,
            (x * 100.0).floor() / 100.0,
            names.soc_init
        )
    };
    Some(format!("{window}: {advice}"))
}

/// The forward pass of an already solved DP with any final SOC accepted, and the
/// [`verdict`] on it (what the HCU runs at initialisation).
pub fn forward_with_verdict(
    solver: &DpSolver,
    model: &QuasistaticModel,
    profile: &CycleProfile,
    options: &DpOptions,
    names: &OptionNames,
) -> Result<(PcsPlan, Option<String>), PcsError> {
    let relaxed = DpOptions { final_tolerance: ANY_FINAL_SOC, ..options.clone() };
    let plan = solver.forward(model, profile, &relaxed)?;
    let warning = verdict(model, profile, options, &plan, names);
    Ok((plan, warning))
}

/// [`plan_cycle`] with the one verdict: the plan whatever its final SOC, and a warning when
/// that is outside the target window (what `hevsim pcs` runs). Errors: bad options, a cycle
/// the vehicle cannot follow, or a step where neither ICE state keeps the battery within its
/// limits.
pub fn plan_cycle_verdict(
    data: &VehicleData,
    cycle: &Cycle,
    options: &PlanOptions,
    line: Option<&dyn EngineSpeedLine>,
    names: &OptionNames,
) -> Result<(PcsPlan, Option<String>), PcsError> {
    let started = std::time::Instant::now();
    let (model, profile, dp) = prepare(data, cycle, options, line)?;
    let mut solver = DpSolver::new(profile.len(), dp.grid, dp.layers(&model))?;
    solver.backward(&model, &profile, &dp)?;
    let (mut plan, warning) = forward_with_verdict(&solver, &model, &profile, &dp, names)?;
    plan.solve_time = started.elapsed();
    Ok((plan, warning))
}
