//! An FMU instance of either standard: [`Instance::new`] reads the unpacked FMU's
//! `fmiVersion` and instantiates it through [`crate::fmi2`] or [`crate::fmi3`]; the master
//! calls the same methods on both.

use crate::fmi2::LogBook;
use crate::model_description::UnpackedFmu;
use crate::{fmi2, fmi3};

/// One co-simulation instance, FMI 2.0 or FMI 3.0.
pub enum Instance {
    Fmi2(fmi2::Instance),
    Fmi3(fmi3::Instance),
}

/// Forwards a method to the instance of either standard.
macro_rules! forward {
    ($( $(#[$doc:meta])* fn $name:ident(&mut self $(, $arg:ident: $ty:ty)*) -> Result<(), String>; )*) => {
        $(
            $(#[$doc])*
            pub fn $name(&mut self $(, $arg: $ty)*) -> Result<(), String> {
                match self {
                    Instance::Fmi2(i) => i.$name($($arg),*),
                    Instance::Fmi3(i) => i.$name($($arg),*),
                }
            }
        )*
    };
}

impl Instance {
    /// Instantiates `fmu` for co-simulation through the API of its `fmiVersion`.
    pub fn new(fmu: &UnpackedFmu, name: &str, logging_on: bool) -> Result<Self, String> {
        if fmu.description.is_fmi3() {
            fmi3::Instance::new(fmu, name, logging_on).map(Instance::Fmi3)
        } else {
            fmi2::Instance::new(fmu, name, logging_on).map(Instance::Fmi2)
        }
    }

    /// The messages the FMU logged.
    pub fn log(&self) -> &LogBook {
        match self {
            Instance::Fmi2(i) => &i.log,
            Instance::Fmi3(i) => &i.log,
        }
    }

    /// The distinct warnings the FMU logged, prefixed with the instance name.
    pub fn warnings(&self) -> Vec<String> {
        match self {
            Instance::Fmi2(i) => i.warnings(),
            Instance::Fmi3(i) => i.warnings(),
        }
    }

    forward! {
        /// Start and stop time (FMI 3.0: passed on by `enter_initialization_mode`).
        fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), String>;
        fn enter_initialization_mode(&mut self) -> Result<(), String>;
        fn exit_initialization_mode(&mut self) -> Result<(), String>;
        fn terminate(&mut self) -> Result<(), String>;
        fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
        fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), String>;
        fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), String>;
        /// Booleans as 1 / 0.
        fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), String>;
        fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), String>;
        fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), String>;
        /// Booleans as non-zero / zero.
        fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), String>;
        fn set_string(&mut self, vr: u32, value: &str) -> Result<(), String>;
    }
}

/// The table of an FMU binary's entry points, for [`crate::fmi2`] and [`crate::fmi3`]:
/// `field: b"symbol" => fn type;` per entry point gives a `Functions` struct with one
/// function pointer per field and `Functions::load`, which resolves every symbol with
/// libloading (an error names the missing one).
macro_rules! fmi_functions {
    ($($field:ident : $symbol:literal => $ty:ty;)*) => {
        /// The entry points of one FMU binary.
        #[allow(non_snake_case)]
        struct Functions {
            $($field: $ty,)*
        }

        impl Functions {
            /// Resolves every entry point; an error names the missing one.
            fn load(lib: &libloading::Library, path: &str) -> Result<Self, String> {
                Ok(Functions {
                    $($field: {
                        // SAFETY: the symbol has the signature the FMI standard gives it,
                        // written in the table.
                        let sym: libloading::Symbol<$ty> = unsafe { lib.get($symbol) }
                            .map_err(|e| format!("{path}: missing {}: {e}", String::from_utf8_lossy($symbol)))?;
                        *sym
                    },)*
                })
            }
        }
    };
}
pub(crate) use fmi_functions;
