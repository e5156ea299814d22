//! `hevsim sweep DESIGN.toml --out DIR`: every case of a design ([`design`]) co-simulated
//! in parallel threads, each in its own FMU instances, into one table ([`table`]); and
//! `hevsim merge`, which joins the tables of shards (`docs/sweep.md`).
//!
//! The output folder holds `design.toml` (a copy), `cases.csv` (the expanded case table,
//! written before any case runs), `sweep.csv` (a row appended and flushed as each case
//! finishes, sorted by case at the end), `sweep.parquet` (the same table, typed), and with
//! `--traces` `traces/case-NNNNN.csv`; data-file factors write each case's data file to
//! `data/case-NNNNN.toml`.

pub mod design;
pub mod table;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use crate::case::{run_case, Fmus};
use crate::observe::CsvRecorder;
pub use design::Design;
use table::{RowWriter, Table, LEAD};

/// What `hevsim sweep` needs besides the design.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub out: PathBuf,
    pub fmu_dir: PathBuf,
    /// Worker threads (at least 1).
    pub jobs: usize,
    /// Skip the cases already in `sweep.csv`.
    pub resume: bool,
    /// Run the cases `k, k + n, k + 2n, …` only: `(k, n)`, `0 <= k < n`.
    pub shard: Option<(usize, usize)>,
    /// Write each case's trace to `traces/`.
    pub traces: bool,
    /// Progress bar (`true`) or plain lines.
    pub bar: bool,
}

/// What a sweep did.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepReport {
    pub cases: usize,
    /// Cases of this shard run now.
    pub run: usize,
    pub failed: usize,
    /// Cases skipped because `sweep.csv` already had them.
    pub skipped: usize,
    pub wall_time_s: f64,
}

/// Parses `K/N` of `--shard`.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard {text}: expected K/N with 0 <= K < N (e.g. 0/4)");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Checks every name the design sets against the FMUs' variables and the data file's
/// entries; an unknown name gets the nearest names.
pub fn check_names(design: &Design, fmus: &Fmus) -> Result<(), String> {
    let entries = hev_data::overrides::entries(hev_data::DEFAULT_TOML, hev_data::DEFAULT_FILE_NAME).map_err(|e| e.0)?;
    let settable = |md: &crate::model_description::ModelDescription, prefix: &str| -> Vec<String> {
        md.variables
            .iter()
            .filter(|v| v.causality == "parameter" || v.causality == "input")
            .map(|v| format!("{prefix}.{}", v.name))
            .collect()
    };
    let mut known = settable(&fmus.plant.description, "plant");
    known.extend(settable(&fmus.hcu.description, "hcu"));
    known.extend(entries.iter().map(|e| format!("data.{}", e.key)));
    for name in design.names() {
        if matches!(name, "cycle" | "step" | "style") || known.iter().any(|k| k == name) {
            continue;
        }
        let near = hev_data::overrides::nearest(name, known.iter().map(String::as_str), 3);
        return Err(format!("{}: no parameter or data entry '{name}'; nearest: {}", design.name, near.join(", ")));
    }
    Ok(())
}

/// Progress on the terminal (a bar) or as plain lines.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: AtomicUsize,
    failed: AtomicUsize,
}

impl Progress {
    fn new(total: usize, bar: bool) -> Self {
        let bar = bar.then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "  [{elapsed_precise}] {wide_bar} {pos}/{len} cases, {msg}, ETA {eta}",
            ) {
                b.set_style(style);
            }
            b.set_message("0 failed");
            b
        });
        Progress { bar, total, done: AtomicUsize::new(0), failed: AtomicUsize::new(0) }
    }

    fn finished(&self, case: usize, outcome: &Result<crate::summary::Summary, String>) {
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        let failed = self.failed.load(Ordering::SeqCst) + usize::from(outcome.is_err());
        if outcome.is_err() {
            self.failed.fetch_add(1, Ordering::SeqCst);
        }
        match &self.bar {
            Some(b) => {
                b.set_message(format!("{failed} failed"));
                b.inc(1);
            }
            None => eprintln!(
                "  case {case:>5}  {done}/{}  {}",
                self.total,
                match outcome {
                    Ok(s) => format!("ok      {:7.2} s", s.wall_time_s),
                    Err(e) => format!("failed  {}", e.lines().next().unwrap_or_default()),
                }
            ),
        }
    }

    fn end(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }
}

