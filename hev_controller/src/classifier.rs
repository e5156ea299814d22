//! Driving-style classifier (thesis §3.3.1–3.3.2, SPEC §5 strategy 1).
//!
//! - The inputs (vehicle acceleration a, and v_excess,rel = (v − v_limit)/v_limit while
//!   v > `excess_min_speed`) are filtered by a moving average over `filter_window` (2 s),
//!   built from 20 buckets of `filter_window`/20 each.
//! - Every `window_sample_time` (1 s) the moving averages are stored in a ring of
//!   `classify_window`/`window_sample_time` samples (180 s of data).
//! - Every `classify_period` (60 s) the style is evaluated; before the first evaluation it is
//!   `style_default` (0.5).
//! - Window weighting (Fig. 3.25): a sample of age τ counts with w(τ) from
//!   `[driveability].window_weight` (default: 1 for τ ≤ 60 s, then linearly down to 0.25 at
//!   180 s). The acceleration input is the weighted sample w·a with the largest |w·a| (its
//!   sign kept); the v_excess,rel input is the weighted mean Σw·x / Σw over the valid samples.
//! - Branch: acceleration if that largest |w·a| ≥ `accel_branch_threshold` (1.5 m/s²), else
//!   v_excess,rel; with no valid v_excess sample in the window (standing), the style holds.
//! - Sugeno system with three rules (low → 0, medium → 0.5, high → 1, each weighted 1):
//!   style = Σ μ_i z_i / Σ μ_i. Membership functions over breakpoints lo < mid < hi:
//!   "low" 1 up to lo, falling linearly to 0 at mid; "medium" a triangle lo–mid–hi; "high"
//!   rising from mid to 1 at hi (the three sum to 1 everywhere). For the acceleration the
//!   breakpoints are fractions of the traction capability a_trac = T_EM,max·i_EM·i_FD·η_gear·
//!   η_FD/(r·m) for a ≥ 0 and of the braking capability a_brake = T_B(pedal 1)/(r·m) for a < 0
//!   (the deceleration functions are wider, Fig. 3.33).

use hev_data::{tables::Curve, VehicleData};
use serde::{Deserialize, Serialize};

use crate::finite_or;

/// Number of buckets of the moving-average filter.
const BUCKETS: usize = 20;

/// Relative tolerance on the clocks (accumulated floating-point steps).
const CLOCK_EPS: f64 = 1e-9;

/// Memberships (low, medium, high) of `x` for breakpoints `lo < mid < hi`.
pub fn memberships(x: f64, lo: f64, mid: f64, hi: f64) -> [f64; 3] {
    let low = ((mid - x) / (mid - lo)).clamp(0.0, 1.0);
    let high = ((x - mid) / (hi - mid)).clamp(0.0, 1.0);
    let medium =
        if x <= mid { ((x - lo) / (mid - lo)).clamp(0.0, 1.0) } else { ((hi - x) / (hi - mid)).clamp(0.0, 1.0) };
    [low, medium, high]
}

/// Sugeno defuzzification of the three rules: low → 0, medium → 0.5, high → 1, weights 1.
pub fn sugeno(mu: [f64; 3]) -> f64 {
    let sum = mu[0] + mu[1] + mu[2];
    if sum > 0.0 {
        ((0.5 * mu[1] + mu[2]) / sum).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// The configured classifier.
#[derive(Clone, Debug, PartialEq)]
pub struct Classifier {
    pub bucket_time: f64,
    pub sample_time: f64,
    pub period: f64,
    /// Number of samples in the window.
    pub window_len: usize,
    pub style_default: f64,
    pub weight: Curve,
    pub accel_threshold: f64,
    /// Fractions (low, medium, high) of the capability.
    pub accel_fractions: [f64; 3],
    pub excess: [f64; 3],
    pub excess_min_speed: f64,
    /// Traction capability [m/s²] (> 0).
    pub a_traction_max: f64,
    /// Braking capability [m/s²] (> 0).
    pub a_brake_max: f64,
}

/// One bucket of the moving-average filter: integrals over its duration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Bucket {
    pub dt: f64,
    pub a: f64,
    /// ∫ v_excess,rel dt over the time it was valid, and that time.
    pub x: f64,
    pub x_dt: f64,
}

/// One sample of the window: the moving averages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub a: f64,
    pub x: f64,
    /// The v_excess,rel average had data (v > excess_min_speed at some time of the filter window).
    pub x_valid: bool,
}

