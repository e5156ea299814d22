//! The C layer driven through its raw pointers, as an importer would: null pointers,
//! panics turned into fmi2Fatal, FMU-state pointer checks, the serialisation buffer
//! protocol, and logging through a C callback.
//!
//! The logger is a plain (non-variadic) `extern "C"` function cast to the variadic
//! `fmi2CallbackLogger` type. On x86-64 System V a variadic call passes its arguments in the
//! same registers as a non-variadic one, so the sixth parameter receives the single `"%s"`
//! argument; that is why this module is compiled on x86-64 Linux only.

// Test code: a failed unwrap is a failed test, and the model panics on purpose.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};

use serde::{Deserialize, Serialize};

use super::*;
use crate::logger::CallbackLogger;
use crate::logger::{CallbackFunctions, Logger, Status};
use crate::variables::{real_var, Causality, RealVar, Variable};
use crate::{description, Environment, FmuInfo, ModelError, Values};

const VARS: &[Variable] =
    &[Variable::real("u", Causality::Input, "input"), Variable::real("x", Causality::Output, "integral of u")];
const U: RealVar = real_var(VARS, "u");
const X: RealVar = real_var(VARS, "x");

/// Integrates its input; panics (a deliberate model bug) when the input is 13.
pub(crate) struct Integrator;

#[derive(Clone, Serialize, Deserialize)]
pub(crate) struct IntegratorState {
    x: f64,
}

impl Model for Integrator {
    type State = IntegratorState;
    const INFO: FmuInfo = FmuInfo::test_model("integrator", "test model", VARS);
    fn configure(_: &Values, _: &Environment<'_>) -> Result<Self, ModelError> {
        Ok(Integrator)
    }
    fn initialize(&self, _: f64, _: &mut Values, _: &Logger) -> Result<IntegratorState, ModelError> {
        Ok(IntegratorState { x: 0.0 })
    }
    fn do_step(&self, s: &mut IntegratorState, _: f64, h: f64, io: &mut Values, _: &Logger) -> Result<(), ModelError> {
        if io[U] == 13.0 {
            panic!("unlucky input");
        }
        s.x += io[U] * h;
        io[X] = s.x;
        Ok(())
    }
}

type M = Integrator;

thread_local! {
    static LOG: RefCell<Vec<(i32, String, String)>> = const { RefCell::new(Vec::new()) };
}

extern "C" fn record(
    _env: *mut c_void,
    _name: *const c_char,
    status: i32,
    category: *const c_char,
    format: *const c_char,
    argument: *const c_char,
) {
    // SAFETY: the shell passes valid C strings; format is always "%s" with one argument.
    let (category, format, message) = unsafe {
        (
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(format).to_string_lossy().into_owned(),
            CStr::from_ptr(argument).to_string_lossy().into_owned(),
        )
    };
    assert_eq!(format, "%s");
    LOG.with(|l| l.borrow_mut().push((status, category, message)));
}

fn last_message() -> String {
    LOG.with(|l| l.borrow().last().map(|r| r.2.clone()).unwrap_or_default())
}

