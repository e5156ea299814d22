//! The sweep's results table: one row per case with `case`, `status`, `error`, every factor
//! and every field of the case's `summary.json` (nested objects flattened to `outer.inner`),
//! as CSV (appended and flushed row by row) and as Parquet (typed columns, written at the
//! end).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{ConvertedType, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde_json::Value;

use crate::cosim::Totals;
use crate::summary::{FuelData, Summary};

/// The columns every table starts with.
pub const LEAD: [&str; 3] = ["case", "status", "error"];

/// `value` flattened: objects become `prefix.key` entries, arrays stay JSON text.
fn flatten(prefix: &str, value: &Value, out: &mut Vec<(String, Value)>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                flatten(&name, v, out);
            }
        }
        other => out.push((prefix.to_owned(), other.clone())),
    }
}

/// A summary's fields, flattened, in serialisation order.
pub fn summary_fields(summary: &Summary) -> Result<Vec<(String, Value)>, String> {
    let value = serde_json::to_value(summary).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    flatten("", &value, &mut out);
    Ok(out)
}

/// The summary columns: the fields of a summary of a one-second run at 1 ms (every optional
/// metric present), so that any field `Summary` gains becomes a column.
pub fn summary_columns() -> Result<Vec<String>, String> {
    let second = |w| {
        let mut m = hev_comfort::WeightedMetrics::new(w, 1000.0).ok()?;
        (0..1000).for_each(|_| m.push(0.0));
        Some(m)
    };
    let totals = Totals {
        duration: 1.0,
        seat_x: second(crate::cosim::SEAT_X_WEIGHTING),
        seat_z: second(crate::cosim::SEAT_Z_WEIGHTING),
        ..Totals::default()
    };
    let fuel = FuelData { battery_energy: 1.0, lower_heating_value: 1.0, density: 1.0 };
    let s = Summary::new("", 0, "", 1e-3, &totals, fuel, 0.0);
    Ok(summary_fields(&s)?.into_iter().map(|(k, _)| k).collect())
}

/// A JSON value as a table cell: numbers in serde_json's shortest round-trip form, strings
/// as they are, null empty, objects and arrays as JSON text.
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        other => other.to_string(),
    }
}

/// The table row of a case: `case`, `status`, `error`, the factors, the summary columns.
pub fn row(
    case: usize,
    factors: &[String],
    outcome: &Result<Summary, String>,
    summary_columns: &[String],
) -> Result<Vec<String>, String> {
    let mut out = vec![case.to_string()];
    match outcome {
        Ok(summary) => {
            out.extend(["ok".to_owned(), String::new()]);
            out.extend(factors.iter().cloned());
            let fields: BTreeMap<String, Value> = summary_fields(summary)?.into_iter().collect();
            for c in summary_columns {
                // A field that is an object in this run but was null in the template run
                // keeps its JSON text under its own name.
                let v = fields.get(c).cloned().or_else(|| {
                    let value = serde_json::to_value(summary).ok()?;
                    c.split('.').try_fold(value, |v, k| v.get(k).cloned())
                });
                out.push(v.as_ref().map(cell).unwrap_or_default());
            }
        }
        Err(e) => {
            out.extend(["failed".to_owned(), e.replace(['\n', '\r'], " ").trim().to_owned()]);
            out.extend(factors.iter().cloned());
            out.extend(summary_columns.iter().map(|_| String::new()));
        }
    }
    Ok(out)
}

