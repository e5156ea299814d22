//! Every file in `cycles/` loads, writes back byte for byte, has its published duration and
//! distance, and carries the speed-limit column of the documented rule (cycles/README.md).

// Test helpers may unwrap and panic: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::path::{Path, PathBuf};

use hev_cycle::Cycle;

fn cycles_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("cycles")
}

fn load(name: &str) -> Cycle {
    let path = cycles_dir().join(format!("{name}.csv"));
    Cycle::from_csv_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// (file, duration [s], published distance [km], decimals of the published figure, source
/// of the figure). The tolerance is half a unit of the published figure's last digit.
const PUBLISHED: [(&str, f64, f64, i32, &str); 10] = [
    ("wltc_3b", 1800.0, 23.266, 3, "SPEC §7; UN GTR No. 15 Annex 1"),
    ("udds", 1369.0, 11.99, 2, "SPEC §7; US EPA"),
    ("hwfet", 765.0, 16.507, 3, "SPEC §7; US EPA"),
    ("us06", 600.0, 12.888, 3, "SPEC §7; US EPA"),
    ("nedc", 1180.0, 11.01, 2, "SPEC §7; UN ECE R83 (11.007 km theoretical)"),
    ("wltc_3b_twice", 3600.0, 46.53, 2, "twice UN GTR No. 15 Annex 1 class 3b (2 x 23.266 km)"),
    ("wltc_3b_low", 589.0, 3.095, 3, "UN GTR No. 15 Annex 1, class 3b phase Low"),
    ("wltc_3b_medium", 433.0, 4.756, 3, "UN GTR No. 15 Annex 1, class 3b phase Medium"),
    ("wltc_3b_high", 455.0, 7.162, 3, "UN GTR No. 15 Annex 1, class 3b phase High"),
    ("wltc_3b_extra_high", 323.0, 8.254, 3, "UN GTR No. 15 Annex 1, class 3b phase Extra High"),
];

#[test]
fn every_file_loads_and_writes_back_byte_for_byte() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(cycles_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "csv") {
            let cycle = Cycle::from_csv_file(&path).unwrap_or_else(|e| panic!("{e}"));
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(cycle.write_csv() == text, "{}: write_csv differs from the file", path.display());
            assert!(!cycle.comments().is_empty(), "{}: no provenance comment", path.display());
            assert!(cycle.grade().iter().all(|&g| g == 0.0), "{}: the standard cycles are flat", path.display());
            assert_eq!(cycle.speed()[0], 0.0, "{}: starts at rest", path.display());
            names.push(cycle.name().to_owned());
        }
    }
    names.sort();
    let mut expected: Vec<String> = PUBLISHED.iter().map(|p| p.0.to_owned()).collect();
    expected.sort();
    assert_eq!(names, expected, "cycles/ holds exactly the documented files");
}

#[test]
fn durations_and_distances_match_the_published_figures() {
    for (name, duration, km, decimals, source) in PUBLISHED {
        let c = load(name);
        let distance_km = c.distance() / 1000.0;
        let tolerance = 0.5 * 10f64.powi(-decimals);
        println!(
            "{name:20} {:6.0} s (published {duration:4.0}) {distance_km:8.4} km (published {km}, {:+.3} %) [{source}]",
            c.duration(),
            100.0 * (distance_km / km - 1.0)
        );
        assert_eq!(c.duration(), duration, "{name}: duration");
        assert_eq!(c.time()[1] - c.time()[0], 1.0, "{name}: 1 Hz");
        assert!(c.time().windows(2).all(|w| w[1] - w[0] == 1.0), "{name}: 1 Hz throughout");
        assert!(
            (distance_km - km).abs() <= tolerance,
            "{name}: {distance_km} km, published {km} km ± {tolerance} ({source})"
        );
    }
}

#[test]
fn the_wltc_phases_concatenate_to_the_whole_cycle() {
    let parts: Vec<Cycle> =
        ["low", "medium", "high", "extra_high"].iter().map(|p| load(&format!("wltc_3b_{p}"))).collect();
    let joined = Cycle::concatenate(&parts.iter().collect::<Vec<_>>()).unwrap();
    let whole = load("wltc_3b");
    assert_eq!(joined.time(), whole.time());
    assert_eq!(joined.speed(), whole.speed());
    assert_eq!(joined.grade(), whole.grade());
    assert_eq!(joined.speed_limit(), whole.speed_limit());
    let sum: f64 = parts.iter().map(Cycle::distance).sum();
    assert!((joined.distance() - sum).abs() < 1e-9);
    assert!((whole.distance() - sum).abs() < 1e-9);
}

