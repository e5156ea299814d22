//! Tip-in metrics on synthetic responses with known delay and overshoot.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::too_many_arguments)]

use hev_comfort::tip_in::{tip_in_metrics, TipInConfig};
use std::f64::consts::PI;

const DT: f64 = 0.001;

/// Unit step response of ω²/(s² + 2ζωs + ω²) and its derivative.
fn step2(t: f64, zeta: f64, wn: f64) -> (f64, f64) {
    if t <= 0.0 {
        return (0.0, 0.0);
    }
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let e = (-zeta * wn * t).exp();
    let y = 1.0 - e * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
    let dy = e * wn * wn / wd * (wd * t).sin();
    (y, dy)
}

struct Case {
    t: Vec<f64>,
    a: Vec<f64>,
    p: Vec<f64>,
}

fn case(a0: f64, da: f64, t_pedal: f64, delay: f64, zeta: f64, wn: f64, pedal_to: f64, t_end: f64) -> Case {
    let n = (t_end / DT).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * DT).collect();
    let a = t.iter().map(|&x| a0 + da * step2(x - t_pedal - delay, zeta, wn).0).collect();
    let p = t.iter().map(|&x| if x >= t_pedal { pedal_to } else { 0.2 }).collect();
    Case { t, a, p }
}

fn near(got: Option<f64>, want: f64, tol: f64, what: &str) {
    let g = got.unwrap_or_else(|| panic!("{what}: none"));
    assert!((g - want).abs() <= tol, "{what}: got {g}, want {want}");
}

#[test]
fn underdamped_tip_in() {
    let (a0, da, t_pedal, delay, zeta, wn) = (0.2, 2.0, 1.0, 0.15, 0.3, 2.0 * PI * 2.0);
    let c = case(a0, da, t_pedal, delay, zeta, wn, 1.0, 8.0);
    let m = tip_in_metrics(&c.t, &c.a, &c.p, &TipInConfig::default()).unwrap();
    assert_eq!(m.direction, 1.0);
    assert!((m.t0_s - t_pedal).abs() < 1e-9);
    assert!((m.a0 - a0).abs() < 1e-9 && (m.a_ss - (a0 + da)).abs() < 1e-3, "{m:?}");
    let wd = wn * (1.0f64 - zeta * zeta).sqrt();
    let mp = (-PI * zeta / (1.0f64 - zeta * zeta).sqrt()).exp();
    // Response delay: dead time + time to 10 % of the step (bisection on the analytic response).
    let t10 = {
        let (mut lo, mut hi) = (0.0, PI / wd);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if step2(mid, zeta, wn).0 < 0.1 {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo
    };
    near(m.response_delay_s, delay + t10, 2e-3, "response delay");
    near(m.first_peak, da * (1.0 + mp), 1e-3, "first peak");
    near(m.first_peak_time_s, delay + PI / wd, 2e-3, "first peak time");
    near(m.overshoot, mp, 1e-3, "overshoot");
    near(m.first_minimum, da * (1.0 - mp * mp), 1e-3, "first minimum");
    near(m.first_minimum_time_s, delay + 2.0 * PI / wd, 2e-3, "first minimum time");
    near(m.peak_to_peak, da * (mp + mp * mp), 2e-3, "peak-to-peak");
    // Maximum jerk: maximum of da·ẏ, at tan(ωd t) = ωd/(ζωn).
    let tj = (wd / (zeta * wn)).atan() / wd;
    let jmax = da * step2(tj, zeta, wn).1;
    assert!((m.jerk_max - jmax).abs() < 0.01 * jmax, "jerk max {} vs {jmax}", m.jerk_max);
    assert!(m.jerk_mean.unwrap() > 0.0 && m.jerk_mean.unwrap() < jmax);
    assert_eq!(m.sag, 0.0, "an underdamped rise has no sag");
}

#[test]
fn tip_out_is_mirrored() {
    let (zeta, wn) = (0.4, 2.0 * PI * 3.0);
    let c = case(1.0, -1.5, 0.5, 0.1, zeta, wn, 0.0, 5.0);
    let m = tip_in_metrics(&c.t, &c.a, &c.p, &TipInConfig::default()).unwrap();
    let mp = (-PI * zeta / (1.0f64 - zeta * zeta).sqrt()).exp();
    assert_eq!(m.direction, -1.0);
    assert!((m.delta_a + 1.5).abs() < 1e-3);
    near(m.first_peak, 1.5 * (1.0 + mp), 2e-3, "first peak (magnitude)");
    near(m.overshoot, mp, 2e-3, "overshoot");
    assert!(m.jerk_max > 0.0 && m.jerk_mean.unwrap() < 0.0);
}

#[test]
fn overdamped_has_no_peak_and_kickdown_sag_is_found() {
    // First-order lag (T = 0.4 s) after 0.2 s dead time: no peak, no sag; delay = 0.2 + T·ln(1/0.9),
    // rise time 10–90 % = T·ln 9.
    let n = 10001;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * DT).collect();
    let a: Vec<f64> = t.iter().map(|&x| if x > 1.2 { 1.0 - (-(x - 1.2) / 0.4).exp() } else { 0.0 }).collect();
    let p: Vec<f64> = t.iter().map(|&x| if x >= 1.0 { 1.0 } else { 0.0 }).collect();
    let m = tip_in_metrics(&t, &a, &p, &TipInConfig::default()).unwrap();
    assert!(m.first_peak.is_none() && m.peak_to_peak.is_none() && m.sag == 0.0, "{m:?}");
    near(m.response_delay_s, 0.2 + 0.4 * (1.0f64 / 0.9).ln(), 2e-3, "response delay");
    near(m.rise_time_s, 0.4 * 9.0f64.ln(), 2e-3, "rise time");
    near(m.jerk_mean, 0.8 / (0.4 * 9.0f64.ln()), 0.01, "mean jerk");
    assert!((m.jerk_max - 1.0 / 0.4).abs() < 0.01, "jerk max {}", m.jerk_max);

    // Kickdown: a quick 0.5 m/s² response, a dip of 0.3 m/s² during the shift, then 3 m/s².
    let n = 8001;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * DT).collect();
    let a: Vec<f64> = t
        .iter()
        .map(|&x| {
            let first = 0.5 * step2(x - 1.1, 0.7, 2.0 * PI * 4.0).0;
            let dip = -0.3 * (-(((x - 1.6) / 0.12).powi(2))).exp();
            let main = 3.0 * step2(x - 1.9, 0.8, 2.0 * PI * 1.5).0;
            first + dip + main
        })
        .collect();
    let p: Vec<f64> = t.iter().map(|&x| if x >= 1.0 { 1.0 } else { 0.1 }).collect();
    let m = tip_in_metrics(&t, &a, &p, &TipInConfig::default()).unwrap();
    assert!(m.sag > 0.25 && m.sag < 0.35, "sag {}", m.sag);
    near(m.sag_time_s, 0.6, 0.05, "sag time");
    // A stricter pedal threshold finds no event.
    let cfg = TipInConfig { pedal_threshold: 2.0, ..TipInConfig::default() };
    assert!(tip_in_metrics(&t, &a, &p, &cfg).is_err());
}

#[test]
fn bad_input() {
    assert!(tip_in_metrics(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], &TipInConfig::default()).is_err());
    assert!(tip_in_metrics(&[0.0, 1.0, 2.0], &[0.0; 3], &[0.0; 2], &TipInConfig::default()).is_err());
    assert!(tip_in_metrics(&[0.0, 1.0, 1.0], &[0.0; 3], &[0.0, 1.0, 1.0], &TipInConfig::default()).is_err());
}
