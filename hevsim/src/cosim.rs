//! The master algorithm: both FMUs instantiated through the FMI C API, parameters applied,
//! outputs connected to inputs by name per the connection list, the drive cycle fed in, and
//! both stepped with a fixed communication step in Jacobi order (both from the values at
//! the same communication point; deterministic) or Gauss–Seidel order (plant first, the
//! controller sees the plant's new outputs).

use std::io::Write;
use std::path::{Path, PathBuf};

use hev_comfort::{WeightedMetrics, Weighting};

use crate::concurrent::{with_controller_thread, Controller};
use crate::connections::{self, Connection, Side};
use crate::fmu::Instance;
use crate::model_description::{ModelDescription, UnpackedFmu, VarType};
use crate::observe::{self, CsvRecorder, Observer, Profile, Row, RunEnd, RunStart, StepSample, SummaryAccumulator};

/// What the drive cycle (or a manoeuvre) prescribes at a time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drive {
    pub v_cycle: f64,
    pub grade: f64,
    pub v_limit: f64,
    /// Open-loop pedals (driver_mode 1), if the stimulus prescribes them.
    pub pedals: Option<(f64, f64)>,
}

/// A source of [`Drive`] values for increasing times.
pub trait Stimulus {
    fn at(&mut self, t: f64) -> Drive;
    /// The end time of the stimulus [s].
    fn duration(&self) -> f64;
}

/// Order of the FMU steps within a communication step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    Jacobi,
    GaussSeidel,
}

/// A parameter value for one FMU, as text, converted by the variable's type.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub name: String,
    pub value: String,
}

/// Everything a run needs.
#[derive(Clone, Debug)]
pub struct Config {
    pub plant_fmu: PathBuf,
    pub hcu_fmu: PathBuf,
    pub connections: String,
    pub step: f64,
    pub output_interval: f64,
    pub order: Order,
    /// `name=value` settings; a name is looked up in the plant, then the controller, or
    /// given as `plant.name` / `hcu.name`.
    pub settings: Vec<Setting>,
    pub logging: bool,
    /// Measure the wall time of plant, controller and exchange separately (costs a few
    /// clock reads per step; for benchmarks).
    pub profile: bool,
    /// Which threads step the FMUs ([`Threads`]). One by default: a sweep already keeps
    /// every core busy with runs of its own.
    pub threads: Threads,
}

/// Which threads step the FMUs in Jacobi order (Gauss–Seidel steps both on one: the
/// controller needs the plant's new outputs). The results are the same bits either way
/// ([`crate::concurrent`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Threads {
    /// Both FMUs on the calling thread.
    One,
    /// The controller on a second thread beside the plant, back on the calling thread for
    /// a while whenever hand-overs are slow (the cores are shared:
    /// [`crate::concurrent::Fallback`]).
    Two,
    /// The controller on the second thread at every step (tests: slow on shared cores).
    TwoAlways,
    /// [`Threads::Two`] on a machine with at least two cores when both FMUs are this
    /// project's (`generationTool` fmi_shell, which keeps no thread-local state), else
    /// [`Threads::One`] (`hevsim run`'s default).
    Auto,
}

impl Threads {
    /// From a thread count as the user gives it (`--threads`, Python's `threads=`):
    /// `None` is [`Threads::Auto`].
    pub fn from_count(count: Option<u8>) -> Result<Threads, String> {
        match count {
            None => Ok(Threads::Auto),
            Some(1) => Ok(Threads::One),
            Some(2) => Ok(Threads::Two),
            Some(n) => Err(format!("{n} threads: 1 or 2 (or none given: two on a machine with two cores)")),
        }
    }

    /// `Auto` decided for these two FMUs on this machine.
    pub fn resolve(self, plant: &ModelDescription, hcu: &ModelDescription) -> Threads {
        // The tool's name without its version, as fmi_shell writes it.
        let shell = fmi_shell::description::GENERATION_TOOL.split(' ').next();
        let ours = |md: &ModelDescription| md.generation_tool.split(' ').next() == shell;
        match self {
            Threads::Auto
                if std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2) && ours(plant) && ours(hcu) =>
            {
                Threads::Two
            }
            Threads::Auto => Threads::One,
            other => other,
        }
    }
}

impl Config {
    /// A run of `hev_vehicle.fmu` and `hev_hcu.fmu` in `fmu_dir` with `settings`: the built-in
    /// connection list, 1 ms steps in Jacobi order, a results row every 0.1 s, no debug
    /// logging, no profiling, both FMUs stepped on the calling thread (change the fields
    /// for anything else).
    pub fn new(fmu_dir: &Path, settings: Vec<Setting>) -> Config {
        Config {
            plant_fmu: fmu_dir.join("hev_vehicle.fmu"),
            hcu_fmu: fmu_dir.join("hev_hcu.fmu"),
            connections: connections::DEFAULT_CONNECTIONS.to_owned(),
            step: hev_data::DEFAULT_STEP,
            output_interval: 0.1,
            order: Order::Jacobi,
            settings,
            logging: false,
            profile: false,
            threads: Threads::One,
        }
    }
}

