//! Predictive charging strategy (thesis §3.4; SPEC §5 `strategy = 2`): an ICE on/off
//! schedule that minimises the fuel over a known drive cycle and ends at a target SOC.
//!
//! - [`quasistatic`]: the quasistatic vehicle model (3.89)–(3.102) built from the vehicle
//!   data, its per-cycle precalculation ([`CycleProfile`]) and a forward pass with a given
//!   schedule;
//! - [`dp`]: the dynamic-programming solver (3.81)–(3.88);
//! - [`plan_cycle`]: both in one call, with the `[pcs]` defaults (what `hevsim pcs` and the
//!   HCU call).
//!
//! ```no_run
//! let data = hev_data::VehicleData::default_data().unwrap();
//! let cycle = hev_cycle::Cycle::from_csv_file("cycles/wltc_3b.csv").unwrap();
//! let plan = hev_pcs::plan_cycle(&data, &cycle, &hev_pcs::PlanOptions::new(0.9), None).unwrap();
//! println!("{} kg, final SOC {}", plan.fuel, plan.final_soc);
//! ```

pub mod dp;
pub mod error;
pub mod quasistatic;

pub use dp::{solve, Decision, DpOptions, DpSolver, PcsPlan, MAX_COST_TO_GO};
pub use error::PcsError;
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
    solve(&model, &profile, &dp)
}
