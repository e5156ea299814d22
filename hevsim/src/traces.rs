//! `hevsim plot`: the traces of one or more runs (their `results.csv`) as an SVG figure, one
//! panel per column over time, the runs overlaid in different colours for comparison.

use std::path::{Path, PathBuf};

use hev_cycle::csv::{reader, record_line};

use crate::plot::{Figure, Panel, Series};

/// The columns drawn when none are asked for: the cycle and the vehicle's speed, SOC, engine
/// speed, battery power and fuel.
pub const DEFAULT_COLUMNS: [&str; 5] = ["v_veh", "soc", "w_ice", "p_bat", "fuel_mass"];

/// Colours of the runs, in order (repeated beyond eight runs).
const COLORS: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];

/// One run's results table: column names and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// What the legend calls the run (the folder's name).
    pub label: String,
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Results {
    /// Reads `results.csv` of a run folder (or a CSV file given directly); errors name the
    /// file and line.
    pub fn read(path: &Path) -> Result<Self, String> {
        let file: PathBuf = if path.is_dir() { path.join("results.csv") } else { path.to_owned() };
        let text = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
        let mut reader = reader(&text);
        let mut record = csv::StringRecord::new();
        // An error is not reachable from a `&str` without quoting (no I/O, valid UTF-8).
        let mut next =
            |record: &mut csv::StringRecord| reader.read_record(record).map_err(|e| format!("{}: {e}", file.display()));
        if !next(&mut record)? {
            return Err(format!("{}: empty file", file.display()));
        }
        let names: Vec<String> = record.iter().map(|n| n.trim().to_owned()).collect();
        let mut rows = Vec::new();
        while next(&mut record)? {
            // The crate skips empty lines; a line of spaces is one blank field.
            if record.len() == 1 && record.get(0).is_some_and(|f| f.trim().is_empty()) {
                continue;
            }
            let line = record_line(&text, &record).unwrap_or(0);
            let row: Result<Vec<f64>, _> = record.iter().map(|x| x.trim().parse::<f64>()).collect();
            let row = row.map_err(|e| format!("{}:{line}: {e}", file.display()))?;
            if row.len() != names.len() {
                return Err(format!("{}:{line}: {} fields, the header has {}", file.display(), row.len(), names.len()));
            }
            rows.push(row);
        }
        let label = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        Ok(Results { label, names, rows })
    }

    /// The (time, value) points of a column, `None` if the run has no such column.
    pub fn points(&self, column: &str) -> Option<Vec<(f64, f64)>> {
        let time = self.names.iter().position(|n| n == "time")?;
        let j = self.names.iter().position(|n| n == column)?;
        Some(self.rows.iter().map(|r| (r[time], r[j])).collect())
    }
}

/// The figure of `columns` (one panel each) of every run; `v_veh` also draws each run's
/// cycle target `v_cycle` dashed. Errors name a column no run has, with the columns there are.
pub fn figure(runs: &[Results], columns: &[String]) -> Result<Figure, String> {
    if runs.is_empty() {
        return Err("hevsim plot: give at least one run folder (with results.csv)".to_owned());
    }
    let mut figure = Figure::new(runs.iter().map(|r| r.label.as_str()).collect::<Vec<_>>().join(" vs "), "time [s]");
    for column in columns {
        let mut panel = Panel::new(column.clone());
        for (k, run) in runs.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            let Some(points) = run.points(column) else { continue };
            let label = if runs.len() > 1 { format!("{} {column}", run.label) } else { column.clone() };
            panel = panel.with(Series::line(label, color, points));
            if column == "v_veh" {
                if let Some(target) = run.points("v_cycle") {
                    let label = if runs.len() > 1 { format!("{} v_cycle", run.label) } else { "v_cycle".to_owned() };
                    panel = panel.with(Series::line(label, color, target).dashed());
                }
            }
        }
        if panel.series.is_empty() {
            let known = runs[0].names.iter().filter(|n| *n != "time").cloned().collect::<Vec<_>>().join(", ");
            return Err(format!("hevsim plot: no run has a column '{column}'; the columns are: {known}"));
        }
        figure = figure.with(panel);
    }
    Ok(figure)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(label: &str, scale: f64) -> Results {
        Results {
            label: label.to_owned(),
            names: vec!["time".into(), "v_veh".into(), "v_cycle".into(), "soc".into()],
            rows: (0..5).map(|k| vec![k as f64, scale * k as f64, k as f64, 0.9 - 0.01 * k as f64]).collect(),
        }
    }

    #[test]
    fn one_panel_per_column_and_one_series_per_run() {
        let runs = [run("a", 1.0), run("b", 2.0)];
        let f = figure(&runs, &["v_veh".to_owned(), "soc".to_owned()]).unwrap();
        assert_eq!(f.panels.len(), 2);
        // v_veh: each run's speed and its dashed cycle target.
        assert_eq!(f.panels[0].series.len(), 4);
        assert!(f.panels[0].series[1].dashed && f.panels[0].series[1].label == "a v_cycle");
        assert_eq!(f.panels[0].series[2].points[4], (4.0, 8.0));
        assert_eq!(f.panels[1].series.len(), 2);
        let svg = f.to_svg();
        assert!(svg.starts_with("<svg") && svg.contains("b soc"));
    }

    #[test]
    fn an_unknown_column_names_the_columns_there_are() {
        let e = figure(&[run("a", 1.0)], &["w_ice".to_owned()]).unwrap_err();
        assert!(e.contains("'w_ice'") && e.contains("v_veh, v_cycle, soc"), "{e}");
        assert!(figure(&[], &["soc".to_owned()]).is_err());
    }

    #[test]
    fn reading_checks_the_rows() {
        let dir = std::env::temp_dir().join(format!("hevsim-traces-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("results.csv"), "time,soc\n0.0,0.9\n0.1,0.89\n").unwrap();
        let r = Results::read(&dir).unwrap();
        assert_eq!(r.points("soc").unwrap(), vec![(0.0, 0.9), (0.1, 0.89)]);
        std::fs::write(dir.join("results.csv"), "time,soc\n0.0\n").unwrap();
        assert!(Results::read(&dir).unwrap_err().contains("results.csv:2"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
