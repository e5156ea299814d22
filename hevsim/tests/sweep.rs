//! `hevsim sweep`, `hevsim merge`, `hevsim params` and `hevsim run --set data.…` through the
//! command line, on the FMUs of `scripts/build-fmus`, over the first 20 s of WLTC (short
//! cases keep the suite quick; every figure is still a full co-simulation through FMI).

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const STOP: &str = "20";

fn hevsim(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hevsim")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn wltc() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../cycles/wltc_3b.csv")
        .canonicalize()
        .unwrap()
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hevsim-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes a design (the cycle and stop added) and returns its path.
fn design(dir: &Path, body: &str) -> String {
    let path = dir.join("design.toml");
    std::fs::write(&path, format!("cycle = \"{}\"\nstop = {STOP}.0\n{body}", wltc())).unwrap();
    path.display().to_string()
}

/// `sweep.csv` as rows of column → cell.
fn table(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(dir.join("sweep.csv")).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    r.records().map(|rec| header.iter().cloned().zip(rec.unwrap().iter().map(str::to_owned)).collect()).collect()
}

/// A table without the columns that measure time.
fn without_wall_times(t: Vec<BTreeMap<String, String>>) -> Vec<BTreeMap<String, String>> {
    t.into_iter().map(|r| r.into_iter().filter(|(k, _)| !k.starts_with("wall_time")).collect()).collect()
}

/// The fields of a pretty-printed `summary.json` as written: `(name, text)`, nested objects
/// as `outer.inner`, strings unquoted, null empty. The numbers keep their text (serde_json's
/// shortest round-trip form), so equal text is equal bits; parsing them to f64 with
/// serde_json would not be exact.
fn summary_fields(json: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut outer: Option<String> = None;
    for line in json.lines().map(str::trim) {
        if line.starts_with('}') {
            outer = None;
            continue;
        }
        let Some((key, value)) = line.split_once("\": ") else { continue };
        let key = key.trim_start_matches('"').to_owned();
        let value = value.trim_end_matches(',');
        if value == "{" {
            outer = Some(key);
            continue;
        }
        let name = outer.as_ref().map_or(key.clone(), |o| format!("{o}.{key}"));
        let text = if value == "null" { String::new() } else { value.trim_matches('"').to_owned() };
        out.push((name, text));
    }
    out
}

/// Runs `hevsim run` with `args` and checks that every figure of its summary.json equals
/// the sweep row's, as text (equal text, equal bits).
fn assert_row_equals_single_run(row: &BTreeMap<String, String>, args: &[&str], out: &Path) {
    let o = out.display().to_string();
    let cycle = wltc();
    let mut all = vec!["run", "--cycle", &cycle, "--stop", STOP, "--out", &o];
    all.extend_from_slice(args);
    let (ok, _, stderr) = hevsim(&all);
    assert!(ok, "{stderr}");
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    // The helper reads what serde_json parses.
    let parsed: serde_json::Value = serde_json::from_str(&json).unwrap();
    let fields = summary_fields(&json);
    assert!(fields.iter().all(|(k, _)| k.split('.').try_fold(&parsed, |v, k| v.get(k)).is_some()));
    let mut compared = 0;
    for (name, text) in fields {
        if name.starts_with("wall_time") {
            continue;
        }
        // A non-empty list (`warnings`) spans lines in the pretty file: the table holds it
        // as compact JSON.
        let text = if text == "[" { serde_json::to_string(&parsed[&name]).unwrap() } else { text };
        let column = if row.contains_key(&format!("summary.{name}")) { format!("summary.{name}") } else { name };
        assert_eq!(row.get(&column), Some(&text), "{column} of case {} vs hevsim run {args:?}", row["case"]);
        compared += 1;
    }
    assert!(compared > 40, "{compared} fields compared");
}

