use super::*;

/// A small non-uniformly sampled cycle with grade and limit changes.
fn uneven() -> Cycle {
    Cycle::new(
        "uneven",
        vec![0.0, 0.5, 1.0, 3.0, 3.25, 7.0, 10.0],
        vec![0.0, 1.0 / 3.0, 2.5, 10.1, 10.0, 0.7, 0.0],
        vec![0.0, 0.0, 0.01, 0.03, -0.02, -0.02, 0.0],
        vec![13.9, 13.9, 13.9, 19.4, 19.4, 27.8, 27.8],
    )
    .unwrap()
}

/// 1 Hz, integer times (like the standard cycles).
fn one_hertz() -> Cycle {
    let speed = vec![0.0, 0.894094506, 2.1, 1.0 / 3.0, 7.7, 7.7, 0.0];
    let n = speed.len();
    Cycle::new("one_hertz", (0..n).map(|i| i as f64).collect(), speed, vec![0.0; n], vec![13.88888888888889; n])
        .unwrap()
}

/// xorshift64*: a deterministic pseudo-random sequence in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn interpolation_is_exact_at_the_samples() {
    for cycle in [uneven(), one_hertz()] {
        for i in 0..cycle.sample_count() {
            let s = cycle.sample(cycle.time()[i]);
            assert_eq!(s.speed, cycle.speed()[i], "{} sample {i}", cycle.name());
            assert_eq!(s.grade, cycle.grade()[i]);
            assert_eq!(s.speed_limit, cycle.speed_limit()[i]);
        }
    }
}

#[test]
fn interpolation_at_midpoints() {
    // 1 Hz, integer times: the midpoint weight is exactly 0.5 and the value (a + b) / 2.
    let c = one_hertz();
    for i in 0..c.sample_count() - 1 {
        let s = c.sample(i as f64 + 0.5);
        assert_eq!(s.speed, (c.speed()[i] + c.speed()[i + 1]) / 2.0, "midpoint {i}");
        assert_eq!(s.speed_limit, c.speed_limit()[i]);
    }
    // Uneven times: the weight is computed, so allow rounding.
    let c = uneven();
    for i in 0..c.sample_count() - 1 {
        let t = 0.5 * (c.time()[i] + c.time()[i + 1]);
        let s = c.sample(t);
        let expect = |x: &[f64]| 0.5 * (x[i] + x[i + 1]);
        assert!((s.speed - expect(c.speed())).abs() <= 1e-14, "speed at {t}");
        assert!((s.grade - expect(c.grade())).abs() <= 1e-15, "grade at {t}");
        assert!((s.speed_limit - expect(c.speed_limit())).abs() <= 1e-13, "limit at {t}");
    }
    // A quarter of the way, by hand: 2.5 + 0.25 (10.1 - 2.5) between 1 s and 3 s.
    assert!((c.sample(1.5).speed - 4.4).abs() < 1e-14);
}

#[test]
fn values_are_held_outside_the_cycle() {
    let c = uneven();
    let first = CycleSample { speed: 0.0, grade: 0.0, speed_limit: 13.9 };
    let last = CycleSample { speed: 0.0, grade: 0.0, speed_limit: 27.8 };
    assert_eq!(c.sample(-1.0), first);
    assert_eq!(c.sample(f64::NEG_INFINITY), first);
    assert_eq!(c.sample(f64::NAN), first);
    assert_eq!(c.sample(10.0), last);
    assert_eq!(c.sample(1e9), last);
    assert_eq!(c.sample(f64::INFINITY), last);
}

#[test]
fn acceleration_is_the_segment_slope() {
    let c = uneven();
    assert_eq!(c.acceleration(-0.1), 0.0);
    assert_eq!(c.acceleration(0.0), (1.0 / 3.0) / 0.5);
    assert_eq!(c.acceleration(0.75), (2.5 - 1.0 / 3.0) / 0.5);
    // Right-continuous: at a sample, the slope of the segment that starts there.
    assert_eq!(c.acceleration(1.0), (10.1 - 2.5) / 2.0);
    assert_eq!(c.acceleration(3.25), (0.7 - 10.0) / 3.75);
    assert_eq!(c.acceleration(9.999), -0.7 / 3.0);
    assert_eq!(c.acceleration(10.0), 0.0);
    assert_eq!(c.acceleration(f64::NAN), 0.0);
}

#[test]
fn cursor_equals_sample_for_increasing_times() {
    let c = uneven();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut cursor = c.cursor();
    let mut t = -0.3;
    let mut count = 0;
    while t < 11.0 {
        let (a, b) = (cursor.sample(t), c.sample(t));
        assert_eq!(a.speed.to_bits(), b.speed.to_bits(), "speed at {t}");
        assert_eq!(a.grade.to_bits(), b.grade.to_bits(), "grade at {t}");
        assert_eq!(a.speed_limit.to_bits(), b.speed_limit.to_bits(), "limit at {t}");
        assert_eq!(cursor.acceleration(t).to_bits(), c.acceleration(t).to_bits(), "acceleration at {t}");
        // Steps from 0 (the same time twice) to 0.2 s, and now and then a sample time exactly.
        let r = rng.next();
        t = if r < 0.05 { c.time().iter().copied().find(|&x| x > t).unwrap_or(11.0) } else { t + 0.2 * rng.next() };
        count += 1;
    }
    assert!(count > 50);
}

