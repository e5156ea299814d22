//! The digital weightings against ISO 8041-1 Annex B (tests/data, see README there).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use hev_comfort::metrics::rms;
use hev_comfort::weighting::{Discretisation, Weighting, WeightingFilter, DEFAULT_RATE_HZ};

struct Row {
    weighting: Weighting,
    band: i32,
    f_hz: f64,
    factor: f64,
}

fn reference() -> Vec<Row> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/iso8041_annexB_weighting_factors.csv");
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                weighting: f[0].parse().unwrap(),
                band: f[1].parse().unwrap(),
                f_hz: f[2].parse().unwrap(),
                factor: f[3].parse().unwrap(),
            }
        })
        .collect()
}

/// Largest relative deviation (and its band frequency) of the digital response for bands up to fs/10.
fn max_deviation(w: Weighting, disc: Discretisation, fs: f64) -> (f64, f64) {
    let filt = WeightingFilter::with_discretisation(w, fs, disc).unwrap();
    let mut worst = (0.0f64, 0.0);
    for r in reference().iter().filter(|r| r.weighting == w && r.f_hz <= fs / 10.0 * (1.0 + 1e-9)) {
        let dev = filt.magnitude(r.f_hz) / r.factor - 1.0;
        if dev.abs() > worst.0.abs() {
            worst = (dev, r.f_hz);
        }
    }
    worst
}

#[test]
fn reference_file_covers_every_weighting() {
    let rows = reference();
    for w in Weighting::ALL {
        let n = rows.iter().filter(|r| r.weighting == w).count();
        assert!(n >= 21, "{w}: {n} bands");
    }
    assert!(rows.iter().any(|r| r.band == 0 && (r.f_hz - 1.0).abs() < 1e-12));
}

#[test]
fn analog_transfer_functions_reproduce_annex_b() {
    // The analogue product with the ISO 8041 parameters against the tabulated factors (4 digits).
    for r in reference() {
        let dev = r.weighting.analog_magnitude(r.f_hz) / r.factor - 1.0;
        assert!(dev.abs() < 1e-3, "{} band {} ({} Hz): {:+.4} %", r.weighting, r.band, r.f_hz, 100.0 * dev);
    }
}

#[test]
fn digital_response_within_2_percent_up_to_fs_over_10() {
    for w in Weighting::ALL {
        let (dev, f) = max_deviation(w, Discretisation::MatchedMagnitude, DEFAULT_RATE_HZ);
        let (dev_b, f_b) = max_deviation(w, Discretisation::Bilinear, DEFAULT_RATE_HZ);
        println!(
            "{w}: matched-magnitude max deviation {:+.3} % at {f} Hz; pre-warped bilinear {:+.3} % at {f_b} Hz",
            100.0 * dev,
            100.0 * dev_b
        );
        assert!(dev.abs() < 0.02, "{w}: {:+.3} % at {f} Hz", 100.0 * dev);
    }
}

#[test]
fn digital_response_other_rates() {
    // Not a requirement; documents the behaviour at 2 kHz and 500 Hz (bands up to fs/10).
    for fs in [2000.0, 500.0] {
        for w in Weighting::ALL {
            let (dev, f) = max_deviation(w, Discretisation::MatchedMagnitude, fs);
            println!("fs {fs} Hz, {w}: {:+.3} % at {f} Hz", 100.0 * dev);
            assert!(dev.abs() < 0.02, "fs {fs}, {w}: {:+.3} % at {f} Hz", 100.0 * dev);
        }
    }
}

#[test]
fn rate_too_low_is_an_error() {
    let e = WeightingFilter::new(Weighting::Wk, 150.0).unwrap_err().to_string();
    assert!(e.contains("too low"), "{e}");
    assert!(WeightingFilter::new(Weighting::Wk, 0.0).is_err());
    assert!(WeightingFilter::new(Weighting::Wf, 10.0).is_ok());
}

#[test]
fn names_parse() {
    for w in Weighting::ALL {
        assert_eq!(w.name().parse::<Weighting>().unwrap(), w);
    }
    assert_eq!("wk".parse::<Weighting>().unwrap(), Weighting::Wk);
    assert!("Wx".parse::<Weighting>().unwrap_err().to_string().contains("Wk"));
}

#[test]
fn sine_through_filter_gives_factor_over_sqrt2() {
    let fs = DEFAULT_RATE_HZ;
    let rows = reference();
    // (weighting, bands) — bands spread over each weighting's range, up to fs/10.
    let cases: &[(Weighting, &[i32])] = &[
        (Weighting::Wk, &[-4, 0, 5, 8, 12, 16, 20]),
        (Weighting::Wd, &[-4, 0, 3, 8, 15, 20]),
        (Weighting::Wb, &[-2, 4, 9, 14, 19]),
        (Weighting::Wc, &[-3, 2, 9, 16]),
        (Weighting::We, &[-3, 0, 6, 13]),
        (Weighting::Wj, &[-2, 6, 12, 18]),
        (Weighting::Wm, &[-1, 2, 10, 17]),
        (Weighting::Wf, &[-10, -8, -5, -2]),
    ];
    let mut worst = 0.0f64;
    for &(w, bands) in cases {
        for &band in bands {
            let r = rows.iter().find(|r| r.weighting == w && r.band == band).unwrap();
            let mut filt = WeightingFilter::new(w, fs).unwrap();
            // Settle for ~ 25 periods of the slowest stage, then measure over whole periods.
            let settle_s = (25.0 / w.params().f1).max(25.0 / r.f_hz);
            let periods = (20.0 * r.f_hz).ceil().max(10.0);
            let n_settle = (settle_s * fs) as usize;
            let n_meas = (periods / r.f_hz * fs).round() as usize;
            let x: Vec<f64> =
                (0..n_settle + n_meas).map(|i| (2.0 * std::f64::consts::PI * r.f_hz * i as f64 / fs).sin()).collect();
            let y = filt.filter(&x);
            let got = rms(&y[n_settle..]);
            let want = r.factor / std::f64::consts::SQRT_2;
            let dev = got / want - 1.0;
            worst = worst.max(dev.abs());
            assert!(dev.abs() < 0.02, "{w} band {band} ({} Hz): rms {got} vs {want} ({:+.3} %)", r.f_hz, 100.0 * dev);
        }
    }
    println!("sine test: worst deviation {:.3} %", 100.0 * worst);
}

#[test]
fn priming_removes_the_step_of_an_offset() {
    let fs = DEFAULT_RATE_HZ;
    let x: Vec<f64> = (0..20_000).map(|i| (2.0 * std::f64::consts::PI * 5.0 * i as f64 / fs).sin()).collect();
    let offset: Vec<f64> = x.iter().map(|v| v + 9.81).collect();
    for w in Weighting::ALL {
        let plain = WeightingFilter::new(w, fs).unwrap().filter(&x);
        let primed = WeightingFilter::new(w, fs).unwrap().filter_primed(&offset);
        let diff = plain.iter().zip(&primed).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-9, "{w}: {diff}");
        // Without priming the offset's step response shows.
        let raw = WeightingFilter::new(w, fs).unwrap().filter(&offset);
        let diff_raw = plain.iter().zip(&raw).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff_raw > 1e-3, "{w}: {diff_raw}");
    }
}