/// The classifier's memory (allocated once by [`Classifier::initial_state`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassifierState {
    pub style: f64,
    pub evaluations: u32,
    /// Which branch the last evaluation used: 0 none, 1 acceleration, 2 v_excess,rel.
    pub branch: u8,
    /// The last evaluation's input.
    pub input: f64,
    pub current: Bucket,
    pub buckets: Vec<Bucket>,
    pub bucket_head: usize,
    pub samples: Vec<Sample>,
    /// Index the next sample is written to, and how many are stored.
    pub sample_head: usize,
    pub sample_count: usize,
    pub sample_clock: f64,
    pub eval_clock: f64,
}

impl Classifier {
    pub fn from_data(data: &VehicleData) -> Self {
        let c = &data.driveability;
        let d = &data.driveline;
        let m = data.vehicle.mass.value;
        let r = data.vehicle.wheel_radius.value;
        let i = d.em_ratio.value * d.final_drive_ratio.value;
        let eta = d.gearbox_efficiency.value * d.final_drive_efficiency.value;
        let sample_time = c.window_sample_time.value;
        Classifier {
            bucket_time: c.filter_window.value / BUCKETS as f64,
            sample_time,
            period: c.classify_period.value,
            window_len: ((c.classify_window.value / sample_time).round() as usize).max(1),
            style_default: c.style_default.value,
            weight: c.window_weight.clone(),
            accel_threshold: c.accel_branch_threshold.value,
            accel_fractions: [c.accel_low_fraction.value, c.accel_medium_fraction.value, c.accel_high_fraction.value],
            excess: [c.excess_low.value, c.excess_medium.value, c.excess_high.value],
            excess_min_speed: c.excess_min_speed.value,
            a_traction_max: (data.traction_machine.torque_max.value * i * eta / (r * m)).max(1e-3),
            a_brake_max: (data.driver.brake_torque_at_full_pedal.value / (r * m)).max(1e-3),
        }
    }

    /// The state at the start: style default, empty window (allocates).
    pub fn initial_state(&self) -> ClassifierState {
        ClassifierState {
            style: self.style_default,
            evaluations: 0,
            branch: 0,
            input: 0.0,
            current: Bucket::default(),
            buckets: vec![Bucket::default(); BUCKETS],
            bucket_head: 0,
            samples: vec![Sample::default(); self.window_len],
            sample_head: 0,
            sample_count: 0,
            sample_clock: 0.0,
            eval_clock: 0.0,
        }
    }

    /// Memberships of a signed acceleration (capability-scaled breakpoints).
    pub fn accel_memberships(&self, a: f64) -> [f64; 3] {
        let cap = if a >= 0.0 { self.a_traction_max } else { self.a_brake_max };
        let f = self.accel_fractions;
        memberships(a.abs(), f[0] * cap, f[1] * cap, f[2] * cap)
    }

    /// Memberships of v_excess,rel.
    pub fn excess_memberships(&self, x: f64) -> [f64; 3] {
        memberships(x, self.excess[0], self.excess[1], self.excess[2])
    }

