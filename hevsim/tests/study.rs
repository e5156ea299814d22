//! `hevsim study --quick` (issue #8, items 4 and 5): the command produces every figure of
//! the thesis's result chapter (Fig. 4.4–4.24, Table 4.1) as a well-formed SVG with data in
//! it, and a report whose thesis-vs-ours table has a row per figure with finite numbers.
//! One study run through the binary is shared by the tests.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use quick_xml::events::Event;

/// The folder of one `hevsim study --quick` run.
fn study() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        let fmu = root.join("target/fmu");
        assert!(fmu.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first");
        let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study-quick");
        let _ = std::fs::remove_dir_all(&out);
        let started = std::time::Instant::now();
        let run = Command::new(env!("CARGO_BIN_EXE_hevsim"))
            .args(["study", "--quick", "--out"])
            .arg(&out)
            .arg("--fmu-dir")
            .arg(&fmu)
            .arg("--cycle")
            .arg(root.join("cycles/wltc_3b.csv"))
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "hevsim study failed:\n{stdout}\n{stderr}");
        println!("hevsim study --quick: {:.1} s\n{stdout}", started.elapsed().as_secs_f64());
        out
    })
}

/// Every figure the thesis's chapter 4 has from Fig. 4.4 on, as (id in the report, file).
fn expected_figures() -> Vec<(String, String)> {
    let mut v = Vec::new();
    let names = [
        (4, "full-load_velocity_pedal"),
        (5, "full-load_em_speed"),
        (6, "full-load_em_power"),
        (7, "full-load_ice_speed"),
        (8, "load-80_ice_speed"),
        (9, "load-80_velocity_pedal"),
        (10, "load-80_em_speed"),
        (11, "load-80_em_power"),
        (12, "load-50_ice_speed"),
        (13, "load-50_velocity_pedal"),
        (14, "load-50_em_speed"),
        (15, "load-50_em_power"),
        (16, "pedal-kick_ice_speed"),
        (17, "pedal-kick_velocity_pedal"),
        (18, "pedal-kick_em_speed"),
        (19, "pedal-kick_em_power"),
    ];
    for (n, name) in names {
        v.push((format!("Fig. 4.{n}"), format!("fig4_{n:02}_{name}.svg")));
    }
    for (key, label) in [("wltc", "WLTC"), ("long", "long trip (2 × WLTC)")] {
        for (n, layout) in [(20, "initial"), (21, "normal"), (22, "eco"), (23, "pcs-eco"), (24, "pcs-normal")] {
            v.push((format!("Fig. 4.{n} ({label})"), format!("fig4_{n}_{key}_{layout}.svg")));
        }
    }
    v.push(("Table 4.1".to_owned(), "table4_1_ecvt_line.svg".to_owned()));
    v.push(("Table 4.1".to_owned(), "table4_1_full-load.svg".to_owned()));
    v.push(("Table 4.1".to_owned(), "table4_1_load-80.svg".to_owned()));
    v
}

/// Parses an SVG completely; returns (root element name, points of every polyline).
fn parse_svg(path: &Path) -> (String, Vec<Vec<(f64, f64)>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut root = String::new();
    let mut lines = Vec::new();
    loop {
        match reader.read_event().unwrap_or_else(|e| panic!("{}: not well-formed XML: {e}", path.display())) {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == "polyline" || root.is_empty() => {
                let name = e.name().as_ref().to_owned();
                if root.is_empty() {
                    root = name.clone();
                }
                if name == "polyline" {
                    let points = e
                        .attributes()
                        .map(|a| a.unwrap())
                        .find(|a| a.key.as_ref() == "points")
                        .map(|a| a.value.into_owned())
                        .unwrap_or_default();
                    let pts = points
                        .split_whitespace()
                        .map(|p| {
                            let (x, y) = p.split_once(',').unwrap();
                            (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap())
                        })
                        .collect();
                    lines.push(pts);
                }
            }
            _ => {}
        }
    }
    (root, lines)
}

#[test]
fn every_figure_is_an_svg_with_data() {
    let dir = study().join("figures");
    for (id, file) in expected_figures() {
        let path = dir.join(&file);
        assert!(path.is_file(), "{id}: {} missing", path.display());
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(size > 2000, "{id}: {file} has only {size} bytes");
        let (root, lines) = parse_svg(&path);
        assert_eq!(root, "svg", "{file}");
        assert!(!lines.is_empty(), "{file}: no polyline");
        for pts in &lines {
            assert!(pts.len() >= 2, "{file}: a polyline with {} point(s)", pts.len());
            assert!(pts.iter().all(|(x, y)| x.is_finite() && y.is_finite()), "{file}");
        }
        // The curves are drawn, not collapsed onto one point.
        let ys: Vec<f64> = lines.iter().flatten().map(|p| p.1).collect();
        let span =
            ys.iter().copied().fold(f64::NEG_INFINITY, f64::max) - ys.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(span > 1.0, "{file}: flat curves only");
    }
    // Manoeuvre figures have one curve per layout (initial, eco, normal, sporty).
    let (_, lines) = parse_svg(&dir.join("fig4_18_pedal-kick_em_speed.svg"));
    assert!(lines.len() >= 4, "Fig. 4.18: {} curves", lines.len());
}

