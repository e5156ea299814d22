//! The guards every C entry point passes: the component behind a pointer (null and magic
//! checks), `catch_unwind` around the body, and C arrays and strings as checked Rust slices.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::{Component, COMPONENT_MAGIC};
use crate::instance::Instance;
use crate::logger::Status;
use crate::Model;

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_owned()
    }
}

/// The component behind `c`, if `c` is non-null and carries the component magic.
///
/// # Safety
/// `c` must be null or a pointer returned by `instantiate::<M>` and not yet freed.
pub(crate) unsafe fn component<'a, M: Model>(c: *mut c_void) -> Option<&'a mut Component<M>> {
    let c = c.cast::<Component<M>>();
    // SAFETY: the caller guarantees c is null or a live component of this FMU.
    let comp = unsafe { c.as_mut()? };
    (comp.magic == COMPONENT_MAGIC).then_some(comp)
}

/// Runs `body` on the component behind `c`, catching panics.
///
/// # Safety
/// As for [`component`].
pub(crate) unsafe fn with<M: Model>(
    c: *mut c_void,
    function: &str,
    body: impl FnOnce(&mut Component<M>) -> Status,
) -> c_int {
    // SAFETY: forwarded contract of this function.
    let Some(comp) = (unsafe { component::<M>(c) }) else {
        return Status::Error as c_int;
    };
    if comp.instance.phase() == crate::state::Phase::Fatal {
        comp.instance.logger().error(&format!("{function}: the instance is in the fatal state"));
        return Status::Error as c_int;
    }
    comp.instance.logger().trace(|| function.to_owned());
    match catch_unwind(AssertUnwindSafe(|| body(&mut *comp))) {
        Ok(status) => status as c_int,
        Err(payload) => {
            comp.instance.set_fatal();
            comp.instance.logger().fatal(&format!("{function}: internal error (panic): {}", panic_text(&*payload)));
            Status::Fatal as c_int
        }
    }
}

/// A slice from a C array; `None` if the pointer is null while `n > 0`.
///
/// # Safety
/// If non-null, `p` must point to `n` readable elements.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null and n elements per the caller's contract.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice from a C array; `None` if the pointer is null while `n > 0`.
///
/// # Safety
/// If non-null, `p` must point to `n` writable elements.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null and n elements per the caller's contract.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A `&str` from a C string.
///
/// # Safety
/// If non-null, `p` must be a NUL-terminated string.
pub(crate) unsafe fn text<'a>(p: *const c_char) -> Result<&'a str, &'static str> {
    if p.is_null() {
        return Err("is NULL");
    }
    // SAFETY: non-null and NUL-terminated per the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| "is not UTF-8")
}

pub(crate) fn null_argument(inst: &Instance<impl Model>, function: &str, argument: &str) -> Status {
    inst.logger().error(&format!("{function}: argument '{argument}' is NULL"));
    Status::Error
}
