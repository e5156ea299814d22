//! The errors of the comfort library: bad sampling rates, unknown weightings, malformed CSV
//! input and command-line mistakes, each with the message a user reads.

use crate::weighting::Weighting;

/// What went wrong in a comfort evaluation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ComfortError {
    /// The weighting filter's sampling rate is not a positive finite number.
    #[error("sampling rate must be a positive number of Hz, got {0}")]
    SamplingRate(f64),
    /// A stage of the weighting lies at or above the Nyquist frequency.
    #[error("{weighting}: sampling rate {fs} Hz too low for the stage at {corner_hz} Hz (needs more than {} Hz)", 2.0 * .corner_hz)]
    SamplingRateTooLow { weighting: Weighting, fs: f64, corner_hz: f64 },
    /// A weighting name that ISO 2631-1 / ISO 8041 does not define.
    #[error("unknown weighting '{name}' (expected one of {expected})")]
    UnknownWeighting { name: String, expected: String },
    /// The resampling rate is not a positive finite number.
    #[error("rate must be a positive number of Hz, got {0}")]
    ResampleRate(f64),
    /// A file sampled too coarsely for weighted vibration metrics.
    #[error(
        "sampled at {file_hz:.3} Hz (mean): weighted vibration metrics need a file sampled at {min_hz} Hz or \
         more, since a coarser file has lost (and folded back) what the weightings weigh; write it finer \
         (hevsim run --output-interval 0.01 or less; summary.json has the metrics at the full rate)"
    )]
    FileRateTooLow { file_hz: f64, min_hz: f64 },
    /// The tip-in traces (time, acceleration, pedal) differ in length.
    #[error("traces differ in length: t {t}, accel {accel}, pedal {pedal}")]
    TraceLengths { t: usize, accel: usize, pedal: usize },
    /// Fewer than the three samples a tip-in evaluation needs.
    #[error("tip-in evaluation needs at least 3 samples")]
    TooFewTipInSamples,
    /// No pedal change in the trace reaches the tip-in threshold.
    #[error("no pedal change larger than {0} in the trace")]
    NoPedalChange(f64),
    /// The tip-in time trace does not increase strictly.
    #[error("time must be strictly increasing")]
    TimeNotIncreasing,
    /// A file that cannot be read.
    #[error("{path}: cannot read: {message}")]
    Read { path: String, message: String },
    /// A CSV input without a header line.
    #[error("{input}: no header line")]
    NoHeader { input: String },
    /// The header has no column of that name.
    #[error("{at}: no column '{column}' (columns: {columns})")]
    NoColumn { at: String, column: String, columns: String },
    /// The column asked for is the time column.
    #[error("{at}: column '{column}' is the time column")]
    TimeColumn { at: String, column: String },
    /// A row with another number of fields than the header.
    #[error("{at}: {fields} fields, the header has {header}")]
    FieldCount { at: String, fields: usize, header: usize },
    /// A field that is not a finite number.
    #[error("{at}: '{value}' in column '{column}' is not a finite number")]
    NotANumber { at: String, value: String, column: String },
    /// A time stamp not after the previous one.
    #[error("{at}: time {t} s does not increase (previous {previous} s)")]
    TimeNotIncreasingAt { at: String, t: f64, previous: f64 },
    /// Fewer than two samples in a CSV input.
    #[error("{input}: fewer than 2 samples")]
    TooFewSamples { input: String },
    /// An error about the named file.
    #[error("{path}: {error}")]
    InFile { path: String, error: Box<ComfortError> },
    /// A command-line mistake; the message ends with the usage line.
    #[error("{0}")]
    Usage(String),
}
