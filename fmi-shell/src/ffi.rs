//! The C ABI of FMI 2.0 co-simulation: null checks, C-string and array conversion, and a
//! `catch_unwind` around every body, then a call into [`Instance`]. [`export_fmu!`] emits
//! the `#[no_mangle]` functions of one FMU from these generic ones.
//!
//! A panic inside a call never unwinds into the host: it becomes `fmi2Fatal` with a log line,
//! and the instance refuses every further call but `fmi2FreeInstance`.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{mask, Instance, StatusKind};
use crate::logger::{CallbackFunctions, Logger, Status};
use crate::state::Snapshot;
use crate::Model;

/// `fmi2Boolean`.
pub type Fmi2Boolean = c_int;
/// `fmi2Type` value of co-simulation.
pub const FMI2_COSIMULATION: c_int = 1;

pub(crate) const COMPONENT_MAGIC: u64 = 0x4845_5646_4d55_4331; // "HEVFMUC1"

/// What an `fmi2Component` points to.
pub struct Component<M: Model> {
    pub(crate) magic: u64,
    pub instance: Instance<M>,
    /// FMU states handed out by this instance and not yet freed.
    pub(crate) states: Vec<*mut FmuState<M>>,
}

/// What an `fmi2FMUstate` points to. Only pointers in the owning component's list are
/// ever dereferenced, so a foreign or stale pointer is refused, not followed.
pub struct FmuState<M: Model> {
    snapshot: Snapshot<M::State>,
    /// Serialised bytes, computed once by `fmi2SerializedFMUstateSize`.
    serialized: Option<Vec<u8>>,
}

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

/// `fmi2DoStep`.
///
/// # Safety
/// `c` must be null or a live component.
pub unsafe fn do_step<M: Model>(c: *mut c_void, t: f64, h: f64, _no_set_prior: Fmi2Boolean) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, "fmi2DoStep", |comp| comp.instance.do_step(t, h)) }
}

/// Checks that `state` is a live FMU state of this component.
fn owned_state<M: Model>(comp: &Component<M>, state: *mut c_void) -> Option<*mut FmuState<M>> {
    let state = state.cast::<FmuState<M>>();
    comp.states.iter().copied().find(|&s| s == state)
}

/// `fmi2GetFMUstate`: a new state, or the given one overwritten.
///
/// # Safety
/// `state` must be null or point to an `fmi2FMUstate` (null or one of this instance's).
pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    const F: &str = "fmi2GetFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            if !comp.instance.allowed(F, mask::GET_FMU_STATE) {
                return Status::Error;
            }
            let Some(slot) = state.as_mut() else { return null_argument(&comp.instance, F, "FMUstate") };
            let snapshot = comp.instance.snapshot();
            if slot.is_null() {
                let boxed = Box::into_raw(Box::new(FmuState::<M> { snapshot, serialized: None }));
                comp.states.push(boxed);
                *slot = boxed.cast();
            } else {
                let Some(existing) = owned_state(comp, *slot) else {
                    comp.instance.logger().error(&format!("{F}: *FMUstate is not a state of this instance"));
                    return Status::Error;
                };
                // SAFETY: `existing` is a live state owned by this component.
                let existing = &mut *existing;
                existing.snapshot = snapshot;
                existing.serialized = None;
            }
            Status::Ok
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `c` must be null or a live component.
pub unsafe fn set_fmu_state<M: Model>(c: *mut c_void, state: *mut c_void) -> c_int {
    const F: &str = "fmi2SetFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            if !comp.instance.allowed(F, mask::SET_FMU_STATE) {
                return Status::Error;
            }
            let Some(owned) = owned_state(comp, state) else {
                comp.instance.logger().error(&format!("{F}: FMUstate is NULL or not a state of this instance"));
                return Status::Error;
            };
            // SAFETY: a live state owned by this component; the snapshot is cloned out.
            let snapshot = &(*owned).snapshot;
            comp.instance.restore(snapshot)
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` must be null or point to an `fmi2FMUstate`.
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    const F: &str = "fmi2FreeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            if !comp.instance.allowed(F, mask::FREE_FMU_STATE) {
                return Status::Error;
            }
            let Some(slot) = state.as_mut() else { return null_argument(&comp.instance, F, "FMUstate") };
            if slot.is_null() {
                return Status::Ok; // FMI 2.0: freeing a NULL state is a no-op
            }
            let Some(owned) = owned_state(comp, *slot) else {
                comp.instance.logger().error(&format!("{F}: *FMUstate is not a state of this instance"));
                return Status::Error;
            };
            comp.states.retain(|&s| s != owned);
            // SAFETY: came from Box::into_raw and was just removed from the live list.
            drop(Box::from_raw(owned));
            *slot = std::ptr::null_mut();
            Status::Ok
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` must be null or writable.
pub unsafe fn serialized_size<M: Model>(c: *mut c_void, state: *mut c_void, size: *mut usize) -> c_int {
    const F: &str = "fmi2SerializedFMUstateSize";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            if !comp.instance.allowed(F, mask::SERIALIZE) {
                return Status::Error;
            }
            let Some(size) = size.as_mut() else { return null_argument(&comp.instance, F, "size") };
            let Some(owned) = owned_state(comp, state) else {
                comp.instance.logger().error(&format!("{F}: FMUstate is NULL or not a state of this instance"));
                return Status::Error;
            };
            let owned = &mut *owned;
            if owned.serialized.is_none() {
                match comp.instance.serialize(&owned.snapshot) {
                    Ok(bytes) => owned.serialized = Some(bytes),
                    Err(e) => {
                        comp.instance.logger().error(&format!("{F}: {e}"));
                        return Status::Error;
                    }
                }
            }
            *size = owned.serialized.as_ref().map_or(0, Vec::len);
            Status::Ok
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `bytes` must be null or point to `size` writable bytes.
pub unsafe fn serialize<M: Model>(c: *mut c_void, state: *mut c_void, bytes: *mut c_char, size: usize) -> c_int {
    const F: &str = "fmi2SerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            if !comp.instance.allowed(F, mask::SERIALIZE) {
                return Status::Error;
            }
            let Some(owned) = owned_state(comp, state) else {
                comp.instance.logger().error(&format!("{F}: FMUstate is NULL or not a state of this instance"));
                return Status::Error;
            };
            let owned = &mut *owned;
            let blob = match owned.serialized.take() {
                Some(b) => b,
                None => match comp.instance.serialize(&owned.snapshot) {
                    Ok(b) => b,
                    Err(e) => {
                        comp.instance.logger().error(&format!("{F}: {e}"));
                        return Status::Error;
                    }
                },
            };
            let status = if blob.len() != size {
                comp.instance.logger().error(&format!(
                    "{F}: buffer of {size} bytes given, the state needs {} (see fmi2SerializedFMUstateSize)",
                    blob.len()
                ));
                Status::Error
            } else if let Some(out) = slice_mut(bytes.cast::<u8>(), size) {
                out.copy_from_slice(&blob);
                Status::Ok
            } else {
                null_argument(&comp.instance, F, "serializedState")
            };
            owned.serialized = Some(blob);
            status
        })
    }
}

