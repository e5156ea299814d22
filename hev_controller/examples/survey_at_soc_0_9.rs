//! The survey behind the thesis-fidelity table of docs/driveability.md (issue #12): strategy
//! 0 and strategy 1 with eco and normal fixed, on the public cycles, 2 × WLTC and an unseen
//! composite trip (UDDS + HWFET + US06), from SOC 0.9, in-process (no FMI). An analysis
//! that prints, not a test (≈ 2 min on two cores); the relations it shows are asserted
//! through the FMUs by `thesis_fuel_relations_through_the_fmus_from_soc_0_9`
//! (hevsim/tests/closed_loop.rs):
//!
//! `cargo run --release -p hev_controller --example survey_at_soc_0_9`
//!
//! Environment: `CYCLES`, a comma-separated subset of WLTC, UDDS, HWFET, US06, NEDC, 2xWLTC,
//! UDDS+HWFET+US06.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../tests/common/mod.rs"]
mod common;
use common::cycle;
use common::survey::{print, run_all, Controller};

use hev_cycle::Cycle;

fn main() {
    let wltc = cycle("wltc_3b.csv");
    let (udds, hwfet, us06) = (cycle("udds.csv"), cycle("hwfet.csv"), cycle("us06.csv"));
    let cycles = [
        ("WLTC", wltc.clone()),
        ("UDDS", udds.clone()),
        ("HWFET", hwfet.clone()),
        ("US06", us06.clone()),
        ("NEDC", cycle("nedc.csv")),
        ("2xWLTC", Cycle::concatenate(&[&wltc, &wltc]).unwrap()),
        ("UDDS+HWFET+US06", Cycle::concatenate(&[&udds, &hwfet, &us06]).unwrap()),
    ];
    let only = std::env::var("CYCLES").unwrap_or_default();
    let controllers =
        [("initial", Controller::Initial), ("eco", Controller::Fixed(0.0)), ("normal", Controller::Fixed(0.5))];
    let jobs: Vec<(String, Cycle, Controller)> = cycles
        .iter()
        .filter(|(n, _)| only.is_empty() || only.split(',').any(|o| o == *n))
        .flat_map(|(n, c)| controllers.iter().map(move |(name, k)| (format!("{n} {name}"), c.clone(), *k)))
        .collect();
    print(&run_all(jobs, 0.9));
}
