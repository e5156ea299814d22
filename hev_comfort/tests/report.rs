//! CSV reading, resampling and the comfort report.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use hev_comfort::csv::{parse_column, resample, TimeSeries};
use hev_comfort::weighting::Weighting;
use hev_comfort::{cli, comfort_report};
use std::f64::consts::{PI, SQRT_2};
use std::path::PathBuf;

fn tmp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hev_comfort_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn parse_errors_name_file_and_line() {
    let e = parse_column("time,a\n0,1\n0.1,x\n", "a", "f.csv").unwrap_err().to_string();
    assert!(e.starts_with("f.csv:3:") && e.contains("'x'"), "{e}");
    let e = parse_column("time,a\n0,1\n0.1\n", "a", "f.csv").unwrap_err().to_string();
    assert!(e.starts_with("f.csv:3:"), "{e}");
    let e = parse_column("time,a\n0,1\n0,2\n", "a", "f.csv").unwrap_err().to_string();
    assert!(e.starts_with("f.csv:3:") && e.contains("does not increase"), "{e}");
    let e = parse_column("time,a\n0,1\n", "b", "f.csv").unwrap_err().to_string();
    assert!(e.starts_with("f.csv:1:") && e.contains("columns: time, a"), "{e}");
    let ts = parse_column("# comment\ntime, a ,b\n\n0,1,5\n0.5,2,6\n", "b", "f.csv").unwrap();
    assert_eq!(ts.t, vec![0.0, 0.5]);
    assert_eq!(ts.x, vec![5.0, 6.0]);
}

#[test]
fn resampling() {
    let ts = TimeSeries { name: "a".into(), t: vec![0.0, 0.001, 0.002], x: vec![1.0, 2.0, 3.0] };
    assert_eq!(resample(&ts, 1000.0).unwrap(), vec![1.0, 2.0, 3.0]);
    let ts = TimeSeries { name: "a".into(), t: vec![0.0, 0.01, 0.02], x: vec![0.0, 1.0, 0.0] };
    let r = resample(&ts, 1000.0).unwrap();
    assert_eq!(r.len(), 21);
    assert!((r[5] - 0.5).abs() < 1e-12 && (r[10] - 1.0).abs() < 1e-12 && r[20].abs() < 1e-12);
    assert!(resample(&ts, 0.0).is_err());
}

#[test]
fn report_of_a_sine_file() {
    // 8 Hz sine, amplitude 1 m/s², 40 s at 1 kHz; Wk factor at 7.9433 Hz = 1.037.
    let f = 7.9433;
    let sine_csv = |dt: f64| {
        let mut text = String::from("time,v,a_seat_x\n");
        for i in 0..=(40.0 / dt).round() as usize {
            let t = i as f64 * dt;
            text.push_str(&format!("{t},{},{}\n", 3.0, (2.0 * PI * f * t).sin()));
        }
        text
    };
    let p = tmp("sine.csv", &sine_csv(0.001));
    let r = comfort_report(&p, "a_seat_x", Weighting::Wk, None).unwrap();
    assert_eq!(r.samples, 40001);
    assert!((r.duration_s - 40.001).abs() < 1e-9);
    let want = 1.037 / SQRT_2;
    assert!((r.a_wt / want - 1.0).abs() < 0.02, "a_wT {} vs {want}", r.a_wt);
    assert!((r.a_ws_max / want - 1.0).abs() < 0.03, "a_wS_max {}", r.a_ws_max);
    assert!(r.a_wf_max >= r.a_ws_max);
    assert_eq!(r.mtvv, r.a_ws_max);
    // The filter starts at rest: the switch-on transient of the sine raises the peak above A·1.037
    // (crest factor √2 of the steady sine, ~1.5 with the transient).
    assert!(r.crest_factor > SQRT_2 && r.crest_factor < 1.6, "crest {}", r.crest_factor);
    let vdv = 1.037 * (3.0 * 40.0 / 8.0f64).powf(0.25);
    assert!((r.vdv / vdv - 1.0).abs() < 0.02, "vdv {} vs {vdv}", r.vdv);
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    for k in ["a_wT", "a_wS_max", "a_wF_max", "mtvv", "vdv", "crest_factor", "duration_s"] {
        assert!(json[k].is_number(), "{k} missing in {json}");
    }

    // The command-line entry.
    let args: Vec<String> =
        [p.to_str().unwrap(), "--column", "a_seat_x", "--weighting", "Wd", "--rate", "500"].map(String::from).to_vec();
    let out: serde_json::Value = serde_json::from_str(&cli(&args).unwrap()).unwrap();
    assert_eq!(out["weighting"], "Wd");
    assert_eq!(out["rate_hz"], 500.0);
    let e = cli(&[p.to_str().unwrap().to_string(), "--weighting".into(), "Wk".into()]).unwrap_err().to_string();
    assert!(e.contains("--column") && e.contains("usage"), "{e}");
    // The same signal sampled at 100 Hz: linear interpolation to 1 kHz attenuates 8 Hz by about 2 %
    // (documented in docs/comfort.md).
    let p100 = tmp("sine100.csv", &sine_csv(0.01));
    let r100 = comfort_report(&p100, "a_seat_x", Weighting::Wk, None).unwrap();
    let att = r100.a_wt / r.a_wt - 1.0;
    println!("100 Hz file, linear interpolation: a_wT {:+.2} %", 100.0 * att);
    assert!(att < 0.0 && att > -0.03, "{att}");
    // At 10 Hz (the master's default results.csv) the file is refused, with the way out.
    let p10 = tmp("sine10.csv", &sine_csv(0.1));
    let e = comfort_report(&p10, "a_seat_x", Weighting::Wk, None).unwrap_err().to_string();
    assert!(e.contains("sine10.csv: sampled at 10.000 Hz") && e.contains("--output-interval 0.01"), "{e}");
    // A constant offset (gravity in z) does not change the metrics: the filter starts primed.
    let mut text = String::from("time,a_z\n");
    for i in 0..=40_000 {
        let t = i as f64 * 0.001;
        text.push_str(&format!("{t},{}\n", 9.81 + (2.0 * PI * f * t).sin()));
    }
    let pz = tmp("offset.csv", &text);
    let rz = comfort_report(&pz, "a_z", Weighting::Wk, None).unwrap();
    assert!((rz.a_wt - r.a_wt).abs() < 1e-9 && (rz.a_wf_max - r.a_wf_max).abs() < 1e-9, "{rz:?}");
    let e = comfort_report(&p, "nope", Weighting::Wk, None).unwrap_err().to_string();
    assert!(e.contains("sine.csv:1:"), "{e}");
}
