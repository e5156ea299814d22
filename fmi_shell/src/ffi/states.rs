//! FMU states: get, set, free, and the serialisation buffer protocol. Only states this
//! component handed out and has not freed are ever dereferenced.

use std::ffi::{c_char, c_int, c_void};

use super::guards::{null_argument, slice, slice_mut, with};
use super::{Component, FmuState};
use crate::instance::mask;
use crate::logger::Status;
use crate::Model;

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
