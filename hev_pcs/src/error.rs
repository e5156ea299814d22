//! Errors of the predictive charging strategy.

/// Why a plan cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PcsError {
    /// A parameter is out of its range (the message names it).
    #[error("PCS: invalid argument: {0}")]
    InvalidArgument(String),
    /// The vehicle cannot follow the cycle at time `t` [s], whatever the ICE does.
    #[error("PCS: the vehicle cannot follow the cycle at t = {t} s: {reason}")]
    CycleInfeasible { t: f64, reason: String },
    /// No schedule keeps the battery within its limits and reaches the final SOC window.
    #[error("PCS: infeasible problem: {0}")]
    Infeasible(String),
    /// A given schedule leaves the battery's limits at step `step` (time `t`).
    #[error("PCS: the schedule is infeasible at step {step} (t = {t} s): {reason}")]
    ScheduleInfeasible { step: usize, t: f64, reason: String },
    /// Reading the cycle or the data failed.
    #[error("PCS: {0}")]
    Input(String),
}

/// Why the HCU's PCS follower cannot be set up or cannot plan (the HCU logs the text).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FollowerError {
    /// Strategy 2 without a cycle to plan over.
    #[error(
        "strategy 2 (predictive charging) needs the drive cycle: set pcs_cycle_file to a cycle CSV \
         (hevsim run --strategy 2 --cycle FILE sets it)"
    )]
    NoCycleFile,
    /// The cycle file cannot be read.
    #[error("pcs_cycle_file: {0}")]
    CycleFile(#[from] hev_cycle::CycleError),
    /// The cycle was read, but its power profile cannot be made.
    #[error("pcs_cycle_file {file}: {source}")]
    Profile { file: String, source: PcsError },
    /// A grid size that is not a count of points.
    #[error("pcs_soc_grid = {0} must be positive")]
    Grid(i32),
    /// The DP over the cycle failed.
    #[error(transparent)]
    Solver(#[from] PcsError),
    /// The forward pass from the measured SOC failed.
    #[error("PCS over '{cycle}' from SOC {soc}: {source}")]
    Plan { cycle: String, soc: f64, source: PcsError },
}
