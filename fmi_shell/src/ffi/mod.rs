//! The C ABI of FMI 2.0 co-simulation: null checks, C-string and array conversion, and a
//! `catch_unwind` around every body, then a call into [`Instance`]. [`export_fmu!`] emits
//! the `#[no_mangle]` functions of one FMU from these generic ones.
//!
//! A panic inside a call never unwinds into the host: it becomes `fmi2Fatal` with a log line,
//! and the instance refuses every further call but `fmi2FreeInstance`.

use std::ffi::c_int;

use crate::instance::Instance;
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

mod export;
mod guards;
mod lifecycle;
mod states;
mod values;

pub(crate) use guards::{null_argument, slice, slice_mut, text, with};
pub use lifecycle::*;
pub use states::*;
pub use values::*;

#[cfg(all(test, target_arch = "x86_64", target_os = "linux"))]
pub(crate) mod tests;