#[test]
fn a_grid_gives_one_row_per_case_equal_to_single_runs_and_a_bad_value_fails_alone() {
    let dir = scratch("grid");
    let d = design(
        &dir,
        "[set]\n\"hcu.strategy\" = 1\n[[grid]]\nname = \"plant.soc_init\"\nvalues = [0.5, 0.9]\n\
         [[grid]]\nname = \"style\"\nvalues = [\"eco\", \"normal\", \"sporty\"]\n",
    );
    let out = dir.join("out");
    let (ok, stdout, stderr) = hevsim(&["sweep", &d, "--out", &out.display().to_string(), "--jobs", "2"]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("6 cases: 6 run (0 failed)"), "{stdout}");
    // Plain progress lines off a terminal, one per case.
    assert_eq!(stderr.lines().filter(|l| l.trim_start().starts_with("case")).count(), 6, "{stderr}");
    let cases = std::fs::read_to_string(out.join("cases.csv")).unwrap();
    assert_eq!(cases.lines().count(), 7);
    assert!(cases.starts_with("case,cycle,step,plant.soc_init,style\n0,"), "{cases}");
    let rows = table(&out);
    assert_eq!(rows.len(), 6);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row["case"], i.to_string());
        assert_eq!(row["status"], "ok", "{row:?}");
        let soc = &row["plant.soc_init"];
        let style = &row["style"];
        assert_eq!(row["soc_initial"].parse::<f64>().unwrap(), soc.parse::<f64>().unwrap());
        let set_soc = format!("plant.soc_init={soc}");
        assert_row_equals_single_run(
            row,
            &["--strategy", "1", "--style", style, "--set", &set_soc],
            &dir.join(format!("run-{i}")),
        );
    }
    // The same design with a value out of the data file's range: that case fails with the
    // reason, the others finish.
    let d = design(&dir, "[[grid]]\nname = \"data.battery.capacity\"\nvalues = [19.4, 900.0, 30.0]\n");
    let out = dir.join("bad");
    let (ok, stdout, stderr) = hevsim(&["sweep", &d, "--out", &out.display().to_string(), "--jobs", "2"]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("3 cases: 3 run (1 failed)"), "{stdout}");
    let rows = table(&out);
    assert_eq!(rows.iter().map(|r| r["status"].as_str()).collect::<Vec<_>>(), ["ok", "failed", "ok"]);
    assert!(rows[1]["error"].contains("battery.capacity: 900 A.h is outside the plausible range"), "{:?}", rows[1]);
    assert_eq!(rows[1]["fuel_kg"], "");
    // The larger battery keeps more of its charge for the same drive: a data factor takes.
    let soc = |r: &BTreeMap<String, String>| r["soc_final"].parse::<f64>().unwrap();
    assert!(soc(&rows[2]) > soc(&rows[0]), "{} vs {}", soc(&rows[2]), soc(&rows[0]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_latin_hypercube_over_fmu_and_data_factors_equals_single_runs() {
    let dir = scratch("lhs");
    let d = design(
        &dir,
        "[lhs]\nsamples = 5\nseed = 2016\nfactors = [\n  { name = \"plant.soc_init\", min = 0.4, max = 0.9 },\n  \
         { name = \"data.battery.capacity\", min = 15.0, max = 30.0 },\n]\n",
    );
    let out = dir.join("out");
    let (ok, _, stderr) = hevsim(&["sweep", &d, "--out", &out.display().to_string()]);
    assert!(ok, "{stderr}");
    let rows = table(&out);
    assert_eq!(rows.len(), 5);
    // One sample in each fifth of each range.
    let mut fifths: Vec<usize> =
        rows.iter().map(|r| ((r["data.battery.capacity"].parse::<f64>().unwrap() - 15.0) / 3.0) as usize).collect();
    fifths.sort_unstable();
    assert_eq!(fifths, [0, 1, 2, 3, 4]);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row["status"], "ok", "{row:?}");
        let soc = format!("plant.soc_init={}", row["plant.soc_init"]);
        let cap = format!("data.battery.capacity={}", row["data.battery.capacity"]);
        assert_row_equals_single_run(row, &["--set", &soc, "--set", &cap], &dir.join(format!("run-{i}")));
        // Each case's data file is kept, with its capacity.
        let data = hev_data::VehicleData::from_file(&out.join(format!("data/case-{i:05}.toml"))).unwrap();
        assert_eq!(
            data.battery.capacity.value.to_string(),
            row["data.battery.capacity"].parse::<f64>().unwrap().to_string()
        );
    }
    // The same seed, the same cases.
    let again = dir.join("again");
    let (ok, _, stderr) = hevsim(&["sweep", &d, "--out", &again.display().to_string(), "--shard", "0/5"]);
    assert!(ok, "{stderr}");
    assert_eq!(std::fs::read(out.join("cases.csv")).unwrap(), std::fs::read(again.join("cases.csv")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn resume_after_a_kill_and_merged_shards_equal_the_whole_sweep() {
    let dir = scratch("resume");
    let d = design(&dir, "[[grid]]\nname = \"plant.soc_init\"\nvalues = [0.4, 0.5, 0.6, 0.7, 0.8, 0.9]\n");
    let whole = dir.join("whole");
    let (ok, _, stderr) = hevsim(&["sweep", &d, "--out", &whole.display().to_string(), "--jobs", "2"]);
    assert!(ok, "{stderr}");
    let expected = without_wall_times(table(&whole));
    assert_eq!(expected.len(), 6);

    // Killed once the first rows are in: the finished rows are on disk.
    let part = dir.join("part");
    let p = part.display().to_string();
    let mut child = Command::new(env!("CARGO_BIN_EXE_hevsim"))
        .args(["sweep", &d, "--out", &p, "--jobs", "1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    loop {
        let lines = std::fs::read_to_string(part.join("sweep.csv")).map(|t| t.lines().count()).unwrap_or(0);
        if lines >= 3 || started.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let kept = table(&part).len();
    assert!(kept >= 2, "{kept} rows after the kill ({status})");
    // A row cut short by the kill is dropped and rerun.
    std::fs::OpenOptions::new()
        .append(true)
        .open(part.join("sweep.csv"))
        .map(|mut f| {
            std::io::Write::write_all(&mut f, b"5,ok,,/x,0.0").unwrap();
        })
        .unwrap();
    // Without --resume an existing sweep is not overwritten.
    let (ok, _, stderr) = hevsim(&["sweep", &d, "--out", &p]);
    assert!(!ok && stderr.contains("--resume"), "{stderr}");
    let (ok, stdout, stderr) = hevsim(&["sweep", &d, "--out", &p, "--resume"]);
    assert!(ok, "{stderr}");
    if kept < 6 {
        assert!(stdout.contains(&format!("{kept} skipped")), "{stdout}");
    }
    assert_eq!(without_wall_times(table(&part)), expected);

    // Two shards, merged.
    let shards: Vec<String> = (0..2).map(|k| dir.join(format!("shard-{k}")).display().to_string()).collect();
    for (k, s) in shards.iter().enumerate() {
        let (ok, stdout, stderr) = hevsim(&["sweep", &d, "--out", s, "--shard", &format!("{k}/2")]);
        assert!(ok, "{stderr}");
        assert!(stdout.contains("6 cases: 3 run"), "{stdout}");
    }
    let merged = dir.join("merged");
    let m = merged.display().to_string();
    let (ok, stdout, stderr) = hevsim(&["merge", &shards[0], &shards[1], "--out", &m]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("6 rows"), "{stdout}");
    assert_eq!(without_wall_times(table(&merged)), expected);
    assert_eq!(std::fs::read(merged.join("cases.csv")).unwrap(), std::fs::read(whole.join("cases.csv")).unwrap());
    assert!(merged.join("sweep.parquet").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn params_lists_fmu_parameters_and_data_entries_and_unknown_names_get_suggestions() {
    let (ok, stdout, stderr) = hevsim(&["params"]);
    assert!(ok, "{stderr}");
    let line = |name: &str| stdout.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap_or("").to_owned();
    let cap = line("data.battery.capacity");
    assert!(cap.contains("19.4") && cap.contains("A.h") && cap.contains("[1, 500]") && cap.contains("Q_nom"), "{cap}");
    let soc = line("plant.soc_init");
    assert!(soc.contains("[0.0, 1.0]") || soc.contains("[0, 1]"), "{soc}");
    assert!(line("hcu.strategy").contains("driveability controller"), "{}", line("hcu.strategy"));
    // Every data-file scalar is listed.
    let entries = hev_data::overrides::entries(hev_data::DEFAULT_TOML, "x").unwrap();
    for e in &entries {
        assert!(!line(&format!("data.{}", e.key)).is_empty(), "data.{} missing", e.key);
    }
    let (ok, _, stderr) =
        hevsim(&["run", "--stop", "1", "--set", "data.battery.capasity=29.1", "--out", "/tmp/hevsim-x"]);
    assert!(!ok && stderr.contains("nearest: data.battery.capacity"), "{stderr}");
    let (ok, _, stderr) =
        hevsim(&["run", "--stop", "1", "--set", "data.battery.capacity=0.01", "--out", "/tmp/hevsim-x"]);
    assert!(
        !ok && stderr.contains("battery.capacity: 0.01 A.h is outside the plausible range [1, 500] A.h"),
        "{stderr}"
    );
}

#[test]
fn run_with_a_data_entry_runs_both_fmus_on_the_changed_file() {
    let dir = scratch("run-data");
    let out = dir.join("out");
    let o = out.display().to_string();
    let (ok, _, stderr) =
        hevsim(&["run", "--cycle", &wltc(), "--stop", STOP, "--set", "data.battery.capacity=29.1", "--out", &o]);
    assert!(ok, "{stderr}");
    let data = hev_data::VehicleData::from_file(&out.join("hev_data.toml")).unwrap();
    assert_eq!(data.battery.capacity.value, 29.1);
    // The same run with the file given to both FMUs by hand is the same run.
    let file = format!("{}", std::path::absolute(out.join("hev_data.toml")).unwrap().display());
    let by_hand = dir.join("by-hand");
    let (ok, _, stderr) = hevsim(&[
        "run",
        "--cycle",
        &wltc(),
        "--stop",
        STOP,
        "--set",
        &format!("plant.param_file={file}"),
        "--set",
        &format!("hcu.param_file={file}"),
        "--out",
        &by_hand.display().to_string(),
    ]);
    assert!(ok, "{stderr}");
    let read = |d: &Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        v.as_object()
            .unwrap()
            .iter()
            .filter(|(k, _)| !k.starts_with("wall_time"))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect::<Vec<_>>()
    };
    assert_eq!(read(&out), read(&by_hand));
    // 29.1 A.h instead of 19.4: the same charge drawn is a smaller SOC drop.
    let (ok, _, _) =
        hevsim(&["run", "--cycle", &wltc(), "--stop", STOP, "--out", &dir.join("default").display().to_string()]);
    assert!(ok);
    let soc_drop = |d: &Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        v["soc_initial"].as_f64().unwrap() - v["soc_final"].as_f64().unwrap()
    };
    let ratio = soc_drop(&out) / soc_drop(&dir.join("default"));
    assert!((ratio - 19.4 / 29.1).abs() < 0.02, "{ratio}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_shipped_10_ms_capacity_sweep_burns_less_fuel_with_a_bigger_battery() {
    // data/designs/battery_capacity_10ms.toml, whole (2 x WLTC, 15 cases at the 10 ms step):
    // from SOC 0.9 a bigger battery carries more energy, so every style burns less fuel
    // (uncorrected) as the capacity grows; at every capacity the SOC-corrected fuel orders
    // the styles eco < normal < sporty (docs/driveability.md); every case follows the cycle.
    let dir = scratch("capacity");
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/designs/battery_capacity_10ms.toml");
    let (ok, _, err) = hevsim(&["sweep", file.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(ok, "{err}");
    let rows = table(&dir);
    assert_eq!(rows.len(), 15);
    let number = |r: &BTreeMap<String, String>, k: &str| -> f64 { r[k].parse().unwrap() };
    let at = |capacity: f64, style: &str| {
        rows.iter().find(|r| number(r, "data.battery.capacity") == capacity && r["style"] == style).unwrap()
    };
    for r in &rows {
        assert!(r["status"] == "ok" && r["cycle_followed"] == "true", "{r:?}");
        assert_eq!(r["communication_step_s"], "0.01");
    }
    let capacities = [10.0, 15.0, 19.4, 25.0, 30.0];
    for style in ["eco", "normal", "sporty"] {
        let fuel: Vec<f64> = capacities.iter().map(|&c| number(at(c, style), "fuel_l_per_100km")).collect();
        println!("{style}: fuel {fuel:.3?} l/100 km at {capacities:?} A.h");
        assert!(fuel.windows(2).all(|w| w[1] < w[0]), "{style}: {fuel:?}");
    }
    for c in capacities {
        let corrected: Vec<f64> =
            ["eco", "normal", "sporty"].iter().map(|s| number(at(c, s), "fuel_l_per_100km_soc_corrected")).collect();
        println!("{c} A.h: SOC-corrected eco / normal / sporty {corrected:.4?} l/100 km");
        // Eco at most normal within the 10 ms step's accuracy (0.2 % SOC-corrected, docs/master.md
        // "Coarser steps for studies"): at 10 A.h eco is 0.4 % below normal at 1 ms and within
        // 0.01 % of it at 10 ms. Sporty above both.
        assert!(corrected[0] < corrected[1] * 1.002 && corrected[1] < corrected[2], "{c} A.h: {corrected:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