/// Per-step accumulations for the summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Totals {
    /// The pedals came from the stimulus (a manoeuvre): there was no cycle to follow.
    pub open_loop: bool,
    pub duration: f64,
    pub distance_cycle: f64,
    pub speed_error_sq_integral: f64,
    pub speed_error_max: f64,
    pub ice_starts: u32,
    pub ice_on_time: f64,
    pub energy_bat_out: f64,
    pub energy_bat_in: f64,
    pub soc_initial: f64,
    pub soc_final: f64,
    pub fuel_mass: f64,
    pub distance: f64,
    pub steps: u64,
    pub time_plant: f64,
    pub time_hcu: f64,
    pub time_exchange: f64,
    /// Controller steps taken on its own thread and its pauses there ([`Profile`]; they
    /// change from run to run with the machine's load, the results do not).
    pub controller_beside: u64,
    pub controller_pauses: u32,
    /// Extremes over every step (battery limits and SOC window checks).
    pub p_bat_max: f64,
    pub p_bat_min: f64,
    pub i_bat_max: f64,
    pub i_bat_min: f64,
    pub soc_min: f64,
    pub soc_max: f64,
    /// ICE starts less than 2 s after the previous stop.
    pub ice_quick_restarts: u32,
    /// The smallest battery power at one of those restarts [W] (+∞ without any): a restart
    /// under a high discharge power is one the controller's TC1 forces.
    pub quick_restart_p_bat_min: f64,
    /// Seat accelerations (x weighted [`SEAT_X_WEIGHTING`], z [`SEAT_Z_WEIGHTING`]) at every
    /// communication point, filtered and summed as they come (no signal kept; the metrics
    /// of the whole signal bit for bit); `None` where the communication rate is too low for
    /// the filter.
    pub seat_x: Option<WeightedMetrics>,
    pub seat_z: Option<WeightedMetrics>,
    /// Time of the largest speed error |v_cycle − v_veh| [s].
    pub speed_error_max_time: f64,
    /// The largest amount by which the speed error left the tolerance band
    /// [`speed_tolerance`] [m/s] (≤ 0: never), its time [s], and the time spent outside [s].
    pub speed_band_excess_max: f64,
    pub speed_band_excess_time: f64,
    pub time_outside_speed_band: f64,
    /// The plant's nominal battery energy E_bat,nominal [J] as it ran (its calculated
    /// parameter `bat_energy_nominal`: data file and `bat_capacity`); `None` for a plant
    /// without it.
    pub bat_energy_nominal: Option<f64>,
    /// With the PCS (HCU strategy 2): the planned SOC at the end of the run
    /// (`pcs_soc_plan`), and the largest |soc − pcs_soc_plan| with its time [s].
    pub pcs_plan: Option<PlanDeviation>,
    /// The distinct warnings both FMUs logged, prefixed with the instance name, then the
    /// summary's own (seat comfort metrics left out at a coarse step).
    pub warnings: Vec<String>,
}

/// Speed tolerance of a followed cycle: ±2 km/h [m/s], the speed-trace tolerance of UN GTR
/// No. 15 (WLTP) Annex 6 (±2.0 km/h about the trace, within ±1.0 s of the point in time).
pub const SPEED_TOLERANCE: f64 = 2.0 / 3.6;
/// Time tolerance of the same rule [s].
pub const TIME_TOLERANCE: f64 = 1.0;
/// Relative distance error a followed cycle stays within (|d − d_cycle| / d_cycle).
pub const DISTANCE_TOLERANCE: f64 = 0.01;

/// The speed error a vehicle that follows the cycle within the GTR 15 band may show where
/// the cycle accelerates at `a_cycle` [m/s²]: the band's ±2 km/h plus what the trace
/// changes in ±1 s, taken at the current slope: 2 km/h + 1 s × |a_cycle| [m/s].
pub fn speed_tolerance(a_cycle: f64) -> f64 {
    SPEED_TOLERANCE + TIME_TOLERANCE * a_cycle.abs()
}

/// How far a run with the PCS strayed from the planned SOC.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanDeviation {
    pub soc_planned_at_end: f64,
    pub deviation_max: f64,
    pub deviation_max_time: f64,
}

/// ISO 2631-1 weighting of the seat's x acceleration (comfort, seat surface).
pub const SEAT_X_WEIGHTING: Weighting = Weighting::Wd;
/// ISO 2631-1 weighting of the seat's z acceleration (comfort, seat surface).
pub const SEAT_Z_WEIGHTING: Weighting = Weighting::Wk;

/// One direction of the exchange, grouped by type, with one `fmi2Get…` call on the source
/// and one `fmi2Set…` call on the destination per type and step. The get lists carry the
/// connected outputs first and then the master's probes of that FMU (read in the same
/// call); the set lists carry the connected inputs first and then the stimulus inputs of
/// the destination (written in the same call). The two halves are apart so that, in Jacobi
/// order, the thread that steps the destination can write it while the other thread reads
/// the source of its own step ([`crate::concurrent`]); [`deliver`] copies one into the
/// other between steps.
#[derive(Default)]
struct Transfer {
    source: Outbox,
    destination: Inbox,
}

