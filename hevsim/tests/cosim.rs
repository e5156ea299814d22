//! The master on the FMUs built by `scripts/build-fmus` (target/fmu/): a short WLTC run, the
//! summary's bookkeeping, determinism, Gauss–Seidel, and the errors a user meets.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use hevsim::cosim::{CoSimulation, Config, Order, Setting, Stimulus, Totals};
use hevsim::cycle::CycleStimulus;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn config(order: Order) -> Config {
    let fmu = root().join("target").join("fmu");
    assert!(fmu.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first: {} has no FMUs", fmu.display());
    Config { order, ..Config::new(&fmu, vec![Setting { name: "soc_init".into(), value: "0.8".into() }]) }
}

fn wltc() -> CycleStimulus {
    CycleStimulus::from_file(&root().join("cycles").join("wltc_3b.csv")).unwrap()
}

fn run(order: Order, stop: f64) -> (String, Totals) {
    let mut cycle = wltc();
    let mut sim = CoSimulation::new(config(order), stop, cycle.at(0.0)).unwrap();
    let mut out = Vec::new();
    let totals = sim.run(&mut cycle, stop, &mut out, &mut |_| {}).unwrap();
    (String::from_utf8(out).unwrap(), totals)
}

#[test]
fn a_short_wltc_run_writes_every_output_and_books_the_cycle() {
    let (csv, t) = run(Order::Jacobi, 20.0);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    for name in ["v_veh", "soc", "fuel_mass", "ice_on", "em_torque_dem", "mode", "style"] {
        assert!(header.contains(&name), "{name}");
    }
    assert_eq!(lines.count(), 201, "rows at 0, 0.1, …, 20 s");
    assert_eq!(t.steps, 20_000);
    assert_eq!(t.soc_initial, 0.8, "--set soc_init reached the plant");
    // The cycle distance is the trapezoidal integral of the cycle speed at the step.
    let cycle = wltc();
    let v = |k: u32| cycle.cycle().sample(f64::from(k) * 1e-3).speed;
    let expected: f64 = (0..20_000).map(|k| 0.5 * (v(k) + v(k + 1)) * 1e-3).sum();
    assert!((t.distance_cycle - expected).abs() < 1e-9, "{} vs {expected}", t.distance_cycle);
}

#[test]
fn runs_are_deterministic_and_gauss_seidel_runs_too() {
    let (a, _) = run(Order::Jacobi, 5.0);
    let (b, _) = run(Order::Jacobi, 5.0);
    assert_eq!(a, b, "bit-identical results from identical runs");
    let (c, tc) = run(Order::GaussSeidel, 5.0);
    assert_eq!(tc.steps, 5000);
    assert_eq!(a.lines().count(), c.lines().count());
}

#[test]
fn user_errors_are_reported_clearly() {
    let start = wltc().at(0.0);
    let with = |f: &dyn Fn(&mut Config)| {
        let mut c = config(Order::Jacobi);
        f(&mut c);
        CoSimulation::new(c, 10.0, start).err().unwrap()
    };
    let e = with(&|c| c.settings.push(Setting { name: "no_such_parameter".into(), value: "1".into() }));
    assert!(e.contains("neither FMU has a variable of that name"), "{e}");
    let e = with(&|c| c.settings.push(Setting { name: "soc_init".into(), value: "1.5".into() }));
    assert!(e.contains("fmi2SetReal") && e.contains("above the maximum"), "the FMU's own message is reported: {e}");
    let e = with(&|c| c.settings.push(Setting { name: "plant.soc_init".into(), value: "fast".into() }));
    assert!(e.contains("not a number"), "{e}");
    // An input the master writes every step would lose the value.
    let e = with(&|c| c.settings.push(Setting { name: "hcu.v_veh".into(), value: "3".into() }));
    assert!(e.contains("an input the master sets every step from the other FMU's output 'v_veh'"), "{e}");
    let e = with(&|c| c.connections.push_str("\nplant.v_veh -> hcu.style\n"));
    assert!(e.contains("not an input"), "{e}");
    let e = with(&|c| c.plant_fmu = root().join("nope.fmu"));
    assert!(e.contains("cannot open FMU"), "{e}");
    let e = with(&|c| {
        c.settings.push(Setting { name: "plant.param_file".into(), value: "/nonexistent/vehicle.toml".into() })
    });
    // Reported by the first call that needs the data: the initial-value exchange.
    assert!(e.contains("param_file: cannot read vehicle data file /nonexistent/vehicle.toml"), "{e}");
}

#[test]
fn summary_carries_seat_comfort_metrics_from_every_step() {
    let (_, t) = run(Order::Jacobi, 20.0);
    // One sample per step went through the filters (1 ms steps: 20 s of signal).
    let samples = |m: &Option<hev_comfort::WeightedMetrics>| m.as_ref().and_then(|m| m.metrics()).map(|m| m.duration_s);
    for axis in [&t.seat_x, &t.seat_z] {
        assert!((samples(axis).unwrap() - 20.0).abs() < 1e-9, "{:?}", samples(axis));
    }
    let fuel = hevsim::summary::FuelData { battery_energy: 24e6, lower_heating_value: 42.7e6, density: 745.0 };
    let s = hevsim::summary::Summary::new("wltc", 0, "auto", 1e-3, &t, fuel, 1.0);
    let (x, z) = (s.seat_x_wd.unwrap(), s.seat_z_wk.unwrap());
    // The car launches at 11 s: longitudinal seat vibration, weighted, well below the
    // ISO 2631-1 "not uncomfortable" 0.315 m/s² over the whole segment but not zero.
    assert!(x.a_wT > 1e-3 && x.a_wT < 0.315, "{}", x.a_wT);
    assert!(z.a_wT >= 0.0 && z.a_wT < x.a_wT, "pitch-induced z below x on a flat road: {} vs {}", z.a_wT, x.a_wT);
    let sum = s.seat_vector_sum_a_wt.unwrap();
    assert!((sum - (x.a_wT.powi(2) + z.a_wT.powi(2)).sqrt()).abs() < 1e-12);
    // A 10 ms step is too coarse for the Wk/Wd filters: no metrics rather than wrong ones
    // (the run filters the seat accelerations at its own communication rate).
    let mut cycle = wltc();
    let mut c = config(Order::Jacobi);
    c.step = 1e-2;
    let mut sim = CoSimulation::new(c, 2.0, cycle.at(0.0)).unwrap();
    let t = sim.run(&mut cycle, 2.0, &mut Vec::new(), &mut |_| {}).unwrap();
    assert_eq!(t.steps, 200);
    let coarse = hevsim::summary::Summary::new("wltc", 0, "auto", 1e-2, &t, fuel, 1.0);
    assert!(coarse.seat_x_wd.is_none() && coarse.seat_z_wk.is_none());
}

/// The observers see one run: the trace collector keeps exactly the numbers the CSV
/// recorder writes (the text parses back to the same bits), and a run observed by the
/// summary alone (no results rows read) books the same totals as one that writes CSV.
#[test]
fn observers_see_the_same_run_and_the_summary_needs_no_rows() {
    use hevsim::observe::{CsvRecorder, SummaryAccumulator, TraceCollector};
    let stop = 3.0;
    let (csv, with_rows) = run(Order::Jacobi, stop);
    let mut cycle = wltc();
    let mut sim = CoSimulation::new(config(Order::Jacobi), stop, cycle.at(0.0)).unwrap();
    let mut recorder = CsvRecorder::new(Vec::new());
    let mut trace = TraceCollector::new(&["time", "soc", "ice_on", "v_cycle"]);
    let mut summary = SummaryAccumulator::new();
    let end = sim.observe(&mut cycle, stop, &mut (&mut summary, (&mut recorder, &mut trace)), &mut |_| {}).unwrap();
    assert_eq!(String::from_utf8(recorder.into_inner()).unwrap(), csv, "the same CSV as CoSimulation::run");
    assert_eq!(summary.into_totals(), with_rows);
    assert_eq!(end.steps, 3000);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|f| f.parse().unwrap()).collect()).collect();
    let columns = trace.into_columns();
    for (k, name) in ["time", "soc", "ice_on", "v_cycle"].iter().enumerate() {
        let i = header.iter().position(|h| h == name).unwrap();
        let parsed: Vec<u64> = rows.iter().map(|r| r[i].to_bits()).collect();
        let kept: Vec<u64> = columns[k].iter().map(|x| x.to_bits()).collect();
        assert_eq!(kept, parsed, "{name}");
    }
    // The summary alone: no results rows read, the same totals bit for bit.
    let mut cycle = wltc();
    let mut sim = CoSimulation::new(config(Order::Jacobi), stop, cycle.at(0.0)).unwrap();
    let mut alone = SummaryAccumulator::new();
    sim.observe(&mut cycle, stop, &mut alone, &mut |_| {}).unwrap();
    assert_eq!(alone.into_totals(), with_rows);
    // A column the FMUs do not output stops the run at its start, by name.
    let mut cycle = wltc();
    let mut sim = CoSimulation::new(config(Order::Jacobi), stop, cycle.at(0.0)).unwrap();
    let e = sim.observe(&mut cycle, stop, &mut TraceCollector::new(&["no_such_output"]), &mut |_| {}).unwrap_err();
    assert!(e.contains("no output 'no_such_output'"), "{e}");
}

