//! Objective driveability and comfort metrics (SPEC §9, thesis §2.3.3):
//!
//! * [`weighting`] — ISO 2631-1 / ISO 8041 frequency weightings as digital biquad cascades;
//! * [`metrics`] — a_wT (2.1), running r.m.s. a_wS / a_wF (2.2), MTVV, VDV (2.7), vector sum
//!   (2.5)/(2.6), crest factor;
//! * [`stream`] — the same metrics accumulated sample by sample (no signal kept);
//! * [`tip_in`] — tip-in / tip-out metrics (Fig. 2.10, 2.11);
//! * [`csv`] — a time series from a CSV file, resampled to the filter rate;
//! * [`comfort_report`] / [`cli`] — the metrics of one CSV column as JSON
//!   (`hevsim comfort FILE.csv --column NAME --weighting Wk [--rate HZ]`).
//!
//! See `docs/comfort.md`.

pub mod csv;
pub mod error;
pub mod metrics;
pub mod stream;
pub mod tip_in;
pub mod weighting;

use std::path::Path;

pub use error::ComfortError;
pub use metrics::{AxisFactors, Metrics};
pub use stream::{MetricsAccumulator, WeightedMetrics};
pub use tip_in::{tip_in_metrics, TipInConfig, TipInMetrics};
pub use weighting::{Discretisation, Weighting, WeightingFilter, DEFAULT_RATE_HZ};

/// The comfort metrics of one weighted signal, as printed by `hevsim comfort`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    /// Column evaluated.
    pub column: String,
    /// Weighting applied.
    pub weighting: String,
    /// Sampling rate of the evaluation, Hz.
    pub rate_hz: f64,
    /// Number of samples evaluated.
    pub samples: usize,
    /// r.m.s. of the weighted signal, m/s².
    #[serde(rename = "a_wT")]
    pub a_wt: f64,
    /// Maximum of the slow running r.m.s. (τ = 1 s), m/s².
    #[serde(rename = "a_wS_max")]
    pub a_ws_max: f64,
    /// Maximum of the fast running r.m.s. (τ = 0.125 s), m/s².
    #[serde(rename = "a_wF_max")]
    pub a_wf_max: f64,
    /// Maximum transient vibration value (= a_wS_max, ISO 2631-1 §6.3.1), m/s².
    pub mtvv: f64,
    /// Vibration dose value, m/s^1.75.
    pub vdv: f64,
    /// Peak |a_w| / a_wT.
    pub crest_factor: f64,
    /// Duration of the evaluated signal, s.
    pub duration_s: f64,
}

impl Report {
    /// Pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain numbers and strings cannot fail; non-finite numbers become null.
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

/// Weight `x` (uniform at `rate_hz`; the filter starts in the steady state for the first sample,
/// see [`WeightingFilter::prime`]) and compute the report fields.
pub fn report_from_samples(
    x: &[f64],
    column: &str,
    weighting: Weighting,
    rate_hz: f64,
) -> Result<Report, ComfortError> {
    let aw = WeightingFilter::new(weighting, rate_hz)?.filter_primed(x);
    let m = metrics::metrics(&aw, rate_hz);
    Ok(Report {
        column: column.to_string(),
        weighting: weighting.name().to_string(),
        rate_hz,
        samples: aw.len(),
        a_wt: m.a_wt,
        a_ws_max: m.a_ws_max,
        a_wf_max: m.a_wf_max,
        mtvv: m.mtvv,
        vdv: m.vdv,
        crest_factor: m.crest_factor,
        duration_s: m.duration_s,
    })
}

/// The coarsest mean sampling rate of a file [`comfort_report`] accepts [Hz]: a file written at
/// 100 Hz from a 1 kHz simulation keeps the seat accelerations' content up to 50 Hz (interpolated
/// to the filter rate it loses about 2 % of an 8 Hz a_wT, docs/comfort.md); the master's default
/// `results.csv` at 10 Hz keeps only point samples every 0.1 s, whose weighted peaks were off by
/// a factor 2.6 against the full-rate metrics of the same WLTC run.
pub const MIN_FILE_RATE_HZ: f64 = 100.0;

/// Read column `column` of the CSV at `path` (first column time in s), resample it to `rate_hz`
/// (default [`DEFAULT_RATE_HZ`]) if its time step differs, apply `weighting` and compute the
/// metrics.
pub fn comfort_report(
    path: &Path,
    column: &str,
    weighting: Weighting,
    rate_hz: Option<f64>,
) -> Result<Report, ComfortError> {
    let rate = rate_hz.unwrap_or(DEFAULT_RATE_HZ);
    let ts = csv::read_column(path, column)?;
    let in_file = |e| ComfortError::InFile { path: path.display().to_string(), error: Box::new(e) };
    let file_hz = (ts.t.len() - 1) as f64 / (ts.t[ts.t.len() - 1] - ts.t[0]);
    if file_hz < MIN_FILE_RATE_HZ * (1.0 - csv::UNIFORM_TOLERANCE) {
        return Err(in_file(ComfortError::FileRateTooLow { file_hz, min_hz: MIN_FILE_RATE_HZ }));
    }
    let x = csv::resample(&ts, rate)
        .map_err(|e| ComfortError::InFile { path: path.display().to_string(), error: Box::new(e) })?;
    report_from_samples(&x, column, weighting, rate)
}

/// Usage line of [`cli`].
pub const USAGE: &str = "comfort FILE.csv --column NAME --weighting Wb|Wc|Wd|We|Wf|Wj|Wk|Wm [--rate HZ]";

/// The command line `FILE.csv --column NAME --weighting W [--rate HZ]` (arguments after the
/// subcommand name): returns the report's JSON, or an error message that includes the usage.
pub fn cli(args: &[String]) -> Result<String, ComfortError> {
    let usage = |m: String| ComfortError::Usage(m);
    let (mut file, mut column, mut weighting, mut rate) = (None, None, None, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value =
            |name: &str| it.next().cloned().ok_or_else(|| usage(format!("{name} needs a value\nusage: {USAGE}")));
        match a.as_str() {
            "--column" => column = Some(value("--column")?),
            "--weighting" => weighting = Some(value("--weighting")?.parse::<Weighting>()?),
            "--rate" => {
                let v = value("--rate")?;
                rate = Some(v.parse::<f64>().map_err(|_| usage(format!("--rate: '{v}' is not a number")))?);
            }
            "-h" | "--help" => return Err(usage(format!("usage: {USAGE}"))),
            s if s.starts_with("--") => return Err(usage(format!("unknown option {s}\nusage: {USAGE}"))),
            s if file.is_none() => file = Some(s.to_string()),
            s => return Err(usage(format!("unexpected argument {s}\nusage: {USAGE}"))),
        }
    }
    let file = file.ok_or_else(|| usage(format!("no CSV file given\nusage: {USAGE}")))?;
    let column = column.ok_or_else(|| usage(format!("--column is required\nusage: {USAGE}")))?;
    let weighting = weighting.ok_or_else(|| usage(format!("--weighting is required\nusage: {USAGE}")))?;
    Ok(comfort_report(Path::new(&file), &column, weighting, rate)?.to_json())
}