    /// One step of length `h` with the inputs at its start; returns the style.
    pub fn step(&self, st: &mut ClassifierState, v: f64, a: f64, v_limit: f64, h: f64) -> f64 {
        let h = finite_or(h, 0.0).max(0.0);
        let (v, a, v_limit) = (finite_or(v, 0.0), finite_or(a, 0.0), finite_or(v_limit, 0.0));
        st.current.dt += h;
        st.current.a += a * h;
        if v > self.excess_min_speed && v_limit > 0.0 {
            st.current.x += (v - v_limit) / v_limit * h;
            st.current.x_dt += h;
        }
        if st.current.dt >= self.bucket_time * (1.0 - CLOCK_EPS) {
            let n = st.buckets.len();
            if let Some(b) = st.buckets.get_mut(st.bucket_head) {
                *b = st.current;
            }
            st.bucket_head = if n > 0 { (st.bucket_head % n + 1) % n } else { 0 };
            st.sample_clock += st.current.dt;
            st.current = Bucket::default();
            if st.sample_clock >= self.sample_time * (1.0 - CLOCK_EPS) {
                st.sample_clock = (st.sample_clock - self.sample_time).max(0.0);
                let (mut dt, mut sa, mut sx, mut xdt) = (0.0, 0.0, 0.0, 0.0);
                for b in &st.buckets {
                    dt += b.dt;
                    sa += b.a;
                    sx += b.x;
                    xdt += b.x_dt;
                }
                let sample = Sample {
                    a: if dt > 0.0 { sa / dt } else { 0.0 },
                    x: if xdt > 0.0 { sx / xdt } else { 0.0 },
                    x_valid: xdt > 0.0,
                };
                let n = st.samples.len();
                if let Some(s) = st.samples.get_mut(st.sample_head) {
                    *s = sample;
                }
                st.sample_head = if n > 0 { (st.sample_head % n + 1) % n } else { 0 };
                st.sample_count = st.sample_count.saturating_add(1).min(n);
            }
        }
        st.eval_clock += h;
        if st.eval_clock >= self.period * (1.0 - CLOCK_EPS) {
            st.eval_clock = (st.eval_clock - self.period).max(0.0);
            self.evaluate(st);
        }
        st.style
    }