/// What is read from the source FMU: connected outputs, then probes.
#[derive(Default)]
pub(crate) struct Outbox {
    get_real_vr: Vec<u32>,
    get_real: Vec<f64>,
    get_int_vr: Vec<u32>,
    get_int: Vec<i32>,
    get_bool_vr: Vec<u32>,
    get_bool: Vec<i32>,
    /// Connected Reals (the first entries of `get_real`).
    real_links: usize,
}

/// What is written to the destination FMU: connected inputs, then the stimulus (Reals).
#[derive(Default)]
pub(crate) struct Inbox {
    set_real_vr: Vec<u32>,
    set_real: Vec<f64>,
    set_int_vr: Vec<u32>,
    set_int: Vec<i32>,
    set_bool_vr: Vec<u32>,
    set_bool: Vec<i32>,
    /// Connected Reals (the first entries of `set_real`).
    real_links: usize,
}

impl Outbox {
    /// Reads the source's connected outputs and probes (no call for an empty list).
    pub(crate) fn read(&mut self, src: &mut Instance) -> Result<(), String> {
        if !self.get_real_vr.is_empty() {
            src.get_real(&self.get_real_vr, &mut self.get_real)?;
        }
        if !self.get_int_vr.is_empty() {
            src.get_integer(&self.get_int_vr, &mut self.get_int)?;
        }
        if !self.get_bool_vr.is_empty() {
            src.get_boolean(&self.get_bool_vr, &mut self.get_bool)?;
        }
        Ok(())
    }

    /// The probes read last (after the connected Reals).
    fn probes_real(&self) -> &[f64] {
        &self.get_real[self.real_links..]
    }
}

impl Inbox {
    /// Writes the delivered values and the stimulus to the destination's inputs.
    pub(crate) fn write(&self, dst: &mut Instance) -> Result<(), String> {
        if !self.set_real_vr.is_empty() {
            dst.set_real(&self.set_real_vr, &self.set_real)?;
        }
        if !self.set_int_vr.is_empty() {
            dst.set_integer(&self.set_int_vr, &self.set_int)?;
        }
        if !self.set_bool_vr.is_empty() {
            dst.set_boolean(&self.set_bool_vr, &self.set_bool)?;
        }
        Ok(())
    }

    /// The stimulus values written with the next [`Self::write`].
    fn stimulus_mut(&mut self) -> &mut [f64] {
        &mut self.set_real[self.real_links..]
    }
}

/// `value` if it is a finite time above zero; else the error "`what` `value`: must be a
/// positive time" (a step, a stop or an output interval of the CLI, a sweep, Python).
pub fn positive_time(what: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{what} {value}: must be a positive time"))
    }
}

/// The number of communication steps of `h` from 0 to `stop`: an error unless both are
/// positive and finite and `h` divides `stop` (to 1e-9 of a step), since the last step would
/// otherwise end past the stop time (which the FMUs refuse) or short of it.
pub fn steps_to(stop: f64, h: f64) -> Result<u64, String> {
    positive_time("communication step [s]", h)?;
    positive_time("stop time [s]", stop)?;
    let steps = stop / h;
    let n = steps.round();
    if (steps - n).abs() > 1e-9 * steps.max(1.0) || n < 1.0 {
        return Err(format!(
            "a communication step of {h} s does not divide the stop time {stop} s ({steps:.3} steps): \
             choose a step that does (the default {} s does for a stop time in whole milliseconds) \
             or a stop time that is a whole number of steps",
            hev_data::DEFAULT_STEP
        ));
    }
    Ok(n as u64)
}

/// `n` values followed by at least 128 bytes of unused capacity: the buffers of a transfer
/// are allocated one after the other, so that the values of two of them (a source half and
/// a destination half, written by two threads, [`crate::concurrent`]) never share a cache
/// line.
fn padded<T: Clone>(value: T, n: usize) -> Vec<T> {
    let mut v = vec![value; n];
    pad(&mut v);
    v
}

/// At least 128 bytes of unused capacity after the values of `v` ([`padded`]).
fn pad<T>(v: &mut Vec<T>) {
    v.reserve_exact(128 / std::mem::size_of::<T>().max(1));
}

impl Transfer {
    /// The connections from `from`, then `probe_real` / `probe_bool` read from the source
    /// and `stimulus_real` written to the destination.
    fn new(links: &[Connection], from: Side, probe_real: &[u32], probe_bool: &[u32], stimulus_real: &[u32]) -> Self {
        let mut t = Transfer::default();
        let (src, dst) = (&mut t.source, &mut t.destination);
        for c in links.iter().filter(|c| c.from == from) {
            let (get, set) = match c.var_type {
                VarType::Real => (&mut src.get_real_vr, &mut dst.set_real_vr),
                VarType::Integer => (&mut src.get_int_vr, &mut dst.set_int_vr),
                VarType::Boolean => (&mut src.get_bool_vr, &mut dst.set_bool_vr),
                VarType::String => continue,
            };
            get.push(c.from_vr);
            set.push(c.to_vr);
        }
        src.real_links = src.get_real_vr.len();
        dst.real_links = dst.set_real_vr.len();
        src.get_real_vr.extend_from_slice(probe_real);
        src.get_bool_vr.extend_from_slice(probe_bool);
        dst.set_real_vr.extend_from_slice(stimulus_real);
        src.get_real = padded(0.0, src.get_real_vr.len());
        src.get_int = padded(0, src.get_int_vr.len());
        src.get_bool = padded(0, src.get_bool_vr.len());
        dst.set_real = padded(0.0, dst.set_real_vr.len());
        dst.set_int = padded(0, dst.set_int_vr.len());
        dst.set_bool = padded(0, dst.set_bool_vr.len());
        t
    }