#[test]
fn a_long_trip_wltc_twice() {
    let w = load("wltc_3b");
    let twice = Cycle::concatenate(&[&w, &w]).unwrap();
    assert_eq!(twice.duration(), 3600.0);
    assert_eq!(twice.sample_count(), 2 * w.sample_count() - 1);
    assert!((twice.distance() - 2.0 * w.distance()).abs() < 1e-9);
    // The master's loop: 1 ms steps through the whole trip with the cursor.
    let mut cursor = twice.cursor();
    let mut distance = 0.0;
    let mut previous = cursor.sample(0.0).speed;
    for k in 1..=3_600_000u32 {
        let v = cursor.sample(f64::from(k) * 1e-3).speed;
        distance += 0.5 * (previous + v) * 1e-3;
        previous = v;
    }
    assert!((distance - twice.distance()).abs() < 1e-6, "{distance} vs {}", twice.distance());
}

fn kmh(v: f64) -> f64 {
    v / 3.6
}

#[test]
fn wltc_speed_limit_per_phase() {
    let w = load("wltc_3b");
    // Phase boundaries from the fastsim phase files: samples 0-589, 590-1022, 1023-1477, 1478-1800.
    for (i, &limit) in w.speed_limit().iter().enumerate() {
        let expected = match i {
            0..=589 => 50.0,
            590..=1022 => 70.0,
            1023..=1477 => 100.0,
            _ => 130.0,
        };
        assert_eq!(limit, kmh(expected), "sample {i}");
    }
    for (phase, limit) in [("low", 50.0), ("medium", 70.0), ("high", 100.0), ("extra_high", 130.0)] {
        assert!(load(&format!("wltc_3b_{phase}")).speed_limit().iter().all(|&l| l == kmh(limit)), "{phase}");
    }
}

/// The micro-trip rule of cycles/README.md, written again here to check the files.
fn micro_trip_limits(speed: &[f64]) -> Vec<f64> {
    let n = speed.len();
    let steps = [30.0, 50.0, 70.0, 100.0, 130.0].map(kmh);
    let mut trips = Vec::new(); // (first, last, limit), standstill ends included
    let mut i = 0;
    while i < n {
        if speed[i] > 0.0 {
            let mut j = i;
            while j + 1 < n && speed[j + 1] > 0.0 {
                j += 1;
            }
            let (a, b) = (i.saturating_sub(1), (j + 1).min(n - 1));
            let v_max = speed[a..=b].iter().copied().fold(0.0, f64::max);
            let limit = steps.into_iter().find(|&s| v_max <= s).unwrap();
            trips.push((a, b, limit));
            i = j + 1;
        } else {
            i += 1;
        }
    }
    let mut limit: Vec<Option<f64>> = vec![None; n];
    for &(a, b, l) in &trips {
        for x in &mut limit[a..=b] {
            *x = Some(x.map_or(l, |old: f64| old.max(l)));
        }
    }
    (0..n)
        .map(|k| limit[k].unwrap_or_else(|| trips.iter().find(|t| t.0 > k).unwrap_or_else(|| trips.last().unwrap()).2))
        .collect()
}

#[test]
fn other_cycles_follow_the_micro_trip_rule() {
    for name in ["udds", "hwfet", "us06", "nedc"] {
        let c = load(name);
        assert_eq!(c.speed_limit(), micro_trip_limits(c.speed()), "{name}");
        // The rule keeps the cycle at or below its limit, also between the samples.
        let mut cursor = c.cursor();
        for k in 0..=(c.duration() as u32 * 10) {
            let s = cursor.sample(f64::from(k) * 0.1);
            assert!(s.speed <= s.speed_limit, "{name} at {} s", f64::from(k) * 0.1);
        }
    }
}

#[test]
fn the_readme_example_loads() {
    let readme = std::fs::read_to_string(cycles_dir().join("README.md")).unwrap();
    let section = readme.split("## Writing your own cycle").nth(1).unwrap();
    let example = section.split("```text\n").nth(1).unwrap().split("```").next().unwrap();
    let c = Cycle::from_csv_str(example, "README example").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.duration(), 310.0);
    assert!((c.sample(150.0).speed - 13.8889).abs() < 1e-12);
    assert!((c.sample(150.0).grade - 0.03f64.atan()).abs() < 1e-6);
}
