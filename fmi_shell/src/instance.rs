//! One FMU instance: the FMI 2.0 co-simulation state machine around a [`Model`], in safe
//! Rust. [`crate::ffi`] forwards every exported function here after checking pointers.
//!
//! Allowed phases per function follow the FMI 2.0 co-simulation state machine (§4.2.4),
//! like the per-function masks of the Reference-FMUs' `fmi2Functions.c`. A call in a phase
//! where it is not allowed logs "illegal call sequence" and returns `fmi2Error` without
//! changing anything. Argument errors (unknown value reference, wrong type, value out of
//! range, wrong communication point) also leave the instance unchanged and usable. A failure
//! of the model itself in `fmi2DoStep` moves the instance to the `error` phase, from which
//! only getters, `fmi2Reset` and `fmi2FreeInstance` are accepted.

use std::ffi::{c_char, CString};
use std::path::PathBuf;

use crate::description;
use crate::logger::{Logger, Status};
use crate::state::{self, Phase, Snapshot};
use crate::variables::{slots, Causality, Kind, SetPhase, Slot, Start, Values, Variable};
use crate::{Environment, Model};

/// Allowed-phase masks, one per FMI function (bit = [`Phase::bit`]).
pub mod mask {
    use crate::state::Phase::*;

    const fn bits(phases: &[crate::state::Phase]) -> u32 {
        let mut m = 0;
        let mut i = 0;
        while i < phases.len() {
            m |= phases[i].bit();
            i += 1;
        }
        m
    }

