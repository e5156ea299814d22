//! `hevsim study`: the thesis's result chapter (Ramsauer 2016, chapter 4) rerun with the
//! FMUs and written to a folder as figures (SVG), per-run data and a report (`report.md`,
//! `report.html`) with a table of every figure's number next to the thesis's:
//!
//! - §4.2, Fig. 4.4–4.19: the four open-loop manoeuvres (full load, 80 %, 50 %, short pedal
//!   kick) × (initial layout, driveability eco, normal, sporty): velocity and pedal, EM
//!   speed, EM power, ICE speed over velocity;
//! - §4.3, Fig. 4.20–4.24: fuel, ICE state and SOC over a cycle for the initial layout,
//!   driveability normal and eco, and PCS eco and normal, on WLTC class 3b and on a long
//!   trip (WLTC twice, 3600 s, 46.5 km — about the thesis's Graz cycle, 3646 s, 46.3 km),
//!   from SOC 0.9;
//! - §4.4, Table 4.1: the component proposal (battery discharge limit 80 → 90 kW): the ICE
//!   power and the eCVT-line ICE speed needed at full EM power, and the full-load manoeuvre
//!   rerun with the modified data file.
//!
//! Every run goes through the FMI C API ([`crate::case::run_case`], the engine of `hevsim
//! sweep`, with both FMUs unpacked and loaded once); runs are independent and run in
//! parallel threads. The report reads every outcome (fuel, SOC, ICE starts …) from the
//! runs; nothing is assumed about what a strategy does.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use hev_cycle::Cycle;

use crate::case::{run_case, Case, CaseDrive, Fmus};
use crate::cosim::Setting;
use crate::observe::TraceCollector;
use crate::plot::{Figure, Panel, Series};
use crate::summary::{FuelData, Summary};

/// rad/s → rpm.
const RPM: f64 = 60.0 / (2.0 * std::f64::consts::PI);
/// 100 km/h in m/s.
const V_100: f64 = 100.0 / 3.6;
/// Length of the cycle in `--quick` mode [s]: the last this many seconds of WLTC, from a
/// standstill (the Extra High phase, 1470–1800 s).
pub const QUICK_CYCLE_S: f64 = 330.0;
/// The battery discharge power limit of the component proposal (Table 4.1) [W].
pub const PROPOSED_DISCHARGE_LIMIT_W: f64 = 90e3;

/// An operating-strategy configuration of the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Short name used in file names.
    pub key: &'static str,
    pub label: &'static str,
    pub strategy: i32,
    /// Fixed driving style (`hcu.style_mode = 1`, `hcu.style_fixed`); `None`: not set.
    pub style: Option<f64>,
    pub color: &'static str,
    pub dashed: bool,
}

pub const INITIAL: Layout =
    Layout { key: "initial", label: "initial layout", strategy: 0, style: None, color: "#000000", dashed: false };
pub const ECO: Layout =
    Layout { key: "eco", label: "driveability eco", strategy: 1, style: Some(0.0), color: "#2ca02c", dashed: false };
pub const NORMAL: Layout = Layout {
    key: "normal",
    label: "driveability normal",
    strategy: 1,
    style: Some(0.5),
    color: "#1f77b4",
    dashed: false,
};
pub const SPORTY: Layout = Layout {
    key: "sporty",
    label: "driveability sporty",
    strategy: 1,
    style: Some(1.0),
    color: "#d62728",
    dashed: false,
};
pub const PCS_ECO: Layout =
    Layout { key: "pcs-eco", label: "PCS eco", strategy: 2, style: Some(0.0), color: "#2ca02c", dashed: true };
pub const PCS_NORMAL: Layout =
    Layout { key: "pcs-normal", label: "PCS normal", strategy: 2, style: Some(0.5), color: "#1f77b4", dashed: true };

/// The layouts of the manoeuvre figures (Fig. 4.4–4.19).
pub const MANOEUVRE_LAYOUTS: [Layout; 4] = [INITIAL, ECO, NORMAL, SPORTY];
/// The layouts of the cycle figures in the thesis's order (Fig. 4.20 … 4.24).
pub const CYCLE_LAYOUTS: [Layout; 5] = [INITIAL, NORMAL, ECO, PCS_ECO, PCS_NORMAL];
/// The manoeuvres rerun with the proposed battery (Table 4.1): full load as in the thesis's
/// argument, and 80 % load, where the driveability controller does draw more than 80 kW.
pub const PROPOSAL_MANOEUVRES: [(&str, &str); 2] = [("full-load", "full load"), ("load-80", "80 % load")];
/// The manoeuvres in the thesis's order.
pub const MANOEUVRES: [&str; 4] = ["full-load", "load-80", "load-50", "pedal-kick"];

/// What `hevsim study` needs.
#[derive(Clone, Debug)]
pub struct StudyOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// Folder with `hev_vehicle.fmu` and `hev_hcu.fmu`.
    pub fmu_dir: PathBuf,
    /// The WLTC class 3b cycle file.
    pub wltc: PathBuf,
    /// Cycles cut to [`QUICK_CYCLE_S`] (for tests); manoeuvres unchanged.
    pub quick: bool,
    /// Parallel runs (threads); at least 1.
    pub jobs: usize,
    /// Communication step [s].
    pub step: f64,
}

/// One figure of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureInfo {
    /// The thesis's number, e.g. `Fig. 4.4` or `Fig. 4.20 (WLTC)`.
    pub id: String,
    /// File name inside `figures/`.
    pub file: String,
    pub caption: String,
}

/// One row of the thesis-vs-ours table.
#[derive(Clone, Debug, PartialEq)]
pub struct ComparisonRow {
    pub id: String,
    pub quantity: String,
    /// The thesis's statement, quoted, with its section.
    pub thesis: String,
    /// The thesis's number(s) as text ("–" where the thesis gives none).
    pub thesis_value: String,
    /// Ours, as text.
    pub ours: String,
    /// Ours, as numbers: the finite ones (an event that did not happen, e.g. no ICE start,
    /// or an undefined ratio shows as `none` in [`ComparisonRow::ours`]).
    pub ours_values: Vec<f64>,
    pub unit: String,
}

/// What a study produced.
#[derive(Clone, Debug)]
pub struct StudyReport {
    pub figures: Vec<FigureInfo>,
    pub rows: Vec<ComparisonRow>,
    pub runs: usize,
    pub wall_time_s: f64,
    pub report_md: PathBuf,
}

/// The signals of one run the study keeps, at the output interval.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    pub time: Vec<f64>,
    pub v: Vec<f64>,
    pub pedal: Vec<f64>,
    /// [rad/s]
    pub w_ice: Vec<f64>,
    /// [rad/s]
    pub w_em: Vec<f64>,
    /// EM mechanical power t_em · w_em [W].
    pub p_em: Vec<f64>,
    /// Fuel used [l].
    pub fuel_l: Vec<f64>,
    pub ice_on: Vec<f64>,
    pub soc: Vec<f64>,
    pub p_bat: Vec<f64>,
}

/// The columns of `results.csv` a [`Trace`] is built from.
const TRACE_COLUMNS: [&str; 10] =
    ["time", "v_veh", "pedal_acc", "w_ice", "w_em", "t_em", "fuel_mass", "ice_on", "soc", "p_bat"];

/// A [`Trace`] from the [`TRACE_COLUMNS`] a [`TraceCollector`] kept; `density` [kg/m³].
fn trace_of(columns: Vec<Vec<f64>>, density: f64) -> Trace {
    let c = columns;
    let p_em = c[4].iter().zip(&c[5]).map(|(w, t)| w * t).collect();
    let fuel_l = c[6].iter().map(|m| m / density * 1000.0).collect();
    Trace {
        time: c[0].clone(),
        v: c[1].clone(),
        pedal: c[2].clone(),
        w_ice: c[3].clone(),
        w_em: c[4].clone(),
        p_em,
        fuel_l,
        ice_on: c[7].clone(),
        soc: c[8].clone(),
        p_bat: c[9].clone(),
    }
}

