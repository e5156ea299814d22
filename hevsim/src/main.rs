//! `hevsim`: co-simulate the HEV plant and controller FMUs over a drive cycle or a manoeuvre.
//!
//! `hevsim run` with no arguments runs WLTC class 3b with the defaults.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use hevsim::cosim::{positive_time, CoSimulation, Config, Order, Setting, Stimulus, Threads};
use hevsim::cycle::CycleStimulus;
use hevsim::manoeuvre::Manoeuvre;

#[derive(Parser)]
#[command(name = "hevsim", version, about = "Co-simulation of the HEV plant and controller FMUs (FMI 2.0)")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Style {
    /// The controller's driving-style classifier decides.
    Auto,
    Eco,
    Normal,
    Sporty,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum StepOrder {
    Jacobi,
    GaussSeidel,
}

#[derive(clap::Args, Clone, Debug)]
struct RunArgs {
    /// Drive cycle CSV (time_s,speed_mps,grade_rad,speed_limit_mps); default the project's cycles/wltc_3b.csv.
    #[arg(long)]
    cycle: Option<PathBuf>,
    /// Open-loop manoeuvre instead of a cycle: full-load, load-80, load-50, pedal-kick.
    #[arg(long, conflicts_with = "cycle")]
    manoeuvre: Option<String>,
    /// Operating strategy of the controller: 0 initial layout, 1 driveability, 2 with PCS.
    #[arg(long, default_value_t = 0)]
    strategy: i32,
    /// Driving style of strategies 1 and 2. Strategy 0 (the initial layout) has no driving
    /// styles: a style other than auto is ignored there, with a warning.
    #[arg(long, value_enum, default_value_t = Style::Auto)]
    style: Style,
    /// Vehicle data file (TOML, the format of data/hev_default.toml) for both FMUs: sets
    /// param_file of the plant and of the controller, so that both run the same vehicle.
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Set an FMU parameter or input: NAME=VALUE, NAME found in the plant then the controller,
    /// or plant.NAME / hcu.NAME (e.g. bat_capacity=29.1, hcu.pcs_soc_grid=256);
    /// data.SECTION.KEY=VALUE changes a data-file entry (its own unit and range check) for both
    /// FMUs. `hevsim params` lists the names. Repeatable. param_file=FILE is --data FILE (both
    /// FMUs); a run whose two FMUs would read different data files is refused, and so are
    /// hcu.strategy (use --strategy) and the inputs the master writes every step (from the
    /// cycle or the other FMU).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Communication step [s].
    #[arg(long, default_value_t = hev_data::DEFAULT_STEP, allow_negative_numbers = true)]
    step: f64,
    /// Interval of the rows of results.csv [s].
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    output_interval: f64,
    /// Order of the FMU steps.
    #[arg(long, value_enum, default_value_t = StepOrder::Jacobi)]
    order: StepOrder,
    /// Threads that step the FMUs: 2 steps the controller beside the plant (Jacobi order;
    /// bit-identical results), 1 steps both on one thread. Default: 2 on a machine with at
    /// least two cores for this project's FMUs, else 1.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=2))]
    threads: Option<u8>,
    /// Stop earlier than the end of the cycle [s].
    #[arg(long, allow_negative_numbers = true)]
    stop: Option<f64>,
    /// Output folder for results.csv and summary.json; default out/<cycle or manoeuvre>.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Folder with hev_vehicle.fmu and hev_hcu.fmu; default $HEVSIM_FMU_DIR, else ../fmu beside this program's folder (target/fmu for target/release/hevsim), else the project's target/fmu (with a warning).
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
    /// Connection list; default data/connections.txt (built in).
    #[arg(long)]
    connections: Option<PathBuf>,
    /// Turn on the FMUs' debug logging (messages are reported with errors).
    #[arg(long)]
    debug_logging: bool,
    /// Run the system of an SSP package (target/fmu/hev_system.ssp): its FMUs, connections
    /// and parameter sets replace --fmu-dir, --connections, --strategy and --style.
    #[arg(long, conflicts_with = "manoeuvre")]
    ssp: Option<PathBuf>,
    /// Parameter set of the SSP package, applied after the ones its SSD binds: initial, eco,
    /// normal, sporty, auto, pcs.
    #[arg(long, requires = "ssp")]
    parameter_set: Option<String>,
    /// FMI version of the FMU pair: 2 (<fmu-dir>/*.fmu) or 3 (<fmu-dir>/fmi3/*.fmu, docs/fmi3.md).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    fmi: u8,
}

