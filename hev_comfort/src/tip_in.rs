//! Tip-in / tip-out metrics on a longitudinal acceleration trace with its pedal trace
//! (thesis §2.3.3, Fig. 2.10 after [28] and Fig. 2.11 after [60]).
//!
//! Definitions (all times relative to the pedal event t₀; `s` = +1 for a tip-in, −1 for a
//! tip-out, so that every magnitude below is positive in the direction of the expected change):
//!
//! * **pedal event t₀** — first sample at which |pedal − pedal(start)| exceeds
//!   `pedal_threshold`; its sign decides tip-in / tip-out.
//! * **a₀** — mean acceleration over `pre_window_s` before t₀; **a_ss** — mean over the last
//!   `steady_window_s` of the evaluated window (`window_s` after t₀, or to the end of the trace);
//!   **Δa = a_ss − a₀** ("change of steady-state acceleration", Fig. 2.10).
//! * **response delay** — time from t₀ until s·(a − a₀) first reaches
//!   `response_fraction`·|Δa| (Fig. 2.11: the vehicle does not follow the pedal at once).
//! * **rise time** — time between the `rise_low` and `rise_high` fractions of |Δa|;
//!   **mean jerk** = (rise_high − rise_low)·Δa / rise time; **maximum jerk** — maximum of
//!   s·da/dt (central differences) from t₀ to the first peak (or the end of the window).
//! * **first peak** — first local maximum of s·(a − a₀) after the response, above
//!   `rise_high`·|Δa| (Fig. 2.10 "first peak"); reported as s·(a_peak − a₀), with its time and the
//!   overshoot (a_peak − a_ss)/Δa.
//! * **first minimum / peak-to-peak** — first local minimum of s·(a − a₀) after the first peak and
//!   the difference first peak − first minimum (Fig. 2.10 "first peak-to-peak value").
//! * **sag** — the largest drop of s·(a − a₀) below its own running maximum before the
//!   acceleration first reaches `rise_high`·|Δa| (Fig. 2.11: hesitation after an initial response,
//!   e.g. a kickdown); 0 for a monotone rise and also 0 for the oscillation of an underdamped
//!   response after it has risen (that is measured by the peak-to-peak value).

use crate::error::ComfortError;

/// Thresholds of the tip-in / tip-out evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipInConfig {
    /// Pedal change that defines the event, in the pedal trace's units (default 0.05, i.e. 5 %
    /// for a pedal in 0..1).
    pub pedal_threshold: f64,
    /// Window before t₀ averaged for a₀, s (default 0.5).
    pub pre_window_s: f64,
    /// Evaluated window after t₀, s (`None`: to the end of the trace).
    pub window_s: Option<f64>,
    /// Window at the end of the evaluated window averaged for a_ss, s (default 0.5).
    pub steady_window_s: f64,
    /// Fraction of |Δa| that ends the response delay (default 0.1).
    pub response_fraction: f64,
    /// Lower fraction of the rise (default 0.1).
    pub rise_low: f64,
    /// Upper fraction of the rise (default 0.9).
    pub rise_high: f64,
}

impl Default for TipInConfig {
    fn default() -> Self {
        TipInConfig {
            pedal_threshold: 0.05,
            pre_window_s: 0.5,
            window_s: None,
            steady_window_s: 0.5,
            response_fraction: 0.1,
            rise_low: 0.1,
            rise_high: 0.9,
        }
    }
}

/// Result of a tip-in / tip-out evaluation. Times in s from t₀ unless said otherwise.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TipInMetrics {
    /// +1 tip-in, −1 tip-out.
    pub direction: f64,
    /// Pedal event, absolute time, s.
    pub t0_s: f64,
    /// Acceleration before the event, m/s².
    pub a0: f64,
    /// Steady-state acceleration after the event, m/s².
    pub a_ss: f64,
    /// a_ss − a₀, m/s².
    pub delta_a: f64,
    /// Response delay, s.
    pub response_delay_s: Option<f64>,
    /// Rise time between `rise_low` and `rise_high`, s.
    pub rise_time_s: Option<f64>,
    /// Mean jerk over the rise, m/s³ (signed like Δa).
    pub jerk_mean: Option<f64>,
    /// Maximum of s·da/dt up to the first peak, m/s³ (magnitude).
    pub jerk_max: f64,
    /// First peak s·(a_peak − a₀), m/s².
    pub first_peak: Option<f64>,
    /// Time of the first peak, s.
    pub first_peak_time_s: Option<f64>,
    /// Overshoot (a_peak − a_ss)/Δa, 1.
    pub overshoot: Option<f64>,
    /// First minimum after the first peak, s·(a_min − a₀), m/s².
    pub first_minimum: Option<f64>,
    /// Time of the first minimum, s.
    pub first_minimum_time_s: Option<f64>,
    /// First peak − first minimum, m/s².
    pub peak_to_peak: Option<f64>,
    /// Sag depth, m/s² (0 when there is none).
    pub sag: f64,
    /// Time of the deepest sag point, s.
    pub sag_time_s: Option<f64>,
}

