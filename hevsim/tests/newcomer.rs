//! Issue #19, the first hour without traps: each trap on the command a user would type
//! (`hevsim run`, `pcs`, `plot`), through the FMUs (release build; `scripts/build-fmus`
//! first).

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cycle(name: &str) -> String {
    root().join("cycles").join(name).display().to_string()
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hevsim-newcomer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

struct Outcome {
    ok: bool,
    stdout: String,
    stderr: String,
}

fn hevsim(args: &[&str]) -> Outcome {
    let fmu = root().join("target").join("fmu");
    assert!(fmu.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first");
    let out = Command::new(env!("CARGO_BIN_EXE_hevsim")).args(args).env("HEVSIM_FMU_DIR", &fmu).output().unwrap();
    Outcome {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The default data file with the battery capacity replaced.
fn data_with_capacity(dir: &Path, capacity: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join("data").join("hev_default.toml")).unwrap();
    let changed = text.replacen("capacity = { value = 19.4,", &format!("capacity = {{ value = {capacity},"), 1);
    assert_ne!(text, changed, "data/hev_default.toml: battery capacity entry not found");
    let path = dir.join("bigger_battery.toml");
    std::fs::write(&path, changed).unwrap();
    path
}

#[test]
fn soc_correction_uses_the_battery_the_plant_ran_with() {
    // Item 1: 29.1 A.h instead of 19.4 A.h, by --set and by a data file given with --data.
    let dir = scratch("battery");
    let file = data_with_capacity(&dir, 29.1);
    let mut energies = Vec::new();
    for (name, extra) in [
        ("default", vec![]),
        ("set", vec!["--set", "bat_capacity=29.1"]),
        ("data", vec!["--data", file.to_str().unwrap()]),
    ] {
        let out = dir.join(name);
        let mut args = vec!["run", "--stop", "60", "--out", out.to_str().unwrap()];
        args.extend(extra);
        let r = hevsim(&args);
        assert!(r.ok, "{}", r.stderr);
        let s = summary(&out);
        let e = s["battery_energy_nominal_j"].as_f64().unwrap();
        // The correction, recomputed by hand from the fields: fuel + ΔSOC·E / (0.35·H_u).
        let fuel_kg = s["fuel_kg"].as_f64().unwrap();
        let dsoc = s["soc_initial"].as_f64().unwrap() - s["soc_final"].as_f64().unwrap();
        let corrected_kg = fuel_kg + dsoc * e / (0.35 * 42.7e6);
        let per_100km = corrected_kg / 745.0 * 1000.0 / (s["distance_m"].as_f64().unwrap() / 1e5);
        let got = s["fuel_l_per_100km_soc_corrected"].as_f64().unwrap();
        assert!((got - per_100km).abs() <= 1e-9 * per_100km.abs().max(1.0), "{name}: {got} vs {per_100km}");
        energies.push(e);
    }
    // Default: 6.70 kWh (data file); 29.1 A.h scales it by 29.1 / 19.4 = 1.5, both ways.
    assert!((energies[0] / 3.6e6 - 6.70).abs() < 0.01, "{energies:?}");
    assert!((energies[1] / energies[0] - 1.5).abs() < 1e-12, "{energies:?}");
    assert_eq!(energies[1], energies[2]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn both_fmus_read_one_data_file() {
    // Item 2: param_file for one FMU only, or two different files: refused, naming both.
    let dir = scratch("data");
    let file = data_with_capacity(&dir, 29.1);
    let f = file.to_str().unwrap();
    let out = dir.join("x");
    let o = out.to_str().unwrap();
    let r = hevsim(&["run", "--stop", "1", "--out", o, "--set", &format!("plant.param_file={f}")]);
    assert!(
        !r.ok && r.stderr.contains("the controller the default data") && r.stderr.contains("--data FILE"),
        "{}",
        r.stderr
    );
    let r = hevsim(&["run", "--stop", "1", "--out", o, "--data", f, "--set", "hcu.param_file=/elsewhere.toml"]);
    assert!(!r.ok && r.stderr.contains("/elsewhere.toml"), "{}", r.stderr);
    // param_file without a prefix is --data: both FMUs, and the run goes.
    let r = hevsim(&["run", "--stop", "1", "--out", o, "--set", &format!("param_file={f}")]);
    assert!(r.ok, "{}", r.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_plant_only_override_is_a_warning_naming_the_entry_for_both() {
    // Item 2's trap through an FMU parameter: the plant applies whatever the controller
    // commands, so a plant-only battery limit would change nothing the user sees.
    let dir = scratch("plant-only");
    let o = dir.to_str().unwrap();
    let r = hevsim(&["run", "--stop", "1", "--set", "bat_power_discharge_max=60000", "--out", o]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stderr.contains("warning: bat_power_discharge_max=60000 changes the plant only"), "{}", r.stderr);
    assert!(r.stderr.contains("set data.battery.power_discharge_max=60000 to change both FMUs"), "{}", r.stderr);
    let s = summary(&dir);
    assert!(s["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("changes the plant only")));
    // The data-file entry changes both FMUs: no warning.
    let r = hevsim(&["run", "--stop", "1", "--set", "data.battery.power_discharge_max=60000", "--out", o]);
    assert!(r.ok && !r.stderr.contains("warning"), "{}", r.stderr);
    // A sweep over the plant-only override carries the warning in its table too.
    let design = dir.join("design.toml");
    let cycle = cycle("wltc_3b.csv");
    std::fs::write(
        &design,
        format!(
            "cycle = \"{cycle}\"\nstop = 1.0\n[[grid]]\nname = \"plant.bat_power_discharge_max\"\nvalues = [60000.0]\n"
        ),
    )
    .unwrap();
    let sweep = dir.join("sweep");
    let r = hevsim(&["sweep", design.to_str().unwrap(), "--out", sweep.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    let table = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    assert!(table.contains("changes the plant only"), "{table}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn style_under_strategy_0_is_a_warning() {
    // Item 3.
    let dir = scratch("style");
    let help = hevsim(&["run", "--help"]);
    let words: Vec<&str> = help.stdout.split_whitespace().collect();
    assert!(
        help.ok && words.join(" ").contains("Strategy 0 (the initial layout) has no driving styles"),
        "{}",
        help.stdout
    );
    let r = hevsim(&["run", "--stop", "1", "--style", "sporty", "--out", dir.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stderr.contains("warning: --style sporty is ignored: strategy 0"), "{}", r.stderr);
    let s = summary(&dir);
    assert_eq!(s["style"], "sporty (ignored by strategy 0)");
    assert!(s["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("--style sporty")));
    // Strategy 1 uses the style: no warning.
    let r = hevsim(&["run", "--stop", "1", "--strategy", "1", "--style", "sporty", "--out", dir.to_str().unwrap()]);
    assert!(r.ok && !r.stderr.contains("warning"), "{}", r.stderr);
    assert!(summary(&dir)["warnings"].as_array().unwrap().is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn seat_metrics_left_out_at_a_coarse_step_say_why() {
    // ISO 2631-1's Wd and Wk are band-limited to 100 Hz: at 5 ms (200 Hz) and above the
    // filters refuse the rate, and summary.json, the report and the terminal say so.
    let dir = scratch("coarse");
    let out = dir.to_str().unwrap();
    let r = hevsim(&["run", "--stop", "2", "--step", "0.005", "--out", out]);
    assert!(r.ok, "{}", r.stderr);
    let s = summary(&dir);
    assert!(s["seat_x_wd"].is_null() && s["seat_z_wk"].is_null(), "{s}");
    let warnings: Vec<&str> = s["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    for axis in ["x, Wd", "z, Wk"] {
        let w = warnings.iter().find(|w| w.contains(&format!("seat comfort metrics ({axis}) not computed")));
        assert!(w.is_some_and(|w| w.contains("0.005 s") && w.contains("200 Hz")), "{warnings:?}");
    }
    for axis in ["x, Wd", "z, Wk"] {
        assert!(r.stderr.contains(&format!("warning: seat comfort metrics ({axis}) not computed")), "{}", r.stderr);
    }
    assert!(r.stdout.contains("not computed (communication step of 5 ms or more; see the warnings)"), "{}", r.stdout);
    // Just below the limit both are computed, without a warning.
    let r = hevsim(&["run", "--stop", "2", "--step", "0.004", "--out", out]);
    assert!(r.ok && !r.stderr.contains("warning"), "{}", r.stderr);
    let s = summary(&dir);
    assert!(s["seat_x_wd"]["a_wT"].is_f64() && s["seat_z_wk"]["a_wT"].is_f64(), "{s}");
    assert!(s["warnings"].as_array().unwrap().is_empty(), "{s}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fmu_warnings_reach_the_user_and_errors_quote_the_fmu() {
    // Item 4: one WLTC cannot use the battery from 0.9 down to 0.3 (all-electric ends near
    // 0.395): the HCU warns at initialisation.
    let dir = scratch("warnings");
    let r = hevsim(&[
        "run",
        "--cycle",
        &cycle("wltc_3b.csv"),
        "--strategy",
        "2",
        "--stop",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stderr.contains("warning: hcu: PCS over 'wltc_3b'") && r.stderr.contains("too little energy"),
        "{}",
        r.stderr
    );
    let w = summary(&dir)["warnings"].as_array().unwrap().clone();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].as_str().unwrap().contains("0.3951"), "{w:?}");
    // A refused value: the FMU's reason, not only the status.
    let r = hevsim(&["run", "--stop", "1", "--set", "soc_init=2", "--out", dir.to_str().unwrap()]);
    assert!(
        !r.ok && r.stderr.contains("fmi2SetReal failed") && r.stderr.contains("above the maximum 1 of 'soc_init'"),
        "{}",
        r.stderr
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pcs_gives_the_hcus_verdict() {
    // Item 5: 2 x WLTC at the defaults (64 points) ends a grid cell high: a warning naming
    // the end and the options, the plan is written. Item 10: the readable summary.
    let dir = scratch("pcs");
    let r = hevsim(&["pcs", "--cycle", &cycle("wltc_3b_twice.csv"), "--out", dir.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stderr.contains("warning: the planned SOC ends at 0.3321") && r.stderr.contains("raise --grid"),
        "{}",
        r.stderr
    );
    for row in ["SOC start / target / end 0.9000 / 0.3000 / 0.3321", "planned fuel", "ICE starts", "DP objective J_0"] {
        assert!(r.stdout.contains(row), "{row}: {}", r.stdout);
    }
    let s = summary(&dir);
    // One list of warnings under the key a run's summary.json uses too.
    let w = s["warnings"].as_array().unwrap();
    assert!(w.len() == 1 && w[0].as_str().unwrap().contains("--soc-final 0.34"), "{w:?}");
    assert!(s.get("warning").is_none());
    assert_eq!(s["steps"], 3600);
    assert!(dir.join("schedule.csv").is_file());
    // The advice works: 256 points reach the window, without a warning.
    let r = hevsim(&["pcs", "--cycle", &cycle("wltc_3b_twice.csv"), "--grid", "256", "--out", dir.to_str().unwrap()]);
    assert!(r.ok && !r.stderr.contains("warning"), "{}", r.stderr);
    assert!((summary(&dir)["final_soc"].as_f64().unwrap() - 0.3).abs() <= 0.025);
    assert_eq!(summary(&dir)["warnings"].as_array().map(Vec::len), Some(0));
    // Only a cycle the vehicle cannot drive is an error: 0 -> 60 m/s in 1 s.
    let bad = dir.join("impossible.csv");
    std::fs::write(&bad, "time_s,speed_mps,grade_rad,speed_limit_mps\n0,0,0,70\n1,60,0,70\n2,60,0,70\n").unwrap();
    let r = hevsim(&["pcs", "--cycle", bad.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(!r.ok && r.stderr.contains("cannot follow the cycle"), "{}", r.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_with_the_pcs_reports_its_plan() {
    // Item 10: planned fuel and final SOC of the plan the HCU follows (the same plan as
    // `hevsim pcs` from the same SOC and style), and the largest deviation from it.
    let dir = scratch("plan");
    let (run, plan) = (dir.join("run"), dir.join("plan"));
    let c = cycle("wltc_3b_low.csv");
    let r = hevsim(&["run", "--cycle", &c, "--strategy", "2", "--style", "normal", "--out", run.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.contains("PCS plan"), "{}", r.stdout);
    let r = hevsim(&["pcs", "--cycle", &c, "--style", "normal", "--out", plan.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    let (s, p) = (summary(&run), summary(&plan));
    let report = &s["pcs_plan"];
    assert!((report["fuel_planned_kg"].as_f64().unwrap() - p["fuel_kg"].as_f64().unwrap()).abs() < 1e-6, "{report}");
    assert!((report["final_soc_planned"].as_f64().unwrap() - p["final_soc"].as_f64().unwrap()).abs() < 1e-6);
    let deviation = report["soc_deviation_max"].as_f64().unwrap();
    assert!(deviation > 0.0 && deviation < 0.1, "{report}");
    let t = report["soc_deviation_max_time_s"].as_f64().unwrap();
    assert!(t > 0.0 && t <= 589.0, "{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_cycle_the_vehicle_cannot_follow_is_flagged() {
    // Item 6: UDDS with its speeds in km/h read as m/s (first 200 s).
    let dir = scratch("follow");
    let text = std::fs::read_to_string(cycle("udds.csv")).unwrap();
    let kmh: String = text
        .lines()
        .map(|l| match l.split(',').collect::<Vec<_>>().as_slice() {
            [t, v, rest @ ..] if v.parse::<f64>().is_ok() => {
                format!("{t},{},{}\n", v.parse::<f64>().unwrap() * 3.6, rest.join(","))
            }
            _ => format!("{l}\n"),
        })
        .collect();
    let bad = dir.join("udds_kmh.csv");
    std::fs::write(&bad, kmh).unwrap();
    let out = dir.join("bad");
    let r = hevsim(&["run", "--cycle", bad.to_str().unwrap(), "--stop", "200", "--out", out.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stderr.contains("did not follow the cycle"), "{}", r.stderr);
    let s = summary(&out);
    assert_eq!(s["cycle_followed"], false);
    let (e, t) = (s["speed_error_max_mps"].as_f64().unwrap(), s["speed_error_max_time_s"].as_f64().unwrap());
    assert!(e > 5.0 && t > 0.0 && t <= 200.0, "{e} at {t}");
    assert!(s["time_outside_speed_band_s"].as_f64().unwrap() > 1.0);
    // The same 200 s in m/s are followed.
    let out = dir.join("good");
    let r = hevsim(&["run", "--cycle", &cycle("udds.csv"), "--stop", "200", "--out", out.to_str().unwrap()]);
    assert!(r.ok && !r.stderr.contains("warning"), "{}", r.stderr);
    let s = summary(&out);
    assert_eq!(s["cycle_followed"], true);
    assert!(s["speed_band_excess_max_mps"].as_f64().unwrap() <= 0.0);
    // A manoeuvre has no cycle to follow.
    let out = dir.join("open");
    let r = hevsim(&["run", "--manoeuvre", "pedal-kick", "--stop", "2", "--out", out.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(summary(&out)["cycle_followed"], Value::Null);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn results_carry_the_cycle_and_the_ice_state_and_plot_draws_them() {
    // Items 8 and 9: target speed, speed limit, the plant's ICE state; the traces as SVG.
    let dir = scratch("results");
    let out = dir.join("run");
    let r =
        hevsim(&["run", "--cycle", &cycle("wltc_3b_extra_high.csv"), "--stop", "120", "--out", out.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&names[names.len() - 2..], ["v_cycle", "v_limit"]);
    let mut unique = names.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "one column per name");
    let col = |n: &str| names.iter().position(|x| *x == n).unwrap();
    let (v_cycle, v_limit, state, ice_on, fuel_rate) =
        (col("v_cycle"), col("v_limit"), col("ice_phase"), col("ice_on"), col("fuel_rate"));
    let cycle = hev_cycle::Cycle::from_csv_file(std::path::Path::new(&cycle("wltc_3b_extra_high.csv"))).unwrap();
    let mut states = [0usize; 4];
    for line in lines {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let s = cycle.sample(f[0]);
        assert_eq!((f[v_cycle], f[v_limit]), (s.speed.max(0.0), s.speed_limit.max(0.0)), "t = {}", f[0]);
        let st = f[state] as usize;
        states[st] += 1;
        // Fuel flows only while running; the HCU's ignition command is on while starting and
        // running (the plant's state follows it, so it may lag by one step).
        if f[fuel_rate] > 0.0 {
            assert_eq!(st, 2, "t = {}", f[0]);
        }
        if st == 0 {
            assert_eq!(f[ice_on], 0.0, "t = {}", f[0]);
        }
    }
    // The extra-high phase starts the ICE: every state but "stopping" at least; off first.
    assert!(states[0] > 0 && states[1] > 0 && states[2] > 0, "{states:?}");
    // hevsim plot: two different runs overlaid (the same segment under strategy 1 eco).
    let eco = dir.join("eco");
    let r = hevsim(&[
        "run",
        "--cycle",
        &crate::cycle("wltc_3b_extra_high.csv"),
        "--stop",
        "120",
        "--strategy",
        "1",
        "--style",
        "eco",
        "--out",
        eco.to_str().unwrap(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let svg = dir.join("traces.svg");
    let o = out.to_str().unwrap();
    let r =
        hevsim(&["plot", o, eco.to_str().unwrap(), "--columns", "v_veh,soc,ice_phase", "--out", svg.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("run v_cycle") && svg_text.contains("ice_phase"));
    assert!(svg_text.contains("eco soc"), "the second run is in the legend");
    assert_eq!(svg_text.matches("<polyline").count(), 2 * 4, "v_veh, v_cycle, soc, ice_phase per run");
    // The runs differ (strategy 1 runs the ICE elsewhere), the cycle's target speed does not:
    // more than four distinct traces, fewer than eight.
    let mut traces: Vec<&str> = svg_text.split("points=\"").skip(1).map(|p| p.split('"').next().unwrap()).collect();
    traces.sort_unstable();
    traces.dedup();
    assert!((5..8).contains(&traces.len()), "{} distinct traces", traces.len());
    let r = hevsim(&["plot", o, "--columns", "nope"]);
    assert!(!r.ok && r.stderr.contains("no run has a column 'nope'"), "{}", r.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn times_and_the_strategy_that_would_mislead_are_refused() {
    // A second newcomer's findings: a step that does not divide the run failed at its very
    // end (HWFET at 7 ms: "step to 765.002 goes past the stop time") or ended short
    // (10 s at 3 ms: 9.999 s); --stop NaN ran the whole cycle; --output-interval 0 wrote every
    // step; --set hcu.strategy ran one strategy and reported the other.
    let dir = scratch("refused");
    let out = dir.to_str().unwrap();
    let refused = |args: &[&str], says: &str| {
        let r = hevsim(&[&["run", "--out", out][..], args].concat());
        assert!(!r.ok && r.stderr.contains(says), "{args:?}: {}", r.stderr);
        assert!(!dir.join("results.csv").exists(), "{args:?}: nothing written");
    };
    refused(&["--stop", "10", "--step", "0.003"], "a communication step of 0.003 s does not divide the stop time 10 s");
    let hwfet = root().join("cycles").join("hwfet.csv");
    refused(&["--cycle", hwfet.to_str().unwrap(), "--step", "0.007"], "does not divide the stop time 765 s");
    refused(&["--stop", "NaN"], "--stop NaN: must be a positive time");
    refused(&["--stop", "-1"], "--stop -1: must be a positive time");
    refused(&["--stop", "2", "--output-interval", "0"], "--output-interval 0: must be a positive time");
    refused(&["--stop", "2", "--set", "hcu.strategy=1"], "use --strategy N instead");
    // Inputs the master writes every step would lose a --set value without a word.
    refused(&["--stop", "2", "--set", "plant.grade=0.2"], "an input the master sets every step from the drive cycle");
    refused(&["--stop", "2", "--set", "plant.em_torque_dem=100"], "from the other FMU's output 'em_torque_dem'");
    // A style set past --style is the style reported.
    let r = hevsim(&[
        "run",
        "--stop",
        "2",
        "--strategy",
        "1",
        "--style",
        "eco",
        "--set",
        "hcu.style_fixed=0.25",
        "--out",
        out,
    ]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(summary(&dir)["style"], "0.25");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_copied_program_says_whose_fmus_it_runs_and_nothing_passes_silently() {
    // A copy of the program away from target/ used the build tree's FMUs without a word.
    let dir = scratch("copied");
    let exe = dir.join("bin").join("hevsim");
    std::fs::create_dir_all(exe.parent().unwrap()).unwrap();
    std::fs::copy(env!("CARGO_BIN_EXE_hevsim"), &exe).unwrap();
    let out = Command::new(&exe).args(["params", "soc_init"]).env_remove("HEVSIM_FMU_DIR").output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success() && stdout.contains("plant.soc_init"), "{stdout}{stderr}");
    let build_tree = root().join("target").join("fmu");
    assert!(
        stderr.contains("warning: no FMUs beside this program: using")
            && stderr.contains(build_tree.file_name().unwrap().to_str().unwrap()),
        "{stderr}"
    );
    // A filter that matches nothing is an error, not an empty table.
    let r = hevsim(&["params", "zzzz"]);
    assert!(!r.ok && r.stderr.contains("no settable name contains 'zzzz'") && r.stdout.is_empty(), "{}", r.stdout);
    // An initial SOC outside the data file's usable range, met by the first getter.
    let out_dir = dir.join("run");
    let r = hevsim(&["run", "--stop", "1", "--set", "plant.soc_init=0.97", "--out", out_dir.to_str().unwrap()]);
    assert!(
        !r.ok
            && r.stderr.contains(
                "the initial values cannot be computed: soc_init 0.97 is outside the battery's usable range [0.3, 0.95]"
            ),
        "{}",
        r.stderr
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
