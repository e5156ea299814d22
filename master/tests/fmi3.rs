//! The FMI 3.0 pair (target/fmu/fmi3/, issue #18) against the FMI 2.0 pair: the whole WLTC
//! class 3b cycle, results and totals bit for bit. The communication step is 10 ms to keep
//! the test short; `hevsim run --fmi 3` at the default 1 ms was compared the same way
//! (docs/fmi3.md).

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use hevsim::cosim::{CoSimulation, Config, Setting, Stimulus, Totals};
use hevsim::cycle::CycleStimulus;
use hevsim::model_description::UnpackedFmu;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run(fmu_dir: &Path, stop: f64, step: f64) -> (Vec<u8>, Totals) {
    assert!(fmu_dir.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first: {}", fmu_dir.display());
    let mut cycle = CycleStimulus::from_file(&root().join("cycles").join("wltc_3b.csv")).unwrap();
    let stop = stop.min(cycle.duration());
    let settings = vec![Setting { name: "soc_init".into(), value: "0.6".into() }];
    let config = Config { step, ..Config::new(fmu_dir, settings) };
    let mut sim = CoSimulation::new(config, stop, cycle.at(0.0)).unwrap();
    let mut out = Vec::new();
    let totals = sim.run(&mut cycle, stop, &mut out, &mut |_| {}).unwrap();
    (out, totals)
}

/// Totals without the wall-clock fields.
fn physics(mut t: Totals) -> Totals {
    t.time_plant = 0.0;
    t.time_hcu = 0.0;
    t.time_exchange = 0.0;
    t
}

#[test]
fn the_fmi3_pair_reproduces_the_fmi2_pair_bit_for_bit_over_wltc() {
    let fmu = root().join("target").join("fmu");
    let (csv2, t2) = run(&fmu, f64::INFINITY, 0.01);
    let (csv3, t3) = run(&fmu.join("fmi3"), f64::INFINITY, 0.01);
    assert_eq!(t2.steps, 180_000, "the whole cycle");
    assert!(csv2 == csv3, "results.csv of the FMI 3.0 pair differs from the FMI 2.0 pair's");
    assert_eq!(physics(t2.clone()), physics(t3));
    assert!(t2.distance > 20_000.0, "a real run: {} m", t2.distance);
}

#[test]
fn the_importer_reads_fmi3_archives() {
    let fmu = UnpackedFmu::open(&root().join("target").join("fmu").join("fmi3").join("hev_vehicle.fmu")).unwrap();
    assert!(fmu.description.is_fmi3());
    assert!(fmu.binary().ends_with("binaries/x86_64-linux/hev_vehicle.so"));
    assert!(fmu.binary().is_file());
    assert!(fmu.resource_path().ends_with("resources/"));
}