/// A table read back: header and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads a `sweep.csv`; a last line cut short (an interrupted sweep) and any row with the
    /// wrong number of fields are dropped.
    pub fn read_csv(path: &Path) -> Result<Self, String> {
        let mut reader = csv::ReaderBuilder::new()
            .flexible(true)
            .from_path(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let header: Vec<String> =
            reader.headers().map_err(|e| format!("{}: {e}", path.display()))?.iter().map(str::to_owned).collect();
        let mut records: Vec<csv::StringRecord> = reader.records().filter_map(Result::ok).collect();
        // Every row is written with its newline: a file that does not end in one was cut
        // inside its last row, which may still have all its fields (cut in the last one).
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        if bytes.last() != Some(&b'\n') {
            records.pop();
        }
        let rows = records
            .iter()
            .filter(|r| r.len() == header.len() && r.get(0).is_some_and(|c| c.parse::<usize>().is_ok()))
            .map(|r| r.iter().map(str::to_owned).collect())
            .collect();
        Ok(Table { header, rows })
    }

    /// The case number of a row.
    pub fn case_of(row: &[String]) -> usize {
        row.first().and_then(|c| c.parse().ok()).unwrap_or(usize::MAX)
    }

    /// Rows sorted by case; one row per case (the first kept).
    pub fn sorted(mut self) -> Self {
        self.rows.sort_by_key(|r| Table::case_of(r));
        self.rows.dedup_by_key(|r| Table::case_of(r));
        self
    }

    /// Writes the table as CSV (through a temporary file renamed into place).
    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
        let tmp = path.with_extension("csv.tmp");
        {
            let mut w = csv::Writer::from_path(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
            w.write_record(&self.header).map_err(|e| e.to_string())?;
            for r in &self.rows {
                w.write_record(r).map_err(|e| e.to_string())?;
            }
            w.flush().map_err(|e| format!("{}: {e}", tmp.display()))?;
        }
        std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Writes the table as Parquet: a column whose non-empty cells are all integers is
    /// INT64, all numbers DOUBLE, all `true`/`false` BOOLEAN, else UTF-8 text; empty cells
    /// are nulls. One row group, uncompressed.
    pub fn write_parquet(&self, path: &Path) -> Result<(), String> {
        let pq = |e: parquet::errors::ParquetError| format!("{}: {e}", path.display());
        let kinds: Vec<Kind> =
            (0..self.header.len()).map(|c| Kind::of(self.rows.iter().map(|r| r[c].as_str()))).collect();
        let mut fields = Vec::new();
        for (name, kind) in self.header.iter().zip(&kinds) {
            let builder = match kind {
                Kind::Int => Type::primitive_type_builder(name, PhysicalType::INT64),
                Kind::Double => Type::primitive_type_builder(name, PhysicalType::DOUBLE),
                Kind::Bool => Type::primitive_type_builder(name, PhysicalType::BOOLEAN),
                Kind::Text => Type::primitive_type_builder(name, PhysicalType::BYTE_ARRAY)
                    .with_converted_type(ConvertedType::UTF8),
            };
            fields.push(Arc::new(builder.with_repetition(Repetition::OPTIONAL).build().map_err(pq)?));
        }
        let schema = Arc::new(Type::group_type_builder("sweep").with_fields(fields).build().map_err(pq)?);
        let tmp = path.with_extension("parquet.tmp");
        let file = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let mut writer =
            SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build())).map_err(pq)?;
        let mut group = writer.next_row_group().map_err(pq)?;
        let mut c = 0;
        while let Some(mut column) = group.next_column().map_err(pq)? {
            let cells: Vec<&str> = self.rows.iter().map(|r| r[c].as_str()).collect();
            let levels: Vec<i16> = cells.iter().map(|s| i16::from(!s.is_empty())).collect();
            let present = cells.iter().filter(|s| !s.is_empty());
            match kinds[c] {
                Kind::Int => {
                    let v: Vec<i64> = present.map(|s| s.parse().unwrap_or_default()).collect();
                    column.typed::<Int64Type>().write_batch(&v, Some(&levels), None).map_err(pq)?;
                }
                Kind::Double => {
                    let v: Vec<f64> = present.map(|s| s.parse().unwrap_or(f64::NAN)).collect();
                    column.typed::<DoubleType>().write_batch(&v, Some(&levels), None).map_err(pq)?;
                }
                Kind::Bool => {
                    let v: Vec<bool> = present.map(|s| *s == "true").collect();
                    column.typed::<BoolType>().write_batch(&v, Some(&levels), None).map_err(pq)?;
                }
                Kind::Text => {
                    let v: Vec<ByteArray> = present.map(|s| ByteArray::from(*s)).collect();
                    column.typed::<ByteArrayType>().write_batch(&v, Some(&levels), None).map_err(pq)?;
                }
            }
            column.close().map_err(pq)?;
            c += 1;
        }
        group.close().map_err(pq)?;
        writer.close().map_err(pq)?;
        std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The type of a Parquet column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Int,
    Double,
    Bool,
    Text,
}