fn mean(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        None
    } else {
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// Time at which `y` (sampled at `t`) first reaches `level` from below, from index `from`,
/// linearly interpolated.
fn crossing(t: &[f64], y: &[f64], level: f64, from: usize) -> Option<f64> {
    if *y.get(from)? >= level {
        return Some(t[from]);
    }
    for i in from + 1..y.len() {
        if y[i] >= level {
            let f = (level - y[i - 1]) / (y[i] - y[i - 1]);
            return Some(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    None
}

/// Evaluate a tip-in or tip-out. `t` strictly increasing (s), `accel` in m/s², `pedal` in any unit.
pub fn tip_in_metrics(
    t: &[f64],
    accel: &[f64],
    pedal: &[f64],
    cfg: &TipInConfig,
) -> Result<TipInMetrics, ComfortError> {
    let n = t.len();
    if accel.len() != n || pedal.len() != n {
        return Err(ComfortError::TraceLengths { t: n, accel: accel.len(), pedal: pedal.len() });
    }
    if n < 3 {
        return Err(ComfortError::TooFewTipInSamples);
    }
    if t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ComfortError::TimeNotIncreasing);
    }
    let p_start = pedal[0];
    let i0 = pedal
        .iter()
        .position(|&p| (p - p_start).abs() > cfg.pedal_threshold)
        .ok_or(ComfortError::NoPedalChange(cfg.pedal_threshold))?;
    let s = if pedal[i0] > p_start { 1.0 } else { -1.0 };
    let t0 = t[i0];
    let pre: Vec<f64> = (0..i0).filter(|&i| t[i] >= t0 - cfg.pre_window_s).map(|i| accel[i]).collect();
    let a0 = mean(&pre).unwrap_or(accel[i0]);
    let t_end = cfg.window_s.map_or(t[n - 1], |w| (t0 + w).min(t[n - 1]));
    let i_end = t.iter().rposition(|&x| x <= t_end).unwrap_or(n - 1);
    let steady: Vec<f64> = (i0..=i_end).filter(|&i| t[i] >= t_end - cfg.steady_window_s).map(|i| accel[i]).collect();
    let a_ss = mean(&steady).unwrap_or(accel[i_end]);
    let delta_a = a_ss - a0;
    let mag = delta_a.abs();
    // Response in the direction of the expected change, relative to a₀.
    let tt = &t[i0..=i_end];
    let y: Vec<f64> = accel[i0..=i_end].iter().map(|a| s * (a - a0)).collect();
    let rel = |x: f64| x - t0;

    let response_delay_s = crossing(tt, &y, cfg.response_fraction * mag, 0).map(rel);
    let t_lo = crossing(tt, &y, cfg.rise_low * mag, 0);
    let t_hi = crossing(tt, &y, cfg.rise_high * mag, 0);
    let rise_time_s = match (t_lo, t_hi) {
        (Some(a), Some(b)) if b > a => Some(b - a),
        _ => None,
    };
    let jerk_mean = rise_time_s.map(|rt| (cfg.rise_high - cfg.rise_low) * delta_a / rt);

    // First peak: first local maximum of y above rise_high·|Δa|.
    let hi_level = cfg.rise_high * mag;
    let i_peak = (1..y.len().saturating_sub(1)).find(|&i| y[i] >= hi_level && y[i] >= y[i - 1] && y[i] > y[i + 1]);
    let first_peak = i_peak.map(|i| y[i]);
    let first_peak_time_s = i_peak.map(|i| rel(tt[i]));
    let overshoot = i_peak.filter(|_| mag > 0.0).map(|i| (y[i] - mag) / mag);
    let i_min =
        i_peak.and_then(|ip| (ip + 1..y.len().saturating_sub(1)).find(|&i| y[i] <= y[i - 1] && y[i] < y[i + 1]));
    let first_minimum = i_min.map(|i| y[i]);
    let first_minimum_time_s = i_min.map(|i| rel(tt[i]));
    let peak_to_peak = match (first_peak, first_minimum) {
        (Some(p), Some(m)) => Some(p - m),
        _ => None,
    };

    // Maximum jerk up to the first peak (or the end of the window).
    let j_end = i_peak.unwrap_or(y.len() - 1).max(1);
    let mut jerk_max = 0.0f64;
    for i in 1..=j_end.min(y.len() - 1) {
        let (a, b) = (i - 1, (i + 1).min(y.len() - 1));
        let d = (y[b] - y[a]) / (tt[b] - tt[a]);
        jerk_max = jerk_max.max(d);
    }

    // Sag: largest drop below the running maximum before the first reach of rise_high·|Δa|.
    let i_hi = y.iter().position(|&v| v >= hi_level).unwrap_or(y.len());
    let mut run_max = f64::NEG_INFINITY;
    let (mut sag, mut sag_i) = (0.0f64, None);
    for (i, &v) in y.iter().enumerate().take(i_hi) {
        run_max = run_max.max(v);
        if run_max - v > sag {
            sag = run_max - v;
            sag_i = Some(i);
        }
    }
    let sag_time_s = sag_i.map(|i| rel(tt[i]));

    Ok(TipInMetrics {
        direction: s,
        t0_s: t0,
        a0,
        a_ss,
        delta_a,
        response_delay_s,
        rise_time_s,
        jerk_mean,
        jerk_max,
        first_peak,
        first_peak_time_s,
        overshoot,
        first_minimum,
        first_minimum_time_s,
        peak_to_peak,
        sag,
        sag_time_s,
    })
}