    pub const SET_DEBUG_LOGGING: u32 =
        bits(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SETUP_EXPERIMENT: u32 = bits(&[Instantiated]);
    pub const ENTER_INITIALIZATION_MODE: u32 = bits(&[Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u32 = bits(&[InitializationMode]);
    pub const TERMINATE: u32 = bits(&[StepComplete, StepFailed]);
    pub const RESET: u32 = bits(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const FREE_INSTANCE: u32 =
        bits(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error, Fatal]);
    pub const GET: u32 = bits(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SET: u32 = bits(&[Instantiated, InitializationMode, StepComplete]);
    pub const GET_FMU_STATE: u32 =
        bits(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const SET_FMU_STATE: u32 = GET_FMU_STATE;
    pub const FREE_FMU_STATE: u32 = GET_FMU_STATE;
    pub const SERIALIZE: u32 = GET_FMU_STATE;
    pub const DIRECTIONAL_DERIVATIVE: u32 = bits(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);
    pub const INPUT_DERIVATIVES: u32 = bits(&[Instantiated, InitializationMode, StepComplete]);
    pub const OUTPUT_DERIVATIVES: u32 = bits(&[StepComplete, StepFailed, Terminated, Error]);
    pub const DO_STEP: u32 = bits(&[StepComplete]);
    pub const CANCEL_STEP: u32 = 0; // no asynchronous steps, so never in stepInProgress
    pub const GET_STATUS: u32 = bits(&[StepComplete, StepFailed, Terminated]);
}

/// Relative tolerance on `currentCommunicationPoint` (masters sum step sizes their own way).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// `fmi2StatusKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_raw(raw: i32) -> Option<Self> {
        match raw {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// A typed value for the generic getter/setter code.
trait Scalar: Copy {
    const KIND: Kind;
    fn store(values: &Values) -> &Vec<Self>;
    fn store_mut(values: &mut Values) -> &mut Vec<Self>;
    /// A reason to refuse `self` for `var`, if there is one.
    fn invalid(self, var: &Variable) -> Option<String>;
    /// Whether `self` passes [`Scalar::invalid`] for a variable with the range `[min, max]`
    /// (±∞ where the variable has no minimum / maximum): the hot path's check, no message.
    fn acceptable(self, min: f64, max: f64) -> bool;
}

/// A value reference resolved once at instantiation: what the getters and setters need on
/// their hot path, in 24 bytes (the table's [`Variable`] is only read to explain a refusal).
#[derive(Clone, Copy, Debug)]
struct Access {
    kind: Kind,
    /// Slot in the typed store of [`Values`].
    index: u32,
    /// Bit `1 << SetPhase` for each phase in which a setter may change the variable.
    settable: u8,
    /// Accepted range (±∞ without min / max).
    min: f64,
    max: f64,
}

/// The bit of `phase` in [`Access::settable`].
fn phase_bit(phase: SetPhase) -> u8 {
    match phase {
        SetPhase::BeforeInitialization => 1,
        SetPhase::InitializationMode => 2,
        SetPhase::Simulation => 4,
    }
}

/// The [`Access`] of every variable of `table` (index = value reference).
fn accesses(table: &[Variable], slots: &[Slot]) -> Vec<Access> {
    let phases = [SetPhase::BeforeInitialization, SetPhase::InitializationMode, SetPhase::Simulation];
    table
        .iter()
        .zip(slots)
        .map(|(v, s)| Access {
            kind: s.kind,
            index: u32::try_from(s.index).unwrap_or(u32::MAX),
            settable: phases.iter().filter(|&&p| v.settable_in(p)).fold(0, |bits, &p| bits | phase_bit(p)),
            min: v.min.unwrap_or(f64::NEG_INFINITY),
            max: v.max.unwrap_or(f64::INFINITY),
        })
        .collect()
}

fn range_problem(x: f64, var: &Variable) -> Option<String> {
    match (var.min, var.max) {
        (Some(min), _) if x < min => Some(format!("{x} is below the minimum {min} of '{}'", var.name)),
        (_, Some(max)) if x > max => Some(format!("{x} is above the maximum {max} of '{}'", var.name)),
        _ => None,
    }
}

impl Scalar for f64 {
    const KIND: Kind = Kind::Real;
    fn store(values: &Values) -> &Vec<f64> {
        &values.real
    }
    fn store_mut(values: &mut Values) -> &mut Vec<f64> {
        &mut values.real
    }
    fn invalid(self, var: &Variable) -> Option<String> {
        if !self.is_finite() {
            return Some(format!("{self} is not a finite value for '{}'", var.name));
        }
        range_problem(self, var)
    }
    fn acceptable(self, min: f64, max: f64) -> bool {
        self.is_finite() && self >= min && self <= max
    }
}

impl Scalar for i32 {
    const KIND: Kind = Kind::Integer;
    fn store(values: &Values) -> &Vec<i32> {
        &values.integer
    }
    fn store_mut(values: &mut Values) -> &mut Vec<i32> {
        &mut values.integer
    }
    fn invalid(self, var: &Variable) -> Option<String> {
        range_problem(f64::from(self), var)
    }
    fn acceptable(self, min: f64, max: f64) -> bool {
        let x = f64::from(self);
        x >= min && x <= max
    }
}

impl Scalar for bool {
    const KIND: Kind = Kind::Boolean;
    fn store(values: &Values) -> &Vec<bool> {
        &values.boolean
    }
    fn store_mut(values: &mut Values) -> &mut Vec<bool> {
        &mut values.boolean
    }
    fn invalid(self, _: &Variable) -> Option<String> {
        None
    }
    fn acceptable(self, _: f64, _: f64) -> bool {
        true
    }
}

/// One FMU instance.
pub struct Instance<M: Model> {
    guid: String,
    pub(crate) log: Logger,
    phase: Phase,
    resource_dir: Option<PathBuf>,
    resource_problem: Option<String>,
    slots: Vec<Slot>,
    /// Per value reference: kind, slot, settable phases and range, resolved once.
    access: Vec<Access>,
    values: Values,
    model: Option<M>,
    /// Parameter values `model` was configured from.
    configured_from: Option<Values>,
    model_state: Option<M::State>,
    /// Whether inputs or parameters changed since the initial values were computed.
    initial_values_stale: bool,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Strings handed out by the last `fmi2GetString`.
    string_out: Vec<CString>,
    /// Slots of the Real inputs, checked before every step.
    real_input_slots: Vec<usize>,
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate` after the FFI checks: checks the GUID and the resource location.
    pub fn new(instance_name: &str, guid: &str, resource_location: Option<&str>, log: Logger) -> Option<Self> {
        let resources = match resource_location {
            None | Some("") => Err("fmi2Instantiate was given no resource location".to_owned()),
            Some(uri) => crate::uri::file_uri_to_path(uri).map_err(|e| {
                log.warning(&format!("{e}; the FMU can only run with parameters that need no resources"));
                e.to_string()
            }),
        };
        Self::with_resources(instance_name, guid, resources, log)
    }

    /// Instantiation after the resource location was resolved (to the folder, or to why there
    /// is none): checks the instance name and the GUID (FMI 3.0: the instantiation token).
    pub fn with_resources(
        instance_name: &str,
        guid: &str,
        resources: Result<PathBuf, String>,
        log: Logger,
    ) -> Option<Self> {
        if instance_name.is_empty() {
            log.error("fmi2Instantiate: instanceName is empty");
            return None;
        }
        let own_guid = description::guid(&M::INFO);
        if guid != own_guid {
            log.error(&format!(
                "fmi2Instantiate: GUID '{guid}' does not match this FMU's GUID '{own_guid}' (FMU {})",
                M::INFO.model_identifier
            ));
            return None;
        }
        let (resource_dir, resource_problem) = match resources {
            Ok(path) => (Some(path), None),
            Err(problem) => (None, Some(problem)),
        };
        let table = M::INFO.variables;
        let slots = slots(table);
        let real_input_slots = table
            .iter()
            .zip(&slots)
            .filter(|(v, s)| v.causality == Causality::Input && s.kind == Kind::Real)
            .map(|(_, s)| s.index)
            .collect();
        let instance = Instance {
            guid: own_guid,
            log,
            phase: Phase::Instantiated,
            resource_dir,
            resource_problem,
            access: accesses(table, &slots),
            slots,
            values: Values::from_table(table),
            model: None,
            configured_from: None,
            model_state: None,
            initial_values_stale: true,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            string_out: Vec::new(),
            real_input_slots,
        };
        instance.log.event(&format!(
            "instantiated {} ({} variables), resources: {}",
            M::INFO.model_identifier,
            table.len(),
            instance.resource_dir.as_deref().map_or_else(|| "none".to_owned(), |p| p.display().to_string())
        ));
        Some(instance)
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn values(&self) -> &Values {
        &self.values
    }
    pub fn logger(&self) -> &Logger {
        &self.log
    }
    pub fn logger_mut(&mut self) -> &mut Logger {
        &mut self.log
    }

    /// Checks that `function` may be called now; logs and refuses otherwise.
    #[inline]
    pub fn allowed(&self, function: &str, mask: u32) -> bool {
        mask & self.phase.bit() != 0 || self.refuse_call(function)
    }

    /// Logs an illegal call sequence; false.
    #[cold]
    #[inline(never)]
    fn refuse_call(&self, function: &str) -> bool {
        self.log.error(&format!("{function}: illegal call sequence: not allowed in state '{}'", self.phase.fmi_name()));
        false
    }

    /// Logs an error and returns `fmi2Error`.
    fn fail(&self, message: &str) -> Status {
        self.log.error(message);
        Status::Error
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        if !self.allowed("fmi2SetupExperiment", mask::SETUP_EXPERIMENT) {
            return Status::Error;
        }
        if !start_time.is_finite() {
            return self.fail(&format!("fmi2SetupExperiment: startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.fail(&format!(
                    "fmi2SetupExperiment: stopTime {stop} is not a finite time at or after startTime {start_time}"
                ));
            }
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        self.initial_values_stale = true;
        Status::Ok
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if !self.allowed("fmi2EnterInitializationMode", mask::ENTER_INITIALIZATION_MODE) {
            return Status::Error;
        }
        self.phase = Phase::InitializationMode;
        self.initial_values_stale = true;
        self.log.event("entered initialization mode");
        Status::Ok
    }

    /// Builds the model from the parameter values in `values`.
    fn configure(&self, values: &Values) -> Result<M, crate::ModelError> {
        let env = Environment {
            resource_dir: self.resource_dir.as_deref(),
            resource_problem: self.resource_problem.as_deref(),
            log: &self.log,
        };
        M::configure(values, &env)
    }

    /// Builds the model if none was built from the current parameters, then computes the
    /// initial state and outputs. Nothing changes when this fails.
    fn refresh_initial_values(&mut self) -> Result<(), String> {
        if !self.initial_values_stale {
            return Ok(());
        }
        let table = M::INFO.variables;
        let reuse = self.configured_from.as_ref().is_some_and(|from| from.same_parameters(&self.values, table));
        let fresh =
            if reuse && self.model.is_some() { None } else { Some(self.configure(&self.values).map_err(|e| e.0)?) };
        let Some(model) = fresh.as_ref().or(self.model.as_ref()) else {
            return Err("internal error: no model to initialize".to_owned());
        };
        let mut io = self.values.clone();
        let model_state = model.initialize(self.start_time, &mut io, &self.log).map_err(|e| e.0)?;
        if let Some(model) = fresh {
            self.model = Some(model);
            self.configured_from = Some(self.values.clone());
        }
        self.values = io;
        self.model_state = Some(model_state);
        self.initial_values_stale = false;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the model is configured and initialised here at the
    /// latest; parameter and data-file errors are reported by this call.
    pub fn exit_initialization_mode(&mut self) -> Status {
        if !self.allowed("fmi2ExitInitializationMode", mask::EXIT_INITIALIZATION_MODE) {
            return Status::Error;
        }
        if let Err(e) = self.refresh_initial_values() {
            return self.fail(&format!("fmi2ExitInitializationMode: {e}"));
        }
        self.time = self.start_time;
        self.phase = Phase::StepComplete;
        self.log.event(&format!("initialized at t = {}", self.time));
        Status::Ok
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        if !self.allowed("fmi2Terminate", mask::TERMINATE) {
            return Status::Error;
        }
        self.phase = Phase::Terminated;
        self.log.event(&format!("terminated at t = {}", self.time));
        Status::Ok
    }

    /// `fmi2Reset`: back to the state right after `fmi2Instantiate` (debug-logging settings
    /// and FMU states held by the importer are kept).
    pub fn reset(&mut self) -> Status {
        if !self.allowed("fmi2Reset", mask::RESET) {
            return Status::Error;
        }
        self.phase = Phase::Instantiated;
        self.values = Values::from_table(M::INFO.variables);
        self.model = None;
        self.configured_from = None;
        self.model_state = None;
        self.initial_values_stale = true;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.string_out.clear();
        self.log.event("reset to the instantiated state");
        Status::Ok
    }

    /// Resolves a value reference for a getter or setter of `kind`.
    fn resolve(&self, function: &str, vr: u32, kind: Kind) -> Result<(usize, &'static Variable), String> {
        let table = M::INFO.variables;
        let index = usize::try_from(vr).ok().filter(|&i| i < table.len());
        let Some(index) = index else {
            return Err(format!("{function}: unknown value reference {vr}"));
        };
        let var = &table[index];
        let slot = self.slots[index];
        if slot.kind != kind {
            return Err(format!(
                "{function}: value reference {vr} ('{}') is a {} variable, not {}",
                var.name,
                var.kind.xml_name(),
                kind.xml_name()
            ));
        }
        Ok((slot.index, var))
    }

    /// The phase for the FMI table of settable variables, or `None` if no setter is legal.
    fn set_phase(&self) -> Option<SetPhase> {
        match self.phase {
            Phase::Instantiated => Some(SetPhase::BeforeInitialization),
            Phase::InitializationMode => Some(SetPhase::InitializationMode),
            Phase::StepComplete => Some(SetPhase::Simulation),
            _ => None,
        }
    }

    /// Before a getter in initialisation mode: bring calculated values up to date.
    fn prepare_get(&mut self, function: &str) -> Result<(), Status> {
        if !self.allowed(function, mask::GET) {
            return Err(Status::Error);
        }
        if self.phase == Phase::InitializationMode {
            if let Err(e) = self.refresh_initial_values() {
                // The getter is where the model first meets the parameters set: say so, so that
                // the error is not read as one of the getter's own arguments.
                return Err(self.fail(&format!("{function}: the initial values cannot be computed: {e}")));
            }
        }
        Ok(())
    }

    /// Reads variables of kind `T` into `out`, converting each value (booleans become C ints).
    fn get_scalar<T: Scalar, D>(
        &mut self,
        function: &str,
        vrs: &[u32],
        out: &mut [D],
        convert: impl Fn(T) -> D,
    ) -> Status {
        if let Err(status) = self.prepare_get(function) {
            return status;
        }
        if vrs.len() != out.len() {
            return self.fail(&format!("{function}: {} value references but {} values", vrs.len(), out.len()));
        }
        // Both tables as local slices: their pointers stay in registers through the loop.
        let (store, access): (&[T], &[Access]) = (T::store(&self.values), &self.access);
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match access.get(*vr as usize) {
                Some(a) if a.kind == T::KIND => *slot = convert(store[a.index as usize]),
                // The table lookup only to explain the refusal.
                _ => {
                    let e = self.resolve(function, *vr, T::KIND).err().unwrap_or_default();
                    return self.fail(&e);
                }
            }
        }
        Status::Ok
    }

    /// Checks every value first, then stores all of them: a refused call changes nothing.
    /// Each value is converted from the caller's type first (C ints become booleans). No
    /// allocation: the value references are resolved again in the storing pass.
    fn set_scalar<T: Scalar, S: Copy>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[S],
        convert: impl Fn(S) -> T,
    ) -> Status {
        if !self.allowed(function, mask::SET) {
            return Status::Error;
        }
        if vrs.len() != values.len() {
            return self.fail(&format!("{function}: {} value references but {} values", vrs.len(), values.len()));
        }
        let Some(phase) = self.set_phase() else {
            return Status::Error;
        };
        // Hot path: every value checked against its pre-resolved access (kind, phase, range,
        // finiteness) without touching the table; a refusal is explained by the full check.
        // Both tables as local slices: their pointers stay in registers through the loops.
        let bit = phase_bit(phase);
        let access: &[Access] = &self.access;
        let accepted = vrs.iter().zip(values).all(|(vr, value)| {
            access
                .get(*vr as usize)
                .is_some_and(|a| a.kind == T::KIND && a.settable & bit != 0 && convert(*value).acceptable(a.min, a.max))
        });
        if accepted {
            let store: &mut [T] = T::store_mut(&mut self.values);
            for (vr, value) in vrs.iter().zip(values) {
                store[access[*vr as usize].index as usize] = convert(*value);
            }
            if phase != SetPhase::Simulation {
                self.initial_values_stale = true;
            }
            return Status::Ok;
        }
        for (vr, value) in vrs.iter().zip(values) {
            let var = match self.resolve(function, *vr, T::KIND) {
                Ok((_, var)) => var,
                Err(e) => return self.fail(&e),
            };
            if !var.settable_in(phase) {
                return self.fail(&format!(
                    "{function}: '{}' ({} {}) cannot be set in state '{}'",
                    var.name,
                    var.causality.xml_name(),
                    var.variability.xml_name(),
                    self.phase.fmi_name()
                ));
            }
            if let Some(problem) = convert(*value).invalid(var) {
                return self.fail(&format!("{function}: {problem}"));
            }
        }
        for (vr, value) in vrs.iter().zip(values) {
            let index = self.slots[*vr as usize].index;
            T::store_mut(&mut self.values)[index] = convert(*value);
        }
        if phase != SetPhase::Simulation {
            self.initial_values_stale = true;
        }
        Status::Ok
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get_scalar("fmi2GetReal", vrs, out, |x: f64| x)
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_scalar("fmi2GetInteger", vrs, out, |x: i32| x)
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        self.get_scalar("fmi2GetBoolean", vrs, out, |x: bool| x)
    }
    /// `fmi2GetBoolean` into C `fmi2Boolean`s (1 / 0).
    pub fn get_boolean_c(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_scalar("fmi2GetBoolean", vrs, out, |x: bool| i32::from(x))
    }
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_scalar("fmi2SetReal", vrs, values, |x: f64| x)
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_scalar("fmi2SetInteger", vrs, values, |x: i32| x)
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        self.set_scalar("fmi2SetBoolean", vrs, values, |x: bool| x)
    }
    /// `fmi2SetBoolean` from C `fmi2Boolean`s (any non-zero value is true).
    pub fn set_boolean_c(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_scalar("fmi2SetBoolean", vrs, values, |x: i32| x != 0)
    }

    /// `fmi2GetString`: the pointers stay valid until the next `fmi2GetString` call.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Status {
        let function = "fmi2GetString";
        if let Err(status) = self.prepare_get(function) {
            return status;
        }
        if vrs.len() != out.len() {
            return self.fail(&format!("{function}: {} value references but {} values", vrs.len(), out.len()));
        }
        let mut strings = Vec::with_capacity(vrs.len());
        for vr in vrs {
            match self.resolve(function, *vr, Kind::String) {
                Ok((index, _)) => strings.push(CString::new(self.values.string[index].as_str()).unwrap_or_default()),
                Err(e) => return self.fail(&e),
            }
        }
        self.string_out = strings;
        for (slot, s) in out.iter_mut().zip(&self.string_out) {
            *slot = s.as_ptr();
        }
        Status::Ok
    }

    /// `fmi2SetString`: the strings are copied; the caller's buffers are not retained.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        let function = "fmi2SetString";
        if !self.allowed(function, mask::SET) {
            return Status::Error;
        }
        if vrs.len() != values.len() {
            return self.fail(&format!("{function}: {} value references but {} values", vrs.len(), values.len()));
        }
        let Some(phase) = self.set_phase() else {
            return Status::Error;
        };
        let mut targets = Vec::with_capacity(vrs.len());
        for vr in vrs {
            let (index, var) = match self.resolve(function, *vr, Kind::String) {
                Ok(r) => r,
                Err(e) => return self.fail(&e),
            };
            if !var.settable_in(phase) {
                return self.fail(&format!(
                    "{function}: '{}' cannot be set in state '{}'",
                    var.name,
                    self.phase.fmi_name()
                ));
            }
            targets.push(index);
        }
        for (index, value) in targets.into_iter().zip(values) {
            self.values.string[index] = (*value).to_owned();
        }
        if phase != SetPhase::Simulation {
            self.initial_values_stale = true;
        }
        Status::Ok
    }

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, current_communication_point: f64, step_size: f64) -> Status {
        if !self.allowed("fmi2DoStep", mask::DO_STEP) {
            return Status::Error;
        }
        let t = current_communication_point;
        if !(step_size.is_finite() && step_size > 0.0) {
            return self.fail(&format!("fmi2DoStep: communicationStepSize {step_size} must be finite and > 0"));
        }
        if !(t.is_finite() && self.time.is_finite())
            || (t - self.time).abs() > TIME_TOLERANCE * self.time.abs().max(1.0)
        {
            return self
                .fail(&format!("fmi2DoStep: currentCommunicationPoint {t} is not the FMU's time {}", self.time));
        }
        let end = t + step_size;
        if let Some(stop) = self.stop_time {
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return self.fail(&format!("fmi2DoStep: step to {end} goes past the stop time {stop}"));
            }
        }
        let real: &[f64] = &self.values.real;
        if let Some(&slot) = self.real_input_slots.iter().find(|&&k| !real[k].is_finite()) {
            return self.fail(&format!("fmi2DoStep: a Real input (slot {slot}) is not finite"));
        }
        let (Some(model), Some(model_state)) = (&self.model, &mut self.model_state) else {
            return self.fail("fmi2DoStep: the model was not initialized");
        };
        match model.do_step(model_state, t, step_size, &mut self.values, &self.log) {
            Ok(()) => {
                self.time = end;
                Status::Ok
            }
            Err(e) => {
                self.phase = Phase::Error;
                self.fail(&format!("fmi2DoStep at t = {t}: {e}"))
            }
        }
    }

    /// The snapshot `fmi2GetFMUstate` stores.
    pub fn snapshot(&self) -> Snapshot<M::State> {
        Snapshot {
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            model_state: self.model_state.clone(),
        }
    }

    /// `fmi2SetFMUstate`: continues from `snapshot`. If the snapshot holds a model state and
    /// the model was not configured from the snapshot's parameters, it is configured first;
    /// if that fails, nothing changes.
    pub fn restore(&mut self, snapshot: &Snapshot<M::State>) -> Status {
        let table = M::INFO.variables;
        if !snapshot.values.fits(table) {
            return self.fail("fmi2SetFMUstate: the state does not fit this FMU's variables");
        }
        if matches!(snapshot.phase, Phase::Fatal) {
            return self.fail("fmi2SetFMUstate: refusing a state taken in the fatal phase");
        }
        if let Err(problem) = check_snapshot_values(snapshot, table) {
            return self.fail(&format!("fmi2SetFMUstate: refusing the state: {problem}"));
        }
        let configured =
            self.configured_from.as_ref().is_some_and(|from| from.same_parameters(&snapshot.values, table));
        if snapshot.model_state.is_some() && !(configured && self.model.is_some()) {
            match self.configure(&snapshot.values) {
                Ok(model) => {
                    self.model = Some(model);
                    self.configured_from = Some(snapshot.values.clone());
                }
                Err(e) => return self.fail(&format!("fmi2SetFMUstate: {e}")),
            }
        }
        self.phase = snapshot.phase;
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.values = snapshot.values.clone();
        self.model_state = snapshot.model_state.clone();
        self.initial_values_stale = snapshot.model_state.is_none();
        Status::Ok
    }

    /// `fmi2SerializeFMUstate` bytes of `snapshot`.
    pub fn serialize(&self, snapshot: &Snapshot<M::State>) -> Result<Vec<u8>, String> {
        state::encode(snapshot, &self.guid, M::STATE_VERSION).map_err(|e| e.to_string())
    }

    /// `fmi2DeSerializeFMUstate`: checks and decodes bytes written by [`Self::serialize`].
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M::State>, String> {
        let snapshot: Snapshot<M::State> =
            state::decode(bytes, &self.guid, M::STATE_VERSION).map_err(|e| e.to_string())?;
        if !snapshot.values.fits(M::INFO.variables) {
            return Err("serialized FMU state does not fit this FMU's variables".to_owned());
        }
        Ok(snapshot)
    }

    /// `fmi2GetRealStatus`.
    pub fn real_status(&self, kind: StatusKind) -> Result<f64, Status> {
        if !self.allowed("fmi2GetRealStatus", mask::GET_STATUS) {
            return Err(Status::Error);
        }
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.time),
            _ => Err(self.discard_status("fmi2GetRealStatus", kind)),
        }
    }

    /// `fmi2GetBooleanStatus`: `fmi2Terminated` is false (the model never ends a run early).
    pub fn boolean_status(&self, kind: StatusKind) -> Result<bool, Status> {
        if !self.allowed("fmi2GetBooleanStatus", mask::GET_STATUS) {
            return Err(Status::Error);
        }
        match kind {
            StatusKind::Terminated => Ok(false),
            _ => Err(self.discard_status("fmi2GetBooleanStatus", kind)),
        }
    }

    /// `fmi2GetStatus`: `fmi2DoStepStatus` of a synchronous step is always `fmi2OK`.
    pub fn status(&self, kind: StatusKind) -> Result<Status, Status> {
        if !self.allowed("fmi2GetStatus", mask::GET_STATUS) {
            return Err(Status::Error);
        }
        match kind {
            StatusKind::DoStepStatus => Ok(Status::Ok),
            _ => Err(self.discard_status("fmi2GetStatus", kind)),
        }
    }

    /// The answer to a status query this FMU has no value for.
    pub fn discard_status(&self, function: &str, kind: StatusKind) -> Status {
        self.log.warning(&format!("{function}: no value for {kind:?}: this FMU steps synchronously (no pending step)"));
        Status::Discard
    }

    /// Marks the instance unusable after a panic inside a call.
    pub fn set_fatal(&mut self) {
        self.phase = Phase::Fatal;
    }

    /// Logs an error for a function this FMU does not provide.
    pub fn unsupported(&self, function: &str, mask: u32, why: &str) -> Status {
        if !self.allowed(function, mask) {
            return Status::Error;
        }
        self.fail(&format!("{function}: not supported: {why}"))
    }
}

/// What the setters would have refused in a snapshot: non-finite times, non-finite Reals,
/// and settable values outside their declared range. A blob that passes the CRC can still
/// have been written by something else than this FMU.
fn check_snapshot_values<S>(snapshot: &Snapshot<S>, table: &[Variable]) -> Result<(), String> {
    if !(snapshot.time.is_finite() && snapshot.start_time.is_finite()) {
        return Err(format!("time {} / start time {} is not finite", snapshot.time, snapshot.start_time));
    }
    if snapshot.stop_time.is_some_and(|t| !t.is_finite()) {
        return Err("the stop time is not finite".to_owned());
    }
    for (var, slot) in table.iter().zip(slots(table)) {
        let value = match slot.kind {
            Kind::Real => snapshot.values.real.get(slot.index).copied(),
            Kind::Integer => snapshot.values.integer.get(slot.index).map(|&i| f64::from(i)),
            _ => None,
        };
        let Some(value) = value else { continue };
        if !value.is_finite() {
            return Err(format!("'{}' = {value} is not finite", var.name));
        }
        let settable = var.causality == Causality::Input
            || matches!(var.start, Start::Real(_) | Start::Integer(_)) && var.has_xml_start();
        if settable && (var.min.is_some_and(|m| value < m) || var.max.is_some_and(|m| value > m)) {
            return Err(format!("'{}' = {value} is outside its declared range", var.name));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