    /// Reads the source's connected outputs and probes ([`Outbox::read`]).
    fn read(&mut self, src: &mut Instance) -> Result<(), String> {
        self.source.read(src)
    }

    /// Adds a Real probe of the source after those given to [`Transfer::new`].
    fn add_probe_real(&mut self, vr: u32) {
        self.source.get_real_vr.push(vr);
        self.source.get_real.push(0.0);
        pad(&mut self.source.get_real);
    }

    /// The probes read last (after the connected Reals).
    fn probes_real(&self) -> &[f64] {
        self.source.probes_real()
    }

    /// The stimulus values written with the next [`Self::write`].
    fn stimulus_mut(&mut self) -> &mut [f64] {
        self.destination.stimulus_mut()
    }

    /// Delivers the values read last and writes them with the stimulus to the destination.
    fn write(&mut self, dst: &mut Instance) -> Result<(), String> {
        deliver(&self.source, &mut self.destination);
        self.destination.write(dst)
    }
}

/// Copies the connected values read last from the source into the destination's inputs.
fn deliver(src: &Outbox, dst: &mut Inbox) {
    let n = dst.real_links;
    dst.set_real[..n].copy_from_slice(&src.get_real[..n]);
    let n = dst.set_int.len();
    dst.set_int.copy_from_slice(&src.get_int[..n]);
    let n = dst.set_bool.len();
    dst.set_bool.copy_from_slice(&src.get_bool[..n]);
}

/// Every output of one FMU, for the results file.
struct OutputSet {
    names: Vec<String>,
    real_vr: Vec<u32>,
    real: Vec<f64>,
    int_vr: Vec<u32>,
    int: Vec<i32>,
    bool_vr: Vec<u32>,
    boolean: Vec<i32>,
    /// Per name: type and index into the typed buffer.
    order: Vec<(VarType, usize)>,
}

impl OutputSet {
    fn new(md: &ModelDescription) -> Self {
        let mut s = OutputSet {
            names: Vec::new(),
            real_vr: Vec::new(),
            real: Vec::new(),
            int_vr: Vec::new(),
            int: Vec::new(),
            bool_vr: Vec::new(),
            boolean: Vec::new(),
            order: Vec::new(),
        };
        for v in md.with_causality("output") {
            let (ty, index) = match v.var_type {
                VarType::Real => {
                    s.real_vr.push(v.value_reference);
                    (VarType::Real, s.real_vr.len() - 1)
                }
                VarType::Integer => {
                    s.int_vr.push(v.value_reference);
                    (VarType::Integer, s.int_vr.len() - 1)
                }
                VarType::Boolean => {
                    s.bool_vr.push(v.value_reference);
                    (VarType::Boolean, s.bool_vr.len() - 1)
                }
                VarType::String => continue,
            };
            s.names.push(v.name.clone());
            s.order.push((ty, index));
        }
        s.real = vec![0.0; s.real_vr.len()];
        s.int = vec![0; s.int_vr.len()];
        s.boolean = vec![0; s.bool_vr.len()];
        s
    }

    fn read(&mut self, src: &mut Instance) -> Result<(), String> {
        src.get_real(&self.real_vr, &mut self.real)?;
        src.get_integer(&self.int_vr, &mut self.int)?;
        src.get_boolean(&self.bool_vr, &mut self.boolean)
    }

    /// Appends the values read last to `row`, in the order of [`OutputSet::names`].
    fn push_values(&self, row: &mut Vec<observe::RowValue>) {
        row.extend(self.order.iter().map(|&(ty, i)| match ty {
            VarType::Real => observe::RowValue::Real(self.real[i]),
            VarType::Integer => observe::RowValue::Integer(self.int[i]),
            _ => observe::RowValue::Boolean(self.boolean[i]),
        }));
    }
}

/// The last columns of `results.csv`: what the cycle prescribes at the row's time — the
/// target speed fed to the plant's input `v_cycle` [m/s] and the speed limit fed to the
/// controller's input `v_limit` [m/s].
pub const STIMULUS_COLUMNS: [&str; 2] = ["v_cycle", "v_limit"];

/// Value references the master reads every step for the summary, and those of the
/// stimulus inputs.
struct ProbeReferences {
    plant_real: [u32; 7], // in the order of [`probes_of`]
    plant_distance: u32,
    hcu_ice_on: Option<u32>,
    plant_v_cycle: u32,
    plant_grade: u32,
    plant_pedals: [u32; 2],
    hcu_v_limit: u32,
    /// `pcs_soc_plan`, probed (the first HCU probe) only when the HCU runs strategy 2.
    hcu_pcs_soc_plan: Option<u32>,
}

/// The plant's probes, named, from the values read in the order of
/// [`ProbeReferences::plant_real`].
/// ([`Transfer::new`] puts exactly these seven after the connected Reals; one length check.)
fn probes_of(values: &[f64]) -> observe::Probes {
    match *values {
        [v_veh, p_bat, soc, fuel_mass, i_bat, a_seat_x, a_seat_z, ..] => {
            observe::Probes { v_veh, p_bat, soc, fuel_mass, i_bat, a_seat_x, a_seat_z }
        }
        _ => observe::Probes::default(),
    }
}

