//! The predictive charging strategy followed at run time, as the HCU does (strategy 2,
//! thesis §3.4, SPEC §5): the solved DP of one cycle ([`Follower`]) and its run-time memory
//! ([`FollowerState`], part of the HCU's FMU state).
//!
//! - Configuration (parameters known): the cycle (the HCU's `pcs_cycle_file`) is read, precalculated
//!   with the quasistatic model and the style's engine-speed line (the fixed style, or the
//!   classifier's default 0.5 when the style is classified), and the backward recursion of
//!   the DP is run once (`hev_pcs::DpSolver::backward`): the cost-to-go J_k(χ) of every
//!   step and SOC grid node. It does not depend on the initial SOC.
//! - Initialisation (the `soc` input known): the forward pass from the actual SOC gives the
//!   planned SOC trajectory (output `pcs_soc_plan`). A target that the cycle cannot reach
//!   is reported as a warning naming the reachable end (`hev_pcs::verdict`, the same as
//!   `hevsim pcs`), and the plan ends there.
//! - Run time, once per PCS step k (length `pcs_dt`): the DP's policy ζ*(k, χ) is evaluated
//!   at the *measured* SOC χ (`DpSolver::decide`), so that the schedule corrects the
//!   difference between the quasistatic model and the vehicle instead of drifting from the
//!   plan; output `pcs_ice_on`. The operating strategy takes ζ as its ICE request with the
//!   CCU's safety rules on top (`hev_controller::Strategy::step_planned`).

use hev_cycle::Cycle;
use hev_data::engine::EcvtLine;
use hev_data::VehicleData;
use serde::{Deserialize, Serialize};

use crate::{CycleProfile, DpOptions, DpSolver, FollowerError, QuasistaticModel, StyleLine};

/// The solved DP of one cycle: everything the run-time policy needs.
#[derive(Clone, Debug)]
pub struct Follower {
    pub model: QuasistaticModel,
    pub profile: CycleProfile,
    pub solver: DpSolver,
    pub options: DpOptions,
    /// Name of the cycle (for messages).
    pub cycle_name: String,
}

/// Run-time memory of the schedule (part of the HCU's FMU state).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowerState {
    /// Planned SOC at the start of each PCS step and after the last.
    pub plan_soc: Vec<f64>,
    /// Start time of the schedule [s] (the FMU's start time).
    pub t0: f64,
    /// PCS step of the current decision (`None`: none taken yet).
    pub step: Option<u64>,
    /// The current decision ζ.
    pub ice_on: bool,
}

impl Follower {
    /// Reads the cycle, precalculates it and runs the backward recursion; `line` is the eCVT
    /// line of `data` (`Engine::ecvt_line` with `[strategy].ecvt_line_points`, as the
    /// controller's `Ecvt` holds it).
    pub fn configure(
        data: &VehicleData,
        line: &EcvtLine,
        cycle_file: &str,
        grid: i32,
        soc_final: f64,
        dt: f64,
        style: f64,
    ) -> Result<Follower, FollowerError> {
        if cycle_file.trim().is_empty() {
            return Err(FollowerError::NoCycleFile);
        }
        let cycle = Cycle::from_csv_file(cycle_file)?;
        let model = QuasistaticModel::with_ecvt_line(data, line.clone());
        let profile = model
            .profile(&cycle, dt, style, &StyleLine::from_data(data))
            .map_err(|source| FollowerError::Profile { file: cycle_file.to_owned(), source })?;
        let grid = usize::try_from(grid).map_err(|_| FollowerError::Grid(grid))?;
        let mut options = DpOptions::from_data(data, soc_final);
        options.grid = grid;
        options.soc_final = soc_final;
        options.accept_higher_final_soc = true;
        let mut solver = DpSolver::new(profile.len(), grid, options.layers(&model))?;
        solver.backward(&model, &profile, &options)?;
        Ok(Follower { model, profile, solver, options, cycle_name: cycle.name().to_owned() })
    }

    /// The forward pass from the actual `soc` at `t0`: the run-time memory with the planned
    /// SOC, the plan's first decision, and the verdict's warning when the final SOC misses
    /// the target window.
    pub fn plan(&self, soc: f64, t0: f64) -> Result<(FollowerState, bool, Option<String>), FollowerError> {
        let mut options = self.options.clone();
        options.soc_init = soc;
        let (plan, verdict) =
            crate::forward_with_verdict(&self.solver, &self.model, &self.profile, &options, &crate::HCU_OPTIONS)
                .map_err(|source| FollowerError::Plan { cycle: self.cycle_name.clone(), soc, source })?;
        let warning = verdict.map(|w| format!("PCS over '{}': {w}", self.cycle_name));
        let first = plan.schedule.first().copied().unwrap_or(false);
        Ok((FollowerState { plan_soc: plan.soc, t0, step: None, ice_on: options.ice_initially_on }, first, warning))
    }