/// What a run is driven by.
#[derive(Clone, Debug)]
enum Drive {
    Manoeuvre(String),
    /// A cycle file (also the PCS's `pcs_cycle_file`).
    Cycle(PathBuf),
}

/// One co-simulation of the study.
#[derive(Clone, Debug)]
struct Job {
    /// Run id, also its folder under `runs/`.
    name: String,
    drive: Drive,
    layout: Layout,
    extra: Vec<Setting>,
    output_interval: f64,
}

/// The outcome of one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub name: String,
    pub trace: Trace,
    pub summary: Summary,
}

fn setting(name: &str, value: impl ToString) -> Setting {
    Setting { name: name.to_owned(), value: value.to_string() }
}

/// The parameters of a layout (and the stimulus).
fn layout_settings(layout: &Layout, drive: &Drive) -> Result<Vec<Setting>, String> {
    let mut s = vec![setting("hcu.strategy", layout.strategy)];
    if let Some(style) = layout.style {
        s.push(setting("hcu.style_mode", 1));
        s.push(setting("hcu.style_fixed", style));
    }
    match drive {
        Drive::Manoeuvre(_) => s.push(setting("plant.driver_mode", 1)),
        Drive::Cycle(path) => {
            s.push(setting("plant.soc_init", 0.9));
            if layout.strategy == 2 {
                let abs = std::fs::canonicalize(path).map_err(|e| format!("{}: {e}", path.display()))?;
                s.push(setting("hcu.pcs_cycle_file", abs.display()));
                // 256 SOC points: at the default 64 the plan keeps about a grid cell above
                // SOC_min and ends the long trip at 0.330 instead of 0.32 (docs/pcs.md).
                s.push(setting("hcu.pcs_soc_grid", 256));
            }
        }
    }
    Ok(s)
}

/// One run on the sweep's engine ([`run_case`]): the FMUs unpacked and loaded once.
fn run_job(job: &Job, options: &StudyOptions, fmus: &Fmus, fuel: FuelData) -> Result<RunResult, String> {
    let mut settings = layout_settings(&job.layout, &job.drive)?;
    settings.extend(job.extra.iter().cloned());
    let case = Case {
        drive: match &job.drive {
            Drive::Manoeuvre(name) => CaseDrive::Manoeuvre(name.clone()),
            Drive::Cycle(path) => CaseDrive::Cycle(path.clone()),
        },
        settings,
        step: options.step,
        stop: None,
        output_interval: job.output_interval,
        style: Some(job.layout.style.map_or_else(|| "auto".to_owned(), |s| s.to_string())),
    };
    let mut columns = TraceCollector::new(&TRACE_COLUMNS);
    let summary = run_case(fmus, &case, None, &mut [&mut columns]).map_err(|e| format!("run {}: {e}", job.name))?;
    let trace = trace_of(columns.into_columns(), fuel.density);
    Ok(RunResult { name: job.name.clone(), trace, summary })
}

/// Runs every job on `options.jobs` threads; results in the jobs' order.
fn run_all(
    jobs: &[Job],
    options: &StudyOptions,
    fuel: FuelData,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<RunResult>, String> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunResult, String>>>> = Mutex::new(vec![None; jobs.len()]);
    let workers = options.jobs.clamp(1, jobs.len().max(1));
    let fmus = Fmus::open(&options.fmu_dir)?;
    let fmus = &fmus;
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(job) = jobs.get(i) else { break };
                let r = run_job(job, options, fmus, fuel);
                progress(&match &r {
                    Ok(r) => format!("{:<28} {:6.2} s", job.name, r.summary.wall_time_s),
                    Err(e) => format!("{:<28} failed: {e}", job.name),
                });
                if let Ok(mut all) = results.lock() {
                    all[i] = Some(r);
                }
            });
        }
    });
    let all = results.into_inner().map_err(|_| "a study run panicked".to_owned())?;
    all.into_iter().zip(jobs).map(|(r, j)| r.unwrap_or_else(|| Err(format!("run {} did not finish", j.name)))).collect()
}

// --- trace evaluation ------------------------------------------------------------------

fn max_of(xs: &[f64]) -> f64 {
    xs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Linear interpolation of `ys` over increasing `xs` at `x`, held at the ends.
fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let i = xs.partition_point(|&t| t <= x);
    if i == 0 {
        return ys.first().copied().unwrap_or(f64::NAN);
    }
    if i >= xs.len() {
        return ys.last().copied().unwrap_or(f64::NAN);
    }
    let (a, b) = (xs[i - 1], xs[i]);
    ys[i - 1] + (x - a) / (b - a) * (ys[i] - ys[i - 1])
}

/// The first time `ys` reaches `level` (interpolated), if it does.
fn first_reach(xs: &[f64], ys: &[f64], level: f64) -> Option<f64> {
    let i = ys.iter().position(|&y| y >= level)?;
    if i == 0 {
        return Some(xs[0]);
    }
    let f = (level - ys[i - 1]) / (ys[i] - ys[i - 1]);
    Some(xs[i - 1] + f * (xs[i] - xs[i - 1]))
}

impl Trace {
    fn value_at(&self, ys: &[f64], t: f64) -> f64 {
        interp(&self.time, ys, t)
    }

    /// Vehicle speed when the ICE first runs.
    fn ice_start_speed(&self) -> Option<f64> {
        self.ice_on.iter().position(|&on| on > 0.5).map(|i| self.v[i])
    }

    /// 0–100 km/h time from the first pedal movement.
    fn time_0_100(&self) -> Option<f64> {
        let t0 = self.pedal.iter().position(|&p| p > 0.0).map(|i| self.time[i])?;
        first_reach(&self.time, &self.v, V_100).map(|t| t - t0)
    }

    /// ICE speed [rad/s] when the vehicle first reaches `v`.
    fn w_ice_at_speed(&self, v: f64) -> Option<f64> {
        let i = self.v.iter().position(|&x| x >= v)?;
        Some(self.w_ice[i])
    }

    /// Vehicle speed when the ICE first reaches 98 % of its largest speed of the run.
    fn speed_at_ice_max(&self) -> Option<f64> {
        let top = max_of(&self.w_ice);
        if top <= 0.0 {
            return None;
        }
        self.w_ice.iter().position(|&w| w >= 0.98 * top).map(|i| self.v[i])
    }

    fn mean_between(&self, ys: &[f64], a: f64, b: f64) -> f64 {
        let (sum, n) = self
            .time
            .iter()
            .zip(ys)
            .filter(|(t, _)| **t >= a && **t <= b)
            .fold((0.0, 0usize), |(s, n), (_, y)| (s + y, n + 1));
        if n == 0 {
            f64::NAN
        } else {
            sum / n as f64
        }
    }

    fn series(&self, xs: &[f64], ys: &[f64], scale: f64) -> Vec<(f64, f64)> {
        xs.iter().zip(ys).map(|(x, y)| (*x, y * scale)).collect()
    }

    fn csv(&self) -> String {
        let mut s = String::from("time_s,v_veh_mps,pedal_acc,w_ice_rpm,w_em_rpm,p_em_kw,fuel_l,ice_on,soc,p_bat_kw\n");
        for i in 0..self.time.len() {
            s.push_str(&format!(
                "{},{:.4},{:.4},{:.1},{:.1},{:.3},{:.5},{},{:.5},{:.3}\n",
                self.time[i],
                self.v[i],
                self.pedal[i],
                self.w_ice[i] * RPM,
                self.w_em[i] * RPM,
                self.p_em[i] / 1e3,
                self.fuel_l[i],
                self.ice_on[i],
                self.soc[i],
                self.p_bat[i] / 1e3
            ));
        }
        s
    }
}

