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

pub(crate) fn parse(text: &str, origin: &str) -> Result<Parsed, CycleError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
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
    let mut fields: Vec<&str> = Vec::with_capacity(8);

    for (index, raw) in text.split('\n').enumerate() {
        let number = index + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let trimmed = line.trim();
        if trimmed.is_empty() {
            continue;
        }
        last_line = number;
        if let Some(comment) = trimmed.strip_prefix('#') {
            if header_fields.is_none() {
                parsed.comments.push(comment.to_owned());
            }
            continue;
        }
        fields.clear();
        fields.extend(trimmed.split(',').map(str::trim));

        let Some(expected) = header_fields else {
            header_fields = Some(check_header(&fields).map_err(|(kind, message)| error(number, kind, message))?);
            continue;
        };
        if fields.len() < expected {
            let missing = COLUMNS.get(fields.len()).map_or_else(String::new, |c| format!(": no value for `{c}`"));
            return Err(error(
                number,
                CycleErrorKind::MissingColumn,
                format!("{} field(s), the header names {expected}{missing}", fields.len()),
            ));
        }
        if fields.len() > expected {
            return Err(error(
                number,
                CycleErrorKind::ExtraField,
                format!("{} fields, the header names only {expected}", fields.len()),
            ));
        }
        let mut values = [0.0; 4];
        for ((value, field), column) in values.iter_mut().zip(&fields).zip(COLUMNS) {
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
