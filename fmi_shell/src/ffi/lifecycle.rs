//! Instantiation, logging set-up, the mode transitions and `fmi2DoStep`, status queries and
//! the refusal of what this FMU does not provide.

use std::ffi::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::guards::{component, null_argument, slice, text, with};
use super::{Component, Fmi2Boolean, COMPONENT_MAGIC, FMI2_COSIMULATION};
use crate::instance::{mask, Instance, StatusKind};
use crate::logger::{CallbackFunctions, Logger, Status};
use crate::Model;

/// `fmi2GetTypesPlatform`.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Pointer arguments must be null or valid C strings / a valid callback struct.
pub unsafe fn instantiate<M: Model>(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> *mut c_void {
    // Without callbacks there is no way to report anything: refuse quietly, as FMI says.
    // SAFETY: null or a valid struct, per the caller's contract.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let Some(callback) = functions.logger else {
        return std::ptr::null_mut();
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or a C string, per the caller's contract.
        let (name, name_problem) = match unsafe { text(instance_name) } {
            Ok(name) => (name, None),
            Err(why) => ("", Some(why)),
        };
        let log = Logger::from_callback(callback, functions.component_environment, name, logging_on != 0);
        if let Some(why) = name_problem {
            log.error(&format!("fmi2Instantiate: instanceName {why}"));
            return std::ptr::null_mut();
        }
        if fmu_type != FMI2_COSIMULATION {
            log.error(&format!(
                "fmi2Instantiate: fmuType {fmu_type} requested, but {} supports only fmi2CoSimulation (1)",
                M::INFO.model_identifier
            ));
            return std::ptr::null_mut();
        }
        // SAFETY: as above.
        let guid = match unsafe { text(guid) } {
            Ok(g) => g,
            Err(why) => {
                log.error(&format!("fmi2Instantiate: fmuGUID {why}"));
                return std::ptr::null_mut();
            }
        };
        // SAFETY: as above.
        let location = match unsafe { text(resource_location) } {
            Ok(l) => Some(l),
            Err("is NULL") => None,
            Err(why) => {
                log.error(&format!("fmi2Instantiate: fmuResourceLocation {why}"));
                return std::ptr::null_mut();
            }
        };
        match Instance::<M>::new(name, guid, location, log) {
            Some(instance) => {
                Box::into_raw(Box::new(Component { magic: COMPONENT_MAGIC, instance, states: Vec::new() }))
                    .cast::<c_void>()
            }
            None => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: also frees every FMU state the instance handed out.
///
/// # Safety
/// `c` must be null or a live component of this FMU; it is dangling afterwards.
pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    // SAFETY: forwarded contract.
    let Some(comp) = (unsafe { component::<M>(c) }) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        comp.instance.logger().event("freeing the instance");
        comp.magic = 0;
        for state in comp.states.drain(..) {
            // SAFETY: every pointer in `states` came from Box::into_raw and is freed once.
            drop(unsafe { Box::from_raw(state) });
        }
        // SAFETY: c came from Box::into_raw in instantiate and is freed exactly once.
        drop(unsafe { Box::from_raw(c.cast::<Component<M>>()) });
    }));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` must be null or point to `n` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: *mut c_void,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    const F: &str = "fmi2SetDebugLogging";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            if !inst.allowed(F, mask::SET_DEBUG_LOGGING) {
                return Status::Error;
            }
            let Some(pointers) = slice(categories, n) else {
                return null_argument(inst, F, "categories");
            };
            let mut names = Vec::with_capacity(n);
            for p in pointers {
                match text(*p) {
                    Ok(name) => names.push(name),
                    Err(why) => {
                        inst.logger().error(&format!("{F}: a category name {why}"));
                        return Status::Error;
                    }
                }
            }
            match inst.logger_mut().set_debug_logging(logging_on != 0, &names) {
                Ok(()) => Status::Ok,
                Err(unknown) => {
                    inst.logger().error(&format!("{F}: unknown log category '{unknown}'"));
                    Status::Error
                }
            }
        })
    }
}

/// `fmi2SetupExperiment` (the tolerance is not used: the internal step is fixed).
///
/// # Safety
/// `c` must be null or a live component.
pub unsafe fn setup_experiment<M: Model>(
    c: *mut c_void,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |comp| {
            comp.instance.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
        })
    }
}

/// Calls without arguments: enter/exit initialisation, terminate, reset.
///
/// # Safety
/// `c` must be null or a live component.
pub unsafe fn simple<M: Model>(c: *mut c_void, function: &str, call: fn(&mut Instance<M>) -> Status) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, function, |comp| call(&mut comp.instance)) }
}

/// `fmi2DoStep`.
///
/// # Safety
/// `c` must be null or a live component.
pub unsafe fn do_step<M: Model>(c: *mut c_void, t: f64, h: f64, _no_set_prior: Fmi2Boolean) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, "fmi2DoStep", |comp| comp.instance.do_step(t, h)) }
}

/// Functions this FMU does not provide (directional and input/output derivatives,
/// cancelling a step): an error with a log line saying so.
///
/// # Safety
/// `c` must be null or a live component.
pub unsafe fn unsupported<M: Model>(c: *mut c_void, function: &str, allowed: u32, why: &str) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, function, |comp| comp.instance.unsupported(function, allowed, why)) }
}

/// `fmi2GetStatus`, `fmi2GetRealStatus`, `fmi2GetIntegerStatus`, `fmi2GetBooleanStatus`,
/// `fmi2GetStringStatus`.
///
/// # Safety
/// `value` must be null or writable.
pub unsafe fn status<M: Model, T>(
    c: *mut c_void,
    function: &str,
    kind: c_int,
    value: *mut T,
    query: fn(&Instance<M>, StatusKind) -> Result<T, Status>,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |comp| {
            let inst = &comp.instance;
            let Some(value) = value.as_mut() else { return null_argument(inst, function, "value") };
            let Some(kind) = StatusKind::from_raw(kind) else {
                inst.logger().error(&format!("{function}: unknown fmi2StatusKind {kind}"));
                return Status::Error;
            };
            match query(inst, kind) {
                Ok(v) => {
                    *value = v;
                    Status::Ok
                }
                Err(status) => status,
            }
        })
    }
}