// --- inputs written to the output folder -----------------------------------------------

/// The last `length` seconds of the cycle or a little less, from a standstill, shifted to
/// start at 0 (for WLTC: the Extra High phase, where the ICE runs).
fn final_segment(cycle: &Cycle, length: f64) -> Result<Cycle, String> {
    let (t, v) = (cycle.time(), cycle.speed());
    let from = cycle.duration() - length;
    let start = (0..t.len().saturating_sub(1)).find(|&i| t[i] >= from && v[i] == 0.0).unwrap_or(0);
    let part = |xs: &[f64]| xs[start..].to_vec();
    let t0 = t[start];
    Cycle::new(
        format!("{}_last_{:.0}s", cycle.name(), cycle.duration() - t0),
        t[start..].iter().map(|x| x - t0).collect(),
        part(v),
        part(cycle.grade()),
        part(cycle.speed_limit()),
    )
    .map(|c| c.with_comments(vec![format!(" {} from {t0} s to its end (hevsim study --quick)", cycle.name())]))
    .map_err(|e| e.to_string())
}

/// The default data file with the battery discharge power limit set to `watts`, keeping
/// every other line (and comment) as it is.
pub fn data_with_discharge_limit(watts: f64) -> Result<String, String> {
    let mut out = String::new();
    let mut section = String::new();
    let mut done = false;
    for line in hev_data::DEFAULT_TOML.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            section = t.to_owned();
        }
        if section == "[battery]" && t.starts_with("power_discharge_max") {
            out.push_str(&format!(
                "power_discharge_max = {{ value = {watts:.1}, unit = \"W\", source = \"hevsim study: thesis Table 4.1 \
                 proposal, battery discharge limitation {:.0} kW\" }}\n",
                watts / 1e3
            ));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    if !done {
        return Err("data/hev_default.toml: no [battery] power_discharge_max".to_owned());
    }
    let data = hev_data::VehicleData::from_toml(&out, "study data").map_err(|e| e.0)?;
    if data.battery.power_discharge_max.value != watts {
        return Err("data/hev_default.toml: the modified discharge limit did not take".to_owned());
    }
    Ok(out)
}

// --- the study ------------------------------------------------------------------------

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The cycles of the comparison: (key, label, file written to the output folder).
fn prepare_cycles(options: &StudyOptions) -> Result<Vec<(&'static str, &'static str, PathBuf)>, String> {
    let wltc = Cycle::from_csv_file(&options.wltc).map_err(|e| e.to_string())?;
    let wltc = if options.quick { final_segment(&wltc, QUICK_CYCLE_S)? } else { wltc };
    let long = Cycle::concatenate(&[&wltc, &wltc]).map_err(|e| e.to_string())?;
    let dir = options.out.join("cycles");
    let wltc_path = dir.join("wltc.csv");
    let long_path = dir.join("long_trip.csv");
    write_file(&wltc_path, &wltc.write_csv())?;
    write_file(&long_path, &long.write_csv())?;
    Ok(vec![("wltc", "WLTC", wltc_path), ("long", "long trip (2 × WLTC)", long_path)])
}