/// The controller stepped on a second thread beside the plant (`Threads::TwoAlways`: at
/// every step, whatever the machine's load; `Threads::Two`, the default of `hevsim run` on
/// two cores, may step it on the calling thread for a while) gives the bits of stepping
/// both on one thread, for strategy 0 and for strategy 2 (whose plan is read as a probe),
/// and the same error after the same rows when either FMU refuses a value mid-run: the
/// controller's own input (refused on the worker thread), or the plant's input while the
/// controller's step runs on the worker. In Gauss–Seidel order the setting is ignored (the
/// controller needs the plant's new outputs).
#[test]
fn the_controller_on_its_own_thread_gives_the_bits_and_the_errors_of_one_thread() {
    use hevsim::cosim::Threads;
    let pcs_cycle = root().join("cycles").join("wltc_3b.csv").display().to_string();
    let strategy_2 = [
        Setting { name: "hcu.strategy".into(), value: "2".into() },
        Setting { name: "hcu.pcs_cycle_file".into(), value: pcs_cycle },
    ];
    let outcome = |order: Order, threads: Threads, extra: &[Setting], connections: Option<String>, stop: f64| {
        let mut c = config(order);
        c.threads = threads;
        c.settings.extend_from_slice(extra);
        if let Some(list) = connections {
            c.connections = list;
        }
        let mut cycle = wltc();
        let mut sim = CoSimulation::new(c, stop, cycle.at(0.0)).unwrap();
        let mut out = Vec::new();
        let totals = sim.run(&mut cycle, stop, &mut out, &mut |_| {});
        (String::from_utf8(out).unwrap(), totals)
    };
    // Where the controller stepped is booked, and is all that differs in the totals.
    let placement_cleared = |t: Totals| Totals { controller_beside: 0, controller_pauses: 0, ..t };
    for (extra, stop) in [(&[][..], 30.0), (&strategy_2[..], 15.0)] {
        let (csv_one, one) = outcome(Order::Jacobi, Threads::One, extra, None, stop);
        let one = one.unwrap();
        assert!(csv_one.lines().count() > 100 && one.controller_beside == 0);
        for threads in [Threads::TwoAlways, Threads::Two] {
            let (csv_two, two) = outcome(Order::Jacobi, threads, extra, None, stop);
            let two = two.unwrap();
            assert_eq!(csv_two, csv_one, "{threads:?}: the same results rows, bit for bit");
            if threads == Threads::TwoAlways {
                assert_eq!((two.controller_beside, two.controller_pauses), (two.steps, 0), "every step on the worker");
            }
            assert_eq!(placement_cleared(two), one, "{threads:?}: the same totals");
        }
    }
    let (gs_one, _) = outcome(Order::GaussSeidel, Threads::One, &[], None, 5.0);
    let (gs_two, gs) = outcome(Order::GaussSeidel, Threads::TwoAlways, &[], None, 5.0);
    assert_eq!(gs_two, gs_one);
    assert_eq!(gs.unwrap().controller_beside, 0, "Gauss–Seidel steps on one thread");
    // The distance driven into the controller's SOC input (at most 1) is refused once the
    // car has rolled 1 m after its launch at 11 s: on the worker thread.
    let default = hevsim::connections::DEFAULT_CONNECTIONS;
    let hcu_refuses = default.replace("plant.soc -> hcu.soc", "plant.distance -> hcu.soc");
    // The EM torque command into the plant's clutch command (at most 1): on this thread,
    // while the controller's step runs on the worker.
    let plant_refuses = default.replace("hcu.clutch_cmd -> plant.clutch_cmd", "hcu.em_torque_dem -> plant.clutch_cmd");
    for (list, who) in [(hcu_refuses, "hcu"), (plant_refuses, "plant")] {
        let (rows_one, one) = outcome(Order::Jacobi, Threads::One, &[], Some(list.clone()), 20.0);
        let (rows_two, two) = outcome(Order::Jacobi, Threads::TwoAlways, &[], Some(list), 20.0);
        let (one, two) = (one.unwrap_err(), two.unwrap_err());
        assert!(one.starts_with(&format!("{who}: fmi2SetReal failed")) && one.contains("above the maximum"), "{one}");
        assert_eq!(two, one, "the same error");
        assert_eq!(rows_two, rows_one, "the same rows up to the error");
        assert!(rows_one.lines().count() > 50, "the error comes mid-run");
    }
}
