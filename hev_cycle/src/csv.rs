//! Reading and writing the cycle CSV format (described in the crate documentation).

use std::fmt::Write as _;

use crate::{check_sample, Cycle, CycleError, CycleErrorKind, COLUMNS};

pub(crate) struct Parsed {
    pub(crate) comments: Vec<String>,
    pub(crate) time: Vec<f64>,
    pub(crate) speed: Vec<f64>,
    pub(crate) grade: Vec<f64>,
    pub(crate) speed_limit: Vec<f64>,
}

fn header_text() -> String {
    COLUMNS.join(",")
}

/// The `csv` crate's reader configured for the project's CSV files (drive cycles, comfort
/// traces, `results.csv`): it splits lines into fields exactly as `line.split(',')` on
/// `text.split('\n')` did before the crate was used; header, comments, field counts and
/// numbers are the caller's.
pub fn reader(text: &str) -> ::csv::Reader<&[u8]> {
    ::csv::ReaderBuilder::new()
        // The header is checked by `check_header`, with this crate's messages.
        .has_headers(false)
        // Rows of any length: the field-count errors (MissingColumn, ExtraField) stay ours.
        .flexible(true)
        // The format has no quoting: `"1.0"` is not a number and every ',' separates fields.
        .quoting(false)
        // Only '\n' ends a line (a '\r' before it is trimmed with the last field); the
        // crate's default would also end a line at a lone '\r'.
        .terminator(::csv::Terminator::Any(b'\n'))
        // The crate skips a leading UTF-8 byte-order mark, as the format says (once, as before).
        // No `comment(Some(b'#'))`: a comment may be indented and the leading comments are
        // kept (`Cycle::comments`), so comments are recognised in `parse`. No `trim`: the crate
        // trims ASCII whitespace only, the fields are trimmed with `str::trim` as before.
        .from_reader(text.as_bytes())
}

/// The 1-based line `record` begins on. The crate's record position is where it began
/// reading, before the byte-order mark and the empty lines it skipped (with
/// `Terminator::Any(b'\n')` an empty line is one '\n'), so these are counted on.
pub fn record_line(text: &str, record: &::csv::StringRecord) -> Option<usize> {
    let start = record.position()?;
    let byte = usize::try_from(start.byte()).ok()?;
    let rest = text.as_bytes().get(byte..)?;
    // Before the first record the crate also skips a UTF-8 byte-order mark.
    let rest = if byte == 0 { rest.strip_prefix(b"\xef\xbb\xbf").unwrap_or(rest) } else { rest };
    let skipped = rest.iter().take_while(|&&b| b == b'\n').count();
    Some(usize::try_from(start.line()).ok()? + skipped)
}

