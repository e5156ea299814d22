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
//!
//! By job: `layouts` (the strategy layouts compared, their settings, shared with `hevsim
//! run --style`), `runner` (the runs in parallel, each trace kept by a
//! [`crate::observe::TraceCollector`], and what a trace says), `inputs` (the quick cycle
//! and the proposal's data file), `thesis` (the thesis's reference numbers next to ours),
//! `report` (the comparison table, `report.md`, `report.html`); this file runs the study
//! and draws the figures.

use std::path::{Path, PathBuf};

use hev_cycle::Cycle;

use crate::case::{run_case, Case, CaseDrive, Fmus};
use crate::cosim::{Setting, Threads};
use crate::observe::TraceCollector;
use crate::plot::{Figure, Panel, Series};
use crate::summary::{FuelData, Summary};

mod inputs;
mod layouts;
mod report;
mod runner;
mod thesis;

pub use inputs::*;
pub use layouts::*;
pub use report::*;
pub use runner::*;
use thesis::*;

/// rad/s → rpm.
const RPM: f64 = 60.0 / (2.0 * std::f64::consts::PI);
/// 100 km/h in m/s.
const V_100: f64 = 100.0 / 3.6;
/// Length of the cycle in `--quick` mode [s]: the last this many seconds of WLTC, from a
/// standstill (the Extra High phase, 1470–1800 s).
pub const QUICK_CYCLE_S: f64 = 330.0;
/// The battery discharge power limit of the component proposal (Table 4.1) [W].
pub const PROPOSED_DISCHARGE_LIMIT_W: f64 = 90e3;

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
    crate::cosim::positive_time("step", options.step)?;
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
                drive: CaseDrive::Cycle(path.clone()),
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
                drive: CaseDrive::Manoeuvre(m.to_owned()),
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
                drive: CaseDrive::Manoeuvre(m.to_owned()),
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
            let s = Series::line(l.label, l.color(), pts);
            if l.dashed() {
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
            .with(Panel::new("fuel [l]").with(Series::line(l.label, l.color(), t.series(&t.time, &t.fuel_l, 1.0))))
            .with(Panel::new("ICE state [on = 1]").range(-0.1, 1.1).with(Series::line(
                l.label,
                l.color(),
                t.series(&t.time, &t.ice_on, 1.0),
            )))
            .with(Panel::new("SOC [-]").with(Series::line(
                l.label,
                l.color(),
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
                let s = Series::line(l.label, l.color(), pts);
                if l.dashed() {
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

    #[test]
    fn html_escapes_text_and_keeps_the_document() {
        let html =
            markdown_to_html("SOC < 0.3 & **fast** `a<b` in `runs/<run>/` or runs/<run>/ \\| x\n\n<div>raw</div>\n");
        assert!(html.starts_with("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>HEV study</title>"));
        assert!(html.contains("border-collapse:collapse") && html.ends_with("</body></html>\n"));
        assert!(html.contains("<p>SOC &lt; 0.3 &amp; <strong>fast</strong> <code>a&lt;b</code>"));
        assert!(html.contains("<code>runs/&lt;run&gt;/</code> or runs/&lt;run&gt;/ | x</p>"));
        // Raw HTML is shown as text, as the hand-written converter did: no tag reaches the page.
        assert!(html.contains("&lt;div&gt;raw&lt;/div&gt;") && !html.contains("<div>"));
        // A '|' escaped in a table cell (as `cell` writes it) stays inside the cell.
        let table = markdown_to_html("| a | b |\n|---|---|\n| x \\| y | z |\n");
        assert!(table.contains("<td>x | y</td><td>z</td>") || table.contains("<td>x | y</td>\n<td>z</td>"), "{table}");
    }
}
