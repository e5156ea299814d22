//! The DP's backward recursion runs on the rayon thread pool from `PARALLEL_NODES` nodes per
//! step, the grid split into parts per thread: every node is computed by the same code from
//! the same J_{k+1}, so the cost-to-go and the plan are the same bit for bit whatever the
//! number of threads.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_pcs::{DpOptions, DpSolver, EcvtOptimal, PcsPlan, QuasistaticModel};

/// The plan and every stored cost-to-go value (as bits) of WLTC 0.5 → 0.5 on `grid` points,
/// solved on a pool of `threads` threads.
fn solve_with_threads(threads: usize, grid: usize) -> (PcsPlan, Vec<u32>) {
    let data = VehicleData::default_data().unwrap();
    let cycle = Cycle::from_csv_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b.csv")).unwrap();
    let model = QuasistaticModel::from_data(&data);
    let profile = model.profile(&cycle, 1.0, 0.5, &EcvtOptimal::from_data(&data)).unwrap();
    let mut options = DpOptions::from_data(&data, 0.5);
    options.soc_final = 0.5;
    options.grid = grid;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut solver = DpSolver::new(profile.len(), grid, options.layers(&model)).unwrap();
    let plan = pool.install(|| solver.solve(&model, &profile, &options)).unwrap();
    let mut j = Vec::new();
    for k in 0..=profile.len() {
        for on in [false, true] {
            j.extend(solver.cost_to_go(k, on).unwrap().iter().map(|x| x.to_bits()));
        }
    }
    (plan, j)
}

#[test]
fn the_plan_does_not_depend_on_the_thread_count() {
    // 1501: parts that are not multiples of four (the vector kernel's scalar remainder).
    for grid in [1501, 4096] {
        assert!(grid * 2 >= hev_pcs::dp::PARALLEL_NODES, "the parallel path is the one tested");
        let (one, j_one) = solve_with_threads(1, grid);
        for threads in [2, 3] {
            let (other, j_other) = solve_with_threads(threads, grid);
            assert_eq!(one.schedule, other.schedule, "grid {grid}, {threads} threads");
            let bits = |p: &PcsPlan| p.soc.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&one), bits(&other), "grid {grid}, {threads} threads");
            assert_eq!(one.fuel.to_bits(), other.fuel.to_bits(), "grid {grid}, {threads} threads");
            assert_eq!(one.cost_estimate.to_bits(), other.cost_estimate.to_bits(), "grid {grid}, {threads} threads");
            assert!(j_one == j_other, "grid {grid}, {threads} threads: the cost-to-go differs");
        }
        // The plan is a real one: the ICE runs in some steps and not in others.
        assert!(one.schedule.iter().any(|&on| on) && one.schedule.iter().any(|&on| !on), "grid {grid}");
    }
}