fn vr_of(md: &ModelDescription, name: &str) -> Result<u32, String> {
    md.variable(name)
        .map(|v| v.value_reference)
        .ok_or_else(|| format!("{} has no variable '{name}' the master needs", md.model_identifier))
}

/// A running co-simulation.
pub struct CoSimulation {
    plant: Instance,
    hcu: Instance,
    plant_md: ModelDescription,
    hcu_md: ModelDescription,
    to_hcu: Transfer,
    to_plant: Transfer,
    plant_out: OutputSet,
    hcu_out: OutputSet,
    probes: ProbeReferences,
    config: Config,
    /// The values of the last results row (reused).
    row: Vec<observe::RowValue>,
    // Unpacked folders live as long as the instances.
    _plant_dir: UnpackedFmu,
    _hcu_dir: UnpackedFmu,
}

/// The parts of a [`CoSimulation`] its stepping loop works on, borrowed apart from the
/// controller's side (its instance, its inputs, the outputs read from it), which the loop
/// steps through a [`Controller`]: on this thread, or on a worker beside the plant's step
/// in Jacobi order ([`crate::concurrent`]).
struct Stepping<'x> {
    plant: &'x mut Instance,
    /// The plant's outputs for the controller (`to_hcu`'s source half).
    from_plant: &'x mut Outbox,
    /// The plant's inputs (`to_plant`'s destination half).
    to_plant: &'x mut Inbox,
    plant_out: &'x mut OutputSet,
    hcu_out: &'x mut OutputSet,
    row: &'x mut Vec<observe::RowValue>,
    probes: &'x ProbeReferences,
    order: Order,
    h: f64,
    n: u64,
    every: u64,
    rows: bool,
    ice_on: bool,
    pcs: bool,
}

impl Stepping<'_> {
    /// The communication steps 0 … n − 1 (rows at every `every`-th point, the last one
    /// included): the steps done, the last probes and the profile.
    fn run<O: Observer + ?Sized>(
        &mut self,
        mut hcu: Controller<'_, '_, '_>,
        stimulus: &mut dyn Stimulus,
        observer: &mut O,
        progress: &mut dyn FnMut(f64),
        mut probes: observe::Probes,
        profile: bool,
    ) -> Result<(u64, observe::Probes, Profile), String> {
        let (h, n) = (self.h, self.n);
        let mut drive = stimulus.at(0.0);
        let report_every = (n / 200).max(1);
        let mut time = Profile::default();
        let now = || profile.then(std::time::Instant::now);
        let since = |a: Option<std::time::Instant>| a.map_or(0.0, |a| a.elapsed().as_secs_f64());
        let mut steps = 0;
        for k in 0..=n {
            let t = k as f64 * h;
            if self.rows && k % self.every == 0 {
                self.read_row(hcu.parts().0, drive)?;
                let row = Row { time: t, values: self.row };
                observer.row(&row)?;
                hcu.caller_was_busy();
            }
            if k == n {
                break;
            }
            if k % report_every == 0 {
                progress(k as f64 / n as f64);
                hcu.caller_was_busy();
            }
            // One set per FMU and type (connected inputs and stimulus), one step each, one
            // get per FMU and type (connected outputs and probes). Jacobi: both from the
            // values at t (the controller's step may run beside the plant's); Gauss–Seidel:
            // the controller sees the plant's new outputs.
            let started = now();
            {
                let (_, hcu_inputs, hcu_outputs) = hcu.parts();
                feed(self.to_plant, hcu_inputs, self.plant, self.probes, drive)?;
                deliver(hcu_outputs, self.to_plant);
            }
            if self.order == Order::Jacobi {
                // The controller's inputs are the plant's outputs at t.
                deliver(self.from_plant, hcu.parts().1);
            }
            if self.order == Order::Jacobi && hcu.beside() {
                let controller = hcu.start(t, h);
                time.plant += self.step_plant(t, h, profile)?;
                controller.finish()?;
            } else {
                // One thread: the plant first, as Gauss–Seidel needs (and Jacobi does not mind).
                time.plant += self.step_plant(t, h, profile)?;
                if self.order == Order::GaussSeidel {
                    deliver(self.from_plant, hcu.parts().1);
                }
                hcu.start(t, h).finish()?;
            }
            // The probes at the end of the step, and the stimulus at the next communication
            // point: compared with the plant's new state now, fed to the FMUs in the next step.
            probes = probes_of(self.from_plant.probes_real());
            let hcu_outputs = hcu.parts().2;
            let next = stimulus.at((k + 1) as f64 * h);
            let sample = StepSample {
                t,
                step: h,
                v_cycle: drive.v_cycle,
                v_cycle_next: next.v_cycle,
                probes,
                ice_on: hcu_outputs.get_bool.last().filter(|_| self.ice_on).map(|&on| on != 0),
                soc_planned: hcu_outputs.probes_real().first().filter(|_| self.pcs).copied(),
            };
            observer.step(&sample);
            drive = next;
            steps += 1;
            time.exchange += since(started);
        }
        progress(1.0);
        (time.controller_beside, _, time.controller_pauses) = hcu.placement();
        if profile {
            let (beside, here) = hcu.busy();
            time.hcu = beside + here;
            // The loop's time less the plant's steps and the controller's steps taken here
            // (beside the plant they ran within its steps; what the loop waited stays in).
            time.exchange -= time.plant + here;
        }
        Ok((steps, probes, time))
    }

    /// The plant's inputs written, its step, its outputs read; the wall time of the step
    /// itself when profiling [s].
    fn step_plant(&mut self, t: f64, h: f64, profile: bool) -> Result<f64, String> {
        self.to_plant.write(self.plant)?;
        let clock = profile.then(std::time::Instant::now);
        self.plant.do_step(t, h)?;
        let time = clock.map_or(0.0, |c| c.elapsed().as_secs_f64());
        self.from_plant.read(self.plant)?;
        Ok(time)
    }

    /// Reads every output of both FMUs into the row buffer, then the stimulus columns.
    fn read_row(&mut self, hcu: &mut Instance, drive: Drive) -> Result<(), String> {
        self.plant_out.read(self.plant)?;
        self.hcu_out.read(hcu)?;
        self.row.clear();
        self.plant_out.push_values(self.row);
        self.hcu_out.push_values(self.row);
        self.row.push(observe::RowValue::Real(drive.v_cycle.max(0.0)));
        self.row.push(observe::RowValue::Real(drive.v_limit.max(0.0)));
        Ok(())
    }
}

