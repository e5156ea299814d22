//! FMI 3.0 co-simulation from the same [`crate::Model`], the same variable table and the
//! same [`crate::instance::Instance`] state machine as FMI 2.0.
//!
//! - [`ffi`]: the FMI 3.0 C layer (null checks, 3.0 array and `fmi3Boolean` conventions,
//!   refusals), forwarding to the generic instance exactly like [`crate::ffi`] does for 2.0;
//! - [`export_fmi3!`](crate::export_fmi3): the `#[no_mangle]` `fmi3…` functions of one FMU —
//!   the same cdylib exports both APIs (the prefixes differ);
//! - [`description`]: the FMI 3.0 `modelDescription.xml` from the variable table;
//! - [`package`]: the FMI 3.0 `.fmu` archive (same binary, `binaries/<arch>-<os>/`);
//! - [`names`]: the shell's messages in FMI 3.0 words (function and type names).
//!
//! The FMI 2.0 phases map onto the FMI 3.0 co-simulation states one to one: `instantiated`,
//! `initializationMode`, `stepComplete` = Step Mode, `terminated`; the shell's `error`
//! phase is the 3.0 state after an `fmi3Error` (getters, FMU states, reset and free only),
//! `fatal` the one after `fmi3Fatal`. Configuration, Event, Clock Activation and
//! Intermediate Update Mode are never entered (see `docs/fmi3.md`).

pub mod description;
mod exports;
pub mod ffi;
pub mod names;
pub mod package;

use crate::FmuInfo;

/// `fmi3Version`.
pub const VERSION: &str = "3.0";

/// The value reference of the independent variable `time` every FMI 3.0 description must
/// declare (FMI 3.0 §2.4.7.4): the first one after the variable table.
pub const fn time_value_reference(info: &FmuInfo) -> u32 {
    info.variables.len() as u32
}

/// The platform tuple of the binary folder (FMI 3.0 §2.5.1.4).
pub const PLATFORM_TUPLE: &str = if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
    "x86_64-linux"
} else if cfg!(all(target_arch = "aarch64", target_os = "linux")) {
    "aarch64-linux"
} else if cfg!(all(target_arch = "x86_64", target_os = "windows")) {
    "x86_64-windows"
} else if cfg!(all(target_arch = "x86_64", target_os = "macos")) {
    "x86_64-darwin"
} else if cfg!(all(target_arch = "aarch64", target_os = "macos")) {
    "aarch64-darwin"
} else {
    "unknown"
};

#[cfg(all(test, target_arch = "x86_64", target_os = "linux"))]
mod tests;