fn callbacks() -> CallbackFunctions {
    // SAFETY: see the module documentation.
    let logger: CallbackLogger = unsafe { std::mem::transmute(record as extern "C" fn(_, _, _, _, _, _)) };
    CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

fn instantiate_with(functions: *const CallbackFunctions, guid: &str, name: &str) -> *mut c_void {
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    // SAFETY: valid C strings and a valid or null callback struct.
    unsafe { instantiate::<M>(name.as_ptr(), FMI2_COSIMULATION, guid.as_ptr(), std::ptr::null(), functions, 0, 0) }
}

fn initialized(functions: &CallbackFunctions) -> *mut c_void {
    let c = instantiate_with(functions, &description::guid(&M::INFO), "i");
    assert!(!c.is_null());
    // SAFETY: c is a live component.
    unsafe {
        assert_eq!(setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(simple::<M>(c, "enter", Instance::enter_initialization_mode), 0);
        assert_eq!(simple::<M>(c, "exit", Instance::exit_initialization_mode), 0);
    }
    c
}

fn set_u(c: *mut c_void, u: f64) -> c_int {
    // SAFETY: c is live; one element arrays.
    unsafe { set::<M, f64>(c, "fmi2SetReal", [0u32].as_ptr(), 1, [u].as_ptr(), Instance::set_real) }
}

fn get_x(c: *mut c_void) -> f64 {
    let mut x = [f64::NAN];
    // SAFETY: c is live; one element arrays.
    let status = unsafe { get::<M, f64>(c, "fmi2GetReal", [1u32].as_ptr(), 1, x.as_mut_ptr(), Instance::get_real) };
    assert_eq!(status, 0);
    x[0]
}

#[test]
fn null_pointers_are_refused_without_a_crash() {
    assert!(instantiate_with(std::ptr::null(), &description::guid(&M::INFO), "i").is_null());
    let mut no_logger = callbacks();
    no_logger.logger = None;
    assert!(instantiate_with(&no_logger, &description::guid(&M::INFO), "i").is_null());
    let functions = callbacks();
    assert!(instantiate_with(&functions, "{wrong}", "i").is_null());
    assert!(last_message().contains("does not match this FMU's GUID"));
    let c = initialized(&functions);
    // SAFETY: deliberately null arguments to a live component, and a null component.
    unsafe {
        assert_eq!(get::<M, f64>(c, "fmi2GetReal", std::ptr::null(), 1, [0.0].as_mut_ptr(), Instance::get_real), 3);
        assert!(last_message().contains("argument 'vr' is NULL"));
        assert_eq!(do_step::<M>(std::ptr::null_mut(), 0.0, 0.1, 0), 3);
        assert_eq!(get_fmu_state::<M>(c, std::ptr::null_mut()), 3);
        assert_eq!(serialized_size::<M>(c, std::ptr::null_mut(), std::ptr::null_mut()), 3);
        free_instance::<M>(std::ptr::null_mut());
        free_instance::<M>(c);
    }
}

#[test]
fn a_panic_becomes_fatal_and_the_instance_refuses_further_calls() {
    let functions = callbacks();
    let c = initialized(&functions);
    assert_eq!(set_u(c, 13.0), 0);
    // SAFETY: c is live.
    unsafe {
        assert_eq!(do_step::<M>(c, 0.0, 0.1, 0), Status::Fatal as c_int);
        assert!(last_message().contains("internal error (panic): unlucky input"), "{}", last_message());
        assert_eq!(do_step::<M>(c, 0.0, 0.1, 0), 3);
        assert!(last_message().contains("fatal state"));
        free_instance::<M>(c);
    }
}

#[test]
fn fmu_state_pointers_are_checked_and_serialisation_needs_the_right_buffer() {
    let functions = callbacks();
    let (a, b) = (initialized(&functions), initialized(&functions));
    assert_eq!(set_u(a, 2.0), 0);
    let mut state: *mut c_void = std::ptr::null_mut();
    // SAFETY: a and b are live components; state pointers come from the shell.
    unsafe {
        assert_eq!(do_step::<M>(a, 0.0, 0.5, 0), 0);
        assert_eq!(get_fmu_state::<M>(a, &mut state), 0);
        assert!(!state.is_null());
        assert_eq!(set_fmu_state::<M>(b, state), 3, "a state of another instance");
        assert!(last_message().contains("not a state of this instance"));
        let mut size = 0usize;
        assert_eq!(serialized_size::<M>(a, state, &mut size), 0);
        let mut small = vec![0 as c_char; size - 1];
        assert_eq!(serialize::<M>(a, state, small.as_mut_ptr(), size - 1), 3);
        let mut blob = vec![0 as c_char; size];
        assert_eq!(serialize::<M>(a, state, blob.as_mut_ptr(), size), 0);
        // Restored into the other instance through the bytes, it continues identically.
        let mut copy: *mut c_void = std::ptr::null_mut();
        assert_eq!(deserialize::<M>(b, blob.as_ptr(), size, &mut copy), 0);
        assert_eq!(set_fmu_state::<M>(b, copy), 0);
        assert_eq!(do_step::<M>(a, 0.5, 0.5, 0), 0);
        assert_eq!(do_step::<M>(b, 0.5, 0.5, 0), 0);
        assert_eq!(get_x(a).to_bits(), get_x(b).to_bits());
        assert_eq!(get_x(a), 2.0);
        blob[size / 2] ^= 0x10;
        let mut bad: *mut c_void = std::ptr::null_mut();
        assert_eq!(deserialize::<M>(b, blob.as_ptr(), size, &mut bad), 3);
        assert!(bad.is_null());
        assert_eq!(free_fmu_state::<M>(a, &mut state), 0);
        assert!(state.is_null());
        free_instance::<M>(a);
        free_instance::<M>(b); // also frees `copy`
    }
}

#[test]
fn debug_logging_categories_are_checked() {
    let functions = callbacks();
    let c = initialized(&functions);
    let good = [c"logEvents".as_ptr()];
    let bad = [c"logNothing".as_ptr()];
    // SAFETY: c is live; arrays of C strings.
    unsafe {
        assert_eq!(set_debug_logging::<M>(c, 1, 1, good.as_ptr()), 0);
        assert_eq!(set_debug_logging::<M>(c, 1, 1, bad.as_ptr()), 3);
        assert!(last_message().contains("unknown log category 'logNothing'"));
        assert_eq!(set_debug_logging::<M>(c, 1, 1, std::ptr::null()), 3);
        free_instance::<M>(c);
    }
}
