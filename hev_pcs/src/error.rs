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
