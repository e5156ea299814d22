//! `hevsim._native`: the extension module under the Python package `hevsim`
//! (docs/python.md). It runs the hevsim master library — the same FMUs through the same
//! FMI 2.0 C API as the `hevsim` program — and hands plain values (JSON text, CSV text,
//! table rows) to the Python layer (`hevsim/__init__.py`), which builds the dicts and
//! pandas DataFrames.
//!
//! Every function releases the GIL while it co-simulates (`Python::detach`), so Python
//! threads run cases in parallel; every error is a `hevsim.SimulationError` carrying the
//! master's (and the FMU logger's) message. Nothing here unwraps or panics; a panic in the
//! library below would still reach Python as `pyo3_runtime.PanicException`, not an abort
//! (the release profile unwinds).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use hevsim::case::{run_case, Case, CaseDrive, Fmus};
use hevsim::cosim::{Setting, Threads};
use hevsim::observe::CsvRecorder;
use hevsim::sweep::table::{self, Table};
use hevsim::sweep::{Design, SweepOptions};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    _native,
    SimulationError,
    PyException,
    "A run, sweep or plan failed: bad input (a parameter, a data-file entry, a cycle, a design) \
     or an FMU error; the message is the master's, with the FMU's logged message."
);

/// A master error as a Python exception.
fn error(message: String) -> PyErr {
    SimulationError::new_err(message)
}

/// Size and modification time of each FMU archive of a folder (`None` for a missing one):
/// what tells a rebuilt or replaced FMU from the one already loaded.
type FmuStamp = Vec<Option<(u64, std::time::SystemTime)>>;

fn fmu_stamp(dir: &Path) -> FmuStamp {
    ["hev_vehicle.fmu", "hev_hcu.fmu"]
        .iter()
        .map(|name| std::fs::metadata(dir.join(name)).ok().and_then(|m| Some((m.len(), m.modified().ok()?))))
        .collect()
}

/// The FMUs of each folder, unpacked and loaded once per process (a case then costs only
/// `fmi2Instantiate` and its run, as in `hevsim sweep`), and loaded anew when an archive
/// there has changed (rebuilt in a running Jupyter kernel, say); runs still going keep the
/// FMUs they started with.
fn fmus(fmu_dir: &Path) -> Result<Arc<Fmus>, String> {
    /// Per folder: the archives' stamp when opened, and what was opened.
    type Opened = BTreeMap<PathBuf, (FmuStamp, Arc<Fmus>)>;
    static OPEN: OnceLock<Mutex<Opened>> = OnceLock::new();
    let key = std::path::absolute(fmu_dir).map_err(|e| format!("{}: {e}", fmu_dir.display()))?;
    let stamp = fmu_stamp(&key);
    let mut open = OPEN.get_or_init(Default::default).lock().map_err(|_| "FMU cache poisoned".to_owned())?;
    if let Some((known, f)) = open.get(&key) {
        if *known == stamp {
            return Ok(Arc::clone(f));
        }
    }
    let f = Arc::new(Fmus::open(&key)?);
    open.insert(key, (stamp, Arc::clone(&f)));
    Ok(f)
}

/// The FMU settings of `hevsim run --strategy S --style STYLE --set NAME=VALUE…`, in the
/// program's order: the strategy, the style's two HCU parameters, then the user's settings.
fn run_settings(strategy: i32, style: &str, set: Vec<(String, String)>) -> Result<Vec<Setting>, String> {
    let setting = |name: &str, value: &str| Setting { name: name.to_owned(), value: value.to_owned() };
    if set.iter().any(|(name, _)| hevsim::case::names_strategy(name)) {
        return Err(format!(
            "set hcu.strategy: the operating strategy is chosen with strategy= (here {strategy}): use strategy=N instead"
        ));
    }
    let mut out = vec![setting("hcu.strategy", &strategy.to_string())];
    let fixed = |x: &str| vec![setting("hcu.style_mode", "1"), setting("hcu.style_fixed", x)];
    out.extend(match style {
        "auto" => vec![setting("hcu.style_mode", "0")],
        "eco" => fixed("0"),
        "normal" => fixed("0.5"),
        "sporty" => fixed("1"),
        other => return Err(format!("style '{other}': expected auto, eco, normal or sporty")),
    });
    out.extend(set.into_iter().map(|(name, value)| Setting { name: name.trim().to_owned(), value }));
    Ok(out)
}