#[test]
fn the_report_shows_every_figure_and_has_a_table_row_for_each() {
    let md = std::fs::read_to_string(study().join("report.md")).unwrap();
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with("| Fig. 4.") || l.starts_with("| Table 4.1")).collect();
    for (id, file) in expected_figures() {
        assert!(md.contains(&format!("](figures/{file})")), "report.md does not show {file}");
        let rows = table.iter().filter(|l| l.starts_with(&format!("| {id} |"))).count();
        assert!(rows >= 1, "no table row for {id}");
    }
    // Every row of the thesis-vs-ours table: six cells, a thesis statement, our value with
    // finite numbers (or `none` for an event that did not happen).
    let header = md.lines().position(|l| l.starts_with("| figure / table |")).expect("the comparison table");
    let rows: Vec<&str> = md.lines().skip(header + 2).take_while(|l| l.starts_with('|')).collect();
    assert!(rows.len() >= 40, "{} rows", rows.len());
    for r in &rows {
        let cells: Vec<&str> = r.trim_matches('|').split(" | ").map(str::trim).collect();
        assert_eq!(cells.len(), 6, "{r}");
        assert!(!cells[2].is_empty() && !cells[4].is_empty(), "{r}");
        let lower = cells[4].to_lowercase();
        assert!(!lower.contains("nan") && !lower.contains("inf"), "{r}");
        let numbers: Vec<f64> = cells[4]
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .filter_map(|w| w.parse::<f64>().ok())
            .collect();
        assert!(!numbers.is_empty() || cells[4].contains("none"), "{r}");
        assert!(numbers.iter().all(|x| x.is_finite()), "{r}");
    }
    let csv = std::fs::read_to_string(study().join("comparison.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() + 1, "comparison.csv has the table's rows");
    let html = std::fs::read_to_string(study().join("report.html")).unwrap();
    assert!(html.contains("<table>") && html.matches("<img ").count() >= expected_figures().len());
}

#[test]
fn every_run_is_written_and_the_component_proposal_uses_the_modified_data() {
    let out = study();
    let runs: Vec<_> = std::fs::read_dir(out.join("runs")).unwrap().map(|e| e.unwrap().path()).collect();
    // 2 cycles x 5 layouts, 4 manoeuvres x 4 layouts, full load and 80 % load x 2 layouts at 90 kW.
    assert_eq!(runs.len(), 30);
    for r in &runs {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r.join("summary.json")).unwrap()).unwrap();
        assert!(json["fuel_kg"].as_f64().unwrap().is_finite(), "{}", r.display());
        assert!(std::fs::read_to_string(r.join("trace.csv")).unwrap().lines().count() > 100);
    }
    let data = std::fs::read_to_string(out.join("data/hev_battery_90kW.toml")).unwrap();
    let data = hev_data::VehicleData::from_toml(&data, "proposal").unwrap();
    assert_eq!(data.battery.power_discharge_max.value, 90e3);
    // The PCS reads the cycle the run drives.
    assert!(out.join("cycles/wltc.csv").is_file() && out.join("cycles/long_trip.csv").is_file());
    // Table 4.1 from the data: less ICE power and a lower eCVT speed with 90 kW.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let row = md.lines().find(|l| l.contains("ICE speed on the eCVT line for that power")).unwrap();
    let ours = row.split(" | ").nth(4).unwrap();
    let n: Vec<f64> = ours.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    assert_eq!(n.len(), 2, "{row}");
    assert!(n[0] > n[1] + 300.0, "{row}");
}

/// Issue #19 item 6: the cycle table says whether each run followed its cycle, as the run's
/// `summary.json` does, and a run that did not is named in a warning.
#[test]
fn the_cycle_table_carries_each_runs_cycle_followed_flag() {
    let out = study();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let header = md.lines().position(|l| l.starts_with("| cycle | layout | distance [km] |")).expect("the cycle table");
    assert!(md.lines().nth(header).unwrap().ends_with("| cycle followed |"));
    let rows: Vec<&str> = md.lines().skip(header + 2).take_while(|l| l.starts_with('|')).collect();
    let cells: Vec<&str> = rows.iter().map(|r| r.trim_end_matches('|').rsplit('|').next().unwrap().trim()).collect();
    let mut unfollowed_runs = Vec::new();
    let mut cycle_runs = 0;
    for entry in std::fs::read_dir(out.join("runs")).unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        if !(name.starts_with("wltc-") || name.starts_with("long-")) {
            continue;
        }
        cycle_runs += 1;
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        let followed = json["cycle_followed"].as_bool().expect("a cycle run has cycle_followed");
        if !followed {
            unfollowed_runs.push(name);
        }
    }
    assert_eq!(rows.len(), cycle_runs, "one table row per cycle run");
    assert!(cells.iter().all(|c| *c == "yes" || *c == "**no**"), "{cells:?}");
    assert_eq!(cells.iter().filter(|c| **c == "**no**").count(), unfollowed_runs.len());
    for name in &unfollowed_runs {
        assert!(md.contains(&format!("`{name}` (speed")), "the warning names {name}");
    }
}