/// Puts the stimulus `d` into the next writes to both FMUs (open-loop pedals, which only
/// manoeuvres prescribe, are set at once).
fn feed(
    to_plant: &mut Inbox,
    to_hcu: &mut Inbox,
    plant: &mut Instance,
    probes: &ProbeReferences,
    d: Drive,
) -> Result<(), String> {
    to_plant.stimulus_mut().copy_from_slice(&[d.v_cycle.max(0.0), d.grade]);
    to_hcu.stimulus_mut()[0] = d.v_limit.max(0.0);
    if let Some((acc, brake)) = d.pedals {
        plant.set_real(&probes.plant_pedals, &[acc.clamp(0.0, 1.0), brake.clamp(0.0, 1.0)])?;
    }
    Ok(())
}

/// Converts a textual setting to the variable's type and sets it.
fn apply(instance: &mut Instance, md: &ModelDescription, name: &str, value: &str) -> Result<(), String> {
    let v = md.variable(name).ok_or_else(|| format!("{} has no variable '{name}'", md.model_identifier))?;
    if !(v.causality == "parameter" || v.causality == "input") {
        return Err(format!("{}.{name} is a {} variable and cannot be set", md.model_identifier, v.causality));
    }
    let bad = |what: &str| format!("{}.{name} = '{value}': not {what}", md.model_identifier);
    match v.var_type {
        VarType::Real => instance.set_real(&[v.value_reference], &[value.parse().map_err(|_| bad("a number"))?]),
        VarType::Integer => {
            instance.set_integer(&[v.value_reference], &[value.parse().map_err(|_| bad("an integer"))?])
        }
        VarType::Boolean => {
            let b = match value {
                "true" | "1" => 1,
                "false" | "0" => 0,
                _ => return Err(bad("a boolean (true/false)")),
            };
            instance.set_boolean(&[v.value_reference], &[b])
        }
        VarType::String => instance.set_string(v.value_reference, value),
    }
}

