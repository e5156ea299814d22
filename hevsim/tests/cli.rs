//! The `hevsim` command line: `pcs` and `comfort` (no FMU needed), and argument errors.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

fn hevsim(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hevsim")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn cycle(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cycles").join(name).display().to_string()
}

#[test]
fn pcs_writes_a_schedule_that_ends_at_the_target() {
    let dir = std::env::temp_dir().join(format!("hevsim-cli-pcs-{}", std::process::id()));
    let d = dir.display().to_string();
    let (ok, stdout, stderr) =
        hevsim(&["pcs", "--cycle", &cycle("wltc_3b.csv"), "--soc-init", "0.5", "--soc-final", "0.5", "--out", &d]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("SOC start / target / end 0.5000 / 0.5000 / 0.4"), "{stdout}");
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(json.contains("\"steps\": 1800") && json.contains("\"soc_final_target\": 0.5"), "{json}");
    let csv = std::fs::read_to_string(dir.join("schedule.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "time,pcs_ice_on,pcs_soc_plan");
    assert_eq!(rows.len(), 1 + 1801, "one row per step start and the end");
    let last_soc: f64 = rows[1801].split(',').nth(2).unwrap().parse().unwrap();
    assert!((last_soc - 0.5).abs() <= 0.025, "{last_soc}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unreachable_targets_are_warnings_and_bad_arguments_clear_errors() {
    // One WLTC cannot use 0.9 -> 0.3 of a 6.7 kWh battery even fully electric: the plan is
    // written, with a warning naming the reachable end and the option that reaches it.
    let (ok, _, stderr) =
        hevsim(&["pcs", "--cycle", &cycle("wltc_3b.csv"), "--soc-init", "0.9", "--out", "/tmp/hevsim-x"]);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("too little energy") && stderr.contains("0.3951") && stderr.contains("--soc-final 0.40"),
        "{stderr}"
    );
    let (ok, _, stderr) = hevsim(&["run", "--cycle", "/nonexistent.csv"]);
    assert!(!ok && stderr.contains("/nonexistent.csv"), "{stderr}");
    let (ok, _, stderr) = hevsim(&["run", "--step", "0"]);
    assert!(!ok && stderr.contains("--step"), "{stderr}");
    let (ok, _, stderr) = hevsim(&["comfort", "/nonexistent.csv", "--column", "a", "--weighting", "Wk"]);
    assert!(!ok && stderr.contains("/nonexistent.csv"), "{stderr}");
}
