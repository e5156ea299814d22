//! The loader's error: where (file and line) and what.

/// What went wrong; [`CycleError::message`] has the details.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CycleErrorKind {
    /// The file could not be read.
    Io,
    /// The file is empty or holds only comments and blank lines.
    Empty,
    /// The header line is missing or names the wrong columns.
    Header,
    /// The header or a data line has fewer than the four columns.
    MissingColumn,
    /// A data line has more fields than the header names.
    ExtraField,
    /// A value is not a number.
    NotANumber,
    /// A value is NaN or infinite.
    NotFinite,
    /// A speed is negative.
    NegativeSpeed,
    /// A speed limit is zero or negative.
    SpeedLimitNotPositive,
    /// A time is not greater than the one before.
    TimeNotIncreasing,
    /// The first time is not 0.
    FirstTimeNotZero,
    /// Fewer than two samples.
    TooFewSamples,
    /// A value is absurd: speed or speed limit above [`crate::MAX_SPEED`], |grade| above
    /// [`crate::MAX_GRADE`].
    OutOfRange,
    /// Columns of different lengths, an empty list to concatenate, a bad scale factor.
    InvalidArgument,
    /// Concatenation: the speed at the end of one cycle differs from the start of the next.
    JointMismatch,
}

/// An error of the cycle loader or of a cycle operation. `Display` gives
/// `origin:line: message` (`origin: message` when no line applies), where `origin` is the
/// file path (or the origin passed to [`crate::Cycle::from_csv_str`], or the cycle name).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{origin}{}: {message}", .line.map_or_else(String::new, |l| format!(":{l}")))]
pub struct CycleError {
    origin: String,
    line: Option<usize>,
    kind: CycleErrorKind,
    message: String,
}

impl CycleError {
    pub(crate) fn new(origin: &str, line: Option<usize>, kind: CycleErrorKind, message: impl Into<String>) -> Self {
        CycleError { origin: origin.to_owned(), line, kind, message: message.into() }
    }

    /// The file (or origin, or cycle name) the error is about.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The 1-based line of the file, counting every line (comments and blank ones too).
    pub fn line(&self) -> Option<usize> {
        self.line
    }

    pub fn kind(&self) -> CycleErrorKind {
        self.kind
    }

    /// The message without the location.
    pub fn message(&self) -> &str {
        &self.message
    }
}
