//! One case: FMU settings, data-file overrides, a drive cycle (or manoeuvre) and a
//! communication step → the run's [`Summary`], with any observers (a trace, a CSV
//! recorder), and no files unless asked. `hevsim sweep`, `hevsim study` and Python run
//! their cases through [`run_case`]; `hevsim run --set data.…` uses [`resolve_data`]. Every
//! surface builds its summary with [`summarise`] (the FMUs' and the master's warnings, the
//! cycle warning, the PCS plan's fuel).
//!
//! [`Fmus`] unpacks both archives once and keeps their binaries loaded for the life of the
//! process part that runs cases, so a case costs only `fmi2Instantiate` and its run.

use std::path::{Path, PathBuf};

use hev_data::VehicleData;

use crate::cosim::{CoSimulation, Config, Setting, Stimulus, Threads, Totals};
use crate::cycle::CycleStimulus;
use crate::fmi2::Library;
use crate::manoeuvre::Manoeuvre;
use crate::model_description::UnpackedFmu;
use crate::observe::{Observer, SummaryAccumulator, Together};
use crate::summary::{FuelData, Summary};

/// What drives a case.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseDrive {
    /// A drive cycle file (CSV).
    Cycle(PathBuf),
    /// One of the open-loop manoeuvres (`full-load`, `load-80`, `load-50`, `pedal-kick`).
    Manoeuvre(String),
}

/// One co-simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub drive: CaseDrive,
    /// FMU settings (`plant.NAME`, `hcu.NAME`, or a bare name), applied in order; `data.…`
    /// names are data-file overrides (see [`resolve_data`]).
    pub settings: Vec<Setting>,
    /// Communication step [s].
    pub step: f64,
    /// Stop before the end of the stimulus [s].
    pub stop: Option<f64>,
    /// Interval of the trace rows [s] (when a trace is asked for).
    pub output_interval: f64,
    /// Style label of the summary (`auto`, `eco`, …); `None`: from the settings.
    pub style: Option<String>,
    /// Which threads step the FMUs (a sweep runs whole cases in parallel: `Threads::One`).
    pub threads: Threads,
}

/// Both FMUs unpacked once, with their binaries held loaded.
pub struct Fmus {
    pub plant: UnpackedFmu,
    pub hcu: UnpackedFmu,
    // dlopen of the same path hands back these handles: cases never reload a binary.
    _plant_library: Library,
    _hcu_library: Library,
}

impl Fmus {
    /// Unpacks `hev_vehicle.fmu` and `hev_hcu.fmu` of `fmu_dir` and loads their binaries.
    pub fn open(fmu_dir: &Path) -> Result<Self, String> {
        let open = |name: &str| {
            let path = fmu_dir.join(name);
            if !path.exists() {
                return Err(format!(
                    "{} not found: build the FMUs with scripts/build-fmus (or pass --fmu-dir)",
                    path.display()
                ));
            }
            UnpackedFmu::open(&path)
        };
        let plant = open("hev_vehicle.fmu")?;
        let hcu = open("hev_hcu.fmu")?;
        Ok(Fmus { _plant_library: Library::load(&plant)?, _hcu_library: Library::load(&hcu)?, plant, hcu })
    }
}

/// Fuel and battery figures of `data` for the summary.
pub fn fuel_data(data: &VehicleData) -> FuelData {
    FuelData {
        battery_energy: data.battery_energy_nominal(),
        lower_heating_value: data.fuel.lower_heating_value.value,
        density: data.fuel.density.value,
    }
}

/// Whether `name` (as given to `--set`) names `parameter` of an FMU (`plant.X`, `hcu.X` or
/// bare `X`).
fn names(name: &str, parameter: &str) -> bool {
    let bare = name.split_once('.').map_or(name, |(side, n)| if side == "plant" || side == "hcu" { n } else { name });
    bare == parameter
}

