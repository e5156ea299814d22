//! The DP's backward recursion runs on the rayon thread pool from `PARALLEL_NODES` nodes per
//! step: every node is computed by the same code from the same J_{k+1}, so the plan is the
//! same bit for bit whatever the number of threads.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_pcs::{solve, DpOptions, EcvtOptimal, PcsPlan, QuasistaticModel};

fn plan_with_threads(threads: usize, grid: usize) -> PcsPlan {
    let data = VehicleData::default_data().unwrap();
    let cycle = Cycle::from_csv_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b.csv")).unwrap();
    let model = QuasistaticModel::from_data(&data);
    let profile = model.profile(&cycle, 1.0, 0.5, &EcvtOptimal::from_data(&data)).unwrap();
    let mut options = DpOptions::from_data(&data, 0.5);
    options.soc_final = 0.5;
    options.grid = grid;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| solve(&model, &profile, &options)).unwrap()
}

#[test]
fn the_plan_does_not_depend_on_the_thread_count() {
    for grid in [1500, 4096] {
        assert!(grid * 2 >= hev_pcs::dp::PARALLEL_NODES, "the parallel path is the one tested");
        let one = plan_with_threads(1, grid);
        let two = plan_with_threads(2, grid);
        let three = plan_with_threads(3, grid);
        for other in [&two, &three] {
            assert_eq!(one.schedule, other.schedule, "grid {grid}");
            let bits = |p: &PcsPlan| p.soc.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&one), bits(other), "grid {grid}");
            assert_eq!(one.fuel.to_bits(), other.fuel.to_bits(), "grid {grid}");
            assert_eq!(one.cost_estimate.to_bits(), other.cost_estimate.to_bits(), "grid {grid}");
        }
    }
}