/// `fmi2DeSerializeFMUstate`: checks the blob (magic, versions, GUID, length, CRC) first.
///
/// # Safety
/// `bytes` must be null or point to `size` bytes; `state` null or writable.
pub unsafe fn deserialize<M: Model>(
    c: *mut c_void,
    bytes: *const c_char,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    const F: &str = "fmi2DeSerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |comp| {
            if !comp.instance.allowed(F, mask::SERIALIZE) {
                return Status::Error;
            }
            let Some(slot) = state.as_mut() else { return null_argument(&comp.instance, F, "FMUstate") };
            let Some(blob) = slice(bytes.cast::<u8>(), size) else {
                return null_argument(&comp.instance, F, "serializedState");
            };
            let snapshot = match comp.instance.deserialize(blob) {
                Ok(s) => s,
                Err(e) => {
                    comp.instance.logger().error(&format!("{F}: {e}"));
                    return Status::Error;
                }
            };
            if !slot.is_null() {
                if let Some(existing) = owned_state(comp, *slot) {
                    let existing = &mut *existing;
                    existing.snapshot = snapshot;
                    existing.serialized = None;
                    return Status::Ok;
                }
                comp.instance.logger().error(&format!("{F}: *FMUstate is not NULL and not a state of this instance"));
                return Status::Error;
            }
            let boxed = Box::into_raw(Box::new(FmuState::<M> { snapshot, serialized: None }));
            comp.states.push(boxed);
            *slot = boxed.cast();
            Status::Ok
        })
    }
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