/// Runs the study and writes it to `options.out`. `progress` gets one line per finished
/// run.
pub fn run_study(options: &StudyOptions, progress: &(dyn Fn(&str) + Sync)) -> Result<StudyReport, String> {
    let started = std::time::Instant::now();
    if !(options.step.is_finite() && options.step > 0.0) {
        return Err(format!("step {}: must be a positive time", options.step));
    }
    for fmu in ["hev_vehicle.fmu", "hev_hcu.fmu"] {
        let p = options.fmu_dir.join(fmu);
        if !p.is_file() {
            return Err(format!("{} not found: build the FMUs with scripts/build-fmus", p.display()));
        }
    }
    std::fs::create_dir_all(&options.out).map_err(|e| format!("cannot create {}: {e}", options.out.display()))?;
    let data = hev_data::VehicleData::default_data().map_err(|e| e.0)?;
    let fuel = FuelData {
        battery_energy: data.battery_energy_nominal(),
        lower_heating_value: data.fuel.lower_heating_value.value,
        density: data.fuel.density.value,
    };
    let cycles = prepare_cycles(options)?;
    let proposal_path = options.out.join("data").join("hev_battery_90kW.toml");
    write_file(&proposal_path, &data_with_discharge_limit(PROPOSED_DISCHARGE_LIMIT_W)?)?;
    let proposal_abs =
        std::fs::canonicalize(&proposal_path).map_err(|e| format!("{}: {e}", proposal_path.display()))?;

    // Every run; the cycles first (the longest), so the threads finish together.
    let mut jobs = Vec::new();
    for (key, _, path) in &cycles {
        for layout in CYCLE_LAYOUTS {
            jobs.push(Job {
                name: format!("{key}-{}", layout.key),
                drive: Drive::Cycle(path.clone()),
                layout,
                extra: Vec::new(),
                output_interval: 0.5,
            });
        }
    }
    for m in MANOEUVRES {
        for layout in MANOEUVRE_LAYOUTS {
            jobs.push(Job {
                name: format!("{m}-{}", layout.key),
                drive: Drive::Manoeuvre(m.to_owned()),
                layout,
                extra: Vec::new(),
                output_interval: 0.01,
            });
        }
    }
    let file = proposal_abs.display().to_string();
    for (m, _) in PROPOSAL_MANOEUVRES {
        for layout in [INITIAL, NORMAL] {
            jobs.push(Job {
                name: format!("{m}-90kW-{}", layout.key),
                drive: Drive::Manoeuvre(m.to_owned()),
                layout,
                extra: vec![setting("plant.param_file", &file), setting("hcu.param_file", &file)],
                output_interval: 0.01,
            });
        }
    }
    let results = run_all(&jobs, options, fuel, progress)?;
    for r in &results {
        let dir = options.out.join("runs").join(&r.name);
        let json = serde_json::to_string_pretty(&r.summary).map_err(|e| e.to_string())?;
        write_file(&dir.join("summary.json"), &(json + "\n"))?;
        write_file(&dir.join("trace.csv"), &r.trace.csv())?;
    }
    let get = |name: &str| results.iter().find(|r| r.name == name).ok_or_else(|| format!("internal: no run '{name}'"));

    let mut figures = Vec::new();
    let mut rows = Vec::new();
    let fig_dir = options.out.join("figures");
    let save = |id: String, file: String, fig: Figure, caption: String| -> Result<FigureInfo, String> {
        write_file(&fig_dir.join(&file), &fig.to_svg())?;
        Ok(FigureInfo { id, file, caption })
    };

    // §4.2 manoeuvres.
    let numbers: [[u32; 4]; 4] = [[4, 5, 6, 7], [9, 10, 11, 8], [13, 14, 15, 12], [17, 18, 19, 16]];
    let titles =
        ["full load manoeuvre", "80 % load acceleration", "50 % load acceleration", "short pedal kick manoeuvre"];
    let mut manoeuvre_figs = Vec::new();
    for (mi, m) in MANOEUVRES.iter().enumerate() {
        let runs: Vec<(&Layout, &RunResult)> = MANOEUVRE_LAYOUTS
            .iter()
            .map(|l| get(&format!("{m}-{}", l.key)).map(|r| (l, r)))
            .collect::<Result<_, _>>()?;
        let style = |l: &Layout, pts: Vec<(f64, f64)>| {
            let s = Series::line(l.label, l.color, pts);
            if l.dashed {
                s.dashed()
            } else {
                s
            }
        };
        let [n_v, n_em, n_p, n_ice] = numbers[mi];
        let mut v_panel = Panel::new("velocity [m/s]");
        let mut pedal_panel = Panel::new("accelerator pedal [-]").range(0.0, 1.1);
        let mut em_panel = Panel::new("EM speed [rpm]");
        let mut p_panel = Panel::new("EM power [kW]");
        let mut ice_panel = Panel::new("ICE speed [rpm]");
        for (l, r) in &runs {
            let t = &r.trace;
            v_panel.series.push(style(l, t.series(&t.time, &t.v, 1.0)));
            pedal_panel.series.push(style(l, t.series(&t.time, &t.pedal, 1.0)));
            em_panel.series.push(style(l, t.series(&t.time, &t.w_em, RPM)));
            p_panel.series.push(style(l, t.series(&t.time, &t.p_em, 1e-3)));
            ice_panel.series.push(style(l, t.series(&t.v, &t.w_ice, RPM)));
        }
        let title = titles[mi];
        let mut one = |n: u32, what: &str, file: &str, fig: Figure| -> Result<(), String> {
            let info = save(
                format!("Fig. 4.{n}"),
                format!("fig4_{n:02}_{m}_{file}.svg"),
                fig,
                format!("{what} of a {title} (thesis Fig. 4.{n})"),
            )?;
            manoeuvre_figs.push((mi, n, info));
            Ok(())
        };
        one(
            n_v,
            "Velocity and pedal position",
            "velocity_pedal",
            Figure::new(format!("Fig. 4.{n_v}: velocity and pedal, {title}"), "time [s]")
                .with(v_panel)
                .with(pedal_panel),
        )?;
        one(
            n_em,
            "EM rotational speed",
            "em_speed",
            Figure::new(format!("Fig. 4.{n_em}: EM speed, {title}"), "time [s]").with(em_panel),
        )?;
        one(
            n_p,
            "EM power",
            "em_power",
            Figure::new(format!("Fig. 4.{n_p}: EM power, {title}"), "time [s]").with(p_panel),
        )?;
        one(
            n_ice,
            "ICE rotational speed over velocity",
            "ice_speed",
            Figure::new(format!("Fig. 4.{n_ice}: ICE speed over velocity, {title}"), "velocity [m/s]").with(ice_panel),
        )?;
    }
    manoeuvre_figs.sort_by_key(|(_, n, _)| *n);
    figures.extend(manoeuvre_figs.into_iter().map(|(_, _, f)| f));
    rows.extend(manoeuvre_rows(&get)?);

    // §4.3 cycles.
    for (key, label, _) in &cycles {
        let runs: Vec<(&Layout, &RunResult)> =
            CYCLE_LAYOUTS.iter().map(|l| get(&format!("{key}-{}", l.key)).map(|r| (l, r))).collect::<Result<_, _>>()?;
        for (k, (l, r)) in runs.iter().enumerate() {
            let n = 20 + k as u32;
            let t = &r.trace;
            let s = &r.summary;
            let fig = Figure::new(
                format!(
                    "Fig. 4.{n} ({label}): {}: {:.2} l, SOC {:.2} → {:.2}",
                    l.label, s.fuel_l, s.soc_initial, s.soc_final
                ),
                "time [s]",
            )
            .with(Panel::new("fuel [l]").with(Series::line(l.label, l.color, t.series(&t.time, &t.fuel_l, 1.0))))
            .with(Panel::new("ICE state [on = 1]").range(-0.1, 1.1).with(Series::line(
                l.label,
                l.color,
                t.series(&t.time, &t.ice_on, 1.0),
            )))
            .with(Panel::new("SOC [-]").with(Series::line(
                l.label,
                l.color,
                t.series(&t.time, &t.soc, 1.0),
            )));
            figures.push(save(
                format!("Fig. 4.{n} ({label})"),
                format!("fig4_{n}_{key}_{}.svg", l.key),
                fig,
                format!("Fuel consumption, ICE state and SOC, {}, {label} (thesis Fig. 4.{n})", l.label),
            )?);
        }
        let mut fuel_panel = Panel::new("fuel [l]");
        let mut soc_panel = Panel::new("SOC [-]");
        for (l, r) in &runs {
            let t = &r.trace;
            let mk = |pts| {
                let s = Series::line(l.label, l.color, pts);
                if l.dashed {
                    s.dashed()
                } else {
                    s
                }
            };
            fuel_panel.series.push(mk(t.series(&t.time, &t.fuel_l, 1.0)));
            soc_panel.series.push(mk(t.series(&t.time, &t.soc, 1.0)));
        }
        figures.push(save(
            format!("Fig. 4.20–4.24 ({label})"),
            format!("fig4_20-24_{key}_comparison.svg"),
            Figure::new(format!("Fig. 4.20–4.24 ({label}): fuel and SOC of every layout"), "time [s]")
                .with(fuel_panel)
                .with(soc_panel),
            format!("Fuel and SOC of the five layouts on top of each other, {label}"),
        )?);
        rows.extend(cycle_rows(key, label, &get, options.quick)?);
    }

    // §4.4 Table 4.1.
    let (table_rows, proposal_figs) = proposal(&data, &get)?;
    rows.extend(table_rows);
    for (file, fig, caption) in proposal_figs {
        figures.push(save("Table 4.1".to_owned(), file, fig, caption)?);
    }

    let wall = started.elapsed().as_secs_f64();
    let report =
        StudyReport { figures, rows, runs: results.len(), wall_time_s: wall, report_md: options.out.join("report.md") };
    let md = report_markdown(&report, &results, options);
    write_file(&report.report_md, &md)?;
    write_file(&options.out.join("report.html"), &markdown_to_html(&md))?;
    write_file(&options.out.join("comparison.csv"), &comparison_csv(&report.rows))?;
    Ok(report)
}

// --- the thesis-vs-ours rows -----------------------------------------------------------

type Getter<'a> = dyn Fn(&str) -> Result<&'a RunResult, String> + 'a;

fn row(
    id: &str,
    quantity: &str,
    thesis: &str,
    thesis_value: &str,
    ours: Vec<(String, f64)>,
    unit: &str,
) -> ComparisonRow {
    ComparisonRow {
        id: id.to_owned(),
        quantity: quantity.to_owned(),
        thesis: thesis.to_owned(),
        thesis_value: thesis_value.to_owned(),
        ours: ours
            .iter()
            .map(|(k, v)| {
                let v = if v.is_finite() { fmt(*v) } else { "none".to_owned() };
                if k.is_empty() {
                    v
                } else {
                    format!("{k} {v}")
                }
            })
            .collect::<Vec<_>>()
            .join(" / "),
        ours_values: ours.iter().map(|x| x.1).filter(|v| v.is_finite()).collect(),
        unit: unit.to_owned(),
    }
}

/// A number with about three significant digits.
fn fmt(v: f64) -> String {
    let a = v.abs();
    let decimals = if (v.fract() == 0.0 && a < 1e6) || a >= 100.0 {
        0
    } else if a >= 10.0 {
        1
    } else {
        3
    };
    format!("{v:.decimals$}")
}