/// The plant FMU's scalar overrides of data-file entries (`mass`, `bat_*`) and the entry
/// each stands for: set this way they change the plant only, while the controller keeps
/// the data file's value (its battery window, the PCS model).
const PLANT_ONLY_OVERRIDES: [(&str, &str); 6] = [
    ("mass", "data.vehicle.mass"),
    ("bat_capacity", "data.battery.capacity"),
    ("bat_power_charge_max", "data.battery.power_charge_max"),
    ("bat_power_discharge_max", "data.battery.power_discharge_max"),
    ("bat_current_charge_max", "data.battery.current_charge_max"),
    ("bat_current_discharge_max", "data.battery.current_discharge_max"),
];

/// A warning for each setting of a plant-only override (`plant.bat_capacity=…` or
/// `bat_capacity=…`, not 0), naming the `data.…` entry that changes both FMUs: the two FMUs
/// would otherwise run different vehicles (the controller limits the battery power it
/// commands by its own data; the plant applies what it is commanded).
pub fn plant_only_warnings(settings: &[Setting]) -> Vec<String> {
    settings
        .iter()
        .filter_map(|s| {
            let name = s.name.strip_prefix("plant.").unwrap_or(&s.name);
            let (_, entry) = PLANT_ONLY_OVERRIDES.iter().find(|(n, _)| *n == name)?;
            let zero = s.value.trim().parse::<f64>().is_ok_and(|v| v == 0.0);
            (!zero).then(|| {
                format!(
                    "hevsim: {}={} changes the plant only: the controller keeps the data file's value \
                     (its battery limits and PCS model); set {entry}={} to change both FMUs",
                    s.name, s.value, s.value
                )
            })
        })
        .collect()
}

/// Splits the `data.section.key` settings off `settings`. Without any, the data file is the
/// one a `param_file` setting names, or the default, and the settings are returned as they
/// are. With some, that file with the overrides applied (units and ranges checked) is
/// written to `file` and both FMUs' `param_file` point at it. Returns the FMU settings and
/// the vehicle data both FMUs run with.
pub fn resolve_data(settings: Vec<Setting>, file: &Path) -> Result<(Vec<Setting>, VehicleData), String> {
    let (data, mut fmu): (Vec<Setting>, Vec<Setting>) = settings.into_iter().partition(|s| s.name.starts_with("data."));
    let base = fmu.iter().rev().find(|s| names(&s.name, "param_file")).map(|s| PathBuf::from(&s.value));
    let (text, origin) = match &base {
        Some(path) if !path.as_os_str().is_empty() => (
            std::fs::read_to_string(path).map_err(|e| format!("param_file {}: {e}", path.display()))?,
            path.display().to_string(),
        ),
        _ => (hev_data::DEFAULT_TOML.to_owned(), hev_data::DEFAULT_FILE_NAME.to_owned()),
    };
    if data.is_empty() {
        let vehicle = VehicleData::from_toml(&text, &origin).map_err(|e| e.0)?;
        return Ok((fmu, vehicle));
    }
    let overrides: Vec<(String, String)> =
        data.iter().map(|s| (s.name.trim_start_matches("data.").to_owned(), s.value.clone())).collect();
    let changed = hev_data::overrides::apply_overrides(&text, &origin, &overrides).map_err(|e| e.0)?;
    let vehicle = VehicleData::from_toml(&changed, &file.display().to_string()).map_err(|e| e.0)?;
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(file, changed).map_err(|e| format!("{}: {e}", file.display()))?;
    let path = std::path::absolute(file).map_err(|e| format!("{}: {e}", file.display()))?.display().to_string();
    fmu.retain(|s| !names(&s.name, "param_file"));
    fmu.push(Setting { name: "plant.param_file".into(), value: path.clone() });
    fmu.push(Setting { name: "hcu.param_file".into(), value: path });
    Ok((fmu, vehicle))
}

/// The last value set for an FMU parameter.
fn last_value<'a>(settings: &'a [Setting], parameter: &str) -> Option<&'a str> {
    settings.iter().rev().find(|s| names(&s.name, parameter)).map(|s| s.value.as_str())
}