    /// The decision ζ for time `t` at the measured `soc` (taken once per PCS step), and the
    /// planned SOC at `t` (linear within the step). After the end of the cycle: off, and
    /// the plan's final SOC.
    pub fn follow(&self, run: &mut FollowerState, t: f64, soc: f64) -> (bool, f64) {
        let dt = self.profile.dt;
        let u = ((t - run.t0) / dt + 1e-9).max(0.0);
        let k = u.floor() as u64;
        let kk = usize::try_from(k).unwrap_or(usize::MAX);
        let last = run.plan_soc.last().copied().unwrap_or(soc);
        let plan_soc = match (run.plan_soc.get(kk), run.plan_soc.get(kk.saturating_add(1))) {
            (Some(a), Some(b)) => a + (u - k as f64).min(1.0) * (b - a),
            _ => last,
        };
        if kk >= self.profile.len() {
            run.step = Some(k);
            run.ice_on = false;
            return (false, plan_soc);
        }
        if run.step != Some(k) {
            let x = if soc.is_finite() { soc.clamp(self.model.soc_min, self.model.soc_max) } else { plan_soc };
            // Both controls infeasible at the measured SOC: keep the plan's own SOC.
            let decision = self
                .solver
                .decide(&self.model, &self.profile, kk, x, run.ice_on)
                .or_else(|_| self.solver.decide(&self.model, &self.profile, kk, plan_soc, run.ice_on));
            run.ice_on = decision.map(|d| d.ice_on).unwrap_or(run.ice_on);
            run.step = Some(k);
        }
        (run.ice_on, plan_soc)
    }
}

#[cfg(test)]
mod tests {
    // Test helpers may unwrap: a failure there is a failed test.
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

    use super::*;
    use crate::PcsError;

    /// `configure` with the default vehicle, `dt` 1 s and mid style.
    fn configure(cycle_file: &str, grid: i32) -> Result<Follower, FollowerError> {
        let data = VehicleData::default_data().unwrap();
        let line = data.engine.ecvt_line(data.strategy.ecvt_line_points.value as usize);
        Follower::configure(&data, &line, cycle_file, grid, 0.3, 1.0, 0.5)
    }

    fn cycle(name: &str) -> String {
        format!("{}/../cycles/{name}", env!("CARGO_MANIFEST_DIR"))
    }

    /// Each way the set-up can fail is its own variant, and its text says what to set.
    #[test]
    fn set_up_errors_name_the_parameter() {
        let e = configure(" ", 64).err().unwrap();
        assert_eq!(e, FollowerError::NoCycleFile);
        assert!(e.to_string().contains("set pcs_cycle_file"), "{e}");

        let e = configure("/nonexistent/cycle.csv", 64).err().unwrap();
        assert!(matches!(e, FollowerError::CycleFile(_)), "{e:?}");
        assert!(
            e.to_string().starts_with("pcs_cycle_file: ") && e.to_string().contains("/nonexistent/cycle.csv"),
            "{e}"
        );

        let e = configure(&cycle("nedc.csv"), -3).err().unwrap();
        assert_eq!((e.clone(), e.to_string()), (FollowerError::Grid(-3), "pcs_soc_grid = -3 must be positive".into()));

        // The solver's own error, once prefixed (it was "PCS: PCS: …" while the errors were
        // strings).
        let e = configure(&cycle("nedc.csv"), 1).err().unwrap();
        assert!(matches!(e, FollowerError::Solver(PcsError::InvalidArgument(_))), "{e:?}");
        assert!(e.to_string().starts_with("PCS: invalid argument: grid = 1"), "{e}");
    }

    /// A follower that was set up plans from any SOC in the window and says from where.
    #[test]
    fn a_configured_follower_plans_and_a_nan_soc_is_an_error_naming_the_cycle() {
        let f = configure(&cycle("nedc.csv"), 32).unwrap();
        let (state, _, _) = f.plan(0.6, 0.0).unwrap();
        assert_eq!(state.plan_soc.first().copied(), Some(0.6));
        match f.plan(f64::NAN, 0.0) {
            Err(FollowerError::Plan { cycle, soc, .. }) => assert!(cycle == f.cycle_name && soc.is_nan()),
            other => panic!("a NaN SOC gave {other:?}"),
        }
    }
}