/// One co-simulation, as `hevsim run` does it: returns the `summary.json` text (pretty,
/// with its final newline, as the program writes it) and the `results.csv` text.
/// `threads`: 1 or 2 (the controller beside the plant), `None` as `hevsim run` decides.
#[pyfunction]
#[pyo3(signature = (cycle, manoeuvre, strategy, style, set, step, output_interval, stop, fmu_dir, threads=None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    cycle: Option<PathBuf>,
    manoeuvre: Option<String>,
    strategy: i32,
    style: String,
    set: Vec<(String, String)>,
    step: f64,
    output_interval: f64,
    stop: Option<f64>,
    fmu_dir: PathBuf,
    threads: Option<u8>,
) -> PyResult<(String, String)> {
    py.detach(|| {
        let threads = Threads::from_count(threads).map_err(|e| format!("threads: {e}"))?;
        let drive = match (cycle, manoeuvre) {
            (Some(c), None) => CaseDrive::Cycle(c),
            (None, Some(m)) => CaseDrive::Manoeuvre(m),
            _ => return Err("give a cycle or a manoeuvre (not both)".to_owned()),
        };
        if strategy == 2
            && matches!(drive, CaseDrive::Manoeuvre(_))
            && !set.iter().any(|(n, _)| n.ends_with("pcs_cycle_file"))
        {
            return Err("strategy 2 plans over a drive cycle: give cycle=, or set pcs_cycle_file".to_owned());
        }
        let settings = run_settings(strategy, &style, set)?;
        // The style run (style=, or a later set of hcu.style_fixed / style_mode), labelled as
        // `hevsim run` labels it.
        let label = hevsim::case::reported_style(strategy, &settings);
        let case = Case { drive, settings, step, stop, output_interval, style: Some(label), threads };
        let fmus = fmus(&fmu_dir)?;
        let mut results = CsvRecorder::new(Vec::new());
        let summary = run_case(&fmus, &case, None, &mut [&mut results])?;
        let results = results.into_inner();
        let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        let csv = String::from_utf8(results).map_err(|e| format!("results: {e}"))?;
        Ok((json + "\n", csv))
    })
    .map_err(error)
}

/// `hevsim sweep DESIGN --out OUT --jobs JOBS` (plain progress lines, no bar): returns the
/// number of cases and of failed cases; the table is `OUT/sweep.parquet` and `sweep.csv`.
#[pyfunction]
fn sweep(py: Python<'_>, design: PathBuf, out: PathBuf, jobs: usize, fmu_dir: PathBuf) -> PyResult<(usize, usize)> {
    py.detach(|| {
        let options =
            SweepOptions { out, fmu_dir, jobs: jobs.max(1), resume: false, shard: None, traces: false, bar: false };
        hevsim::sweep::run_sweep(&design, &options).map(|r| (r.cases, r.failed))
    })
    .map_err(error)
}

/// A design from its text (`dir` resolves its relative paths, `name` names it when the text
/// does not).
fn design(text: &str, dir: &Path, name: &str) -> Result<Design, String> {
    Design::from_toml(text, name, dir, name)
}

/// A design's table header and its cases (the factor values of each), after checking every name it sets against
/// the FMUs and the data file (as `hevsim sweep` does before running anything).
#[pyfunction]
fn design_header(
    py: Python<'_>,
    text: String,
    dir: PathBuf,
    name: String,
    fmu_dir: PathBuf,
) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    py.detach(|| {
        let d = design(&text, &dir, &name)?;
        hevsim::sweep::check_names(&d, &*fmus(&fmu_dir)?)?;
        let (header, _) = hevsim::sweep::header(&d)?;
        Ok((header, d.cases))
    })
    .map_err(error)
}

