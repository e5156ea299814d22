//! The metrics on analytic signals.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use hev_comfort::metrics::{self, AxisFactors};
use std::f64::consts::{PI, SQRT_2};

const FS: f64 = 1000.0;

fn sine(a: f64, f: f64, t_s: f64) -> Vec<f64> {
    (0..(t_s * FS).round() as usize).map(|i| a * (2.0 * PI * f * i as f64 / FS).sin()).collect()
}

fn close(got: f64, want: f64, rel: f64) {
    assert!((got - want).abs() <= rel * want.abs().max(1e-300), "got {got}, want {want}");
}

#[test]
fn constant_signal() {
    let x = vec![0.7; 5000];
    close(metrics::rms(&x), 0.7, 1e-12);
    close(metrics::crest_factor(&x), 1.0, 1e-12);
    // VDV of a constant: a·T^(1/4).
    close(metrics::vdv(&x, FS), 0.7 * 5.0f64.powf(0.25), 1e-12);
    assert_eq!(metrics::rms(&[]), 0.0);
    assert_eq!(metrics::crest_factor(&[0.0; 10]), 0.0);
}

#[test]
fn sine_rms_vdv_crest() {
    let (a, f, t) = (1.3, 5.0, 8.0); // whole periods
    let x = sine(a, f, t);
    close(metrics::rms(&x), a / SQRT_2, 1e-9);
    // ∫ sin⁴ = 3T/8 → VDV = A·(3T/8)^(1/4).
    close(metrics::vdv(&x, FS), a * (3.0 * t / 8.0).powf(0.25), 1e-9);
    close(metrics::crest_factor(&x), SQRT_2, 1e-6);
    close(metrics::peak(&x), a, 1e-6);
}

#[test]
fn running_rms_of_a_step() {
    // a(t) = A from t = 0: a_wτ(t) = A·√(1 − e^{−t/τ}).
    let a = 2.0;
    let x = vec![a; 6000];
    for tau in [metrics::TAU_SLOW_S, metrics::TAU_FAST_S] {
        let r = metrics::running_rms(&x, FS, tau);
        for &i in &[10usize, 125, 500, 1000, 3000, 5999] {
            let t = (i + 1) as f64 / FS;
            close(r[i], a * (1.0 - (-t / tau).exp()).sqrt(), 1e-9);
        }
        close(metrics::running_rms_max(&x, FS, tau), a * (1.0 - (-6.0 / tau).exp()).sqrt(), 1e-9);
    }
    // The fast average reaches 63 % of the mean square after 0.125 s, the slow after 1 s.
    let fast = metrics::running_rms(&x, FS, 0.125);
    close(fast[124].powi(2), a * a * (1.0 - (-1.0f64).exp()), 1e-9);
}

#[test]
fn running_rms_of_a_sine_settles_at_rms_and_mtvv_of_a_burst() {
    let x = sine(1.0, 10.0, 10.0);
    let r = metrics::running_rms(&x, FS, 1.0);
    // After 10 τ the ripple is small (of order 1/(4π f τ)).
    close(r[r.len() - 1], 1.0 / SQRT_2, 0.02);
    // A 0.5 s burst in silence: MTVV below the burst's rms, a_wF_max above a_wS_max (fast ripple
    // of the mean square ~ 1/(4π f τ) = 6 %, i.e. ~3 % on the r.m.s.).
    let mut burst = vec![0.0; 3000];
    burst.extend(sine(1.0, 10.0, 0.5));
    burst.extend(vec![0.0; 3000]);
    let (mtvv, fmax) = (metrics::mtvv(&burst, FS), metrics::running_rms_max(&burst, FS, 0.125));
    let m = metrics::metrics(&burst, FS);
    assert_eq!(m.mtvv, mtvv);
    assert_eq!(m.a_ws_max, mtvv);
    assert!(mtvv < fmax && fmax < 1.0 / SQRT_2 * 1.05, "mtvv {mtvv}, a_wF_max {fmax}");
    // a_wS max = rms·√(1 − e^{−0.5}) at the end of the burst (within the ripple).
    close(mtvv, (1.0 / SQRT_2) * (1.0 - (-0.5f64).exp()).sqrt(), 0.03);
    close(m.duration_s, 6.5, 1e-12);
}

#[test]
fn vector_sum_of_known_axes() {
    close(metrics::vector_sum(3.0, 4.0, 12.0, AxisFactors::COMFORT_SEAT), 13.0, 1e-12);
    close(metrics::vector_sum(1.0, 1.0, 1.0, AxisFactors::HEALTH_SEATED), (1.96f64 * 2.0 + 1.0).sqrt(), 1e-12);
    close(metrics::vector_sum(0.0, 0.0, 2.0, AxisFactors::COMFORT_SEAT_BACK), 0.8, 1e-12);
    close(metrics::vector_sum(1.0, 0.0, 0.0, AxisFactors::default()), 1.0, 1e-12);
    close(metrics::vdv_sum(1.0, 1.0, 1.0, AxisFactors::COMFORT_SEAT), 3.0f64.powf(0.25), 1e-12);
}