#[derive(Subcommand)]
enum Command {
    /// Co-simulate a drive cycle or a manoeuvre and write results.csv and summary.json.
    Run(Box<RunArgs>),
    /// Like `run`, timing plant step, controller step and exchange separately.
    Bench(Box<RunArgs>),
    /// Plan the ICE on/off schedule of the predictive charging strategy over a cycle
    /// (dynamic programming on the quasistatic model): writes schedule.csv and summary.json.
    Pcs(PcsArgs),
    /// Draw the traces of one or more runs (their results.csv) over time as an SVG, one panel
    /// per column, the runs overlaid: hevsim plot out/a out/b --columns v_veh,soc
    Plot(PlotArgs),
    /// Rerun the thesis's result chapter (manoeuvres, cycle comparison, component proposal)
    /// and write figures (SVG), per-run data and report.md / report.html to a folder.
    Study(StudyArgs),
    /// Run every case of a design (factors over FMU parameters, data-file entries, cycles,
    /// the step) in parallel into DIR/sweep.csv and sweep.parquet (docs/sweep.md).
    Sweep(SweepArgs),
    /// Join the tables of sweep shards (same design) into one: hevsim merge DIR... --out DIR.
    Merge(MergeArgs),
    /// List every settable name: FMU parameters (plant.NAME, hcu.NAME) and data-file entries
    /// (data.SECTION.KEY), with default, unit, range and meaning.
    Params(ParamsArgs),
    /// Comfort metrics (ISO 2631-1) of one column of a CSV time series, as JSON:
    /// hevsim comfort FILE.csv --column NAME --weighting Wk|Wd|Wf|Wc|We|Wj|Wm|Wb [--rate HZ]
    Comfort {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

#[derive(clap::Args, Clone, Debug)]
struct PcsArgs {
    /// Drive cycle CSV; default the project's cycles/wltc_3b.csv.
    #[arg(long)]
    cycle: Option<PathBuf>,
    /// SOC grid points (default [pcs].soc_grid of the data file).
    #[arg(long)]
    grid: Option<usize>,
    /// Driving style for the engine-speed line.
    #[arg(long, value_enum, default_value_t = Style::Normal)]
    style: Style,
    /// Initial SOC.
    #[arg(long, default_value_t = 0.9)]
    soc_init: f64,
    /// Final SOC target (default [pcs].soc_final).
    #[arg(long)]
    soc_final: Option<f64>,
    /// Start penalty [kg of fuel per ICE start] (default [pcs].start_penalty).
    #[arg(long)]
    start_penalty: Option<f64>,
    /// Vehicle data file; default data/hev_default.toml.
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Output folder; default out/pcs-<cycle>.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args, Clone, Debug)]
struct PlotArgs {
    /// Run folders (each with results.csv) or results CSV files.
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Columns to draw, comma-separated (v_veh also draws the cycle's v_cycle dashed);
    /// default v_veh,soc,w_ice,p_bat,fuel_mass.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Output SVG; default plot.svg in the first run folder.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `hevsim plot`: the traces of runs as an SVG.
fn plot(args: &PlotArgs) -> Result<(), String> {
    let runs = args.runs.iter().map(|p| hevsim::traces::Results::read(p)).collect::<Result<Vec<_>, _>>()?;
    let columns: Vec<String> = if args.columns.is_empty() {
        hevsim::traces::DEFAULT_COLUMNS.iter().map(|c| (*c).to_owned()).collect()
    } else {
        args.columns.iter().map(|c| c.trim().to_owned()).filter(|c| !c.is_empty()).collect()
    };
    let figure = hevsim::traces::figure(&runs, &columns)?;
    let out = args.out.clone().unwrap_or_else(|| {
        let first = &args.runs[0];
        if first.is_dir() {
            first.join("plot.svg")
        } else {
            first.with_extension("svg")
        }
    });
    std::fs::write(&out, figure.to_svg()).map_err(|e| format!("{}: {e}", out.display()))?;
    println!("  {:<24} {}", "written", out.display());
    Ok(())
}

#[derive(clap::Args, Clone, Debug)]
struct StudyArgs {
    /// Output folder.
    #[arg(long, default_value = "out/study")]
    out: PathBuf,
    /// Short cycles for tests: WLTC's last 330 s (Extra High phase) and twice that; the
    /// manoeuvres stay complete.
    #[arg(long)]
    quick: bool,
    /// Parallel runs; default the number of cores.
    #[arg(long)]
    jobs: Option<usize>,
    /// WLTC class 3b cycle file; default the project's cycles/wltc_3b.csv.
    #[arg(long)]
    cycle: Option<PathBuf>,
    /// Folder with hev_vehicle.fmu and hev_hcu.fmu; default $HEVSIM_FMU_DIR, else ../fmu beside this program's folder (target/fmu for target/release/hevsim), else the project's target/fmu (with a warning).
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
    /// Communication step [s].
    #[arg(long, default_value_t = hev_data::DEFAULT_STEP)]
    step: f64,
}

#[derive(clap::Args, Clone, Debug)]
struct SweepArgs {
    /// The design file (TOML; docs/sweep.md).
    design: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Parallel cases (threads); default the number of cores.
    #[arg(long)]
    jobs: Option<usize>,
    /// Continue a sweep in --out: the cases already in sweep.csv are skipped.
    #[arg(long)]
    resume: bool,
    /// Run every N-th case from K only (0 <= K < N), e.g. --shard $SLURM_ARRAY_TASK_ID/8.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Write each case's trace (every trace_interval of the design) to DIR/traces/.
    #[arg(long)]
    traces: bool,
    /// Folder with hev_vehicle.fmu and hev_hcu.fmu; default $HEVSIM_FMU_DIR, else ../fmu beside this program's folder (target/fmu for target/release/hevsim), else the project's target/fmu (with a warning).
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
}

#[derive(clap::Args, Clone, Debug)]
struct MergeArgs {
    /// The shards' output folders.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Folder for the merged cases.csv, sweep.csv and sweep.parquet.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args, Clone, Debug)]
struct ParamsArgs {
    /// Only names containing this text.
    filter: Option<String>,
    /// Folder with hev_vehicle.fmu and hev_hcu.fmu; default $HEVSIM_FMU_DIR, else ../fmu beside this program's folder (target/fmu for target/release/hevsim), else the project's target/fmu (with a warning).
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
}

/// `hevsim sweep`.
fn sweep(args: &SweepArgs) -> Result<(), String> {
    let options = hevsim::sweep::SweepOptions {
        out: args.out.clone(),
        fmu_dir: args.fmu_dir.clone().unwrap_or_else(default_fmu_dir),
        jobs: args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        resume: args.resume,
        shard: args.shard.as_deref().map(hevsim::sweep::parse_shard).transpose()?,
        traces: args.traces,
        bar: hevsim::sweep::on_terminal(),
    };
    let r = hevsim::sweep::run_sweep(&args.design, &options)?;
    println!(
        "  {:<24} {} cases: {} run ({} failed), {} skipped, in {:.1} s",
        "sweep", r.cases, r.run, r.failed, r.skipped, r.wall_time_s
    );
    println!("  {:<24} {}", "written", args.out.join("sweep.csv").display());
    Ok(())
}

/// `hevsim merge`.
fn merge(args: &MergeArgs) -> Result<(), String> {
    let (rows, missing) = hevsim::sweep::merge(&args.dirs, &args.out)?;
    println!("  {:<24} {rows} rows from {} folders", "merged", args.dirs.len());
    if !missing.is_empty() {
        eprintln!(
            "hevsim: warning: {} cases have no row (first: {:?})",
            missing.len(),
            &missing[..missing.len().min(10)]
        );
    }
    println!("  {:<24} {}", "written", args.out.join("sweep.csv").display());
    Ok(())
}

/// `hevsim params`: every settable name.
fn params(args: &ParamsArgs) -> Result<(), String> {
    let fmus = hevsim::case::Fmus::open(&args.fmu_dir.clone().unwrap_or_else(default_fmu_dir))?;
    let keep = |name: &str| args.filter.as_deref().map_or(true, |f| name.contains(f));
    let mut lines = Vec::new();
    for (prefix, md) in [("plant", &fmus.plant.description), ("hcu", &fmus.hcu.description)] {
        for v in md.variables.iter().filter(|v| v.causality == "parameter" || v.causality == "input") {
            let name = format!("{prefix}.{}", v.name);
            if keep(&name) {
                let range = match (&v.min, &v.max) {
                    (None, None) => String::new(),
                    (lo, hi) => format!("[{}, {}]", lo.as_deref().unwrap_or(""), hi.as_deref().unwrap_or("")),
                };
                let start =
                    v.start.as_deref().map_or(String::new(), |s| if s.is_empty() { "\"\"".into() } else { s.into() });
                let meaning = format!(
                    "{}{}",
                    v.description.as_deref().unwrap_or(""),
                    if v.causality == "input" { " (input)" } else { "" }
                );
                lines.push(format!(
                    "{name:<44} {start:>14} {:<8} {range:<22} {meaning}",
                    v.unit.as_deref().unwrap_or("")
                ));
            }
        }
    }
    let entries = hev_data::overrides::entries(hev_data::DEFAULT_TOML, hev_data::DEFAULT_FILE_NAME).map_err(|e| e.0)?;
    for e in entries.iter().filter(|e| keep(&format!("data.{}", e.key))) {
        let range = e.range.map_or(String::new(), |(lo, hi)| format!("[{lo}, {hi}]"));
        lines.push(format!(
            "{:<44} {:>14} {:<8} {range:<22} {} (source: {})",
            format!("data.{}", e.key),
            e.value,
            e.unit,
            e.meaning,
            e.source
        ));
    }
    if let (true, Some(f)) = (lines.is_empty(), &args.filter) {
        return Err(format!("no settable name contains '{f}' (hevsim params without a filter lists all)"));
    }
    println!("{:<44} {:>14} {:<8} {:<22} meaning", "name", "default", "unit", "range");
    lines.iter().for_each(|l| println!("{l}"));
    Ok(())
}

/// `hevsim study`: every run of the result chapter, figures and the report.
fn study(args: &StudyArgs) -> Result<(), String> {
    let options = hevsim::study::StudyOptions {
        out: args.out.clone(),
        fmu_dir: args.fmu_dir.clone().unwrap_or_else(default_fmu_dir),
        wltc: args.cycle.clone().unwrap_or_else(|| project_root().join("cycles").join("wltc_3b.csv")),
        quick: args.quick,
        jobs: args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        step: args.step,
    };
    let report = hevsim::study::run_study(&options, &|line| eprintln!("  {line}"))?;
    println!(
        "  {:<24} {} runs, {} figures, {} table rows in {:.1} s",
        "study",
        report.runs,
        report.figures.len(),
        report.rows.len(),
        report.wall_time_s
    );
    println!("  {:<24} {}", "written", report.report_md.display());
    Ok(())
}

/// `hevsim pcs`: the DP schedule over a cycle, without any FMU.
fn pcs(args: &PcsArgs) -> Result<(), String> {
    let path = args.cycle.clone().unwrap_or_else(|| project_root().join("cycles").join("wltc_3b.csv"));
    let cycle = hev_cycle::Cycle::from_csv_file(&path).map_err(|e| e.to_string())?;
    let data = vehicle_data(args.data.as_deref())?;
    let mut options = hev_pcs::PlanOptions::new(args.soc_init);
    options.grid = args.grid;
    options.soc_final = args.soc_final;
    options.start_penalty = args.start_penalty;
    options.style = match args.style {
        Style::Eco => 0.0,
        Style::Sporty => 1.0,
        _ => 0.5,
    };
    let (plan, report) = hevsim::summary::plan_pcs(&data, &cycle, &path, &options)?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("pcs-{}", cycle.name())));
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let write = |name: &str, text: String| {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write("schedule.csv", plan.schedule_csv())?;
    write("summary.json", report.summary_json(&plan, data.fuel.density.value)?)?;
    print!("{}", report.table());
    for w in &report.warnings {
        eprintln!("hevsim: warning: {w}");
    }
    println!("  {:<24} {}, {}", "written", out.join("schedule.csv").display(), out.join("summary.json").display());
    Ok(())
}

/// The vehicle data of a file, or the default vehicle.
fn vehicle_data(file: Option<&std::path::Path>) -> Result<hev_data::VehicleData, String> {
    match file {
        Some(p) => hev_data::VehicleData::from_file(p).map_err(|e| e.0),
        None => hev_data::VehicleData::default_data().map_err(|e| e.0),
    }
}

/// The workspace folder this program was built from, or the current folder.
fn project_root() -> PathBuf {
    let built = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    if built.join("cycles").is_dir() {
        built
    } else {
        PathBuf::from(".")
    }
}

fn default_fmu_dir() -> PathBuf {
    if let Ok(dir) = std::env::var("HEVSIM_FMU_DIR") {
        return PathBuf::from(dir);
    }
    let next_to_exe = std::env::current_exe().ok().and_then(|e| e.parent().map(|p| p.join("..").join("fmu")));
    match next_to_exe {
        Some(dir) if dir.join("hev_vehicle.fmu").is_file() => dir,
        _ => {
            // A copied program would otherwise run whatever the build tree holds, silently.
            let dir = project_root().join("target").join("fmu");
            print_warning(&format!("no FMUs beside this program: using {} (pass --fmu-dir to choose)", dir.display()));
            dir
        }
    }
}

/// The FMU settings of a run and the vehicle data file both FMUs read (`None`: the
/// default); `cycle` is the run's drive cycle (handed to the PCS with strategy 2 unless
/// `pcs_cycle_file` is set explicitly). `param_file` without a prefix and `--data` set both
/// FMUs' `param_file`; a run whose FMUs would read different data files is refused.
fn settings(args: &RunArgs, cycle: Option<&std::path::Path>) -> Result<(Vec<Setting>, Option<PathBuf>), String> {
    // --strategy decides hcu.strategy, the PCS's cycle and what the summary reports: a --set
    // of it would run one strategy and report another.
    if args.set.iter().any(|s| s.split('=').next().is_some_and(hevsim::case::names_strategy)) {
        return Err(match &args.ssp {
            Some(_) => "--set hcu.strategy: with --ssp the operating strategy is the parameter set's: \
                        choose it with --parameter-set"
                .to_owned(),
            None => format!(
                "--set hcu.strategy: the operating strategy is chosen with --strategy (here {}): use --strategy N instead",
                args.strategy
            ),
        });
    }
    let mut out = vec![Setting { name: "hcu.strategy".into(), value: args.strategy.to_string() }];
    if args.strategy == 2 && !run_settings_name_set(args, "pcs_cycle_file") {
        let Some(path) = cycle else {
            return Err("--strategy 2 plans over a drive cycle: run it with --cycle FILE (a manoeuvre has no cycle), \
                        or --set pcs_cycle_file=FILE"
                .to_owned());
        };
        let path = std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))?;
        out.push(Setting { name: "hcu.pcs_cycle_file".into(), value: path.display().to_string() });
    }
    let fixed = |x: f64| hevsim::layout::fixed_style(x).to_vec();
    out.extend(match args.style {
        Style::Auto => vec![Setting { name: "hcu.style_mode".into(), value: "0".into() }],
        Style::Eco => fixed(0.0),
        Style::Normal => fixed(0.5),
        Style::Sporty => fixed(1.0),
    });
    if cycle.is_none() {
        out.push(Setting { name: "plant.driver_mode".into(), value: "1".into() });
    }
    if let Some(file) = &args.data {
        out.extend(both_data_files(&file.display().to_string())?);
    }
    out.extend(set_values(args)?);
    let data_file = common_data_file(&out)?;
    Ok((out, data_file))
}

/// `param_file` for both FMUs.
fn both_data_files(file: &str) -> Result<Vec<Setting>, String> {
    let path = std::path::absolute(file).map_err(|e| format!("{file}: {e}"))?.display().to_string();
    Ok(vec![
        Setting { name: "plant.param_file".into(), value: path.clone() },
        Setting { name: "hcu.param_file".into(), value: path },
    ])
}

/// The `--set NAME=VALUE` settings of a run (`param_file=FILE` for both FMUs).
fn set_values(args: &RunArgs) -> Result<Vec<Setting>, String> {
    let mut out = Vec::new();
    for s in &args.set {
        let (name, value) = s.split_once('=').ok_or_else(|| format!("--set {s}: expected NAME=VALUE"))?;
        let (name, value) = (name.trim(), value.trim());
        if name == "param_file" {
            out.extend(both_data_files(value)?);
        } else {
            out.push(Setting { name: name.to_owned(), value: value.to_owned() });
        }
    }
    Ok(out)
}

/// The data file both FMUs read (the last `plant.param_file` and `hcu.param_file` of the
/// settings; `None` or empty: the default); an error when they differ.
fn common_data_file(settings: &[Setting]) -> Result<Option<PathBuf>, String> {
    let last = |side: &str| {
        settings
            .iter()
            .rev()
            .find(|s| s.name == format!("{side}.param_file"))
            .map(|s| s.value.clone())
            .unwrap_or_default()
    };
    let (plant, hcu) = (last("plant"), last("hcu"));
    let same = plant == hcu
        || (!plant.is_empty()
            && !hcu.is_empty()
            && std::path::absolute(&plant).ok().is_some_and(|p| std::path::absolute(&hcu).ok() == Some(p)));
    if !same {
        let shown = |f: &str| if f.is_empty() { "the default data".to_owned() } else { f.to_owned() };
        return Err(format!(
            "the plant would read {} and the controller {}: both FMUs must run the same vehicle; give the file to \
             both with --data FILE",
            shown(&plant),
            shown(&hcu)
        ));
    }
    Ok((!plant.is_empty()).then(|| PathBuf::from(plant)))
}

/// Prints a warning of the run (recorded with or without the `hevsim: ` prefix) to stderr.
fn print_warning(w: &str) {
    eprintln!("hevsim: warning: {}", w.trim_start_matches("hevsim: "));
}

fn run(args: &RunArgs, profile: bool) -> Result<(), String> {
    let root = project_root();
    let (mut stimulus, label, cycle_path): (Box<dyn Stimulus>, String, Option<PathBuf>) = match &args.manoeuvre {
        Some(name) => (Box::new(Manoeuvre::named(name)?), name.clone(), None),
        None => {
            let path = args.cycle.clone().unwrap_or_else(|| root.join("cycles").join("wltc_3b.csv"));
            let cycle = CycleStimulus::from_file(&path)?;
            let label = cycle.name().to_owned();
            (Box::new(cycle), label, Some(path))
        }
    };
    positive_time("--step", args.step)?;
    if let Some(stop) = args.stop {
        positive_time("--stop", stop)?;
    }
    positive_time("--output-interval", args.output_interval)?;
    let stop = args.stop.unwrap_or(stimulus.duration()).min(stimulus.duration());
    // A package brings its own FMUs (no default folder to look for then).
    let fmu_dir = match (&args.fmu_dir, &args.ssp) {
        (Some(dir), _) => dir.clone(),
        (None, Some(_)) => PathBuf::new(),
        (None, None) => default_fmu_dir(),
    };
    let fmu_dir = if args.fmi == 3 { fmu_dir.join("fmi3") } else { fmu_dir };
    let connections = match &args.connections {
        Some(p) => std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
        None => hevsim::connections::DEFAULT_CONNECTIONS.to_owned(),
    };
    let ssp = match &args.ssp {
        Some(p) => Some(hevsim::ssp::read::Package::open(p, args.parameter_set.as_deref())?),
        None => None,
    };
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&label));
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let (run_settings, _data_file) = settings(args, cycle_path.as_deref())?;
    // data.SECTION.KEY settings: the changed data file in the output folder, for both FMUs.
    // The style the controller runs (--style, or a later --set of hcu.style_fixed / style_mode).
    let style_run = hevsim::case::reported_style(args.strategy, &run_settings);
    let (fmu_settings, vehicle_data) = hevsim::case::resolve_data(run_settings, &out.join("hev_data.toml"))?;
    let mut warnings = hevsim::case::plant_only_warnings(&fmu_settings);
    if args.strategy == 0 && args.style != Style::Auto {
        warnings.push(format!(
            "hevsim: --style {} is ignored: strategy 0 (the initial layout) has no driving styles; \
             use --strategy 1 (driveability) or 2 (with the PCS)",
            style_name(args.style)
        ));
    }
    if args.threads == Some(2) && args.order == StepOrder::GaussSeidel {
        warnings.push(
            "hevsim: --threads 2 is ignored in Gauss–Seidel order: the controller needs the plant's new outputs, \
             so both FMUs step on one thread (use --order jacobi, the default, to step them side by side)"
                .to_owned(),
        );
    }
    warnings.iter().for_each(|w| print_warning(w));
    let threads = Threads::from_count(args.threads)?;
    let config = Config {
        connections,
        step: args.step,
        output_interval: args.output_interval,
        order: if args.order == StepOrder::Jacobi { Order::Jacobi } else { Order::GaussSeidel },
        logging: args.debug_logging,
        profile,
        threads,
        ..Config::new(&fmu_dir, fmu_settings)
    };
    let config = match &ssp {
        // The package's parameters, then --set.
        Some(package) => package.configure(config, set_values(args)?),
        None => config,
    };
    for fmu in [&config.plant_fmu, &config.hcu_fmu] {
        if !fmu.is_file() {
            return Err(format!(
                "{} not found: build the FMUs with scripts/build-fmus (or pass --fmu-dir)",
                fmu.display()
            ));
        }
    }
    let started = std::time::Instant::now();
    let first = stimulus.at(0.0);
    let mut sim = CoSimulation::new(config, stop, first)?;
    let results_path = out.join("results.csv");
    let file =
        std::fs::File::create(&results_path).map_err(|e| format!("cannot create {}: {e}", results_path.display()))?;
    let mut results = std::io::BufWriter::new(file);
    let terminal = std::io::stderr().is_terminal();
    let mut progress = |f: f64| {
        if terminal {
            let width = 40;
            let done = (f * width as f64) as usize;
            eprint!("\r  [{}{}] {:5.1} %", "#".repeat(done), " ".repeat(width - done.min(width)), 100.0 * f);
            if f >= 1.0 {
                eprintln!();
            }
        }
    };
    let pcs_file_set = run_settings_name_set(args, "pcs_cycle_file");
    // The plan over the driven cycle, for the summary. A package's parameter set names its
    // own copy of the cycle the controller plans over: reported when that is the driven one.
    let (run_strategy, plan_cycle) = match &ssp {
        Some(package) => (
            package.strategy(),
            package.setting("hcu.pcs_cycle_file").map(PathBuf::from).filter(|plan| match cycle_path.as_deref() {
                Some(driven) => matches!((std::fs::read(plan), std::fs::read(driven)), (Ok(a), Ok(b)) if a == b),
                None => false,
            }),
        ),
        None => (args.strategy, cycle_path.clone()),
    };
    let planned = match (run_strategy, plan_cycle) {
        (2, Some(path)) if !pcs_file_set => hevsim::case::planned_fuel(&mut sim, &path, &vehicle_data),
        _ => None,
    };
    let totals = sim.run(stimulus.as_mut(), stop, &mut results, &mut progress)?;
    results.flush().map_err(|e| format!("{}: {e}", results_path.display()))?;
    let wall = started.elapsed().as_secs_f64();
    let mut strategy = args.strategy;
    let style = match &ssp {
        Some(package) => {
            strategy = package.strategy();
            package.parameter_set.clone()
        }
        None => style_run,
    };
    let printed = warnings.clone();
    let facts = hevsim::case::RunFacts {
        label,
        strategy,
        style,
        step: args.step,
        fuel: hevsim::case::fuel_data(&vehicle_data),
        wall,
        warnings,
        planned,
        whole_cycle: (stop - stimulus.duration()).abs() < args.step,
    };
    let summary = hevsim::case::summarise(&totals, facts);
    summary.warnings.iter().filter(|w| !printed.contains(w)).for_each(|w| print_warning(w));
    let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    let summary_path = out.join("summary.json");
    std::fs::write(&summary_path, json + "\n").map_err(|e| format!("{}: {e}", summary_path.display()))?;
    print!("{}", summary.table());
    if profile {
        let per_step = |x: f64| x / summary.steps.max(1) as f64 * 1e9;
        // On its own thread the controller steps beside the plant; the exchange then holds
        // what the loop waited for it.
        let beside = match totals.controller_beside {
            0 => String::new(),
            n => format!(
                " ({:.0} % of the steps on its own thread beside the plant, {} pauses)",
                n as f64 / summary.steps.max(1) as f64 * 100.0,
                totals.controller_pauses
            ),
        };
        println!(
            "  {:<24} plant {:.0} ns, controller {:.0} ns{beside}, exchange {:.0} ns per step ({} steps; {:.3} s total, {:.0}x real time)",
            "benchmark",
            per_step(summary.wall_time_plant_s),
            per_step(summary.wall_time_hcu_s),
            per_step(summary.wall_time_exchange_s),
            summary.steps,
            wall,
            summary.duration_s / wall
        );
    }
    println!("  {:<24} {}, {}", "written", results_path.display(), summary_path.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run(&args, false),
        Some(Command::Bench(args)) => run(&args, true),
        Some(Command::Pcs(args)) => pcs(&args),
        Some(Command::Plot(args)) => plot(&args),
        Some(Command::Study(args)) => study(&args),
        Some(Command::Sweep(args)) => sweep(&args),
        Some(Command::Merge(args)) => merge(&args),
        Some(Command::Params(args)) => params(&args),
        Some(Command::Comfort { args }) => {
            hev_comfort::cli(&args).map(|json| println!("{json}")).map_err(|e| e.to_string())
        }
        None => match Cli::try_parse_from(["hevsim", "run"]) {
            Ok(Cli { command: Some(Command::Run(args)) }) => run(&args, false),
            _ => Err("internal: default arguments".to_owned()),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hevsim: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The name of a style as the options spell it.
fn style_name(style: Style) -> &'static str {
    match style {
        Style::Auto => "auto",
        Style::Eco => "eco",
        Style::Normal => "normal",
        Style::Sporty => "sporty",
    }
}

/// Whether `--set` names a variable ending in `name`.
fn run_settings_name_set(args: &RunArgs, name: &str) -> bool {
    args.set.iter().any(|s| s.split('=').next().is_some_and(|n| n.trim().ends_with(name)))
}