    /// Classifies the window now (the 60 s cadence calls it).
    pub fn evaluate(&self, st: &mut ClassifierState) {
        let n = st.samples.len();
        let (mut a_best, mut a_abs) = (0.0, -1.0);
        let (mut wx, mut w_sum) = (0.0, 0.0);
        for age in 0..st.sample_count.min(n) {
            // Newest first: age 0 is the sample written last.
            let idx = (st.sample_head % n + n - 1 - age) % n;
            let Some(s) = st.samples.get(idx) else { continue };
            let w = self.weight.eval(age as f64 * self.sample_time);
            if (w * s.a).abs() > a_abs {
                a_abs = (w * s.a).abs();
                a_best = w * s.a;
            }
            if s.x_valid {
                wx += w * s.x;
                w_sum += w;
            }
        }
        st.evaluations = st.evaluations.saturating_add(1);
        if a_abs >= self.accel_threshold {
            st.branch = 1;
            st.input = a_best;
            st.style = sugeno(self.accel_memberships(a_best));
        } else if w_sum > 0.0 {
            st.branch = 2;
            st.input = wx / w_sum;
            st.style = sugeno(self.excess_memberships(st.input));
        } else {
            st.branch = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memberships_at_breakpoints_sum_to_one() {
        let (lo, mid, hi) = (1.0, 2.0, 4.0);
        assert_eq!(memberships(0.5, lo, mid, hi), [1.0, 0.0, 0.0]);
        assert_eq!(memberships(lo, lo, mid, hi), [1.0, 0.0, 0.0]);
        assert_eq!(memberships(1.5, lo, mid, hi), [0.5, 0.5, 0.0]);
        assert_eq!(memberships(mid, lo, mid, hi), [0.0, 1.0, 0.0]);
        assert_eq!(memberships(3.0, lo, mid, hi), [0.0, 0.5, 0.5]);
        assert_eq!(memberships(hi, lo, mid, hi), [0.0, 0.0, 1.0]);
        assert_eq!(memberships(9.0, lo, mid, hi), [0.0, 0.0, 1.0]);
        for k in 0..=500 {
            let x = k as f64 * 0.01;
            let m = memberships(x, lo, mid, hi);
            assert!((m.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{x}: {m:?}");
        }
        // Rules: low → 0, medium → 0.5, high → 1, equal weights.
        assert_eq!(sugeno([1.0, 0.0, 0.0]), 0.0);
        assert_eq!(sugeno([0.0, 1.0, 0.0]), 0.5);
        assert_eq!(sugeno([0.0, 0.0, 1.0]), 1.0);
        assert_eq!(sugeno([0.5, 0.5, 0.0]), 0.25);
        assert_eq!(sugeno([0.0, 0.5, 0.5]), 0.75);
    }

    #[test]
    fn acceleration_bounds_come_from_the_vehicle_capability() {
        let c = Classifier::from_data(&crate::default_data());
        // 307 N.m x 2.45 x 3.42 x 0.98 x 0.97 / (0.317 m x 1800 kg) = 4.29 m/s2;
        // 6000 N.m / (0.317 m x 1800 kg) = 10.5 m/s2.
        assert!((c.a_traction_max - 4.285).abs() < 0.01, "{}", c.a_traction_max);
        assert!((c.a_brake_max - 10.515).abs() < 0.01, "{}", c.a_brake_max);
        let f = c.accel_fractions;
        assert_eq!(c.accel_memberships(f[1] * c.a_traction_max), [0.0, 1.0, 0.0]);
        assert_eq!(c.accel_memberships(-f[1] * c.a_brake_max), [0.0, 1.0, 0.0]);
        assert_eq!(c.accel_memberships(f[2] * c.a_traction_max), [0.0, 0.0, 1.0]);
        // Deceleration functions are wider: the same magnitude is "less sporty" braking.
        assert!(sugeno(c.accel_memberships(-3.0)) < sugeno(c.accel_memberships(3.0)));
        let e = c.excess;
        assert_eq!(c.excess_memberships(e[0]), [1.0, 0.0, 0.0]);
        assert_eq!(c.excess_memberships(e[1]), [0.0, 1.0, 0.0]);
        assert_eq!(c.excess_memberships(e[2]), [0.0, 0.0, 1.0]);
    }

    /// Runs `seconds` of constant inputs at step `h`.
    fn run(c: &Classifier, st: &mut ClassifierState, seconds: f64, v: f64, a: f64, v_limit: f64, h: f64) -> f64 {
        let n = (seconds / h).round() as usize;
        let mut s = st.style;
        for _ in 0..n {
            s = c.step(st, v, a, v_limit, h);
        }
        s
    }

    #[test]
    fn default_for_60_s_then_every_60_s() {
        let c = Classifier::from_data(&crate::default_data());
        for h in [1e-3_f64, 1e-2, 0.1] {
            let mut st = c.initial_state();
            let per = (60.0 / h).round() as usize;
            // Driving at the limit: v_excess,rel = 0 → high → 1 once evaluated at 60 s.
            for _ in 0..per - 1 {
                assert_eq!(c.step(&mut st, 20.0, 0.0, 20.0, h), 0.5);
            }
            let s = c.step(&mut st, 20.0, 0.0, 20.0, h);
            assert_eq!((s, st.evaluations, st.branch), (1.0, 1, 2), "h {h}");
            // Now gentle driving: the style only changes at 120 s.
            for _ in 0..per - 1 {
                assert_eq!(c.step(&mut st, 10.0, 0.0, 20.0, h), 1.0);
            }
            let s = c.step(&mut st, 10.0, 0.0, 20.0, h);
            assert_eq!(st.evaluations, 2);
            // Weighted mean of 60 s at −0.5 (weight 1) and 60 s at 0 (weights 1 → 0.63):
            // ≈ −30 / 109 ≈ −0.275: mostly medium.
            assert!(s > 0.4 && s < 0.6, "{s}");
        }
    }

    #[test]
    fn window_weighting_counts_recent_data_more() {
        let c = Classifier::from_data(&crate::default_data());
        // 120 s at the limit then 60 s well below it, versus the reverse order.
        let mut recent_slow = c.initial_state();
        run(&c, &mut recent_slow, 120.0, 20.0, 0.0, 20.0, 0.01);
        run(&c, &mut recent_slow, 60.0, 10.0, 0.0, 20.0, 0.01);
        let mut recent_fast = c.initial_state();
        run(&c, &mut recent_fast, 60.0, 10.0, 0.0, 20.0, 0.01);
        run(&c, &mut recent_fast, 120.0, 20.0, 0.0, 20.0, 0.01);
        assert_eq!(recent_slow.sample_count, 180);
        // Inputs: weighted means Σ w·x / Σ w over the 180 samples (ages 0 … 179 s).
        let w = |age: usize| c.weight.eval(age as f64);
        let total: f64 = (0..180).map(w).sum();
        let newest: f64 = (0..60).map(w).sum();
        let oldest: f64 = (120..180).map(w).sum();
        assert!((newest - 60.0).abs() < 1e-9 && oldest < 0.5 * newest, "{newest} {oldest}");
        assert!((recent_slow.input - (-0.5 * newest / total)).abs() < 0.01, "{}", recent_slow.input);
        assert!((recent_fast.input - (-0.5 * oldest / total)).abs() < 0.01, "{}", recent_fast.input);
        assert!(recent_slow.style < recent_fast.style);
        // Data older than 180 s is forgotten: 200 s more at the limit → exactly 1.
        run(&c, &mut recent_slow, 240.0, 20.0, 0.0, 20.0, 0.01);
        assert_eq!(recent_slow.style, 1.0);
    }

    #[test]
    fn acceleration_branch_above_the_threshold() {
        let c = Classifier::from_data(&crate::default_data());
        let mut st = c.initial_state();
        // A hard acceleration (3.5 m/s2, 4 s) among gentle driving → acceleration branch.
        run(&c, &mut st, 40.0, 10.0, 0.0, 20.0, 0.01);
        run(&c, &mut st, 4.0, 10.0, 3.5, 20.0, 0.01);
        let s = run(&c, &mut st, 16.0, 10.0, 0.0, 20.0, 0.01);
        assert_eq!(st.branch, 1);
        assert!((st.input - 3.5).abs() < 0.01, "{}", st.input);
        assert!(s > 0.9, "{s}");
        // The 2 s moving average: a 0.5 s spike of 4 m/s2 is 1 m/s2 → below 1.5, v_excess branch.
        let mut st = c.initial_state();
        run(&c, &mut st, 30.0, 10.0, 0.0, 20.0, 0.01);
        run(&c, &mut st, 0.5, 10.0, 4.0, 20.0, 0.01);
        run(&c, &mut st, 29.5, 10.0, 0.0, 20.0, 0.01);
        assert_eq!(st.branch, 2);
        // Standing still the whole time: no valid v_excess sample, the style holds.
        let mut st = c.initial_state();
        let s = run(&c, &mut st, 61.0, 0.0, 0.0, 20.0, 0.01);
        assert_eq!((s, st.branch, st.evaluations), (0.5, 0, 1));
        // Non-finite inputs keep the style finite.
        let s = run(&c, &mut st, 70.0, f64::NAN, f64::INFINITY, f64::NAN, 0.01);
        assert!(s.is_finite());
        // A foreign (deserialised) state with odd indices or empty rings does not panic.
        let mut st = c.initial_state();
        st.sample_head = usize::MAX;
        st.bucket_head = usize::MAX;
        st.sample_count = usize::MAX;
        run(&c, &mut st, 130.0, 10.0, 0.5, 20.0, 0.01);
        st.samples.clear();
        st.buckets.clear();
        assert!(run(&c, &mut st, 130.0, 10.0, 0.5, 20.0, 0.01).is_finite());
    }
}
