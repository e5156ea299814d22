//! Settable entries of the data file and overrides of them by name
//! (`battery.capacity = 29.1`), shared by `hevsim run --set data.…`, `hevsim sweep` and
//! `hevsim params`.
//!
//! An entry is one scalar `key = { value = …, unit = …, source = … }` of a section. Its
//! plausible range is the one the section's `check` applies (recorded while the default file
//! is checked, so the range has one source of truth), its meaning is the doc comment of the
//! field in this crate's source. An override keeps the file's own unit: the value is written
//! into the entry's line of the text (every other line and comment stays as it is) and the
//! whole file is checked again, so an out-of-range value fails with the same message as in
//! an edited file.

use std::cell::RefCell;

use crate::{DataError, VehicleData, DEFAULT_TOML};

/// One scalar entry of the data file.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// `section.key`.
    pub key: String,
    pub value: f64,
    pub unit: String,
    /// The plausible range `check` applies (`None` if the entry is not range-checked).
    pub range: Option<(f64, f64)>,
    /// What the entry is (the field's doc comment).
    pub meaning: String,
    pub source: String,
}

/// A range check seen while recording: key, unit, min, max.
type Recorded = (String, f64, f64);

thread_local! {
    /// While [`recorded_ranges`] runs: every `Quantity::check` of this thread.
    static RECORDER: RefCell<Option<Vec<Recorded>>> = const { RefCell::new(None) };
}

/// Called by `Quantity::check`: notes the range while a recording is on.
pub(crate) fn record_range(key: &str, min: f64, max: f64) {
    RECORDER.with(|r| {
        if let Ok(mut r) = r.try_borrow_mut() {
            if let Some(list) = r.as_mut() {
                list.push((key.to_owned(), min, max));
            }
        }
    });
}

/// The range of every entry that `VehicleData::check` applies, from checking `data`.
fn recorded_ranges(data: &VehicleData) -> Vec<Recorded> {
    RECORDER.with(|r| {
        if let Ok(mut r) = r.try_borrow_mut() {
            *r = Some(Vec::new());
        }
    });
    let _ = data.check("");
    RECORDER.with(|r| r.try_borrow_mut().ok().and_then(|mut r| r.take()).unwrap_or_default())
}

/// This crate's sources, whose doc comments give the entries' meaning.
const SOURCES: [&str; 12] = [
    include_str!("lib.rs"),
    include_str!("vehicle.rs"),
    include_str!("battery.rs"),
    include_str!("machine.rs"),
    include_str!("engine.rs"),
    include_str!("driveline.rs"),
    include_str!("tyre.rs"),
    include_str!("chassis.rs"),
    include_str!("driver.rs"),
    include_str!("strategy.rs"),
    include_str!("pcs.rs"),
    include_str!("driveability.rs"),
];

/// The fields of `pub struct NAME` in the sources: (field, type, doc comment).
fn struct_fields(name: &str) -> Vec<(String, String, String)> {
    let header = format!("pub struct {name} {{");
    let mut out = Vec::new();
    for text in SOURCES {
        let Some(start) = text.find(&header) else { continue };
        let mut doc = String::new();
        for line in text[start + header.len()..].lines() {
            let t = line.trim();
            if t.starts_with('}') {
                break;
            }
            if let Some(d) = t.strip_prefix("///") {
                if !doc.is_empty() {
                    doc.push(' ');
                }
                doc.push_str(d.trim());
            } else if let Some((field, ty)) = t.strip_prefix("pub ").and_then(|f| f.split_once(':')) {
                out.push((field.trim().to_owned(), ty.trim().trim_end_matches(',').to_owned(), doc.clone()));
                doc.clear();
            } else if !t.starts_with("#[") {
                doc.clear();
            }
        }
    }
    out
}

/// Every scalar entry of `text` (a data file) with its value, unit, range, meaning and
/// source, in the file's section order.
pub fn entries(text: &str, origin: &str) -> Result<Vec<Entry>, DataError> {
    let data = VehicleData::from_toml(text, origin)?;
    let ranges = recorded_ranges(&data);
    let table: toml::Table = toml::from_str(text).map_err(|e| DataError(format!("{origin}: {}", e.message())))?;
    let mut out = Vec::new();
    for (section, ty, _) in struct_fields("VehicleData") {
        let Some(toml::Value::Table(entries)) = table.get(&section) else { continue };
        for (field, field_ty, doc) in struct_fields(&ty) {
            // An optional entry (`Option<Quantity>`) is listed where the file has it.
            if field_ty != "Quantity" && field_ty != "Option<Quantity>" {
                continue;
            }
            let Some(q) = entries.get(&field).and_then(|v| v.as_table()) else { continue };
            let key = format!("{section}.{field}");
            let number = |v: Option<&toml::Value>| v.and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)));
            let text_of = |name: &str| q.get(name).and_then(|v| v.as_str()).unwrap_or_default().to_owned();
            out.push(Entry {
                value: number(q.get("value")).unwrap_or(f64::NAN),
                unit: text_of("unit"),
                range: ranges.iter().find(|(k, _, _)| *k == key).map(|&(_, lo, hi)| (lo, hi)),
                meaning: doc,
                source: text_of("source"),
                key,
            });
        }
    }
    Ok(out)
}