/// Whether a setting's name is the controller's `strategy`, which `hevsim run --strategy` and
/// Python's `strategy=` choose (a setting of it would run one strategy and report another).
pub fn names_strategy(name: &str) -> bool {
    matches!(name.trim(), "strategy" | "hcu.strategy")
}

/// The style a run's summary reports: [`style_label`] of the settings, marked as ignored
/// under strategy 0 (the initial layout has no driving styles).
pub fn reported_style(strategy: i32, settings: &[Setting]) -> String {
    let label = style_label(settings);
    if strategy == 0 && label != "auto" {
        format!("{label} (ignored by strategy 0)")
    } else {
        label
    }
}

/// The style label of a summary from the settings: `auto` unless the style is fixed, then
/// `eco` / `normal` / `sporty` for 0 / 0.5 / 1, else the number.
pub fn style_label(settings: &[Setting]) -> String {
    if last_value(settings, "style_mode") != Some("1") {
        return "auto".to_owned();
    }
    match last_value(settings, "style_fixed").and_then(|v| v.parse::<f64>().ok()) {
        Some(0.0) => "eco".to_owned(),
        Some(0.5) => "normal".to_owned(),
        Some(1.0) => "sporty".to_owned(),
        Some(x) => x.to_string(),
        None => "normal".to_owned(),
    }
}

/// The PCS plan a strategy-2 run follows, as the master plans it again.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedFuel {
    /// Planned fuel [kg].
    pub fuel_kg: f64,
    /// The plan's final SOC.
    pub final_soc: f64,
    /// The cycle's distance [m].
    pub distance: f64,
}

/// The fuel, final SOC and cycle distance of the PCS plan the HCU follows: the same plan
/// (`hev_pcs::plan_cycle_verdict`) from the HCU's PCS parameters and the plant's initial
/// SOC, read back from the FMUs after initialisation; `None` when they cannot be read or
/// the plan fails (the HCU reports why).
pub fn planned_fuel(sim: &mut CoSimulation, cycle: &Path, data: &VehicleData) -> Option<PlannedFuel> {
    let cycle = hev_cycle::Cycle::from_csv_file(cycle).ok()?;
    let mut options = hev_pcs::PlanOptions::new(sim.plant_real("soc").ok()?);
    options.grid = usize::try_from(sim.hcu_integer("pcs_soc_grid").ok()?).ok();
    options.soc_final = Some(sim.hcu_real("pcs_soc_final").ok()?);
    options.dt = Some(sim.hcu_real("pcs_dt").ok()?);
    options.style = if sim.hcu_integer("style_mode").ok()? == 1 { sim.hcu_real("style_fixed").ok()? } else { 0.5 };
    let (plan, _) = hev_pcs::plan_cycle_verdict(data, &cycle, &options, None, &hev_pcs::HCU_OPTIONS).ok()?;
    Some(PlannedFuel { fuel_kg: plan.fuel, final_soc: plan.final_soc, distance: cycle.distance() })
}

/// What a run's summary reports besides its [`Totals`].
#[derive(Clone, Debug)]
pub struct RunFacts {
    /// Cycle or manoeuvre name.
    pub label: String,
    pub strategy: i32,
    pub style: String,
    /// Communication step [s].
    pub step: f64,
    pub fuel: FuelData,
    /// Wall time of the run [s].
    pub wall: f64,
    /// The master's warnings about the run's set-up (listed after the FMUs').
    pub warnings: Vec<String>,
    /// The plan of a strategy-2 run over its own cycle.
    pub planned: Option<PlannedFuel>,
    /// Whether the run went to the end of its stimulus (within a step).
    pub whole_cycle: bool,
}