#[test]
fn cursor_handles_jumps_and_going_back() {
    // A long 1 Hz cycle so that the forward walk has to switch to the binary search.
    let n = 2000;
    let speed: Vec<f64> = (0..n).map(|i| 10.0 + 5.0 * (i as f64 * 0.05).sin()).collect();
    let c = Cycle::new("long", (0..n).map(|i| i as f64).collect(), speed, vec![0.0; n], vec![30.0; n]).unwrap();
    let mut cursor = c.cursor();
    let mut rng = Rng(42);
    for _ in 0..5000 {
        let t = -10.0 + 2020.0 * rng.next();
        assert_eq!(cursor.sample(t), c.sample(t), "t = {t}");
        assert_eq!(cursor.acceleration(t), c.acceleration(t), "t = {t}");
    }
    let mut cursor = c.cursor();
    let mut rng = Rng(7);
    let mut t = 0.0;
    while t < 2000.0 {
        assert_eq!(cursor.sample(t), c.sample(t), "t = {t}");
        t += 30.0 * rng.next();
    }
}

#[test]
fn duration_and_distance() {
    let c = uneven();
    assert_eq!(c.duration(), 10.0);
    let expect = 0.5 * (1.0 / 3.0) * 0.5
        + 0.5 * (1.0 / 3.0 + 2.5) * 0.5
        + 0.5 * (2.5 + 10.1) * 2.0
        + 0.5 * (10.1 + 10.0) * 0.25
        + 0.5 * (10.0 + 0.7) * 3.75
        + 0.5 * 0.7 * 3.0;
    assert!((c.distance() - expect).abs() < 1e-12);
    assert_eq!(c.max_speed(), 10.1);
}

#[test]
fn concatenation_adds_durations_and_distances() {
    let a = uneven();
    let b = one_hertz();
    let ab = Cycle::concatenate(&[&a, &b, &a]).unwrap();
    assert_eq!(ab.name(), "uneven+one_hertz+uneven");
    assert_eq!(ab.sample_count(), 2 * a.sample_count() + b.sample_count() - 2, "no duplicate sample at a joint");
    assert_eq!(ab.duration(), 2.0 * a.duration() + b.duration());
    assert!((ab.distance() - (2.0 * a.distance() + b.distance())).abs() < 1e-12);
    // The second part, shifted by the first's duration.
    for i in 0..b.sample_count() {
        let t = b.time()[i] + a.duration();
        assert_eq!(ab.sample(t).speed, b.speed()[i]);
    }
    // At the joint the earlier cycle's sample holds (its speed limit).
    assert_eq!(ab.sample(a.duration()).speed_limit, 27.8);
    assert_eq!(ab.sample(a.duration() + 0.5).speed_limit, 0.5 * 27.8 + 0.5 * 13.88888888888889);
    assert!(ab.time().windows(2).all(|w| w[1] > w[0]));
    assert_eq!(Cycle::concatenate(&[&b]).unwrap().time(), b.time());
}

#[test]
fn concatenation_errors() {
    let e = Cycle::concatenate(&[]).unwrap_err();
    assert_eq!(e.kind(), CycleErrorKind::InvalidArgument);
    let moving_end = Cycle::new("moving_end", vec![0.0, 1.0], vec![0.0, 5.0], vec![0.0; 2], vec![20.0; 2]).unwrap();
    let e = Cycle::concatenate(&[&moving_end, &uneven()]).unwrap_err();
    assert_eq!(e.kind(), CycleErrorKind::JointMismatch);
    assert!(e.to_string().contains("'moving_end' ends at 5 m/s but 'uneven' starts at 0 m/s"), "{e}");
}

#[test]
fn scaling_keeps_time_grade_and_limit() {
    let c = uneven();
    let s = c.scaled(0.8, "gentle").unwrap();
    assert_eq!(s.name(), "gentle");
    assert_eq!(s.time(), c.time());
    assert_eq!(s.grade(), c.grade());
    assert_eq!(s.speed_limit(), c.speed_limit());
    assert!((s.distance() - 0.8 * c.distance()).abs() < 1e-12);
    assert!((s.acceleration(1.5) - 0.8 * c.acceleration(1.5)).abs() < 1e-12);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(c.scaled(bad, "x").unwrap_err().kind(), CycleErrorKind::InvalidArgument, "{bad}");
    }
    let e = c.scaled(10.0, "too_fast").unwrap_err();
    assert_eq!(e.kind(), CycleErrorKind::OutOfRange);
    assert!(e.to_string().starts_with("too_fast: sample 3 (time_s = 3): speed_mps 101"), "{e}");
}

