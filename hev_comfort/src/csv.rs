//! Reading a time series from a CSV file: a header line with the column names, then one row per
//! sample, the first column being time in seconds. Separator ',' (fields trimmed); empty lines
//! and lines starting with '#' are skipped. Errors name the file and the 1-based line.

use crate::error::ComfortError;
use std::path::Path;

use hev_cycle::csv::{reader, record_line};

/// One column of a CSV file against its time column.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeries {
    /// Column name.
    pub name: String,
    /// Time, s (strictly increasing).
    pub t: Vec<f64>,
    /// Values.
    pub x: Vec<f64>,
}

/// Read column `column` of the CSV file at `path`.
pub fn read_column(path: &Path, column: &str) -> Result<TimeSeries, ComfortError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ComfortError::Read { path: path.display().to_string(), message: e.to_string() })?;
    parse_column(&text, column, &path.display().to_string())
}

/// The next record that is neither blank nor a comment (first non-blank character '#'), with
/// its line; `None` at the end of the text.
fn next_row(
    text: &str,
    reader: &mut ::csv::Reader<&[u8]>,
    record: &mut ::csv::StringRecord,
    source: &str,
) -> Result<Option<usize>, ComfortError> {
    loop {
        // An error is not reachable from a `&str` without quoting (no I/O, valid UTF-8).
        let more = reader
            .read_record(record)
            .map_err(|e| ComfortError::Read { path: source.to_string(), message: e.to_string() })?;
        if !more {
            return Ok(None);
        }
        let first = record.get(0).unwrap_or_default();
        // The crate skips empty lines; a line of spaces is one blank field.
        if (record.len() == 1 && first.trim().is_empty()) || first.trim_start().starts_with('#') {
            continue;
        }
        return Ok(Some(record_line(text, record).unwrap_or(0)));
    }
}

/// Parse column `column` from CSV `text`; `source` names the input in error messages.
pub fn parse_column(text: &str, column: &str, source: &str) -> Result<TimeSeries, ComfortError> {
    let mut reader = reader(text);
    let mut record = ::csv::StringRecord::new();
    let hline = next_row(text, &mut reader, &mut record, source)?
        .ok_or_else(|| ComfortError::NoHeader { input: source.to_string() })?;
    let names: Vec<String> = record.iter().map(|s| s.trim().trim_matches('"').to_owned()).collect();
    let col = names.iter().position(|n| *n == column).ok_or_else(|| ComfortError::NoColumn {
        at: format!("{source}:{hline}"),
        column: column.to_string(),
        columns: names.join(", "),
    })?;
    if col == 0 {
        return Err(ComfortError::TimeColumn { at: format!("{source}:{hline}"), column: column.to_string() });
    }
    let (mut t, mut x) = (Vec::new(), Vec::new());
    while let Some(ln) = next_row(text, &mut reader, &mut record, source)? {
        if record.len() != names.len() {
            return Err(ComfortError::FieldCount {
                at: format!("{source}:{ln}"),
                fields: record.len(),
                header: names.len(),
            });
        }
        let num = |k: usize| {
            let field = record.get(k).unwrap_or_default().trim();
            field.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| ComfortError::NotANumber {
                at: format!("{source}:{ln}"),
                value: field.to_string(),
                column: names[k].clone(),
            })
        };
        let (tv, xv) = (num(0)?, num(col)?);
        if let Some(&last) = t.last() {
            if tv <= last {
                return Err(ComfortError::TimeNotIncreasingAt { at: format!("{source}:{ln}"), t: tv, previous: last });
            }
        }
        t.push(tv);
        x.push(xv);
    }
    if t.len() < 2 {
        return Err(ComfortError::TooFewSamples { input: source.to_string() });
    }
    Ok(TimeSeries { name: column.to_string(), t, x })
}

/// Relative tolerance within which every time step must equal 1/rate for the samples to be
/// used as they are.
pub const UNIFORM_TOLERANCE: f64 = 1e-6;

/// The series on a uniform grid at `rate_hz`, starting at the first time stamp and ending at
/// the last grid point not after the last time stamp. If every step of the file already equals
/// 1/rate (within [`UNIFORM_TOLERANCE`]) the samples are returned unchanged; otherwise they are
/// linearly interpolated. No anti-alias filter is applied when the file is sampled faster than
/// `rate_hz`: content above rate/2 folds back (the weightings' band-limiting at 100 Hz does not
/// help against that, it acts after the resampling).
pub fn resample(ts: &TimeSeries, rate_hz: f64) -> Result<Vec<f64>, ComfortError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(ComfortError::ResampleRate(rate_hz));
    }
    let dt = 1.0 / rate_hz;
    if ts.t.windows(2).all(|w| ((w[1] - w[0]) - dt).abs() <= UNIFORM_TOLERANCE * dt) {
        return Ok(ts.x.clone());
    }
    let (t0, t1) = (ts.t[0], ts.t[ts.t.len() - 1]);
    let n = ((t1 - t0) / dt * (1.0 + 1e-12)).floor() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let tk = t0 + k as f64 * dt;
        while j + 2 < ts.t.len() && ts.t[j + 1] < tk {
            j += 1;
        }
        let (ta, tb) = (ts.t[j], ts.t[j + 1]);
        let f = ((tk - ta) / (tb - ta)).clamp(0.0, 1.0);
        out.push(ts.x[j] + f * (ts.x[j + 1] - ts.x[j]));
    }
    Ok(out)
}