impl CoSimulation {
    /// Loads, instantiates, sets the parameters, and initialises both FMUs with the initial
    /// values exchanged in initialisation mode (twice, so each side sees the other's
    /// initial outputs computed from its own inputs).
    pub fn new(config: Config, stop_time: f64, first: Drive) -> Result<Self, String> {
        steps_to(stop_time, config.step)?;
        positive_time("output interval [s]", config.output_interval)?;
        let plant_dir = UnpackedFmu::open(&config.plant_fmu)?;
        let hcu_dir = UnpackedFmu::open(&config.hcu_fmu)?;
        let plant_md = plant_dir.description.clone();
        let hcu_md = hcu_dir.description.clone();
        let links = connections::parse(&config.connections, "connections", &plant_md, &hcu_md)?;
        let mut plant = Instance::new(&plant_dir, "plant", config.logging)?;
        let mut hcu = Instance::new(&hcu_dir, "hcu", config.logging)?;
        for s in &config.settings {
            let (target, name) = match s.name.split_once('.') {
                Some(("plant", n)) => (Side::Plant, n),
                Some(("hcu", n)) => (Side::Hcu, n),
                _ if plant_md.variable(&s.name).is_some() => (Side::Plant, s.name.as_str()),
                _ if hcu_md.variable(&s.name).is_some() => (Side::Hcu, s.name.as_str()),
                _ => return Err(format!("--set {}: neither FMU has a variable of that name", s.name)),
            };
            // An input the master writes every communication step would silently lose the
            // value: the connected inputs and the cycle's (v_cycle, grade, v_limit).
            let stimulus = match (target, name) {
                (Side::Plant, "v_cycle" | "grade") | (Side::Hcu, "v_limit") => {
                    Some("the drive cycle; change the cycle file")
                }
                (Side::Plant, "pedal_acc_in" | "pedal_brake_in") => {
                    Some("a manoeuvre's pedal trace (and is ignored while the driver follows a cycle)")
                }
                _ => None,
            };
            if let Some(from) = links.iter().find(|l| l.to == target && l.input == name).map(|l| l.output.as_str()) {
                return Err(format!(
                    "--set {}: an input the master sets every step from the other FMU's output '{from}' \
                     (data/connections.txt); set what drives it instead",
                    s.name
                ));
            }
            if let Some(source) = stimulus {
                return Err(format!("--set {}: an input the master sets every step from {source} instead", s.name));
            }
            match target {
                Side::Plant => apply(&mut plant, &plant_md, name, &s.value)?,
                Side::Hcu => apply(&mut hcu, &hcu_md, name, &s.value)?,
            }
        }
        let probes = ProbeReferences {
            plant_real: [
                vr_of(&plant_md, "v_veh")?,
                vr_of(&plant_md, "p_bat")?,
                vr_of(&plant_md, "soc")?,
                vr_of(&plant_md, "fuel_mass")?,
                vr_of(&plant_md, "i_bat")?,
                vr_of(&plant_md, "a_seat_x")?,
                vr_of(&plant_md, "a_seat_z")?,
            ],
            plant_distance: vr_of(&plant_md, "distance")?,
            hcu_ice_on: hcu_md.variable("ice_on").map(|v| v.value_reference),
            plant_v_cycle: vr_of(&plant_md, "v_cycle")?,
            plant_grade: vr_of(&plant_md, "grade")?,
            plant_pedals: [vr_of(&plant_md, "pedal_acc_in")?, vr_of(&plant_md, "pedal_brake_in")?],
            hcu_v_limit: vr_of(&hcu_md, "v_limit")?,
            hcu_pcs_soc_plan: None,
        };
        let ice_on_probe: Vec<u32> = probes.hcu_ice_on.into_iter().collect();
        let mut sim = CoSimulation {
            to_hcu: Transfer::new(&links, Side::Plant, &probes.plant_real, &[], &[probes.hcu_v_limit]),
            to_plant: Transfer::new(&links, Side::Hcu, &[], &ice_on_probe, &[probes.plant_v_cycle, probes.plant_grade]),
            plant_out: OutputSet::new(&plant_md),
            hcu_out: OutputSet::new(&hcu_md),
            probes,
            row: Vec::new(),
            plant,
            hcu,
            plant_md,
            hcu_md,
            config,
            _plant_dir: plant_dir,
            _hcu_dir: hcu_dir,
        };
        sim.plant.setup_experiment(0.0, Some(stop_time))?;
        sim.hcu.setup_experiment(0.0, Some(stop_time))?;
        sim.plant.enter_initialization_mode()?;
        sim.hcu.enter_initialization_mode()?;
        sim.feed(first)?;
        // The stimulus first on its own: the initial outputs depend on it.
        let p = &sim.probes;
        sim.plant.set_real(&[p.plant_v_cycle, p.plant_grade], sim.to_plant.stimulus_mut())?;
        sim.hcu.set_real(&[p.hcu_v_limit], sim.to_hcu.stimulus_mut())?;
        for _ in 0..2 {
            sim.to_hcu.read(&mut sim.plant)?;
            sim.to_hcu.write(&mut sim.hcu)?;
            sim.to_plant.read(&mut sim.hcu)?;
            sim.to_plant.write(&mut sim.plant)?;
        }
        sim.plant.exit_initialization_mode()?;
        sim.hcu.exit_initialization_mode()?;
        if let (Some(strategy), Some(plan)) = (sim.hcu_md.variable("strategy"), sim.hcu_md.variable("pcs_soc_plan")) {
            let mut value = [0];
            sim.hcu.get_integer(&[strategy.value_reference], &mut value)?;
            if value[0] == 2 {
                // Read with the HCU's connected outputs, in the same `fmi2GetReal`.
                sim.probes.hcu_pcs_soc_plan = Some(plan.value_reference);
                sim.to_plant.add_probe_real(plan.value_reference);
            }
        }
        Ok(sim)
    }

    /// Names of the results columns after `time`: every output of the plant, then of the
    /// controller, then [`STIMULUS_COLUMNS`].
    pub fn output_names(&self) -> Vec<String> {
        let stimulus = STIMULUS_COLUMNS.iter().map(|c| (*c).to_owned());
        self.plant_out.names.iter().chain(&self.hcu_out.names).cloned().chain(stimulus).collect()
    }

    /// The distinct warnings both FMUs logged so far.
    pub fn warnings(&self) -> Vec<String> {
        let mut all = self.plant.warnings();
        all.extend(self.hcu.warnings());
        all
    }

    /// The stimulus `d` into the next writes ([`feed`]).
    fn feed(&mut self, d: Drive) -> Result<(), String> {
        feed(&mut self.to_plant.destination, &mut self.to_hcu.destination, &mut self.plant, &self.probes, d)
    }