impl Kind {
    fn of<'a>(cells: impl Iterator<Item = &'a str> + Clone) -> Kind {
        let mut present = cells.filter(|s| !s.is_empty()).peekable();
        if present.peek().is_none() {
            return Kind::Text;
        }
        if present.clone().all(|s| s.parse::<i64>().is_ok()) {
            Kind::Int
        } else if present.clone().all(|s| s.parse::<f64>().is_ok()) {
            Kind::Double
        } else if present.clone().all(|s| s == "true" || s == "false") {
            Kind::Bool
        } else {
            Kind::Text
        }
    }
}

/// Appends rows to `sweep.csv` as cases finish, each flushed to the file at once.
pub struct RowWriter {
    writer: csv::Writer<std::fs::File>,
}

impl RowWriter {
    /// Opens `path` for appending; writes `header` first if the file is new or empty.
    pub fn append(path: &Path, header: &[String]) -> Result<Self, String> {
        let fresh = std::fs::metadata(path).map(|m| m.len() == 0).unwrap_or(true);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        let mut writer = csv::WriterBuilder::new().has_headers(false).from_writer(file);
        if fresh {
            writer.write_record(header).map_err(|e| e.to_string())?;
            writer.flush().map_err(|e| e.to_string())?;
        }
        Ok(RowWriter { writer })
    }

    /// Writes one row and flushes it to the file.
    pub fn write(&mut self, row: &[String]) -> Result<(), String> {
        self.writer.write_record(row).map_err(|e| e.to_string())?;
        // csv's flush writes its buffer through to the file (no further buffer).
        self.writer.flush().map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_columns_cover_every_field_flattened() {
        let cols = summary_columns().unwrap();
        for c in ["cycle", "fuel_l_per_100km", "ice_starts", "seat_x_wd.a_wT", "seat_z_wk.vdv", "wall_time_s"] {
            assert!(cols.iter().any(|x| x == c), "{c} missing from {cols:?}");
        }
    }

    #[test]
    fn a_failed_row_keeps_its_reason_on_one_line() {
        let r = row(3, &["a".into()], &Err("bad\nvalue".into()), &["x".into(), "y".into()]).unwrap();
        assert_eq!(r, ["3", "failed", "bad value", "a", "", ""]);
    }

    #[test]
    fn column_kinds() {
        assert_eq!(Kind::of(["1", "", "-2"].into_iter()), Kind::Int);
        assert_eq!(Kind::of(["1", "2.5"].into_iter()), Kind::Double);
        assert_eq!(Kind::of(["true", "false"].into_iter()), Kind::Bool);
        assert_eq!(Kind::of(["eco", "1"].into_iter()), Kind::Text);
        assert_eq!(Kind::of(["", ""].into_iter()), Kind::Text);
    }

    #[test]
    fn a_cut_last_line_is_dropped_on_reading() {
        let dir = std::env::temp_dir().join(format!("hevsim-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("sweep.csv");
        std::fs::write(&p, "case,status,error,x\n1,ok,,2.5\n0,ok,,1.5\n2,o").unwrap();
        let t = Table::read_csv(&p).unwrap().sorted();
        assert_eq!(t.rows, [["0", "ok", "", "1.5"], ["1", "ok", "", "2.5"]]);
        // Cut inside its last field, the row still has every field: dropped too (a newcomer
        // found it kept, with its last field cut short).
        std::fs::write(&p, "case,status,error,x\n1,ok,,2.5\n0,ok,,1.5\n2,ok,,3.2").unwrap();
        let t = Table::read_csv(&p).unwrap().sorted();
        assert_eq!(t.rows, [["0", "ok", "", "1.5"], ["1", "ok", "", "2.5"]]);
        let _ = std::fs::remove_dir_all(dir);
    }
}