#[test]
fn csv_round_trip_is_exact() {
    let awkward = Cycle::new(
        "awkward",
        vec![0.0, 1e-7, 0.1 + 0.2, 1.0 / 3.0, 12345.678901234567],
        vec![0.0, 1e-300, 36.11111111111111, 99.99999999999999, 0.0],
        vec![0.0, -0.0, -0.4999999, 1.0 / 7.0, 0.0],
        vec![13.88888888888889, 5e-324, 100.0, 8.333333333333334, 0.1],
    )
    .unwrap()
    .with_comments(vec![" first comment".into(), "second\nthird".into()]);
    let text = awkward.write_csv();
    assert!(text.starts_with("# first comment\n#second\n#third\ntime_s,speed_mps,grade_rad,speed_limit_mps\n"));
    let back = Cycle::from_csv_str(&text, "some/dir/awkward.csv").unwrap();
    assert_eq!(back, awkward);
    for (a, b) in back.grade().iter().zip(awkward.grade()) {
        assert_eq!(a.to_bits(), b.to_bits(), "signed zero kept");
    }
    assert_eq!(back.write_csv(), text);
    for c in [uneven(), one_hertz()] {
        let name = format!("{}.csv", c.name());
        assert_eq!(Cycle::from_csv_str(&c.write_csv(), &name).unwrap(), c);
    }
}

#[test]
fn lenient_parts_of_the_format() {
    let text = "\u{feff}# a comment\r\n\r\n  # another\r\ntime_s, speed_mps ,grade_rad,speed_limit_mps,road_type\r\n\
                0, 0, 0, 13.9, urban\r\n# a comment between samples is skipped\r\n\r\n1.5,2.0,0.01,13.9,\r\n2,1e0,0,1.39e1,x";
    let c = Cycle::from_csv_str(text, "lenient.csv").unwrap();
    assert_eq!(c.name(), "lenient");
    assert_eq!(c.comments(), [" a comment".to_owned(), " another".to_owned()]);
    assert_eq!(c.time(), [0.0, 1.5, 2.0]);
    assert_eq!(c.speed(), [0.0, 2.0, 1.0]);
    assert_eq!(c.grade(), [0.0, 0.01, 0.0]);
    assert_eq!(c.speed_limit(), [13.9, 13.9, 13.9]);
    // Extra columns are not written back.
    assert!(c.write_csv().contains("time_s,speed_mps,grade_rad,speed_limit_mps\n0.0,0.0,0.0,13.9\n"));
}

#[test]
fn new_checks_the_rules() {
    let ok = || (vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 0.0], vec![10.0, 10.0]);
    let check = |time: Vec<f64>, speed: Vec<f64>, grade: Vec<f64>, limit: Vec<f64>, kind: CycleErrorKind| {
        let e = Cycle::new("built", time, speed, grade, limit).unwrap_err();
        assert_eq!(e.kind(), kind, "{e}");
        assert_eq!(e.origin(), "built");
        assert_eq!(e.line(), None);
    };
    let (t, v, g, l) = ok();
    assert!(Cycle::new("built", t, v, g, l).is_ok());
    let (t, v, g, _) = ok();
    check(t, v, g, vec![10.0], CycleErrorKind::InvalidArgument);
    let (_, v, g, l) = ok();
    check(vec![0.0, 0.0], v, g, l, CycleErrorKind::TimeNotIncreasing);
    let (_, v, g, l) = ok();
    check(vec![1.0, 2.0], v, g, l, CycleErrorKind::FirstTimeNotZero);
    let (t, _, g, l) = ok();
    check(t, vec![0.0, -0.1], g, l, CycleErrorKind::NegativeSpeed);
    let (t, _, g, l) = ok();
    check(t, vec![0.0, f64::NAN], g, l, CycleErrorKind::NotFinite);
    let (t, v, _, l) = ok();
    check(t, v, vec![0.0, 0.6], l, CycleErrorKind::OutOfRange);
    let (t, v, g, _) = ok();
    check(t, v, g, vec![10.0, 0.0], CycleErrorKind::SpeedLimitNotPositive);
    check(vec![0.0], vec![0.0], vec![0.0], vec![1.0], CycleErrorKind::TooFewSamples);
    check(vec![], vec![], vec![], vec![], CycleErrorKind::TooFewSamples);
}

#[test]
fn sample_from_equals_the_cursor_bit_for_bit_and_survives_a_bad_hint() {
    let c = Cycle::from_csv_str(
        "time_s,speed_mps,grade_rad,speed_limit_mps\n0,0,0,10\n1,2,0.01,10\n2.5,3,0,12\n4,0,-0.01,12\n",
        "test",
    )
    .unwrap();
    let mut cursor = c.cursor();
    let mut segment = 0;
    for k in 0..=5000 {
        let t = k as f64 * 1e-3 - 0.2;
        let (a, b) = (cursor.sample(t), c.sample_from(&mut segment, t));
        assert_eq!(
            (a.speed.to_bits(), a.grade.to_bits(), a.speed_limit.to_bits()),
            (b.speed.to_bits(), b.grade.to_bits(), b.speed_limit.to_bits()),
            "t = {t}"
        );
    }
    let mut bad = usize::MAX;
    assert_eq!(c.sample_from(&mut bad, 1.5), c.sample(1.5));
}