/// The summary of a finished run, the one builder of `hevsim run`, `sweep`, `study` and
/// Python: the totals' figures, the FMUs' warnings, then the master's, then the cycle
/// warning ([`Summary::cycle_warning`]), and with a PCS plan its fuel (when the plan's
/// final SOC is the HCU's over a whole cycle, to 1e-6: the HCU's output is interpolated
/// within its PCS step).
pub fn summarise(totals: &Totals, facts: RunFacts) -> Summary {
    let mut summary =
        Summary::new(&facts.label, facts.strategy, &facts.style, facts.step, totals, facts.fuel, facts.wall);
    summary.warnings.extend(facts.warnings);
    if let Some(w) = summary.cycle_warning() {
        summary.warnings.push(w);
    }
    if let (Some(report), Some(plan)) = (summary.pcs_plan.as_mut(), facts.planned) {
        if (!facts.whole_cycle || (plan.final_soc - report.soc_planned_at_end).abs() <= 1e-6) && plan.distance > 0.0 {
            report.final_soc_planned = Some(plan.final_soc);
            report.fuel_planned_kg = Some(plan.fuel_kg);
            report.fuel_planned_l_per_100km = Some(plan.fuel_kg / facts.fuel.density * 1000.0 / (plan.distance / 1e5));
        }
    }
    summary
}

