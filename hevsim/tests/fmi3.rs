//! The FMI 3.0 pair (target/fmu/fmi3/, issue #18) against the FMI 2.0 pair, results and
//! totals bit for bit: the whole WLTC class 3b cycle with strategy 0, and a WLTC segment in
//! which the ICE runs with strategy 1 (eco) and with strategy 2, whose `pcs_cycle_file` (a
//! String parameter) goes through `fmi3SetString`. The communication step is 10 ms to keep
//! the tests short; `hevsim run --fmi 3` at the default 1 ms was compared the same way
//! (docs/fmi3.md), and tests/python/test_fmi3.py compares the program's results.csv.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use hevsim::cosim::{CoSimulation, Config, Setting, Stimulus, Totals};
use hevsim::cycle::CycleStimulus;
use hevsim::model_description::UnpackedFmu;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cycle_path(name: &str) -> PathBuf {
    root().join("cycles").join(format!("{name}.csv"))
}

fn setting(name: &str, value: impl ToString) -> Setting {
    Setting { name: name.into(), value: value.to_string() }
}

/// A run of the pair in `fmu_dir` over `cycle` up to `stop` at `step`: results.csv and totals.
fn run(fmu_dir: &Path, cycle: &Path, stop: f64, step: f64, settings: &[Setting]) -> (Vec<u8>, Totals) {
    assert!(fmu_dir.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first: {}", fmu_dir.display());
    let mut cycle = CycleStimulus::from_file(cycle).unwrap();
    let stop = stop.min(cycle.duration());
    let config = Config { step, ..Config::new(fmu_dir, settings.to_vec()) };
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

/// Runs the FMI 2.0 and the FMI 3.0 pair alike and asserts equal results.csv bytes and
/// totals; returns the FMI 2.0 totals.
fn both_standards_agree(cycle: &Path, stop: f64, settings: &[Setting]) -> Totals {
    let fmu = root().join("target").join("fmu");
    let (csv2, t2) = run(&fmu, cycle, stop, 0.01, settings);
    let (csv3, t3) = run(&fmu.join("fmi3"), cycle, stop, 0.01, settings);
    assert!(csv2 == csv3, "results.csv of the FMI 3.0 pair differs from the FMI 2.0 pair's");
    assert_eq!(physics(t2.clone()), physics(t3));
    t2
}

#[test]
fn the_fmi3_pair_reproduces_the_fmi2_pair_bit_for_bit_over_wltc() {
    let t = both_standards_agree(&cycle_path("wltc_3b"), f64::INFINITY, &[setting("soc_init", 0.6)]);
    assert_eq!(t.steps, 180_000, "the whole cycle");
    assert!(t.distance > 20_000.0, "a real run: {} m", t.distance);
}

/// The WLTC segment of the strategy 1 and 2 comparisons: the first 120 s of the Low phase
/// from SOC 0.35, where both strategies start the ICE.
const SEGMENT: &str = "wltc_3b_low";
const SEGMENT_STOP: f64 = 120.0;
const SEGMENT_SOC: f64 = 0.35;

#[test]
fn with_strategy_1_eco_the_fmi3_pair_reproduces_the_fmi2_pair_bit_for_bit() {
    let mut settings = vec![setting("hcu.strategy", 1), setting("soc_init", SEGMENT_SOC)];
    settings.extend(hevsim::layout::fixed_style(0.0));
    let t = both_standards_agree(&cycle_path(SEGMENT), SEGMENT_STOP, &settings);
    assert_eq!(t.steps, 12_000);
    assert!(t.ice_starts >= 1 && t.ice_on_time > 5.0, "the ICE ran: {} starts, {} s", t.ice_starts, t.ice_on_time);
    assert!(t.fuel_mass > 0.0);
}

#[test]
fn with_the_pcs_the_fmi3_pair_reproduces_the_fmi2_pair_bit_for_bit() {
    let cycle = cycle_path(SEGMENT);
    let mut settings = vec![
        setting("hcu.strategy", 2),
        setting("hcu.pcs_cycle_file", cycle.display()),
        setting("soc_init", SEGMENT_SOC),
        // A plan that charges: the ICE runs in the segment (to 0.45 it charges only after
        // 120 s since the start transients of fuel and power are apart, 0.84 / 1.07 s).
        setting("hcu.pcs_soc_final", 0.5),
    ];
    settings.extend(hevsim::layout::fixed_style(0.0));
    let t = both_standards_agree(&cycle, SEGMENT_STOP, &settings);
    assert_eq!(t.steps, 12_000);
    let plan = t.pcs_plan.as_ref().expect("the PCS ran (strategy 2 reports its plan)");
    assert!(plan.soc_planned_at_end.is_finite(), "{plan:?}");
    assert!(t.ice_starts >= 1 && t.ice_on_time > 5.0, "the ICE ran: {} starts, {} s", t.ice_starts, t.ice_on_time);
}

#[test]
fn an_fmu_warning_reaches_the_totals_of_both_standards() {
    // The PCS warns at initialisation that its plan ends above the target (64 SOC points,
    // docs/pcs.md). The FMI 3.0 importer once left logStatusWarning off, so the 3.0 run
    // had no warning in its summary; both_standards_agree compares the warnings too.
    let cycle = cycle_path(SEGMENT);
    let mut settings = vec![
        setting("hcu.strategy", 2),
        setting("hcu.pcs_cycle_file", cycle.display()),
        setting("soc_init", SEGMENT_SOC),
    ];
    settings.extend(hevsim::layout::fixed_style(0.0));
    let t = both_standards_agree(&cycle, 5.0, &settings);
    assert!(
        t.warnings.iter().any(|w| w.starts_with("hcu: PCS over 'wltc_3b_low': the planned SOC ends at")),
        "{:?}",
        t.warnings
    );
}

#[test]
fn the_importer_reads_fmi3_archives() {
    let fmu = UnpackedFmu::open(&root().join("target").join("fmu").join("fmi3").join("hev_vehicle.fmu")).unwrap();
    assert!(fmu.description.is_fmi3());
    assert!(fmu.binary().ends_with("binaries/x86_64-linux/hev_vehicle.so"));
    assert!(fmu.binary().is_file());
    assert!(fmu.resource_path().ends_with("resources/"));
}