/// The `count` names of `names` nearest to `name` (Jaro–Winkler similarity), best first.
pub fn nearest<'a>(name: &str, names: impl IntoIterator<Item = &'a str>, count: usize) -> Vec<&'a str> {
    let mut scored: Vec<(f64, &str)> = names.into_iter().map(|n| (strsim::jaro_winkler(name, n), n)).collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
    scored.into_iter().take(count).map(|(_, n)| n).collect()
}

/// `text` (a data file) with the value of each `(section.key, value)` replaced, in the
/// file's own unit; checked like a file on loading. An unknown key names the nearest ones;
/// a value that is not a number or is outside the entry's range is an error naming the
/// key.
pub fn apply_overrides(text: &str, origin: &str, overrides: &[(String, String)]) -> Result<String, DataError> {
    if overrides.is_empty() {
        return Ok(text.to_owned());
    }
    let known = entries(text, origin)?;
    let mut out: Vec<String> = text.lines().map(str::to_owned).collect();
    for (key, value) in overrides {
        let number: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| DataError(format!("data.{key} = '{value}': not a number")))?;
        if !known.iter().any(|e| e.key == *key) {
            if let Some((section, field)) = optional_field(key) {
                return Err(DataError(format!(
                    "data.{key}: {origin} has no `{field}`, an optional entry of [{section}] (absent, its fall-back \
                     applies; `hevsim params` shows the default file's entry and what it means); add `{field} = \
                     {{ value = …, unit = …, source = … }}` under [{section}] to set it"
                )));
            }
            let near = nearest(key, known.iter().map(|e| e.key.as_str()), 3);
            return Err(DataError(format!(
                "data.{key}: no such entry in the data file; nearest: {} (hevsim params lists every name)",
                near.iter().map(|n| format!("data.{n}")).collect::<Vec<_>>().join(", ")
            )));
        }
        let (section, field) = key.split_once('.').unwrap_or_default();
        let line = find_entry_line(&out, section, field).ok_or_else(|| {
            DataError(format!("{origin}: data.{key}: not written on one line as `{field} = {{ value = … }}`"))
        })?;
        out[line] = replace_value(&out[line], number)
            .ok_or_else(|| DataError(format!("{origin}: data.{key}: no `value = …` on its line")))?;
    }
    let mut changed = out.join("\n");
    changed.push('\n');
    let with = overrides.iter().map(|(k, v)| format!("data.{k}={v}")).collect::<Vec<_>>().join(" ");
    let data_origin = format!("{origin} with {with}");
    VehicleData::from_toml(&changed, &data_origin)?;
    // The text edit took: each entry now reads the value asked for.
    let now = entries(&changed, &data_origin)?;
    for (key, value) in overrides {
        let want: f64 = value.trim().parse().unwrap_or(f64::NAN);
        if now.iter().find(|e| e.key == *key).map(|e| e.value) != Some(want) {
            return Err(DataError(format!("{origin}: data.{key}: the override did not take")));
        }
    }
    Ok(changed)
}

/// The section and field of `key` (`section.field`) if the field is an optional entry
/// (`Option<Quantity>`) of its section.
fn optional_field(key: &str) -> Option<(&str, &str)> {
    let (section, field) = key.split_once('.')?;
    let (_, ty, _) = struct_fields("VehicleData").into_iter().find(|(name, _, _)| name == section)?;
    struct_fields(&ty).iter().any(|(name, t, _)| name == field && t == "Option<Quantity>").then_some((section, field))
}

/// The default data file with `overrides` applied.
pub fn default_with_overrides(overrides: &[(String, String)]) -> Result<String, DataError> {
    apply_overrides(DEFAULT_TOML, crate::DEFAULT_FILE_NAME, overrides)
}

/// Index of the line `field = { … }` of `[section]`.
fn find_entry_line(lines: &[String], section: &str, field: &str) -> Option<usize> {
    let header = format!("[{section}]");
    let mut inside = false;
    for (i, line) in lines.iter().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t == header;
            continue;
        }
        if inside {
            if let Some(rest) = t.strip_prefix(field) {
                if rest.trim_start().starts_with('=') && rest.contains("value") {
                    return Some(i);
                }
            }
        }
    }
    None
}

