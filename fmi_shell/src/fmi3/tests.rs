//! The FMI 3.0 exports of the FMI 2.0 C-layer tests' model (an integrator of its input
//! that panics on 13), called through their C signatures as an importer would: the lifecycle, a panic in a step (fmi3Fatal), logging through
//! `logMessage` (and without one), 3.0 array and boolean conventions, refusals. The
//! fmpy suite (`tests/python/test_fmi3*.py`) does the same on the real FMUs.

// Test code: a failed unwrap is a failed test, and the model panics on purpose.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};

use crate::description;
use crate::ffi::tests::Integrator;
use crate::Model;

crate::export_fmi3!(Integrator);
use fmi3_exports::*;

thread_local! {
    static LOG: RefCell<Vec<(i32, String, String)>> = const { RefCell::new(Vec::new()) };
}

unsafe extern "C" fn record(_env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    // SAFETY: the shell passes valid C strings.
    let (category, message) = unsafe {
        (
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    LOG.with(|l| l.borrow_mut().push((status, category, message)));
}

fn last_message() -> String {
    LOG.with(|l| l.borrow().last().map(|r| r.2.clone()).unwrap_or_default())
}

const TIME: u32 = 2;

fn instantiate(token: &str, logger: bool, event_mode_used: u8) -> *mut c_void {
    let name = CString::new("i3").unwrap();
    let token = CString::new(token).unwrap();
    let log: Option<crate::logger::Fmi3LogMessage> = if logger { Some(record) } else { None };
    // SAFETY: valid C strings, no intermediate variables.
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            event_mode_used,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            log,
            std::ptr::null(),
        )
    }
}

fn initialized(logger: bool) -> *mut c_void {
    let c = instantiate(&description::guid(&Integrator::INFO), logger, 0);
    assert!(!c.is_null());
    // SAFETY: c is a live instance.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 10.0), 0);
        assert_eq!(fmi3ExitInitializationMode(c), 0);
    }
    c
}

/// (status, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)
fn step(c: *mut c_void, t: f64, h: f64) -> (c_int, bool, bool, bool, f64) {
    let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
    // SAFETY: c is live; the outputs are writable.
    let s = unsafe { fmi3DoStep(c, t, h, 1, &mut e, &mut term, &mut early, &mut last) };
    (s, e, term, early, last)
}

fn get_f64(c: *mut c_void, vrs: &[u32]) -> (c_int, Vec<f64>) {
    let mut out = vec![f64::NAN; vrs.len()];
    // SAFETY: c is live; both arrays hold vrs.len() elements.
    let s = unsafe { fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
    (s, out)
}

#[test]
fn a_step_integrates_and_never_asks_for_events() {
    // (fmi3Boolean bytes: test_fmi3_negative.py, on the plant's Boolean input.)
    let c = initialized(true);
    // SAFETY: c is live; one-element arrays.
    assert_eq!(unsafe { fmi3SetFloat64(c, [0u32].as_ptr(), 1, [2.0].as_ptr(), 1) }, 0);
    assert_eq!(step(c, 0.0, 0.25), (0, false, false, false, 0.25));
    assert_eq!(get_f64(c, &[1, TIME]), (0, vec![0.5, 0.25]), "x = 2 * 0.25 and the independent variable");
    // SAFETY: c is live and freed once.
    unsafe {
        assert_eq!(fmi3Terminate(c), 0);
        fmi3FreeInstance(c);
    }
}

#[test]
fn a_panic_in_a_step_is_fatal_and_contained() {
    let c = initialized(true);
    // SAFETY: c is live; one-element arrays.
    assert_eq!(unsafe { fmi3SetFloat64(c, [0u32].as_ptr(), 1, [13.0].as_ptr(), 1) }, 0);
    assert_eq!(step(c, 0.0, 0.1).0, 4, "fmi3Fatal");
    assert!(last_message().contains("fmi3DoStep: internal error (panic): unlucky input"), "{}", last_message());
    assert_eq!(step(c, 0.0, 0.1).0, 3, "every later call is refused");
    assert!(last_message().contains("fatal state"));
    // SAFETY: c is live; freeing is still allowed.
    unsafe { fmi3FreeInstance(c) };
}

#[test]
fn messages_name_fmi3_functions_and_a_missing_logger_is_accepted() {
    let c = initialized(true);
    assert_eq!(get_f64(c, &[99]).0, 3);
    assert_eq!(last_message(), "fmi3GetFloat64: unknown value reference 99");
    let mut out = [0.0; 2];
    // SAFETY: c is live; nValues (2) is larger than nValueReferences (1), the arrays hold 2.
    assert_eq!(unsafe { fmi3GetFloat64(c, [1u32].as_ptr(), 1, out.as_mut_ptr(), 2) }, 3);
    assert!(last_message().contains("nValues = 2 but nValueReferences = 1"), "{}", last_message());
    LOG.with(|l| {
        assert!(l.borrow().iter().all(|(_, category, m)| category == "logStatusError" && !m.contains("fmi2")))
    });
    // SAFETY: c is live and freed once.
    unsafe { fmi3FreeInstance(c) };

    let quiet = initialized(false);
    assert_eq!(get_f64(quiet, &[99]).0, 3, "errors without a logger are still errors");
    assert_eq!(step(quiet, 0.0, 0.1).0, 0);
    // SAFETY: quiet is live and freed once.
    unsafe { fmi3FreeInstance(quiet) };
}

#[test]
fn what_is_not_provided_is_refused() {
    assert!(instantiate("{wrong}", true, 0).is_null());
    assert!(last_message().contains("instantiation token '{wrong}' does not match"), "{}", last_message());
    assert!(instantiate(&description::guid(&Integrator::INFO), true, 1).is_null());
    assert!(last_message().contains("hasEventMode"));
    let name = CString::new("me").unwrap();
    // SAFETY: valid C strings.
    let me = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            name.as_ptr(),
            std::ptr::null(),
            0,
            0,
            std::ptr::null_mut(),
            Some(record),
        )
    };
    assert!(me.is_null());
    assert!(last_message().contains("co-simulation FMU only"));
    let c = initialized(true);
    // SAFETY: c is live; refused functions only read the instance.
    unsafe {
        assert_eq!(fmi3EnterEventMode(c), 3);
        assert_eq!(fmi3EnterStepMode(c), 3);
        assert_eq!(fmi3SetTime(c, 1.0), 3);
        assert!(last_message().contains("fmi3SetTime: not supported"));
        let mut x = [0.0f32];
        assert_eq!(fmi3GetFloat32(c, [1u32].as_ptr(), 1, x.as_mut_ptr(), 1), 3);
        assert!(last_message().contains("is a Float64 variable, not Float32"), "{}", last_message());
        assert_eq!(fmi3GetFloat32(c, std::ptr::null(), 0, x.as_mut_ptr(), 0), 0, "an empty call succeeds");
        assert_eq!(fmi3SetFloat64(c, [TIME].as_ptr(), 1, [1.0].as_ptr(), 1), 3, "time cannot be set");
    }
    assert_eq!(step(c, 0.0, 0.1).0, 0, "refusals change nothing");
    // SAFETY: c is live and freed once.
    unsafe { fmi3FreeInstance(c) };
    // SAFETY: fmi3GetVersion returns a static C string.
    assert_eq!(unsafe { CStr::from_ptr(fmi3GetVersion()) }.to_str(), Ok("3.0"));
}
