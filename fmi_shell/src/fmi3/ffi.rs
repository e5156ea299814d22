//! The C ABI of FMI 3.0 co-simulation over the generic [`Instance`], in the style of
//! [`crate::ffi`] (which it reuses: the same component, the same `catch_unwind` wrapper, the
//! same FMU-state handling). What FMI 3.0 changes is handled here:
//!
//! - `fmi3InstantiateCoSimulation` takes a resource *path* (not a URI), a non-variadic
//!   `logMessage` callback, and asks about Event Mode and intermediate updates, which this
//!   FMU does not provide (refused clearly); Model Exchange and Scheduled Execution are
//!   refused;
//! - `fmi3EnterInitializationMode` carries what `fmi2SetupExperiment` did;
//! - getters and setters take `nValues` besides `nValueReferences` (array semantics, FMI 3.0
//!   §2.2.6.2): every variable here is a scalar, so both must be equal; `fmi3Boolean` is a
//!   C `bool`; the independent variable `time` has a value reference of its own;
//! - types without variables (Float32, Int8 … UInt64, Binary) answer every value reference
//!   with a type error, and functions this FMU does not provide (clocks, derivatives, Event
//!   Mode, Model Exchange, configuration mode) are refused with `fmi3Error` and a message.
//!
//! Every `fmi3Boolean` argument is read as a byte (non-zero is true), so an importer's
//! non-canonical `true` is not undefined behaviour.

use std::ffi::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::ffi::{null_argument, slice, text, with, Component, COMPONENT_MAGIC};
use crate::instance::{mask, Instance};
use crate::logger::{Fmi3LogMessage, Logger, Status};
use crate::Model;

/// An `fmi3Boolean` as the FMU reads it from the importer.
pub type Fmi3Boolean = u8;

/// Every phase: for refusals, which are errors in whatever state they are called.
const ANY_PHASE: u32 = u32::MAX;

