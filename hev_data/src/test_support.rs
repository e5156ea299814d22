//! Helpers shared by the data sections' tests.

use crate::DEFAULT_TOML;

/// The default data file with the first occurrence of `from` replaced by `to` (which must
/// occur, so that a test cannot silently test the unchanged file).
pub(crate) fn replace(from: &str, to: &str) -> String {
    assert!(DEFAULT_TOML.contains(from), "{from}");
    DEFAULT_TOML.replacen(from, to, 1)
}