/// Case `index` of a design: its `sweep.csv` row (a failed case is a row with status
/// `failed` and the reason, not an exception), as one task of a distributed sweep.
#[pyfunction]
fn design_case(
    py: Python<'_>,
    text: String,
    dir: PathBuf,
    name: String,
    index: usize,
    fmu_dir: PathBuf,
) -> PyResult<Vec<String>> {
    py.detach(|| {
        let d = design(&text, &dir, &name)?;
        let factors = d.cases.get(index).ok_or_else(|| format!("{name}: no case {index}"))?;
        let (_, summary_columns) = hevsim::sweep::header(&d)?;
        let outcome = d.case(index).and_then(|case| {
            // A data-file factor writes the case's file, as the sweep does, into a temporary folder.
            run_case(&*fmus(&fmu_dir)?, &case, None, &mut [])
        });
        table::row(index, factors, &outcome, &summary_columns)
    })
    .map_err(error)
}

/// Writes rows (sorted by case) with `header` as `path` in Parquet, typed as
/// `sweep.parquet` is.
#[pyfunction]
fn write_table(py: Python<'_>, header: Vec<String>, rows: Vec<Vec<String>>, path: PathBuf) -> PyResult<()> {
    py.detach(|| {
        if let Some(bad) = rows.iter().find(|r| r.len() != header.len()) {
            return Err(format!("a row has {} cells for {} columns", bad.len(), header.len()));
        }
        Table { header, rows }.sorted().write_parquet(&path)
    })
    .map_err(error)
}

/// `hevsim pcs`: the DP schedule of the predictive charging strategy over a cycle, with
/// the default data file and the `data.`-style overrides of `set`. Returns the
/// `schedule.csv` text and the `summary.json` text.
#[pyfunction]
#[pyo3(signature = (cycle, soc_init, style, grid, soc_final, start_penalty, set))]
#[allow(clippy::too_many_arguments)]
fn pcs(
    py: Python<'_>,
    cycle: PathBuf,
    soc_init: f64,
    style: String,
    grid: Option<usize>,
    soc_final: Option<f64>,
    start_penalty: Option<f64>,
    set: Vec<(String, String)>,
) -> PyResult<(String, String)> {
    py.detach(|| {
        let c = hev_cycle::Cycle::from_csv_file(&cycle).map_err(|e| e.to_string())?;
        let overrides: Vec<(String, String)> =
            set.into_iter().map(|(n, v)| (n.trim().trim_start_matches("data.").to_owned(), v)).collect();
        let text =
            hev_data::overrides::apply_overrides(hev_data::DEFAULT_TOML, hev_data::DEFAULT_FILE_NAME, &overrides)
                .map_err(|e| e.0)?;
        let data = hev_data::VehicleData::from_toml(&text, hev_data::DEFAULT_FILE_NAME).map_err(|e| e.0)?;
        let mut options = hev_pcs::PlanOptions::new(soc_init);
        options.grid = grid;
        options.soc_final = soc_final;
        options.start_penalty = start_penalty;
        options.style = match style.as_str() {
            "eco" => 0.0,
            "normal" => 0.5,
            "sporty" => 1.0,
            other => return Err(format!("style '{other}': expected eco, normal or sporty")),
        };
        let (plan, report) = hevsim::summary::plan_pcs(&data, &c, &cycle, &options)?;
        Ok((plan.schedule_csv(), report.summary_json(&plan, data.fuel.density.value)?))
    })
    .map_err(error)
}

/// The module: the functions above and `SimulationError`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(design_header, m)?)?;
    m.add_function(wrap_pyfunction!(design_case, m)?)?;
    m.add_function(wrap_pyfunction!(write_table, m)?)?;
    m.add_function(wrap_pyfunction!(pcs, m)?)?;
    Ok(())
}
