//! `fmi2Get…`/`fmi2Set…` for Real, Integer, Boolean and String: C arrays checked, then the
//! instance's typed getters and setters.

use std::ffi::{c_char, c_int, c_void};

use super::guards::{null_argument, slice, slice_mut, text, with};
use super::Fmi2Boolean;
use crate::instance::Instance;
use crate::logger::Status;
use crate::Model;

/// `fmi2GetReal`, `fmi2GetInteger`.
///
/// # Safety
/// `vr` and `value` must be null or point to `n` elements.
pub unsafe fn get<M: Model, T: Copy>(
    c: *mut c_void,
    function: &str,
    vr: *const u32,
    n: usize,
    value: *mut T,
    call: fn(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |comp| {
            let inst = &mut comp.instance;
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, function, "vr") };
            let Some(out) = slice_mut(value, n) else { return null_argument(inst, function, "value") };
            call(inst, vrs, out)
        })
    }
}

/// `fmi2SetReal`, `fmi2SetInteger`.
///
/// # Safety
/// `vr` and `value` must be null or point to `n` elements.
pub unsafe fn set<M: Model, T: Copy>(
    c: *mut c_void,
    function: &str,
    vr: *const u32,
    n: usize,
    value: *const T,
    call: fn(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |comp| {
            let inst = &mut comp.instance;
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, function, "vr") };
            let Some(values) = slice(value, n) else { return null_argument(inst, function, "value") };
            call(inst, vrs, values)
        })
    }
}

/// `fmi2GetBoolean` (fmi2Boolean is a C int).
///
/// # Safety
/// `vr` and `value` must be null or point to `n` elements.
pub unsafe fn get_boolean<M: Model>(c: *mut c_void, vr: *const u32, n: usize, value: *mut Fmi2Boolean) -> c_int {
    const F: &str = "fmi2GetBoolean";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, F, "vr") };
            let Some(out) = slice_mut(value, n) else { return null_argument(inst, F, "value") };
            inst.get_boolean_c(vrs, out)
        })
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// `vr` and `value` must be null or point to `n` elements.
pub unsafe fn set_boolean<M: Model>(c: *mut c_void, vr: *const u32, n: usize, value: *const Fmi2Boolean) -> c_int {
    const F: &str = "fmi2SetBoolean";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, F, "vr") };
            let Some(values) = slice(value, n) else { return null_argument(inst, F, "value") };
            inst.set_boolean_c(vrs, values)
        })
    }
}

/// `fmi2GetString`.
///
/// # Safety
/// `vr` and `value` must be null or point to `n` elements.
pub unsafe fn get_string<M: Model>(c: *mut c_void, vr: *const u32, n: usize, value: *mut *const c_char) -> c_int {
    const F: &str = "fmi2GetString";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, F, "vr") };
            let Some(out) = slice_mut(value, n) else { return null_argument(inst, F, "value") };
            inst.get_string(vrs, out)
        })
    }
}

/// `fmi2SetString`.
///
/// # Safety
/// `vr` and `value` must be null or point to `n` elements; each string NUL-terminated.
pub unsafe fn set_string<M: Model>(c: *mut c_void, vr: *const u32, n: usize, value: *const *const c_char) -> c_int {
    const F: &str = "fmi2SetString";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            let inst = &mut comp.instance;
            let Some(vrs) = slice(vr, n) else { return null_argument(inst, F, "vr") };
            let Some(pointers) = slice(value, n) else { return null_argument(inst, F, "value") };
            let mut strings = Vec::with_capacity(n);
            for (vr, p) in vrs.iter().zip(pointers) {
                match text(*p) {
                    Ok(s) => strings.push(s),
                    Err(why) => {
                        inst.logger().error(&format!("{F}: the string for value reference {vr} {why}"));
                        return Status::Error;
                    }
                }
            }
            inst.set_string(vrs, &strings)
        })
    }
}