/// Emits the complete set of FMI 2.0 co-simulation functions for the model type `$model`.
/// Use it once per FMU crate: `fmi_shell::export_fmu!(MyModel);`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        #[allow(clippy::missing_safety_doc)]
        mod fmi2_exports {
            use super::*;
            use std::ffi::{c_char, c_int, c_void};
            use $crate::ffi::{self, Fmi2Boolean};
            use $crate::instance::{mask, Instance};
            use $crate::logger::{CallbackFunctions, Status};
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: *mut c_void,
                on: Fmi2Boolean,
                n: usize,
                categories: *const *const c_char,
            ) -> c_int {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, categories) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: *const c_char,
                fmu_type: c_int,
                guid: *const c_char,
                resources: *const c_char,
                functions: *const CallbackFunctions,
                visible: Fmi2Boolean,
                logging_on: Fmi2Boolean,
            ) -> *mut c_void {
                unsafe { ffi::instantiate::<M>(name, fmu_type, guid, resources, functions, visible, logging_on) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: *mut c_void,
                tol_defined: Fmi2Boolean,
                tol: f64,
                start: f64,
                stop_defined: Fmi2Boolean,
                stop: f64,
            ) -> c_int {
                unsafe { ffi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int {
                unsafe { ffi::simple::<M>(c, "fmi2EnterInitializationMode", Instance::enter_initialization_mode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int {
                unsafe { ffi::simple::<M>(c, "fmi2ExitInitializationMode", Instance::exit_initialization_mode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int {
                unsafe { ffi::simple::<M>(c, "fmi2Terminate", Instance::terminate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> c_int {
                unsafe { ffi::simple::<M>(c, "fmi2Reset", Instance::reset) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const u32, n: usize, v: *mut f64) -> c_int {
                unsafe { ffi::get::<M, f64>(c, "fmi2GetReal", vr, n, v, Instance::get_real) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *mut c_int) -> c_int {
                unsafe { ffi::get::<M, i32>(c, "fmi2GetInteger", vr, n, v, Instance::get_integer) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: *mut c_void,
                vr: *const u32,
                n: usize,
                v: *mut Fmi2Boolean,
            ) -> c_int {
                unsafe { ffi::get_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: *mut c_void,
                vr: *const u32,
                n: usize,
                v: *mut *const c_char,
            ) -> c_int {
                unsafe { ffi::get_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const u32, n: usize, v: *const f64) -> c_int {
                unsafe { ffi::set::<M, f64>(c, "fmi2SetReal", vr, n, v, Instance::set_real) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: *mut c_void,
                vr: *const u32,
                n: usize,
                v: *const c_int,
            ) -> c_int {
                unsafe { ffi::set::<M, i32>(c, "fmi2SetInteger", vr, n, v, Instance::set_integer) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: *mut c_void,
                vr: *const u32,
                n: usize,
                v: *const Fmi2Boolean,
            ) -> c_int {
                unsafe { ffi::set_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: *mut c_void,
                vr: *const u32,
                n: usize,
                v: *const *const c_char,
            ) -> c_int {
                unsafe { ffi::set_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int {
                unsafe { ffi::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, s: *mut c_void) -> c_int {
                unsafe { ffi::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int {
                unsafe { ffi::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: *mut c_void,
                s: *mut c_void,
                size: *mut usize,
            ) -> c_int {
                unsafe { ffi::serialized_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: *mut c_void,
                s: *mut c_void,
                bytes: *mut c_char,
                size: usize,
            ) -> c_int {
                unsafe { ffi::serialize::<M>(c, s, bytes, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: *mut c_void,
                bytes: *const c_char,
                size: usize,
                s: *mut *mut c_void,
            ) -> c_int {
                unsafe { ffi::deserialize::<M>(c, bytes, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: *mut c_void,
                _unknown: *const u32,
                _n_unknown: usize,
                _known: *const u32,
                _n_known: usize,
                _dv_known: *const f64,
                _dv_unknown: *mut f64,
            ) -> c_int {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        mask::DIRECTIONAL_DERIVATIVE,
                        "providesDirectionalDerivative is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: *mut c_void,
                _vr: *const u32,
                _n: usize,
                _order: *const c_int,
                _value: *const f64,
            ) -> c_int {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        mask::INPUT_DERIVATIVES,
                        "canInterpolateInputs is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: *mut c_void,
                _vr: *const u32,
                _n: usize,
                _order: *const c_int,
                _value: *mut f64,
            ) -> c_int {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        mask::OUTPUT_DERIVATIVES,
                        "maxOutputDerivativeOrder is 0",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, no_prior: Fmi2Boolean) -> c_int {
                unsafe { ffi::do_step::<M>(c, t, h, no_prior) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
                unsafe { ffi::unsupported::<M>(c, "fmi2CancelStep", mask::CANCEL_STEP, "steps are never asynchronous") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, kind: c_int, v: *mut c_int) -> c_int {
                unsafe { ffi::status::<M, c_int>(c, "fmi2GetStatus", kind, v, |i, k| i.status(k).map(|s| s as c_int)) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, v: *mut f64) -> c_int {
                unsafe { ffi::status::<M, f64>(c, "fmi2GetRealStatus", kind, v, Instance::real_status) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, kind: c_int, v: *mut c_int) -> c_int {
                unsafe {
                    ffi::status::<M, c_int>(c, "fmi2GetIntegerStatus", kind, v, |i, k| {
                        if !i.allowed("fmi2GetIntegerStatus", mask::GET_STATUS) {
                            return Err(Status::Error);
                        }
                        Err(i.discard_status("fmi2GetIntegerStatus", k))
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, v: *mut Fmi2Boolean) -> c_int {
                unsafe {
                    ffi::status::<M, Fmi2Boolean>(c, "fmi2GetBooleanStatus", kind, v, |i, k| {
                        i.boolean_status(k).map(Fmi2Boolean::from)
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, kind: c_int, v: *mut *const c_char) -> c_int {
                unsafe {
                    ffi::status::<M, *const c_char>(c, "fmi2GetStringStatus", kind, v, |i, k| {
                        if !i.allowed("fmi2GetStringStatus", mask::GET_STATUS) {
                            return Err(Status::Error);
                        }
                        Err(i.discard_status("fmi2GetStringStatus", k))
                    })
                }
            }
        }
    };
}

#[cfg(all(test, target_arch = "x86_64", target_os = "linux"))]
pub(crate) mod tests;