/// Whether standard error is a terminal (the progress bar's default).
pub fn on_terminal() -> bool {
    std::io::stderr().is_terminal()
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The header of `sweep.csv` (lead columns, factors, summary fields; a summary field named
/// like a factor, such as `cycle` or `style`, is called `summary.NAME`) and the summary
/// fields in column order.
pub fn header(design: &Design) -> Result<(Vec<String>, Vec<String>), String> {
    let summary = table::summary_columns()?;
    let mut h: Vec<String> = LEAD.iter().map(|s| (*s).to_owned()).collect();
    h.extend(design.columns.iter().cloned());
    h.extend(summary.iter().map(|k| {
        if design.columns.contains(k) || LEAD.contains(&k.as_str()) {
            format!("summary.{k}")
        } else {
            k.clone()
        }
    }));
    Ok((h, summary))
}

/// Runs the sweep of `design_path` into `options.out`.
pub fn run_sweep(design_path: &Path, options: &SweepOptions) -> Result<SweepReport, String> {
    let started = std::time::Instant::now();
    let design = Design::from_file(design_path)?;
    let fmus = Fmus::open(&options.fmu_dir)?;
    check_names(&design, &fmus)?;
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let cases_csv = design.cases_csv()?;
    let cases_path = out.join("cases.csv");
    let sweep_path = out.join("sweep.csv");
    if options.resume {
        if let Ok(old) = std::fs::read_to_string(&cases_path) {
            if old != cases_csv {
                return Err(format!(
                    "--resume: {} differs from the design's cases (the design changed?); use a new --out",
                    cases_path.display()
                ));
            }
        }
    } else if sweep_path.exists() {
        return Err(format!("{} exists: pass --resume to continue it, or choose a new --out", sweep_path.display()));
    }
    write(&cases_path, &cases_csv)?;
    let design_text = std::fs::read_to_string(design_path).map_err(|e| format!("{}: {e}", design_path.display()))?;
    write(&out.join("design.toml"), &design_text)?;
    let (header, summary_columns) = header(&design)?;
    // Resume: keep the complete rows, rewrite the file clean, skip those cases.
    let mut done = std::collections::BTreeSet::new();
    if options.resume && sweep_path.exists() {
        let old = Table::read_csv(&sweep_path)?;
        if old.header != header {
            return Err(format!("--resume: the columns of {} differ from this sweep's", sweep_path.display()));
        }
        let old = old.sorted();
        done.extend(old.rows.iter().map(|r| Table::case_of(r)));
        old.write_csv(&sweep_path)?;
    }
    let mine: Vec<usize> = (0..design.cases.len())
        .filter(|i| options.shard.map_or(true, |(k, n)| i % n == k))
        .filter(|i| !done.contains(i))
        .collect();
    let skipped = design.cases.len() - mine.len();
    if options.traces {
        std::fs::create_dir_all(out.join("traces")).map_err(|e| format!("cannot create traces/: {e}"))?;
    }
    let writes_data = design.names().any(|n| n.starts_with("data."));
    if writes_data {
        std::fs::create_dir_all(out.join("data")).map_err(|e| format!("cannot create data/: {e}"))?;
    }
    let rows = Mutex::new(RowWriter::append(&sweep_path, &header)?);
    let progress = Progress::new(mine.len(), options.bar);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| format!("cannot start {} threads: {e}", options.jobs))?;
    let first_error: Mutex<Option<String>> = Mutex::new(None);
    pool.install(|| {
        mine.par_iter().with_max_len(1).for_each(|&i| {
            let outcome = design.case(i).and_then(|case| {
                let data_file = writes_data.then(|| out.join("data").join(format!("case-{i:05}.toml")));
                if options.traces {
                    let path = out.join("traces").join(format!("case-{i:05}.csv"));
                    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                    let mut w = std::io::BufWriter::new(file);
                    let s = run_case(&fmus, &case, data_file.as_deref(), &mut [&mut CsvRecorder::new(&mut w)]);
                    let flushed = std::io::Write::flush(&mut w).map_err(|e| format!("{}: {e}", path.display()));
                    if s.is_err() {
                        // No trace of a case that did not run through.
                        drop(w);
                        let _ = std::fs::remove_file(&path);
                    }
                    let s = s?;
                    flushed?;
                    Ok(s)
                } else {
                    run_case(&fmus, &case, data_file.as_deref(), &mut [])
                }
            });
            progress.finished(i, &outcome);
            let written = table::row(i, &design.cases[i], &outcome, &summary_columns)
                .and_then(|r| rows.lock().map_err(|_| "row writer poisoned".to_owned())?.write(&r));
            if let Err(e) = written {
                if let Ok(mut first) = first_error.lock() {
                    first.get_or_insert(e);
                }
            }
        });
    });
    progress.end();
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(format!("{}: {e}", sweep_path.display()));
    }
    drop(rows);
    let table = Table::read_csv(&sweep_path)?.sorted();
    table.write_csv(&sweep_path)?;
    table.write_parquet(&out.join("sweep.parquet"))?;
    let failed = table.rows.iter().filter(|r| mine.contains(&Table::case_of(r)) && r[1] == "failed").count();
    Ok(SweepReport {
        cases: design.cases.len(),
        run: mine.len(),
        failed,
        skipped,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// `hevsim merge`: joins the `sweep.csv` of several shard folders (same `cases.csv`) into
/// `out` (`cases.csv`, `sweep.csv`, `sweep.parquet`). Returns the number of rows and the
/// cases that no shard has.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(usize, Vec<usize>), String> {
    let first = dirs.first().ok_or("merge: give at least one sweep folder")?;
    let cases = std::fs::read_to_string(first.join("cases.csv"))
        .map_err(|e| format!("{}: {e}", first.join("cases.csv").display()))?;
    let mut merged: Option<Table> = None;
    for dir in dirs {
        let these = std::fs::read_to_string(dir.join("cases.csv")).map_err(|e| format!("{}: {e}", dir.display()))?;
        if these != cases {
            return Err(format!(
                "{}: cases.csv differs from {}'s: not shards of one sweep",
                dir.display(),
                first.display()
            ));
        }
        let t = Table::read_csv(&dir.join("sweep.csv"))?;
        match &mut merged {
            None => merged = Some(t),
            Some(m) if m.header == t.header => m.rows.extend(t.rows),
            Some(_) => {
                return Err(format!("{}: sweep.csv has other columns than {}'s", dir.display(), first.display()))
            }
        }
    }
    let table = merged.ok_or("merge: nothing to merge")?.sorted();
    let total = cases.lines().count().saturating_sub(1);
    let have: std::collections::BTreeSet<usize> = table.rows.iter().map(|r| Table::case_of(r)).collect();
    let missing: Vec<usize> = (0..total).filter(|i| !have.contains(i)).collect();
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    write(&out.join("cases.csv"), &cases)?;
    table.write_csv(&out.join("sweep.csv"))?;
    table.write_parquet(&out.join("sweep.parquet"))?;
    Ok((table.rows.len(), missing))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards() {
        assert_eq!(parse_shard("0/4"), Ok((0, 4)));
        assert_eq!(parse_shard("3/4"), Ok((3, 4)));
        for bad in ["4/4", "1", "a/2", "0/0", "-1/2"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