/// `fmi3GetVersion`.
pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// String arguments must be null or NUL-terminated; `required_intermediate` null or
/// pointing to `n_required` value references.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate: *const u32,
    n_required: usize,
    environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
) -> *mut c_void {
    const F: &str = "fmi3InstantiateCoSimulation";
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or a C string, per the caller's contract.
        let (name, name_problem) = match unsafe { text(instance_name) } {
            Ok(name) => (name, None),
            Err(why) => ("", Some(why)),
        };
        let log = Logger::from_fmi3_callback(log_message, environment, name, logging_on != 0);
        if let Some(why) = name_problem {
            log.error(&format!("{F}: instanceName {why}"));
            return std::ptr::null_mut();
        }
        if event_mode_used != 0 {
            log.error(&format!(
                "{F}: eventModeUsed = true requested, but {} has no Event Mode (hasEventMode=\"false\"): \
                 it never needs event handling; instantiate with eventModeUsed = false",
                M::INFO.model_identifier
            ));
            return std::ptr::null_mut();
        }
        if n_required > 0 {
            log.error(&format!(
                "{F}: {n_required} requiredIntermediateVariables requested, but {} provides no intermediate \
                 update (providesIntermediateUpdate=\"false\")",
                M::INFO.model_identifier
            ));
            return std::ptr::null_mut();
        }
        // SAFETY: as above.
        let token = match unsafe { text(instantiation_token) } {
            Ok(t) => t,
            Err(why) => {
                log.error(&format!("{F}: instantiationToken {why}"));
                return std::ptr::null_mut();
            }
        };
        // SAFETY: as above.
        let resources = match unsafe { text(resource_path) } {
            Ok("") | Err("is NULL") => Err(format!("{F} was given no resourcePath")),
            Ok(path) => Ok(PathBuf::from(path)),
            Err(why) => {
                log.error(&format!("{F}: resourcePath {why}"));
                return std::ptr::null_mut();
            }
        };
        match Instance::<M>::with_resources(name, token, resources, log) {
            Some(instance) => {
                Box::into_raw(Box::new(Component { magic: COMPONENT_MAGIC, instance, states: Vec::new() }))
                    .cast::<c_void>()
            }
            None => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateScheduledExecution`: refused with a
/// message through `logMessage` (if given); no instance.
///
/// # Safety
/// `instance_name` must be null or NUL-terminated.
pub unsafe fn refuse_instantiation<M: Model>(
    function: &str,
    instance_name: *const c_char,
    environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
) -> *mut c_void {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or a C string, per the caller's contract.
        let name = unsafe { text(instance_name) }.unwrap_or("");
        Logger::from_fmi3_callback(log_message, environment, name, false).error(&format!(
            "{function}: {} is a co-simulation FMU only: use fmi3InstantiateCoSimulation",
            M::INFO.model_identifier
        ));
    }));
    std::ptr::null_mut()
}

/// `fmi3EnterInitializationMode`: the experiment (start and stop time; the tolerance is not
/// used, the internal step is fixed) and the mode change in one call.
///
/// # Safety
/// `c` must be null or a live instance.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: *mut c_void,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi3Boolean,
    stop_time: f64,
) -> c_int {
    const F: &str = "fmi3EnterInitializationMode";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            if !inst.allowed(F, mask::ENTER_INITIALIZATION_MODE) {
                return Status::Error;
            }
            match inst.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time)) {
                Status::Ok => inst.enter_initialization_mode(),
                refused => refused,
            }
        })
    }
}

/// `fmi3DoStep`: never returns early and never asks for Event Mode; `lastSuccessfulTime`
/// is the instance's time after the call.
///
/// # Safety
/// `c` must be null or a live instance; the output pointers null or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi3Boolean,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> c_int {
    const F: &str = "fmi3DoStep";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            let (Some(event), Some(terminate), Some(early), Some(last)) = (
                event_handling_needed.as_mut(),
                terminate_simulation.as_mut(),
                early_return.as_mut(),
                last_successful_time.as_mut(),
            ) else {
                return null_argument(
                    inst,
                    F,
                    "eventHandlingNeeded/terminateSimulation/earlyReturn/lastSuccessfulTime",
                );
            };
            let status = inst.do_step(current_communication_point, communication_step_size);
            *event = false;
            *terminate = false;
            *early = false;
            *last = inst.time();
            status
        })
    }
}

/// Logs and refuses a call whose `nValues` is not its number of value references.
fn count_mismatch<M: Model>(inst: &Instance<M>, function: &str, n_vr: usize, n_values: usize) -> Status {
    inst.logger().error(&format!(
        "{function}: nValues = {n_values} but nValueReferences = {n_vr}: every variable of {} is a scalar, \
         so they must be equal",
        M::INFO.model_identifier
    ));
    Status::Error
}

/// What FMI 3.0 adds to a 2.0 getter or setter: `nValues` must equal `nValueReferences`,
/// and the independent variable `time` is answered here. `Some(status)` ends the call.
///
/// # Safety
/// `vr` must be null or point to `n_vr` value references.
unsafe fn precheck<M: Model>(
    c: *mut c_void,
    function: &str,
    vr: *const u32,
    n_vr: usize,
    n_values: usize,
    type_name: &str,
    setter: bool,
) -> Option<c_int> {
    let time_vr = super::time_value_reference(&M::INFO);
    // SAFETY: forwarded contract; a null array is reported by the 2.0 function.
    let touches_time = unsafe { slice(vr, n_vr) }.is_some_and(|vrs| vrs.contains(&time_vr));
    if n_values == n_vr && !touches_time {
        return None;
    }
    // SAFETY: forwarded contract.
    Some(unsafe {
        with::<M>(c, function, |comp| {
            let inst = &comp.instance;
            if !inst.allowed(function, if setter { mask::SET } else { mask::GET }) {
                return Status::Error;
            }
            if n_values != n_vr {
                return count_mismatch(inst, function, n_vr, n_values);
            }
            let why = if setter {
                "it is the independent variable and cannot be set".to_owned()
            } else {
                format!("it is the independent variable of type Float64, not {type_name}")
            };
            inst.logger().error(&format!("{function}: value reference {time_vr} ('time'): {why}"));
            Status::Error
        })
    })
}

/// `fmi3GetInt32`, `fmi3GetBoolean`, `fmi3GetString`: the 2.0 getter after the 3.0 checks.
///
/// # Safety
/// `vr` and `values` must be null or point to `n_vr` / `n_values` elements.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get<M: Model, T: Copy>(
    c: *mut c_void,
    function: &str,
    type_name: &str,
    vr: *const u32,
    n_vr: usize,
    values: *mut T,
    n_values: usize,
    call: fn(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { precheck::<M>(c, function, vr, n_vr, n_values, type_name, false) }
        // SAFETY: forwarded contract; n_values == n_vr here.
        .unwrap_or_else(|| unsafe { crate::ffi::get::<M, T>(c, function, vr, n_vr, values, call) })
}

/// `fmi3SetFloat64`, `fmi3SetInt32`, `fmi3SetBoolean`, `fmi3SetString`: the 2.0 setter
/// after the 3.0 checks.
///
/// # Safety
/// `vr` and `values` must be null or point to `n_vr` / `n_values` elements.
#[allow(clippy::too_many_arguments)]
pub unsafe fn set<M: Model, T: Copy>(
    c: *mut c_void,
    function: &str,
    type_name: &str,
    vr: *const u32,
    n_vr: usize,
    values: *const T,
    n_values: usize,
    call: fn(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { precheck::<M>(c, function, vr, n_vr, n_values, type_name, true) }
        // SAFETY: forwarded contract; n_values == n_vr here.
        .unwrap_or_else(|| unsafe { crate::ffi::set::<M, T>(c, function, vr, n_vr, values, call) })
}

/// `fmi3GetFloat64`, which also answers the independent variable `time`.
///
/// # Safety
/// `vr` and `values` must be null or point to `n_vr` / `n_values` elements.
pub unsafe fn get_float64<M: Model>(
    c: *mut c_void,
    vr: *const u32,
    n_vr: usize,
    values: *mut f64,
    n_values: usize,
) -> c_int {
    const F: &str = "fmi3GetFloat64";
    let time_vr = super::time_value_reference(&M::INFO);
    // SAFETY: forwarded contract.
    let touches_time = unsafe { slice(vr, n_vr) }.is_some_and(|vrs| vrs.contains(&time_vr));
    if n_values != n_vr || !touches_time {
        // SAFETY: forwarded contract.
        return unsafe { get::<M, f64>(c, F, "Float64", vr, n_vr, values, n_values, Instance::get_real) };
    }
    // SAFETY: forwarded contract; both arrays have n_vr elements.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            let (Some(vrs), Some(out)) = (slice(vr, n_vr), crate::ffi::slice_mut(values, n_vr)) else {
                return null_argument(inst, F, "values");
            };
            if !inst.allowed(F, mask::GET) {
                return Status::Error;
            }
            for (r, o) in vrs.iter().zip(out.iter_mut()) {
                if *r == time_vr {
                    *o = inst.time();
                } else {
                    let status = inst.get_real(std::slice::from_ref(r), std::slice::from_mut(o));
                    if status != Status::Ok {
                        return status;
                    }
                }
            }
            Status::Ok
        })
    }
}

/// `fmi3SetBoolean` from the importer's bytes (non-zero is true); no allocation for up to
/// 32 values (the master's exchange).
pub fn set_boolean_bytes<M: Model>(inst: &mut Instance<M>, vrs: &[u32], values: &[u8]) -> Status {
    let mut small = [false; 32];
    if let Some(buffer) = small.get_mut(..values.len()) {
        for (b, &v) in buffer.iter_mut().zip(values) {
            *b = v != 0;
        }
        return inst.set_boolean(vrs, buffer);
    }
    let values: Vec<bool> = values.iter().map(|&b| b != 0).collect();
    inst.set_boolean(vrs, &values)
}

/// Getters and setters of a type no variable of this FMU has (Float32, Int8, UInt8, Int16,
/// UInt16, UInt32, Int64, UInt64, Binary): an empty call succeeds, any value reference is
/// an error naming the variable's actual type.
///
/// # Safety
/// `vr` must be null or point to `n_vr` value references.
pub unsafe fn absent_type<M: Model>(
    c: *mut c_void,
    function: &str,
    type_name: &str,
    setter: bool,
    vr: *const u32,
    n_vr: usize,
    n_values: usize,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |comp| {
            let inst = &comp.instance;
            if !inst.allowed(function, if setter { mask::SET } else { mask::GET }) {
                return Status::Error;
            }
            let Some(vrs) = slice(vr, n_vr) else { return null_argument(inst, function, "valueReferences") };
            if n_values != n_vr {
                return count_mismatch(inst, function, n_vr, n_values);
            }
            let Some(&first) = vrs.first() else { return Status::Ok };
            let table = M::INFO.variables;
            let problem = match table.get(first as usize) {
                Some(v) => format!(
                    "value reference {first} ('{}') is a {} variable",
                    v.name,
                    super::description::type_name(v.kind)
                ),
                None if first == super::time_value_reference(&M::INFO) => {
                    format!("value reference {first} ('time') is a Float64 variable")
                }
                None => format!("unknown value reference {first}"),
            };
            inst.logger().error(&format!(
                "{function}: {problem}, not {type_name}: {} has no {type_name} variables",
                M::INFO.model_identifier
            ));
            Status::Error
        })
    }
}

/// A function this FMU does not provide: `fmi3Error` and a message saying why.
///
/// # Safety
/// `c` must be null or a live instance.
pub unsafe fn refuse<M: Model>(c: *mut c_void, function: &str, why: &str) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, function, |comp| comp.instance.unsupported(function, ANY_PHASE, why)) }
}

/// `fmi3SetString`: the 2.0 setter (which copies the strings) after the 3.0 checks.
///
/// # Safety
/// `vr` and `values` must be null or point to `n_vr` / `n_values` elements, each string
/// NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: *mut c_void,
    vr: *const u32,
    n_vr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { precheck::<M>(c, "fmi3SetString", vr, n_vr, n_values, "String", true) }
        // SAFETY: forwarded contract; n_values == n_vr here.
        .unwrap_or_else(|| unsafe { crate::ffi::set_string::<M>(c, vr, n_vr, values) })
}