pub(crate) fn parse(text: &str, origin: &str) -> Result<Parsed, CycleError> {
    let error = |line: usize, kind: CycleErrorKind, message: String| CycleError::new(origin, Some(line), kind, message);
    let mut parsed = Parsed {
        comments: Vec::new(),
        time: Vec::new(),
        speed: Vec::new(),
        grade: Vec::new(),
        speed_limit: Vec::new(),
    };
    let mut header_fields: Option<usize> = None;
    let mut last_line = 0;
    let mut previous_time = None;
    let mut reader = reader(text);
    let mut record = ::csv::StringRecord::new();

    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            // Not reachable from a `&str` without quoting (no I/O, valid UTF-8); kept an error.
            Err(e) => {
                let line = e.position().map_or(last_line + 1, |p| p.line() as usize);
                return Err(error(line, CycleErrorKind::Io, format!("cannot read the text: {e}")));
            }
        }
        let number = record_line(text, &record).unwrap_or(last_line + 1);
        let first = record.get(0).unwrap_or_default();
        // The crate skips empty lines; a line of spaces is one blank field.
        if record.len() == 1 && first.trim().is_empty() {
            continue;
        }
        last_line = number;
        if first.trim_start().starts_with('#') {
            if header_fields.is_none() {
                // The line as it was (no quoting: the fields joined by ',' are the line).
                let line = record.iter().collect::<Vec<_>>().join(",");
                parsed.comments.push(line.trim().strip_prefix('#').unwrap_or_default().to_owned());
            }
            continue;
        }
        let fields = record.len();

        let Some(expected) = header_fields else {
            let names: Vec<&str> = record.iter().map(str::trim).collect();
            header_fields = Some(check_header(&names).map_err(|(kind, message)| error(number, kind, message))?);
            continue;
        };
        if fields < expected {
            let missing = COLUMNS.get(fields).map_or_else(String::new, |c| format!(": no value for `{c}`"));
            return Err(error(
                number,
                CycleErrorKind::MissingColumn,
                format!("{fields} field(s), the header names {expected}{missing}"),
            ));
        }
        if fields > expected {
            return Err(error(
                number,
                CycleErrorKind::ExtraField,
                format!("{fields} fields, the header names only {expected}"),
            ));
        }
        let mut values = [0.0; 4];
        for ((value, field), column) in values.iter_mut().zip(record.iter().map(str::trim)).zip(COLUMNS) {
            *value = field.parse::<f64>().map_err(|_| {
                let message = if field.is_empty() {
                    format!("empty value in column `{column}`")
                } else {
                    format!("`{field}` in column `{column}` is not a number")
                };
                error(number, CycleErrorKind::NotANumber, message)
            })?;
        }
        let [t, v, grade, limit] = values;
        check_sample(previous_time, t, v, grade, limit).map_err(|(kind, message)| error(number, kind, message))?;
        previous_time = Some(t);
        parsed.time.push(t);
        parsed.speed.push(v);
        parsed.grade.push(grade);
        parsed.speed_limit.push(limit);
    }

    if header_fields.is_none() {
        let message = if last_line == 0 {
            format!("empty file; expected the header `{}` and samples", header_text())
        } else {
            format!("no header: the file holds only comments; expected `{}`", header_text())
        };
        return Err(error(last_line.max(1), CycleErrorKind::Empty, message));
    }
    if parsed.time.len() < 2 {
        return Err(error(
            last_line,
            CycleErrorKind::TooFewSamples,
            format!("{} sample(s) at the end of the file; a cycle needs at least 2", parsed.time.len()),
        ));
    }
    Ok(parsed)
}

/// The number of header fields, or what is wrong with the header.
fn check_header(fields: &[&str]) -> Result<usize, (CycleErrorKind, String)> {
    if fields.first().is_some_and(|f| f.parse::<f64>().is_ok()) {
        return Err((
            CycleErrorKind::Header,
            format!("missing header: found a data line where `{}` was expected", header_text()),
        ));
    }
    for (j, column) in COLUMNS.iter().enumerate() {
        match fields.get(j) {
            None => {
                return Err((
                    CycleErrorKind::MissingColumn,
                    format!("the header lacks the column `{column}`; it must begin with `{}`", header_text()),
                ))
            }
            Some(found) if found != column => {
                return Err((
                    CycleErrorKind::Header,
                    format!(
                        "column {} of the header is `{found}`, expected `{column}`; the header must begin with `{}`",
                        j + 1,
                        header_text()
                    ),
                ))
            }
            Some(_) => {}
        }
    }
    Ok(fields.len())
}

pub(crate) fn write(cycle: &Cycle) -> String {
    let mut out = String::with_capacity(256 + 64 * cycle.time.len());
    for comment in &cycle.comments {
        out.push('#');
        out.push_str(comment);
        out.push('\n');
    }
    out.push_str(&header_text());
    out.push('\n');
    for i in 0..cycle.time.len() {
        // Writing into a String cannot fail.
        let _ =
            writeln!(out, "{:?},{:?},{:?},{:?}", cycle.time[i], cycle.speed[i], cycle.grade[i], cycle.speed_limit[i]);
    }
    out
}
