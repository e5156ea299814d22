//! The metrics of [`crate::metrics::metrics`] on a weighted signal computed one sample at a
//! time, without keeping the signal: the co-simulation's seat accelerations (1.8 million
//! samples per WLTC at 1 ms) are filtered and summed as they come. Every sum runs in the same
//! order and with the same operations as the slice functions, so the numbers are the same
//! bit for bit (tested against them).

use crate::error::ComfortError;
use crate::metrics::{Metrics, TAU_FAST_S, TAU_SLOW_S};
use crate::weighting::{Weighting, WeightingFilter};

/// Running sums of an already weighted signal a_w sampled at `fs`: a_wT (2.1), the running
/// r.m.s. a_wS / a_wF (2.2) and their maxima, VDV (2.7), peak and crest factor.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricsAccumulator {
    fs: f64,
    /// α = e^{−dt/τ} of the slow (τ = 1 s) and the fast (τ = 0.125 s) running r.m.s.
    alpha_slow: f64,
    alpha_fast: f64,
    /// Mean squares of the running r.m.s. and the maxima of their roots.
    mean_sq_slow: f64,
    mean_sq_fast: f64,
    max_slow: f64,
    max_fast: f64,
    /// Σ a_w², Σ a_w⁴, max |a_w| and the number of samples.
    sum_sq: f64,
    sum_fourth: f64,
    peak: f64,
    samples: usize,
}

impl MetricsAccumulator {
    /// No samples yet, for a signal sampled at `fs` [Hz].
    pub fn new(fs: f64) -> Self {
        MetricsAccumulator {
            fs,
            alpha_slow: (-1.0 / (fs * TAU_SLOW_S)).exp(),
            alpha_fast: (-1.0 / (fs * TAU_FAST_S)).exp(),
            mean_sq_slow: 0.0,
            mean_sq_fast: 0.0,
            max_slow: 0.0,
            max_fast: 0.0,
            sum_sq: 0.0,
            sum_fourth: 0.0,
            peak: 0.0,
            samples: 0,
        }
    }

    /// Adds one weighted sample.
    pub fn push(&mut self, v: f64) {
        self.mean_sq_slow = self.alpha_slow * self.mean_sq_slow + (1.0 - self.alpha_slow) * v * v;
        self.mean_sq_fast = self.alpha_fast * self.mean_sq_fast + (1.0 - self.alpha_fast) * v * v;
        self.max_slow = self.max_slow.max(self.mean_sq_slow.sqrt());
        self.max_fast = self.max_fast.max(self.mean_sq_fast.sqrt());
        self.sum_sq += v * v;
        self.sum_fourth += v.powi(4);
        self.peak = self.peak.max(v.abs());
        self.samples += 1;
    }

    /// Samples added so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The metrics of the samples so far (those of [`crate::metrics::metrics`]).
    pub fn metrics(&self) -> Metrics {
        let a_wt = if self.samples == 0 { 0.0 } else { (self.sum_sq / self.samples as f64).sqrt() };
        Metrics {
            a_wt,
            a_ws_max: self.max_slow,
            a_wf_max: self.max_fast,
            mtvv: self.max_slow,
            vdv: (self.sum_fourth / self.fs).powf(0.25),
            crest_factor: if a_wt == 0.0 { 0.0 } else { self.peak / a_wt },
            duration_s: self.samples as f64 / self.fs,
        }
    }
}

/// A raw signal weighted on the fly (the filter primed with the first sample, as
/// [`WeightingFilter::filter_primed`]) and its metrics accumulated.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightedMetrics {
    filter: WeightingFilter,
    sums: MetricsAccumulator,
}

impl WeightedMetrics {
    /// Weighting `w` at the sampling rate `fs` [Hz]; an error where the filter cannot be
    /// realised at that rate (see [`WeightingFilter::new`]).
    pub fn new(w: Weighting, fs: f64) -> Result<Self, ComfortError> {
        Ok(WeightedMetrics { filter: WeightingFilter::new(w, fs)?, sums: MetricsAccumulator::new(fs) })
    }

    /// Adds one raw (unweighted) sample.
    pub fn push(&mut self, x: f64) {
        if self.sums.samples() == 0 {
            self.filter.prime(x);
        }
        let aw = self.filter.process(x);
        self.sums.push(aw);
    }

    /// The metrics of the weighted signal so far; `None` before the first sample.
    pub fn metrics(&self) -> Option<Metrics> {
        (self.sums.samples() > 0).then(|| self.sums.metrics())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::metrics;

    /// A deterministic test signal: two tones, a step and a burst (no random numbers).
    fn signal(n: usize, fs: f64) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                let burst = if (3.0..3.5).contains(&t) { 2.0 } else { 0.0 };
                9.81 * f64::from(u8::from(t > 1.0))
                    + 0.3 * (2.0 * std::f64::consts::PI * 1.7 * t).sin()
                    + 0.05 * (2.0 * std::f64::consts::PI * 11.0 * t).cos()
                    + burst
            })
            .collect()
    }

    #[test]
    fn streamed_metrics_equal_the_slice_metrics_bit_for_bit() {
        let fs = 1000.0;
        let x = signal(7000, fs);
        for w in [Weighting::Wd, Weighting::Wk] {
            let mut filter = WeightingFilter::new(w, fs).unwrap();
            let whole = metrics(&filter.filter_primed(&x), fs);
            let mut stream = WeightedMetrics::new(w, fs).unwrap();
            x.iter().for_each(|&v| stream.push(v));
            assert_eq!(stream.metrics(), Some(whole), "{w:?}");
        }
    }

    #[test]
    fn no_samples_no_metrics_and_an_unrealisable_rate_is_an_error() {
        assert_eq!(WeightedMetrics::new(Weighting::Wk, 1000.0).unwrap().metrics(), None);
        assert_eq!(MetricsAccumulator::new(100.0).metrics().a_wt, 0.0);
        assert!(WeightedMetrics::new(Weighting::Wk, 10.0).is_err());
    }
}