fn manoeuvre_rows(get: &Getter) -> Result<Vec<ComparisonRow>, String> {
    let t = |m: &str, l: &Layout| get(&format!("{m}-{}", l.key)).map(|r| &r.trace);
    let each = |m: &str, f: &dyn Fn(&Trace) -> f64| -> Result<Vec<(String, f64)>, String> {
        MANOEUVRE_LAYOUTS.iter().map(|l| Ok((l.key.to_owned(), f(t(m, l)?)))).collect()
    };
    let two = |m: &str, f: &dyn Fn(&Trace) -> f64| -> Result<Vec<(String, f64)>, String> {
        Ok(vec![("initial".to_owned(), f(t(m, &INITIAL)?)), ("sporty".to_owned(), f(t(m, &SPORTY)?))])
    };
    let mut rows = Vec::new();
    // Fig. 4.4: full load identical across styles.
    let reference = t("full-load", &INITIAL)?;
    let top = max_of(&reference.v);
    let mut diffs = Vec::new();
    for l in [ECO, NORMAL, SPORTY] {
        let tr = t("full-load", &l)?;
        let worst = reference.v.iter().zip(&tr.v).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        diffs.push((l.key.to_owned(), 100.0 * worst / top));
    }
    rows.push(row(
        "Fig. 4.4",
        "full load: largest velocity difference to the initial layout, % of top speed",
        "§4.2: \"the acceleration behavior [is] equal for all driving styles\"",
        "0 (identical)",
        diffs,
        "%",
    ));
    rows.push(row(
        "Fig. 4.4",
        "full load: 0–100 km/h time",
        "§4.2: not given (figure only)",
        "–",
        each("full-load", &|t| t.time_0_100().unwrap_or(f64::NAN))?,
        "s",
    ));
    rows.push(row(
        "Fig. 4.5",
        "full load: EM speed at 30 s",
        "§4.2: \"an almost linear increase in the angular speed\"",
        "–",
        two("full-load", &|t| t.value_at(&t.w_em, 30.0) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.6",
        "full load: largest EM power",
        "Table 4.1: \"Maximum EM Power 124 kW\"; §4.2: first plateau 5–10 s, then a second, lower one",
        "124",
        two("full-load", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    rows.push(row(
        "Fig. 4.6",
        "full load: mean EM power 5–10 s / 20–30 s (initial layout)",
        "§4.2: \"after reaching the first plateau between seconds 5 and 10, the power drops to a second plateau\"",
        "–",
        {
            let tr = t("full-load", &INITIAL)?;
            vec![
                ("5–10 s".to_owned(), tr.mean_between(&tr.p_em, 5.0, 10.0) / 1e3),
                ("20–30 s".to_owned(), tr.mean_between(&tr.p_em, 20.0, 30.0) / 1e3),
            ]
        },
        "kW",
    ));
    rows.push(row(
        "Fig. 4.7",
        "full load: velocity at which the ICE reaches its maximum speed (98 %)",
        "§4.2: \"the maximum ICE speed is reached at about 17 m/s\"",
        "17",
        two("full-load", &|t| t.speed_at_ice_max().unwrap_or(f64::NAN))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.8",
        "80 % load: ICE speed when passing 10 m/s",
        "§4.2: \"sporty drivers benefit from an engine speed of 4000 rpm at about 10 m/s\"",
        "sporty 4000",
        two("load-80", &|t| t.w_ice_at_speed(10.0).unwrap_or(f64::NAN) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.9",
        "80 % load: velocity at 10 s",
        "§4.2: \"not only the velocity but also the acceleration is improved compared with the basis layout\"",
        "sporty > initial",
        two("load-80", &|t| t.value_at(&t.v, 10.0))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.10",
        "80 % load: EM speed at 10 s",
        "§4.2: \"the EM angular speed … directly correlates with the vehicle velocity\"",
        "–",
        two("load-80", &|t| t.value_at(&t.w_em, 10.0) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.11",
        "80 % load: largest EM power",
        "§4.2: \"the initial layout only provided about 100 kW, sporty drivers benefit from approximately 120 kW\"",
        "initial 100 / sporty 120",
        two("load-80", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    let start = |l: &Layout| -> Result<(String, f64), String> {
        Ok((l.key.to_owned(), t("load-50", l)?.ice_start_speed().unwrap_or(f64::NAN)))
    };
    rows.push(row(
        "Fig. 4.12",
        "50 % load: velocity at the ICE start",
        "§4.2: \"for eco drivers the ICE is started at a speed of 13 m/s, sporty drivers have an ICE starting speed of about 7 m/s\"",
        "eco 13 / sporty 7",
        vec![start(&INITIAL)?, start(&ECO)?, start(&NORMAL)?, start(&SPORTY)?],
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.13",
        "50 % load: velocity at 20 s",
        "§4.2: \"normal and sporty drivers reach higher velocities than the initial layout\"",
        "normal, sporty > initial",
        each("load-50", &|t| t.value_at(&t.v, 20.0))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.14",
        "50 % load: EM speed at 20 s",
        "§4.2: \"the EM angular velocity … also needs to be greater for these driving styles\"",
        "normal, sporty > initial",
        each("load-50", &|t| t.value_at(&t.w_em, 20.0) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.15",
        "50 % load: largest EM power",
        "§4.2: \"the ICE has to be started up earlier when demanding more power from the EM\"",
        "–",
        each("load-50", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    rows.push(row(
        "Fig. 4.16",
        "pedal kick: ICE starts",
        "§4.2: \"sporty and normal drivers provoke an immediate start-up of the engine, the ICE remains switched off for eco drivers\"",
        "eco 0 / normal ≥ 1 / sporty ≥ 1",
        MANOEUVRE_LAYOUTS
            .iter()
            .map(|l| Ok((l.key.to_owned(), get(&format!("pedal-kick-{}", l.key))?.summary.ice_starts as f64)))
            .collect::<Result<_, String>>()?,
        "1",
    ));
    rows.push(row(
        "Fig. 4.17",
        "pedal kick: top velocity",
        "§4.2: \"the increased velocity for normal and sporty drivers\"",
        "normal, sporty > initial",
        each("pedal-kick", &|t| max_of(&t.v))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.18",
        "pedal kick: largest EM speed",
        "§4.2: \"sporty drivers cause the EM to rev up to about 3100 rpm whereas the initial layout produces … about 2200 rpm\"",
        "initial 2200 / sporty 3100",
        two("pedal-kick", &|t| max_of(&t.w_em) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.19",
        "pedal kick: largest EM power",
        "§4.2: \"for sporty drivers the EM delivers about 80 kW, whereas the initial layout only produces close to 40 kW\"",
        "initial 40 / sporty 80",
        two("pedal-kick", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    Ok(rows)
}

/// The thesis's numbers per cycle figure: (fuel [l], final SOC, statement).
const THESIS_CYCLE: [(f64, &str, &str); 5] = [
    (5.8, "0.92", "§4.3: \"a total amount of 5.8 litres is used\"; \"the SOC to be 0.92 at the end of the cycle\"; \"frequent mode shifts occur\""),
    (4.4, "about 0.5", "§4.3: \"4.4 litres of fuel were consumed\"; SOC \"about 0.5 at 3646 s\"; ICE state \"almost identical\" to the initial layout's"),
    (4.0, "about 0.5", "§4.3: \"a total fuel consumption of 4 litres … a saving of 31 %\" against the initial layout"),
    (2.6, "0.3", "§4.3: \"reduced to 2.6 litres … a final SOC of 0.3\"; the PCS \"reduces the frequency of the mode shifts\""),
    (3.2, "0.3", "§4.3: \"normal drivers consume a total amount of 3.2 litres … eco drivers 2.6 litres\" (19 % less)"),
];
/// The thesis's cycle (Graz, §4.1): 46.3 km.
const THESIS_CYCLE_KM: f64 = 46.3;

fn cycle_rows(key: &str, label: &str, get: &Getter, quick: bool) -> Result<Vec<ComparisonRow>, String> {
    let mut rows = Vec::new();
    let note = if quick { " [--quick: shortened cycle]" } else { "" };
    let first = get(&format!("{key}-initial"))?;
    rows.push(row(
        &format!("§4.1 ({label})"),
        &format!("distance error of the dynamic model against the cycle, initial layout{note}"),
        "§4.1 / SPEC §8: 3.4 % at 1 ms (thesis)",
        "3.4",
        vec![(String::new(), 100.0 * first.summary.distance_error_rel)],
        "%",
    ));
    for (k, l) in CYCLE_LAYOUTS.iter().enumerate() {
        let s = &get(&format!("{key}-{}", l.key))?.summary;
        let (fuel, soc, quote) = THESIS_CYCLE[k];
        let id = format!("Fig. 4.{} ({label})", 20 + k);
        rows.push(row(
            &id,
            &format!("{}: fuel, and per 100 km (thesis: over its 46.3 km){note}", l.label),
            quote,
            &format!("{fuel} l / {:.1} l/100 km", 100.0 * fuel / THESIS_CYCLE_KM),
            vec![("".to_owned(), s.fuel_l), ("per 100 km".to_owned(), s.fuel_l_per_100km)],
            "l, l/100 km",
        ));
        rows.push(row(
            &id,
            &format!("{}: SOC-corrected fuel per 100 km{note}", l.label),
            "§4.3: \"the final SOC has to be weighted and converted to a fuel equivalent\" (no number)",
            "–",
            vec![(String::new(), s.fuel_l_per_100km_soc_corrected)],
            "l/100 km",
        ));
        rows.push(row(
            &id,
            &format!("{}: final SOC (from 0.9) and ICE starts{note}", l.label),
            quote,
            &format!("SOC {soc}"),
            vec![("SOC".to_owned(), s.soc_final), ("starts".to_owned(), s.ice_starts as f64)],
            "1",
        ));
    }
    let fuel = |k: &str| get(&format!("{key}-{k}")).map(|r| r.summary.fuel_l);
    rows.push(row(
        &format!("Fig. 4.22 ({label})"),
        &format!("fuel saving of driveability eco against the initial layout{note}"),
        "§4.3: \"a saving of 31 %\" (without considering the final SOC)",
        "31",
        vec![(String::new(), 100.0 * (1.0 - fuel("eco")? / fuel("initial")?))],
        "%",
    ));
    rows.push(row(
        &format!("Fig. 4.24 ({label})"),
        &format!("fuel saving of PCS eco against PCS normal{note}"),
        "§4.3: \"for eco drivers this is equal to a fuel saving potential of 19 %\"",
        "19",
        vec![(String::new(), 100.0 * (1.0 - fuel("pcs-eco")? / fuel("pcs-normal")?))],
        "%",
    ));
    Ok(rows)
}

type ProposalFigure = (String, Figure, String);

fn proposal(data: &hev_data::VehicleData, get: &Getter) -> Result<(Vec<ComparisonRow>, Vec<ProposalFigure>), String> {
    let line = data.engine.ecvt_line(data.strategy.ecvt_line_points.value as usize);
    let p_em = data.traction_machine.power_max.value;
    let p_bat_now = data.battery.power_discharge_max.value;
    let p_bat_new = PROPOSED_DISCHARGE_LIMIT_W;
    let (ice_now, ice_new) = (p_em - p_bat_now, p_em - p_bat_new);
    let (w_now, w_new) = (line.speed_at_power(ice_now), line.speed_at_power(ice_new));
    let mut rows = vec![
        row(
            "Table 4.1",
            "maximum EM power / battery discharge limitation, current / proposed (data file)",
            "Table 4.1: \"Maximum EM Power 124 kW; Battery current discharge limitation 80 kW; Proposed … 90 kW\"",
            "124 / 80 / 90",
            vec![
                ("EM".to_owned(), p_em / 1e3),
                ("current".to_owned(), p_bat_now / 1e3),
                ("proposed".to_owned(), p_bat_new / 1e3),
            ],
            "kW",
        ),
        row(
            "Table 4.1",
            "ICE power needed at full EM power, P_EM,max − P_bat,max, current / proposed",
            "§4.4 (4.3), (4.4): \"P_ICE,current = 124 − 80 = 44 kW\", \"P_ICE,proposed = 124 − 90 = 34 kW\"",
            "44 / 34",
            vec![("current".to_owned(), ice_now / 1e3), ("proposed".to_owned(), ice_new / 1e3)],
            "kW",
        ),
        row(
            "Table 4.1",
            "ICE speed on the eCVT line for that power, current / proposed",
            "§4.4: \"the ICE has to be operated at about 3800 rpm … only … at approximately 3000 rpm for the proposed layout\"",
            "3800 / 3000",
            vec![("current".to_owned(), w_now * RPM), ("proposed".to_owned(), w_new * RPM)],
            "rpm",
        ),
        row(
            "Table 4.1",
            "BSFC on the eCVT line at that point, current / proposed",
            "§4.4: \"3000 rpm correspond to a BSFC of 220 g/kWh (best operating point) whereas 3800 rpm deteriorate the BSFC\"",
            "> 220 / 220",
            vec![
                ("current".to_owned(), line.bsfc_at_power(ice_now)),
                ("proposed".to_owned(), line.bsfc_at_power(ice_new)),
            ],
            "g/kWh",
        ),
    ];
    let mut run_figs = Vec::new();
    for (m, what) in PROPOSAL_MANOEUVRES {
        let mut v_panel = Panel::new("velocity [m/s]");
        let mut ice_panel = Panel::new("ICE speed [rpm]");
        let mut bat_panel = Panel::new("battery power [kW]");
        for l in [INITIAL, NORMAL] {
            let now = get(&format!("{m}-{}", l.key))?;
            let new = get(&format!("{m}-90kW-{}", l.key))?;
            let pick = |f: &dyn Fn(&RunResult) -> f64| vec![("80 kW".to_owned(), f(now)), ("90 kW".to_owned(), f(new))];
            rows.push(row(
                "Table 4.1",
                &format!("{what}, {}: 0–100 km/h time, 80 / 90 kW battery", l.label),
                "§4.4: not given (the proposal is argued from the eCVT line)",
                "–",
                pick(&|r| r.trace.time_0_100().unwrap_or(f64::NAN)),
                "s",
            ));
            rows.push(row(
            "Table 4.1",
            &format!("{what}, {}: mean ICE speed while the ICE runs, 80 / 90 kW battery", l.label),
            "§4.4: a more capable battery \"would lead to less frequent ICE starts … and help operating the ICE at lower rpm\"",
            "lower with 90 kW",
            pick(&|r| {
                let (s, n) =
                    r.trace.w_ice.iter().zip(&r.trace.ice_on).filter(|(_, on)| **on > 0.5).fold((0.0, 0), |(s, n), (w, _)| (s + w, n + 1));
                if n == 0 {
                    0.0
                } else {
                    s / n as f64 * RPM
                }
            }),
            "rpm",
        ));
            rows.push(row(
                "Table 4.1",
                &format!("{what}, {}: velocity at the ICE start, 80 / 90 kW battery", l.label),
                "§4.4: \"less frequent ICE starts\" (later start)",
                "later with 90 kW",
                pick(&|r| r.trace.ice_start_speed().unwrap_or(f64::NAN)),
                "m/s",
            ));
            rows.push(row(
                "Table 4.1",
                &format!("{what}, {}: largest battery discharge power, 80 / 90 kW battery", l.label),
                "Table 4.1: the limit (the run shows whether the controller and plant use it)",
                "80 / 90",
                pick(&|r| r.summary.p_bat_max_w / 1e3),
                "kW",
            ));
            let colour = l.color;
            for (r, tag, dashed) in [(now, "80 kW", false), (new, "90 kW", true)] {
                let t = &r.trace;
                let mk = |pts| {
                    let s = Series::line(format!("{} {tag}", l.key), colour, pts);
                    if dashed {
                        s.dashed()
                    } else {
                        s
                    }
                };
                v_panel.series.push(mk(t.series(&t.time, &t.v, 1.0)));
                ice_panel.series.push(mk(t.series(&t.time, &t.w_ice, RPM)));
                bat_panel.series.push(mk(t.series(&t.time, &t.p_bat, 1e-3)));
            }
        }
        run_figs.push((
            format!("table4_1_{m}.svg"),
            Figure::new(format!("Table 4.1: {what} with 80 kW and 90 kW battery discharge limit"), "time [s]")
                .with(v_panel)
                .with(ice_panel)
                .with(bat_panel),
            format!("{what} manoeuvre with the default (80 kW) and the proposed (90 kW) battery discharge limit"),
        ));
    }
    let ecvt: Vec<(f64, f64)> = line.power.iter().zip(&line.speed).map(|(p, w)| (p / 1e3, w * RPM)).collect();
    let fig_line =
        Figure::new("Table 4.1: eCVT target line and the ICE power needed at full EM power", "ICE power [kW]").with(
            Panel::new("ICE speed [rpm]")
                .with(Series::line("eCVT line (data)", "#000000", ecvt))
                .with(Series::line("80 kW battery", "#d62728", vec![(ice_now / 1e3, w_now * RPM)]).with_markers())
                .with(Series::line("90 kW battery", "#2ca02c", vec![(ice_new / 1e3, w_new * RPM)]).with_markers()),
        );
    let mut figs = vec![(
        "table4_1_ecvt_line.svg".to_owned(),
        fig_line,
        "eCVT target line from the data file's BSFC map, with the ICE power needed at full EM power for \
                 80 and 90 kW battery discharge limit (thesis (4.3), (4.4))"
            .to_owned(),
    )];
    figs.extend(run_figs);
    Ok((rows, figs))
}

// --- the report -----------------------------------------------------------------------

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The thesis-vs-ours table in Markdown.
pub fn comparison_table(rows: &[ComparisonRow]) -> String {
    let mut s = String::from("| figure / table | quantity | thesis (section, quote) | thesis value | ours | unit |\n");
    s.push_str("|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            cell(&r.id),
            cell(&r.quantity),
            cell(&r.thesis),
            cell(&r.thesis_value),
            cell(&r.ours),
            cell(&r.unit)
        ));
    }
    s
}

fn comparison_csv(rows: &[ComparisonRow]) -> String {
    let q = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let mut s = String::from("id,quantity,thesis,thesis_value,ours,unit\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            q(&r.id),
            q(&r.quantity),
            q(&r.thesis),
            q(&r.thesis_value),
            q(&r.ours),
            q(&r.unit)
        ));
    }
    s
}

fn report_markdown(report: &StudyReport, results: &[RunResult], options: &StudyOptions) -> String {
    let mut md = String::new();
    md.push_str("# HEV study: the thesis's result chapter rerun with the FMUs\n\n");
    md.push_str(&format!(
        "Generated by `hevsim study{}` ({} co-simulations through the FMI 2.0 C API, {} ms communication step, \
         Jacobi, {:.1} s wall time on {} thread(s)). Thesis: A. Ramsauer, TU Graz 2016, chapter 4. \
         Per-run data: `runs/<run>/summary.json` and `runs/<run>/trace.csv`; the cycles driven: `cycles/`; \
         the modified data file of the component proposal: `data/hev_battery_90kW.toml`; this table as CSV: \
         `comparison.csv`. How to read it: `docs/study.md`.\n\n",
        if options.quick { " --quick" } else { "" },
        report.runs,
        options.step * 1e3,
        report.wall_time_s,
        options.jobs.max(1)
    ));
    if options.quick {
        md.push_str(&format!(
            "**Quick mode:** the WLTC runs drive only its last {QUICK_CYCLE_S:.0} s (from the standstill before \
             the Extra High phase) and the long trip is that segment twice; the cycle numbers are not \
             comparable with the thesis's.\n\n"
        ));
    }
    md.push_str(
        "Layouts (controller parameters): initial = `hcu.strategy=0`; driveability eco / normal / sporty = \
         `hcu.strategy=1, hcu.style_mode=1, hcu.style_fixed=0 / 0.5 / 1`; PCS eco / normal = `hcu.strategy=2`, \
         style fixed 0 / 0.5, `hcu.pcs_cycle_file` = the cycle driven, `hcu.pcs_soc_grid=256`. Manoeuvres: `plant.driver_mode=1`, pedals \
         from `data/manoeuvres.toml`. Cycles: `plant.soc_init=0.9`.\n\n",
    );
    // Did strategy 2 do anything different from strategy 1?
    let mut same = Vec::new();
    for key in ["wltc", "long"] {
        for (pcs, drv) in [("pcs-eco", "eco"), ("pcs-normal", "normal")] {
            let a = results.iter().find(|r| r.name == format!("{key}-{pcs}"));
            let b = results.iter().find(|r| r.name == format!("{key}-{drv}"));
            if let (Some(a), Some(b)) = (a, b) {
                if a.summary.fuel_kg == b.summary.fuel_kg && a.summary.soc_final == b.summary.soc_final {
                    same.push(format!("{key}-{pcs}"));
                }
            }
        }
    }
    if !same.is_empty() {
        md.push_str(&format!(
            "**Note:** the runs {} with strategy 2 (PCS) came out identical (fuel and final SOC) to the same style \
             with strategy 1: the controller FMU these runs used does not follow a PCS schedule yet, so the PCS \
             rows below show the driveability controller, not the thesis's PCS.\n\n",
            same.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    md.push_str("## Thesis vs ours\n\n");
    md.push_str(
        "Every figure and table of chapter 4 (from Fig. 4.4) with the thesis's number or statement and ours, \
         measured on the runs below. The thesis's cycle is a 46.3 km real-world trip around Graz (3646 s), not \
         public; the long trip (2 × WLTC, 46.5 km, 3600 s) is the closest public equivalent in length. \
         `none` means the event did not happen (no ICE start) or the quantity is undefined (a saving \
         when no fuel was used).\n\n",
    );
    md.push_str(&comparison_table(&report.rows));
    md.push('\n');
    md.push_str("## §4.2 Manoeuvres (Fig. 4.4–4.19)\n\n");
    md.push_str("| manoeuvre | layout | top speed [m/s] | 0–100 km/h [s] | ICE start at [m/s] | ICE starts | max EM speed [rpm] | max EM power [kW] | max ICE speed [rpm] |\n|---|---|---|---|---|---|---|---|---|\n");
    for m in MANOEUVRES {
        for l in MANOEUVRE_LAYOUTS {
            if let Some(r) = results.iter().find(|r| r.name == format!("{m}-{}", l.key)) {
                let t = &r.trace;
                let opt = |x: Option<f64>| x.map_or_else(|| "–".to_owned(), fmt);
                md.push_str(&format!(
                    "| {m} | {} | {} | {} | {} | {} | {:.0} | {:.1} | {:.0} |\n",
                    l.label,
                    fmt(max_of(&t.v)),
                    opt(t.time_0_100()),
                    opt(t.ice_start_speed()),
                    r.summary.ice_starts,
                    max_of(&t.w_em) * RPM,
                    max_of(&t.p_em) / 1e3,
                    max_of(&t.w_ice) * RPM
                ));
            }
        }
    }
    md.push('\n');
    let section = |md: &mut String, pred: &dyn Fn(&FigureInfo) -> bool| {
        for f in report.figures.iter().filter(|f| pred(f)) {
            md.push_str(&format!("**{}** — {}\n\n![{}](figures/{})\n\n", f.id, f.caption, f.id, f.file));
        }
    };
    let fig_no = |f: &FigureInfo| -> u32 {
        f.id.trim_start_matches("Fig. 4.")
            .chars()
            .take_while(char::is_ascii_digit)
            .collect::<String>()
            .parse()
            .unwrap_or(0)
    };
    section(&mut md, &|f| f.id.starts_with("Fig.") && (4..=19).contains(&fig_no(f)));
    md.push_str("## §4.3 Cycle comparison (Fig. 4.20–4.24)\n\n");
    md.push_str("| cycle | layout | distance [km] | fuel [l] | fuel [l/100 km] | SOC-corrected [l/100 km] | SOC final | ICE starts | ICE on [s] | restarts < 2 s |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for key in ["wltc", "long"] {
        for l in CYCLE_LAYOUTS {
            if let Some(r) = results.iter().find(|r| r.name == format!("{key}-{}", l.key)) {
                let s = &r.summary;
                md.push_str(&format!(
                    "| {} | {} | {:.2} | {:.3} | {:.2} | {:.2} | {:.3} | {} | {:.0} | {} |\n",
                    s.cycle,
                    l.label,
                    s.distance_m / 1e3,
                    s.fuel_l,
                    s.fuel_l_per_100km,
                    s.fuel_l_per_100km_soc_corrected,
                    s.soc_final,
                    s.ice_starts,
                    s.ice_on_time_s,
                    s.ice_restarts_within_2s
                ));
            }
        }
    }
    md.push('\n');
    section(&mut md, &|f| f.id.starts_with("Fig.") && fig_no(f) >= 20);
    md.push_str("## §4.4 Component proposal (Table 4.1)\n\n");
    md.push_str(
        "The thesis argues from the eCVT target line: at a full power request the EM's 124 kW come from the \
         battery up to its discharge limit, the rest from the ICE through the generator (efficiencies \
         neglected, as in (4.3) and (4.4)); the ICE speed is the eCVT line's speed for that power, here derived \
         from the data file's BSFC map (`hev_data::Engine::ecvt_line`). The full-load and the 80 % load manoeuvres \
         are rerun with the modified data file (`plant.param_file` and `hcu.param_file`).\n\n",
    );
    let p_bat = |name: &str| results.iter().find(|r| r.name == name).map(|r| r.summary.p_bat_max_w);
    let mut unused = Vec::new();
    for (m, what) in PROPOSAL_MANOEUVRES {
        for l in [INITIAL, NORMAL] {
            if let (Some(a), Some(b)) = (p_bat(&format!("{m}-{}", l.key)), p_bat(&format!("{m}-90kW-{}", l.key))) {
                if a.max(b) < 0.98 * 80e3 {
                    unused.push(format!("{what}, {} ({:.1} / {:.1} kW)", l.label, a / 1e3, b / 1e3));
                }
            }
        }
    }
    if !unused.is_empty() {
        md.push_str(&format!(
            "**Note:** in these runs the battery never reaches the default 80 kW limit — largest discharge \
             power with the 80 / 90 kW limit: {} — so raising the limit cannot change them: the strategy starts \
             the ICE and runs it at high power and the battery supplies only the rest. The eCVT-line rows show \
             the thesis's argument on our data.\n\n",
            unused.join("; ")
        ));
    }
    section(&mut md, &|f| f.id.starts_with("Table"));
    md
}

/// A minimal Markdown → HTML rendering of the report (headings, paragraphs, tables,
/// images, bold and code spans), so it opens in a browser without tools.
pub fn markdown_to_html(md: &str) -> String {
    fn inline(s: &str) -> String {
        let e = crate::plot::escape(s);
        let mut out = String::new();
        let mut bold = false;
        let mut code = false;
        let mut rest = e.as_str();
        while !rest.is_empty() {
            if let Some(r) = rest.strip_prefix("**") {
                out.push_str(if bold { "</b>" } else { "<b>" });
                bold = !bold;
                rest = r;
            } else if let Some(r) = rest.strip_prefix('`') {
                out.push_str(if code { "</code>" } else { "<code>" });
                code = !code;
                rest = r;
            } else {
                let c = rest.chars().next().unwrap_or(' ');
                out.push(c);
                rest = &rest[c.len_utf8()..];
            }
        }
        out
    }
    let mut html = String::from(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>HEV study</title><style>\
         body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}\
         table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #aaa;padding:2px 6px;vertical-align:top}\
         img{max-width:100%}</style></head><body>\n",
    );
    let mut in_table = false;
    for line in md.lines() {
        let t = line.trim();
        if t.starts_with('|') {
            let cells: Vec<String> =
                t.trim_matches('|').split(" | ").map(|c| inline(c.trim()).replace("\\|", "|")).collect();
            if cells.iter().all(|c| c.chars().all(|ch| ch == '-')) {
                continue;
            }
            if !in_table {
                html.push_str("<table>\n<tr>");
                html.extend(cells.iter().map(|c| format!("<th>{c}</th>")));
                html.push_str("</tr>\n");
                in_table = true;
            } else {
                html.push_str("<tr>");
                html.extend(cells.iter().map(|c| format!("<td>{c}</td>")));
                html.push_str("</tr>\n");
            }
            continue;
        }
        if in_table {
            html.push_str("</table>\n");
            in_table = false;
        }
        if t.is_empty() {
            continue;
        }
        if let Some(h) = t.strip_prefix("## ") {
            html.push_str(&format!("<h2>{}</h2>\n", inline(h)));
        } else if let Some(h) = t.strip_prefix("# ") {
            html.push_str(&format!("<h1>{}</h1>\n", inline(h)));
        } else if let (Some(start), true) = (t.strip_prefix("!["), t.ends_with(')')) {
            let (alt, src) = start.split_once("](").unwrap_or(("", ""));
            html.push_str(&format!(
                "<p><img src=\"{}\" alt=\"{}\"></p>\n",
                crate::plot::escape(src.trim_end_matches(')')),
                crate::plot::escape(alt)
            ));
        } else {
            html.push_str(&format!("<p>{}</p>\n", inline(t)));
        }
    }
    if in_table {
        html.push_str("</table>\n");
    }
    html.push_str("</body></html>\n");
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_proposal_data_file_changes_only_the_discharge_limit() {
        let text = data_with_discharge_limit(90e3).unwrap();
        let a = hev_data::VehicleData::from_toml(&text, "x").unwrap();
        let b = hev_data::VehicleData::default_data().unwrap();
        assert_eq!(a.battery.power_discharge_max.value, 90e3);
        assert_eq!(a.engine, b.engine);
        assert_eq!(text.lines().count(), hev_data::DEFAULT_TOML.lines().count());
    }

    #[test]
    fn the_quick_segment_starts_at_a_standstill_and_concatenates() {
        let c = Cycle::new(
            "c",
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            vec![0.0, 0.0, 3.0, 0.0, 0.0, 4.0, 0.0],
            vec![0.0; 7],
            vec![20.0; 7],
        )
        .unwrap();
        let t = final_segment(&c, 4.5).unwrap();
        assert_eq!(t.duration(), 3.0);
        assert_eq!(t.speed(), &[0.0, 0.0, 4.0, 0.0]);
        assert!(Cycle::concatenate(&[&t, &t]).is_ok());
    }

    #[test]
    fn trace_events() {
        let t = Trace {
            time: vec![0.0, 1.0, 2.0, 3.0],
            v: vec![0.0, 10.0, 20.0, 30.0],
            pedal: vec![0.0, 1.0, 1.0, 1.0],
            w_ice: vec![0.0, 0.0, 300.0, 400.0],
            ice_on: vec![0.0, 0.0, 1.0, 1.0],
            ..Trace::default()
        };
        assert_eq!(t.ice_start_speed(), Some(20.0));
        assert!((t.time_0_100().unwrap() - (2.0 + (V_100 - 20.0) / 10.0 - 1.0)).abs() < 1e-12);
        assert_eq!(t.speed_at_ice_max(), Some(30.0));
        assert_eq!(t.w_ice_at_speed(15.0), Some(300.0));
    }

    #[test]
    fn html_has_tables_and_images() {
        let html = markdown_to_html("# T\n\n| a | b |\n|---|---|\n| 1 | `x` |\n\n![f](figures/f.svg)\n");
        assert!(html.contains("<th>a</th>") && html.contains("<td><code>x</code></td>"));
        assert!(html.contains("<img src=\"figures/f.svg\""));
    }
}
