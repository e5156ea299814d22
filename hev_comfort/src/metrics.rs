//! Whole-body vibration metrics of ISO 2631-1 / VDI 2057 (thesis §2.3.3) on a frequency-weighted
//! acceleration a_w sampled uniformly at `fs`. Integrals are rectangle sums over the samples
//! (each sample stands for dt = 1/fs).

/// Time constant of the "slow" running r.m.s. a_wS, s.
pub const TAU_SLOW_S: f64 = 1.0;
/// Time constant of the "fast" running r.m.s. a_wF, s.
pub const TAU_FAST_S: f64 = 0.125;

/// r.m.s. a_wT = √(1/T ∫₀ᵀ a_w² dt), eq. (2.1). 0 for an empty signal.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Running r.m.s. a_wτ(t) = √(1/τ ∫₀ᵗ a_w²(ξ) e^{(ξ−t)/τ} dξ), eq. (2.2), exponential averaging
/// (ISO 2631-1 §6.3.1). Evaluated exactly for a signal held constant over each sample interval:
/// m_n = α m_{n−1} + (1 − α) x_n², α = e^{−dt/τ}; so a constant a from t = 0 gives
/// a·√(1 − e^{−t/τ}) at the end of each interval.
pub fn running_rms(x: &[f64], fs: f64, tau_s: f64) -> Vec<f64> {
    let alpha = (-1.0 / (fs * tau_s)).exp();
    let mut m = 0.0;
    x.iter()
        .map(|v| {
            m = alpha * m + (1.0 - alpha) * v * v;
            m.sqrt()
        })
        .collect()
}

/// Maximum of the running r.m.s. with time constant `tau_s` (0 for an empty signal).
pub fn running_rms_max(x: &[f64], fs: f64, tau_s: f64) -> f64 {
    running_rms(x, fs, tau_s).into_iter().fold(0.0, f64::max)
}

/// Maximum transient vibration value MTVV = max a_wS(t) (ISO 2631-1 §6.3.1: τ = 1 s, "slow").
pub fn mtvv(x: &[f64], fs: f64) -> f64 {
    running_rms_max(x, fs, TAU_SLOW_S)
}

/// Vibration dose value VDV = (∫₀ᵀ a_w⁴ dt)^{1/4}, eq. (2.7), in m/s^1.75.
pub fn vdv(x: &[f64], fs: f64) -> f64 {
    (x.iter().map(|v| v.powi(4)).sum::<f64>() / fs).powf(0.25)
}

/// Crest factor = max |a_w| / a_wT (ISO 2631-1 §6.2.1). 0 when the r.m.s. is 0.
pub fn crest_factor(x: &[f64]) -> f64 {
    let r = rms(x);
    if r == 0.0 {
        return 0.0;
    }
    x.iter().fold(0.0f64, |m, v| m.max(v.abs())) / r
}

/// Peak |a_w|.
pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Multiplying factors k_x, k_y, k_z of the vector sum, eq. (2.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisFactors {
    /// Factor on the x axis.
    pub kx: f64,
    /// Factor on the y axis.
    pub ky: f64,
    /// Factor on the z axis.
    pub kz: f64,
}

impl AxisFactors {
    /// Comfort, seat surface, translational (ISO 2631-1 §8.2.3; the thesis's "transporting
    /// people", eq. (2.6)): 1, 1, 1 with Wd (x, y), Wk (z).
    pub const COMFORT_SEAT: AxisFactors = AxisFactors { kx: 1.0, ky: 1.0, kz: 1.0 };
    /// Health, seated (ISO 2631-1 §7.2.3): 1.4, 1.4, 1 with Wd, Wd, Wk.
    pub const HEALTH_SEATED: AxisFactors = AxisFactors { kx: 1.4, ky: 1.4, kz: 1.0 };
    /// Comfort, seat back (ISO 2631-1 §8.2.3): 0.8 (Wc), 0.5 (Wd), 0.4 (Wd).
    pub const COMFORT_SEAT_BACK: AxisFactors = AxisFactors { kx: 0.8, ky: 0.5, kz: 0.4 };
    /// Comfort, feet (ISO 2631-1 §8.2.3): 0.25, 0.25, 0.4 with Wk on all axes.
    pub const COMFORT_FEET: AxisFactors = AxisFactors { kx: 0.25, ky: 0.25, kz: 0.4 };
    /// Comfort, seat rotational r_x, r_y, r_z (ISO 2631-1 §8.2.3, We): 0.63, 0.4, 0.2 m/rad.
    pub const COMFORT_SEAT_ROTATIONAL: AxisFactors = AxisFactors { kx: 0.63, ky: 0.4, kz: 0.2 };
}

impl Default for AxisFactors {
    fn default() -> Self {
        AxisFactors::COMFORT_SEAT
    }
}

/// Vector sum a_wv = √(k_x² a_wx² + k_y² a_wy² + k_z² a_wz²), eq. (2.5) (eq. (2.6) with k = 1).
/// Works on r.m.s. values (and, as ISO 2631-1 allows, on MTVV values of the axes).
pub fn vector_sum(ax: f64, ay: f64, az: f64, k: AxisFactors) -> f64 {
    ((k.kx * ax).powi(2) + (k.ky * ay).powi(2) + (k.kz * az).powi(2)).sqrt()
}

/// Vector sum of vibration dose values: VDV_v = (Σ (k_i VDV_i)⁴)^{1/4} (fourth-power sum, ISO 2631-1 §6.3.2).
pub fn vdv_sum(vx: f64, vy: f64, vz: f64, k: AxisFactors) -> f64 {
    ((k.kx * vx).powi(4) + (k.ky * vy).powi(4) + (k.kz * vz).powi(4)).powf(0.25)
}

/// The set of metrics for one weighted signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// r.m.s. a_wT, m/s².
    pub a_wt: f64,
    /// max a_wS (τ = 1 s), m/s².
    pub a_ws_max: f64,
    /// max a_wF (τ = 0.125 s), m/s².
    pub a_wf_max: f64,
    /// MTVV = max a_wS, m/s².
    pub mtvv: f64,
    /// VDV, m/s^1.75.
    pub vdv: f64,
    /// Crest factor, 1.
    pub crest_factor: f64,
    /// Duration, s (samples / fs).
    pub duration_s: f64,
}

/// All metrics of a weighted signal `aw` sampled at `fs`.
pub fn metrics(aw: &[f64], fs: f64) -> Metrics {
    let a_ws_max = running_rms_max(aw, fs, TAU_SLOW_S);
    Metrics {
        a_wt: rms(aw),
        a_ws_max,
        a_wf_max: running_rms_max(aw, fs, TAU_FAST_S),
        mtvv: a_ws_max,
        vdv: vdv(aw, fs),
        crest_factor: crest_factor(aw),
        duration_s: aw.len() as f64 / fs,
    }
}