/// Runs `case` on `fmus`. A data-file override writes the changed file to `data_file` (or
/// to a temporary file removed afterwards); `observers` watch the run (results rows every
/// `output_interval` when one of them wants rows). Returns the summary ([`summarise`]).
pub fn run_case(
    fmus: &Fmus,
    case: &Case,
    data_file: Option<&Path>,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, String> {
    let started = std::time::Instant::now();
    crate::cosim::positive_time("step", case.step)?;
    let (mut stimulus, label): (Box<dyn Stimulus>, String) = match &case.drive {
        CaseDrive::Manoeuvre(name) => (Box::new(Manoeuvre::named(name)?), name.clone()),
        CaseDrive::Cycle(path) => {
            let c = CycleStimulus::from_file(path)?;
            let label = c.name().to_owned();
            (Box::new(c), label)
        }
    };
    let mut settings = case.settings.clone();
    // The cycle the HCU plans over when the case does not name one: then the master plans it too.
    let mut plans_over = None;
    match &case.drive {
        CaseDrive::Manoeuvre(_) => settings.insert(0, Setting { name: "plant.driver_mode".into(), value: "1".into() }),
        CaseDrive::Cycle(path) => {
            if last_value(&settings, "strategy") == Some("2") && last_value(&settings, "pcs_cycle_file").is_none() {
                let abs = std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))?;
                settings.push(Setting { name: "hcu.pcs_cycle_file".into(), value: abs.display().to_string() });
                plans_over = Some(path.clone());
            }
        }
    }
    let temporary = data_file.is_none().then(|| {
        std::env::temp_dir().join(format!(
            "hevsim-case-{}-{:?}-{}.toml",
            std::process::id(),
            std::thread::current().id(),
            started.elapsed().as_nanos()
        ))
    });
    let file = data_file.map(Path::to_path_buf).or(temporary.clone()).unwrap_or_default();
    let resolved = resolve_data(settings, &file);
    let outcome = resolved.and_then(|(settings, data)| {
        let strategy = last_value(&settings, "strategy").and_then(|s| s.parse().ok()).unwrap_or(0);
        let style = case.style.clone().unwrap_or_else(|| style_label(&settings));
        let duration = stimulus.duration();
        if let Some(stop) = case.stop {
            crate::cosim::positive_time("stop", stop)?;
        }
        let stop = case.stop.unwrap_or(duration).min(duration);
        let rows = observers.iter().any(|o| o.wants_rows());
        let setup_warnings = plant_only_warnings(&settings);
        let config = Config {
            step: case.step,
            threads: case.threads,
            // Without rows wanted one interval over the whole run.
            output_interval: if rows { case.output_interval } else { stop.max(case.step) },
            ..Config::new(Path::new(""), settings)
        };
        let config = Config { plant_fmu: fmus.plant.dir.clone(), hcu_fmu: fmus.hcu.dir.clone(), ..config };
        let first = stimulus.at(0.0);
        let mut sim = CoSimulation::new(config, stop, first)?;
        let planned = plans_over.and_then(|path| planned_fuel(&mut sim, &path, &data));
        let mut summary = SummaryAccumulator::new();
        sim.observe(stimulus.as_mut(), stop, &mut (&mut summary, Together(observers)), &mut |_| {})?;
        let facts = RunFacts {
            label,
            strategy,
            style,
            step: case.step,
            fuel: fuel_data(&data),
            wall: started.elapsed().as_secs_f64(),
            warnings: setup_warnings,
            planned,
            whole_cycle: (stop - duration).abs() < case.step,
        };
        Ok(summarise(&summary.into_totals(), facts))
    });
    if let Some(t) = temporary {
        let _ = std::fs::remove_file(t);
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(name: &str, value: &str) -> Setting {
        Setting { name: name.into(), value: value.into() }
    }

    #[test]
    fn plant_only_overrides_are_named_with_the_entry_for_both_fmus() {
        let w = plant_only_warnings(&[
            set("bat_capacity", "29.1"),
            set("plant.bat_power_discharge_max", "60000"),
            set("plant.mass", "0"),
            set("hcu.strategy", "1"),
            set("plant.soc_init", "0.5"),
        ]);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].contains("bat_capacity=29.1 changes the plant only") && w[0].contains("data.battery.capacity=29.1")
        );
        assert!(w[1].contains("set data.battery.power_discharge_max=60000 to change both FMUs"), "{}", w[1]);
        // Every entry named is a data-file entry (the list `hevsim params` shows).
        let keys: Vec<String> = hev_data::overrides::entries(hev_data::DEFAULT_TOML, "default")
            .map(|e| e.into_iter().map(|e| format!("data.{}", e.key)).collect())
            .unwrap_or_default();
        for (_, entry) in PLANT_ONLY_OVERRIDES {
            assert!(keys.iter().any(|k| k == entry), "{entry} is not an entry of the data file");
        }
    }

    #[test]
    fn style_labels() {
        assert_eq!(style_label(&[]), "auto");
        assert_eq!(style_label(&[set("hcu.style_mode", "1"), set("hcu.style_fixed", "0")]), "eco");
        assert_eq!(style_label(&[set("style_mode", "1"), set("style_fixed", "1.0")]), "sporty");
        assert_eq!(style_label(&[set("hcu.style_mode", "1"), set("hcu.style_fixed", "0.25")]), "0.25");
        assert_eq!(style_label(&[set("hcu.style_mode", "0"), set("hcu.style_fixed", "0")]), "auto");
    }

    #[test]
    fn data_overrides_write_one_file_for_both_fmus() {
        let dir = std::env::temp_dir().join(format!("hevsim-case-test-{}", std::process::id()));
        let file = dir.join("hev_data.toml");
        let (fmu, data) =
            resolve_data(vec![set("plant.soc_init", "0.5"), set("data.battery.capacity", "29.1")], &file).unwrap();
        assert_eq!(data.battery.capacity.value, 29.1);
        assert_eq!(fmu.len(), 3);
        assert_eq!(fmu[0], set("plant.soc_init", "0.5"));
        let abs = std::path::absolute(&file).unwrap().display().to_string();
        assert_eq!(fmu[1], set("plant.param_file", &abs));
        assert_eq!(fmu[2], set("hcu.param_file", &abs));
        let written = VehicleData::from_file(&file).unwrap();
        assert_eq!(written, data);
        // No data setting: nothing written, the default data.
        let (fmu, data) = resolve_data(vec![set("hcu.strategy", "1")], &dir.join("none.toml")).unwrap();
        assert_eq!((fmu.len(), data), (1, VehicleData::default_data().unwrap()));
        assert!(!dir.join("none.toml").exists());
        // A bad value names the key and its range.
        let e = resolve_data(vec![set("data.battery.capacity", "0.1")], &file).unwrap_err();
        assert!(e.contains("battery.capacity: 0.1 A.h is outside"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