    /// Runs the stimulus to its end (or `stop`), writing results every `output_interval`
    /// to `results` (CSV, [`CsvRecorder`]) and returning the totals
    /// ([`SummaryAccumulator`]). `progress` is called now and then with the fraction done.
    pub fn run(
        &mut self,
        stimulus: &mut dyn Stimulus,
        stop: f64,
        results: &mut impl Write,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Totals, String> {
        let mut csv = CsvRecorder::new(results);
        let mut summary = SummaryAccumulator::new();
        self.observe(stimulus, stop, &mut (&mut summary, &mut csv), progress)?;
        Ok(summary.into_totals())
    }

    /// Runs the stimulus to its end (or `stop`) and terminates both FMUs, handing
    /// `observer` the start, a results row every `output_interval` (read only if it
    /// [wants rows](Observer::wants_rows)), every communication step's probes, and the
    /// end. Several observers: a pair `(a, b)` (static calls) or
    /// [`Together`](crate::observe::Together) (a slice). `progress` is called now and then
    /// with the fraction done.
    pub fn observe<O: Observer + ?Sized>(
        &mut self,
        stimulus: &mut dyn Stimulus,
        stop: f64,
        observer: &mut O,
        progress: &mut dyn FnMut(f64),
    ) -> Result<RunEnd, String> {
        let h = self.config.step;
        let n = steps_to(stop, h)?;
        let every = ((self.config.output_interval / h).round() as u64).max(1);
        let rows = observer.wants_rows();
        // The outputs after initialisation: the first step's inputs and the initial probes.
        self.to_hcu.read(&mut self.plant)?;
        self.to_plant.read(&mut self.hcu)?;
        let probes = probes_of(self.to_hcu.probes_real());
        let bat_energy_nominal = match self.plant_md.variable("bat_energy_nominal") {
            Some(v) => {
                let mut e = [0.0];
                self.plant.get_real(&[v.value_reference], &mut e)?;
                Some(e[0])
            }
            None => None,
        };
        let columns = self.output_names();
        let pcs = self.probes.hcu_pcs_soc_plan.is_some();
        let open_loop = stimulus.at(0.0).pedals.is_some();
        let start = RunStart { columns: &columns, step: h, probes, bat_energy_nominal, pcs, open_loop };
        observer.start(&start)?;
        let ice_on = self.probes.hcu_ice_on.is_some();
        let profile = self.config.profile;
        let threads = match self.config.order {
            Order::Jacobi => self.config.threads.resolve(&self.plant_md, &self.hcu_md),
            Order::GaussSeidel => Threads::One,
        };
        let mut stepping = Stepping {
            plant: &mut self.plant,
            from_plant: &mut self.to_hcu.source,
            to_plant: &mut self.to_plant.destination,
            plant_out: &mut self.plant_out,
            hcu_out: &mut self.hcu_out,
            row: &mut self.row,
            probes: &self.probes,
            order: self.config.order,
            h,
            n,
            every,
            rows,
            ice_on,
            pcs,
        };
        let (hcu, inbox, outbox) = (&mut self.hcu, &mut self.to_hcu.destination, &mut self.to_plant.source);
        let beside = match threads {
            Threads::Two | Threads::TwoAlways => {
                let may_fall_back = threads == Threads::Two;
                let started = with_controller_thread(hcu, inbox, outbox, profile, may_fall_back, |thread| {
                    stepping.run(Controller::Worker(thread), stimulus, observer, progress, probes, profile)
                });
                match started {
                    // Not asked for: without a second thread, both FMUs step on this one.
                    Err(_) if self.config.threads == Threads::Auto => None,
                    other => Some(other?),
                }
            }
            Threads::One | Threads::Auto => None,
        };
        let (steps, probes, time) = match beside {
            Some(run) => run?,
            None => {
                let here = Controller::Here { instance: hcu, inbox, outbox, profile, busy: 0.0 };
                stepping.run(here, stimulus, observer, progress, probes, profile)?
            }
        };
        let mut d = [0.0];
        self.plant.get_real(&[self.probes.plant_distance], &mut d)?;
        self.plant.terminate()?;
        self.hcu.terminate()?;
        let end =
            RunEnd { duration: n as f64 * h, steps, probes, distance: d[0], profile: time, warnings: self.warnings() };
        observer.finish(&end)?;
        Ok(end)
    }

    /// A Real variable of the plant (any causality), e.g. a parameter after initialisation.
    pub fn plant_real(&mut self, name: &str) -> Result<f64, String> {
        let mut v = [0.0];
        self.plant.get_real(&[vr_of(&self.plant_md, name)?], &mut v)?;
        Ok(v[0])
    }

    /// A Real variable of the controller.
    pub fn hcu_real(&mut self, name: &str) -> Result<f64, String> {
        let mut v = [0.0];
        self.hcu.get_real(&[vr_of(&self.hcu_md, name)?], &mut v)?;
        Ok(v[0])
    }

    /// An Integer variable of the controller.
    pub fn hcu_integer(&mut self, name: &str) -> Result<i32, String> {
        let mut v = [0];
        self.hcu.get_integer(&[vr_of(&self.hcu_md, name)?], &mut v)?;
        Ok(v[0])
    }

    /// The plant's model description.
    pub fn plant_description(&self) -> &ModelDescription {
        &self.plant_md
    }

    /// The controller's model description.
    pub fn hcu_description(&self) -> &ModelDescription {
        &self.hcu_md
    }
}
