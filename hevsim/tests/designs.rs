//! The shipped study designs (`data/designs/study_*.toml`) run the same cases as `hevsim
//! study` (hevsim/src/study/layouts.rs): the study's layouts, cycles, manoeuvres and the
//! Table 4.1 proposal are written in both places, and this test keeps them from drifting.
//! No FMU is run: the designs are expanded and compared case by case.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
use std::path::PathBuf;

use hevsim::case::CaseDrive;
use hevsim::study::{
    Layout, CYCLE_LAYOUTS, INITIAL, MANOEUVRES, MANOEUVRE_LAYOUTS, NORMAL, PROPOSAL_MANOEUVRES,
    PROPOSED_DISCHARGE_LIMIT_W,
};
use hevsim::sweep::Design;

fn designs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("data").join("designs")
}

/// The style label of a layout, as a design writes it.
fn style_label(layout: &Layout) -> String {
    let label = match layout.style {
        None => "auto",
        Some(0.0) => "eco",
        Some(0.5) => "normal",
        Some(1.0) => "sporty",
        Some(_) => "not a style of the designs",
    };
    label.to_owned()
}

/// (drive, strategy, style, the value of `extra` or "") of every case of a design.
fn cases(file: &str, extra: &str) -> BTreeSet<(String, String, String, String)> {
    let design = Design::from_file(&designs().join(file)).unwrap();
    (0..design.cases.len())
        .map(|i| {
            let case = design.case(i).unwrap();
            let value = |name: &str| {
                case.settings.iter().rev().find(|s| s.name == name).map(|s| s.value.clone()).unwrap_or_default()
            };
            let drive = match &case.drive {
                CaseDrive::Manoeuvre(m) => m.clone(),
                CaseDrive::Cycle(p) => p.file_stem().unwrap().to_string_lossy().into_owned(),
            };
            (drive, value("hcu.strategy"), case.style.clone().unwrap_or_default(), value(extra))
        })
        .collect()
}

#[test]
fn study_cycles_design_is_the_studys_cycle_comparison() {
    let got = cases("study_cycles.toml", "hcu.pcs_soc_grid");
    // The study plans strategy 2 on 256 SOC points (layouts.rs), the others leave the default.
    let expected: BTreeSet<_> = ["wltc_3b", "wltc_3b_twice"]
        .iter()
        .flat_map(|cycle| {
            CYCLE_LAYOUTS.iter().map(move |l| {
                let grid = if l.strategy == 2 { "256" } else { "64" };
                (cycle.to_string(), l.strategy.to_string(), style_label(l), grid.to_owned())
            })
        })
        .collect();
    assert_eq!(got, expected);
}

#[test]
fn study_manoeuvres_design_holds_the_studys_manoeuvres_and_the_table_4_1_proposal() {
    let got = cases("study_manoeuvres.toml", "data.battery.power_discharge_max");
    let default_limit = hev_data::VehicleData::default_data().unwrap().battery.power_discharge_max.value;
    let kw = |w: f64| format!("{w:.1}");
    let layout = |l: &Layout| (l.strategy.to_string(), style_label(l));
    for m in MANOEUVRES {
        for l in MANOEUVRE_LAYOUTS {
            let (s, st) = layout(&l);
            assert!(got.contains(&(m.to_owned(), s, st, kw(default_limit))), "{m} {} at the default limit", l.key);
        }
    }
    for (m, _) in PROPOSAL_MANOEUVRES {
        for l in [INITIAL, NORMAL] {
            let (s, st) = layout(&l);
            assert!(got.contains(&(m.to_owned(), s, st, kw(PROPOSED_DISCHARGE_LIMIT_W))), "{m} {} at 90 kW", l.key);
        }
    }
    // Nothing else: the manoeuvre layouts at the default and the proposed limit.
    assert_eq!(got.len(), MANOEUVRES.len() * MANOEUVRE_LAYOUTS.len() * 2);
}
