//! Solver benchmark (SPEC §10): DP solve time for 1800 steps (WLTC 3b) and 3646 steps
//! (WLTC twice, 3600 s, followed by the first 46 s of WLTC once more: the length of the
//! thesis's Graz cycle) at 64, 256 (the closed-loop tests' grid) and 4096 SOC points, two
//! layers (SOC and the ICE state), on rayon's default pool (every core; from
//! `PARALLEL_NODES` nodes per step the recursion runs in parallel) and on one thread; and
//! the quasistatic forward pass over WLTC with a given schedule. Best of 5 (forward pass: of
//! 200).
//! `cargo bench -p hev_pcs --bench dp`

use std::time::{Duration, Instant};

use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_pcs::{CycleProfile, DpOptions, DpSolver, EcvtOptimal, QuasistaticModel};

fn best<F: FnMut() -> Duration>(n: usize, mut f: F) -> Duration {
    (0..n).map(|_| f()).min().unwrap_or_default()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let data = VehicleData::default_data()?;
    let wltc = Cycle::from_csv_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b.csv"))?;
    let model = QuasistaticModel::from_data(&data);
    let line = EcvtOptimal::from_data(&data);
    let t = Instant::now();
    let one = model.profile(&wltc, 1.0, 0.5, &line)?;
    println!("profile precalculation, WLTC 1800 steps: {:?}", t.elapsed());
    let long: CycleProfile = one.concatenated(&one)?.concatenated(&one.truncated(46))?;
    let single = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let cases = [("WLTC, 1800 steps, 0.5 -> 0.5", &one, 0.5, 0.5), ("3646 steps, 0.9 -> 0.3", &long, 0.9, 0.3)];
    for ((name, prof, soc_init, soc_final), threads) in
        cases.iter().map(|c| (*c, "all threads")).chain(cases.iter().map(|c| (*c, "1 thread")))
    {
        for grid in [64, 256, 4096] {
            let mut o = DpOptions::from_data(&data, soc_init);
            o.grid = grid;
            o.soc_final = soc_final;
            let t = Instant::now();
            let mut solver = DpSolver::new(prof.len(), grid, o.layers(&model))?;
            let setup = t.elapsed();
            let mut plan = None;
            let mut run = || {
                let t = Instant::now();
                plan = solver.solve(&model, prof, &o).ok();
                t.elapsed()
            };
            let time = if threads == "1 thread" { single.install(|| best(5, run)) } else { best(5, &mut run) };
            match plan {
                Some(p) => println!(
                    "{name}, grid {grid}, {threads}: solve {:.2} ms (set-up {:.2} ms); fuel {:.4} kg, final SOC {:.4}, {} switches",
                    time.as_secs_f64() * 1e3,
                    setup.as_secs_f64() * 1e3,
                    p.fuel,
                    p.final_soc,
                    p.switches
                ),
                None => println!("{name}, grid {grid}, {threads}: infeasible"),
            }
        }
    }
    let mut o = DpOptions::from_data(&data, 0.5);
    o.soc_final = 0.5;
    let plan = hev_pcs::solve(&model, &one, &o)?;
    let mut soc = vec![0.0; one.len() + 1];
    let time = best(200, || {
        let t = Instant::now();
        let _ = model.simulate_into(&one, &plan.schedule, 0.5, &mut soc);
        t.elapsed()
    });
    println!("forward pass, WLTC 1800 steps with the optimal schedule: {:.1} µs", time.as_secs_f64() * 1e6);
    Ok(())
}