/// `line` with the number after `value =` replaced by `value` (written so that it reads
/// back as the same f64, always with a decimal point or exponent: TOML floats).
fn replace_value(line: &str, value: f64) -> Option<String> {
    let at = line.find("value")?;
    let after = &line[at + "value".len()..];
    let eq = after.find('=')?;
    let number_start = at + "value".len() + eq + 1;
    let rest = &line[number_start..];
    let end = rest.find([',', '}']).map(|e| number_start + e)?;
    Some(format!("{} {value:?}{}", &line[..number_start], &line[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(key: &str, value: &str) -> Vec<(String, String)> {
        vec![(key.to_owned(), value.to_owned())]
    }

    #[test]
    fn an_override_changes_one_value_and_keeps_unit_and_comments() {
        let text = default_with_overrides(&set("battery.capacity", "29.1")).unwrap();
        let data = VehicleData::from_toml(&text, "x").unwrap();
        assert_eq!(data.battery.capacity.value, 29.1);
        assert_eq!(data.battery.capacity.unit, "A.h");
        // Everything else unchanged: the default with the value put back equals the default.
        let mut back = data.clone();
        back.battery.capacity.value = 19.4;
        assert_eq!(back, VehicleData::default_data().unwrap());
        assert_eq!(text.lines().count(), DEFAULT_TOML.lines().count());
        assert!(text.starts_with("# Default vehicle data"));
    }

    #[test]
    fn integers_and_negative_values_are_written_as_floats() {
        let text = default_with_overrides(&set("battery.power_charge_max", "-60000")).unwrap();
        assert_eq!(VehicleData::from_toml(&text, "x").unwrap().battery.power_charge_max.value, -60000.0);
    }

    #[test]
    fn out_of_range_unknown_and_malformed_values_are_errors() {
        let e = default_with_overrides(&set("battery.capacity", "900")).unwrap_err();
        assert!(e.0.contains("battery.capacity: 900 A.h is outside the plausible range [1, 500] A.h"), "{e}");
        assert!(e.0.contains("with data.battery.capacity=900"), "{e}");
        let e = default_with_overrides(&set("battery.capacty", "20")).unwrap_err();
        assert!(e.0.contains("nearest: data.battery.capacity"), "{e}");
        let e = default_with_overrides(&set("battery.capacity", "lots")).unwrap_err();
        assert!(e.0.contains("not a number"), "{e}");
        let e = default_with_overrides(&set("battery.ocv", "3")).unwrap_err();
        assert!(e.0.contains("no such entry"), "{e}");
        // An optional entry the file does not have: how to add it, not a look-alike's name.
        let line = DEFAULT_TOML.lines().find(|l| l.starts_with("start_fuel_time")).unwrap();
        let without = DEFAULT_TOML.replace(line, "");
        let e = apply_overrides(&without, "old.toml", &set("pcs.start_fuel_time", "0.5")).unwrap_err();
        assert!(e.0.contains("old.toml has no `start_fuel_time`, an optional entry of [pcs]"), "{e}");
        assert!(!e.0.contains("nearest"), "{e}");
        assert_eq!(apply_overrides(DEFAULT_TOML, "x", &set("pcs.start_fuel_time", "0.5")).map(|_| ()), Ok(()));
    }

    #[test]
    fn entries_carry_value_unit_range_and_meaning() {
        let all = entries(DEFAULT_TOML, "x").unwrap();
        let cap = all.iter().find(|e| e.key == "battery.capacity").unwrap();
        assert_eq!((cap.value, cap.unit.as_str(), cap.range), (19.4, "A.h", Some((1.0, 500.0))));
        assert!(cap.meaning.contains("capacity Q_nom"), "{}", cap.meaning);
        assert!(cap.source.starts_with("assumption"));
        let em = all.iter().find(|e| e.key == "traction_machine.torque_max").unwrap();
        assert_eq!(em.value, 307.0);
        // Every scalar of the file is listed, once.
        let table: toml::Table = toml::from_str(DEFAULT_TOML).unwrap();
        let scalars: usize = table
            .values()
            .filter_map(|v| v.as_table())
            .map(|s| s.values().filter(|v| v.as_table().is_some_and(|t| t.contains_key("value"))).count())
            .sum();
        assert_eq!(all.len(), scalars);
        assert!(all.iter().all(|e| !e.meaning.is_empty()), "an entry without a doc comment");
    }

    #[test]
    fn nearest_names() {
        assert_eq!(
            nearest("batery.capacity", ["battery.capacity", "vehicle.mass", "battery.soc_min"], 1),
            ["battery.capacity"]
        );
    }
}
