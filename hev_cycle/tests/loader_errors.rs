//! Every loader error names the file and the right line (`file:line: message`).

// Test helpers may unwrap and panic: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::path::PathBuf;

use hev_cycle::{Cycle, CycleErrorKind};

const H: &str = "time_s,speed_mps,grade_rad,speed_limit_mps";

fn dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hev_cycle_loader_errors");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `text` to `<case>.csv`, loads it and checks kind, line, the `file:line: ` prefix
/// and a fragment of the message.
fn expect_error(case: &str, text: &str, kind: CycleErrorKind, line: usize, fragment: &str) {
    let path = dir().join(format!("{case}.csv"));
    std::fs::write(&path, text).unwrap();
    let e = Cycle::from_csv_file(&path).unwrap_err();
    let shown = e.to_string();
    assert_eq!(e.kind(), kind, "{case}: {shown}");
    assert_eq!(e.line(), Some(line), "{case}: {shown}");
    assert_eq!(e.origin(), path.display().to_string(), "{case}");
    let prefix = format!("{}:{line}: ", path.display());
    assert!(shown.starts_with(&prefix), "{case}: '{shown}' should start with '{prefix}'");
    assert!(e.message().contains(fragment), "{case}: '{shown}' should contain '{fragment}'");
    // The same text through from_csv_str gives the same error.
    assert_eq!(Cycle::from_csv_str(text, &path.display().to_string()).unwrap_err(), e, "{case}");
}

#[test]
fn file_level_errors() {
    use CycleErrorKind::*;
    expect_error("empty", "", Empty, 1, "empty file");
    expect_error("blank_lines_only", "\n\n  \n", Empty, 1, "empty file");
    expect_error("comments_only", "# just\n# comments\n", Empty, 2, "only comments");
    expect_error("no_header", "0,0,0,10\n1,1,0,10\n", Header, 1, "missing header");
    expect_error("wrong_header", "# units in the names\ntime,speed,grade,limit\n0,0,0,10\n", Header, 2, "`time`");
    expect_error(
        "swapped_columns",
        "time_s,speed_mps,speed_limit_mps,grade_rad\n0,0,10,0\n",
        Header,
        1,
        "column 3 of the header is `speed_limit_mps`, expected `grade_rad`",
    );
    expect_error(
        "header_missing_column",
        "time_s,speed_mps,grade_rad\n0,0,0\n1,1,0\n",
        MissingColumn,
        1,
        "`speed_limit_mps`",
    );
    expect_error("one_sample", &format!("{H}\n0,0,0,10\n"), TooFewSamples, 2, "1 sample(s)");
    expect_error("no_samples", &format!("# c\n{H}\n\n"), TooFewSamples, 2, "0 sample(s)");
}

#[test]
fn line_level_errors() {
    use CycleErrorKind::*;
    let at_line_4 = |case: &str, bad: &str, kind, fragment: &str| {
        expect_error(case, &format!("# comment\n{H}\n0,0,0,10\n{bad}\n3,0,0,10\n"), kind, 4, fragment);
    };
    at_line_4("missing_column", "1,1,0", MissingColumn, "no value for `speed_limit_mps`");
    at_line_4("missing_two_columns", "1,1", MissingColumn, "no value for `grade_rad`");
    at_line_4("extra_field", "1,1,0,10,5", ExtraField, "5 fields");
    at_line_4("not_a_number", "1,fast,0,10", NotANumber, "`fast` in column `speed_mps`");
    at_line_4("empty_value", "1,1,,10", NotANumber, "empty value in column `grade_rad`");
    at_line_4("nan", "1,NaN,0,10", NotFinite, "speed_mps is NaN");
    at_line_4("inf", "1,1,0,inf", NotFinite, "speed_limit_mps is inf");
    at_line_4("nan_time", "nan,1,0,10", NotFinite, "time_s is NaN");
    at_line_4("negative_speed", "1,-0.5,0,10", NegativeSpeed, "speed_mps -0.5 is negative");
    at_line_4("negative_limit", "1,1,0,-10", SpeedLimitNotPositive, "speed_limit_mps -10 must be positive");
    at_line_4("zero_limit", "1,1,0,0", SpeedLimitNotPositive, "speed_limit_mps 0 must be positive");
    at_line_4("time_repeated", "0,1,0,10", TimeNotIncreasing, "time_s 0 does not come after the previous sample's 0");
    at_line_4(
        "time_backwards",
        "-1,1,0,10",
        TimeNotIncreasing,
        "time_s -1 does not come after the previous sample's 0",
    );
    at_line_4("speed_in_kmh", "1,120,0,10", OutOfRange, "speed_mps 120 is above 100 m/s");
    at_line_4("grade_in_percent", "1,1,5,10", OutOfRange, "grade_rad 5 is outside");
    at_line_4("downhill_grade", "1,1,-0.51,10", OutOfRange, "grade_rad -0.51 is outside");
    at_line_4("limit_in_kmh", "1,1,0,130", OutOfRange, "speed_limit_mps 130 is above 100 m/s");
    expect_error(
        "first_time_not_zero",
        &format!("{H}\n1,0,0,10\n2,0,0,10\n"),
        FirstTimeNotZero,
        2,
        "first time_s is 1",
    );
}

#[test]
fn lines_count_blank_lines_comments_and_crlf() {
    let text = format!("\u{feff}# c1\r\n\r\n# c2\r\n{H}\r\n0,0,0,10\r\n\r\n# skipped\r\n1,1,0,10\r\n2,x,0,10\r\n");
    expect_error("crlf", &text, CycleErrorKind::NotANumber, 9, "`x`");
}

#[test]
fn unreadable_file() {
    let path = dir().join("does_not_exist.csv");
    let e = Cycle::from_csv_file(&path).unwrap_err();
    assert_eq!(e.kind(), CycleErrorKind::Io);
    assert_eq!(e.line(), None);
    assert!(e.to_string().starts_with(&format!("{}: cannot read the file", path.display())), "{e}");
}
