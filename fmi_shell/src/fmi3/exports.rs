//! [`export_fmi3!`](crate::export_fmi3): the `#[no_mangle]` FMI 3.0 functions of one FMU.

/// Emits every function of the FMI 3.0 API (`fmi3Functions.h`) for the model type
/// `$model`: co-simulation implemented over the shell's instance, the rest refused with a
/// message. Use it once per FMU crate, next to `export_fmu!`:
/// `fmi_shell::export_fmi3!(MyModel);` — one cdylib then serves FMI 2.0 and FMI 3.0.
#[macro_export]
macro_rules! export_fmi3 {
    (@absent $name:ident $ty:ty: $get:ident, $set:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: *mut c_void, vr: *const u32, n_vr: usize, _v: *mut $ty, n_v: usize) -> c_int {
            unsafe { ffi::absent_type::<M>(c, stringify!($get), stringify!($name), false, vr, n_vr, n_v) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: *mut c_void, vr: *const u32, n_vr: usize, _v: *const $ty, n_v: usize) -> c_int {
            unsafe { ffi::absent_type::<M>(c, stringify!($set), stringify!($name), true, vr, n_vr, n_v) }
        }
    };
    (@refused $name:ident($($arg:ident: $ty:ty),*) => $why:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> c_int {
            unsafe { ffi::refuse::<M>(c, stringify!($name), $why) }
        }
    };
    ($model:ty) => {
        #[allow(clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod fmi3_exports {
            use super::*;
            use std::ffi::{c_char, c_int, c_void};
            use $crate::fmi3::ffi::{self, Fmi3Boolean};
            use $crate::instance::Instance;
            use $crate::logger::Fmi3LogMessage;
            type M = $model;
            type Instance3 = *mut c_void;

            const NO_EVENT_MODE: &str = "hasEventMode is false: this FMU never needs Event Mode";
            const NO_CLOCKS: &str = "this FMU has no clocks";
            const CO_SIMULATION_ONLY: &str = "Model Exchange function: this FMU is co-simulation only";
            const NO_CONFIGURATION: &str = "this FMU has no structural parameters (no Configuration Mode)";

            // Inquire version numbers and set debug logging

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                ffi::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Instance3,
                on: Fmi3Boolean,
                n: usize,
                categories: *const *const c_char,
            ) -> c_int {
                unsafe { $crate::ffi::set_debug_logging::<M>(c, c_int::from(on != 0), n, categories) }
            }

            // Creation and destruction of FMU instances

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: *const c_char,
                _token: *const c_char,
                _resources: *const c_char,
                _visible: Fmi3Boolean,
                _logging_on: Fmi3Boolean,
                env: *mut c_void,
                log: Option<Fmi3LogMessage>,
            ) -> Instance3 {
                unsafe { ffi::refuse_instantiation::<M>("fmi3InstantiateModelExchange", name, env, log) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: *const c_char,
                token: *const c_char,
                resources: *const c_char,
                visible: Fmi3Boolean,
                logging_on: Fmi3Boolean,
                event_mode_used: Fmi3Boolean,
                early_return_allowed: Fmi3Boolean,
                required: *const u32,
                n_required: usize,
                env: *mut c_void,
                log: Option<Fmi3LogMessage>,
                _intermediate_update: *const c_void,
            ) -> Instance3 {
                unsafe {
                    ffi::instantiate_co_simulation::<M>(
                        name,
                        token,
                        resources,
                        visible,
                        logging_on,
                        event_mode_used,
                        early_return_allowed,
                        required,
                        n_required,
                        env,
                        log,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: *const c_char,
                _token: *const c_char,
                _resources: *const c_char,
                _visible: Fmi3Boolean,
                _logging_on: Fmi3Boolean,
                env: *mut c_void,
                log: Option<Fmi3LogMessage>,
                _clock_update: *const c_void,
                _lock_preemption: *const c_void,
                _unlock_preemption: *const c_void,
            ) -> Instance3 {
                unsafe { ffi::refuse_instantiation::<M>("fmi3InstantiateScheduledExecution", name, env, log) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Instance3) {
                unsafe { $crate::ffi::free_instance::<M>(c) }
            }

            // Enter and exit initialization mode, enter event mode, terminate and reset

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Instance3,
                tol_defined: Fmi3Boolean,
                tol: f64,
                start: f64,
                stop_defined: Fmi3Boolean,
                stop: f64,
            ) -> c_int {
                unsafe { ffi::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Instance3) -> c_int {
                unsafe {
                    $crate::ffi::simple::<M>(c, "fmi3ExitInitializationMode", Instance::exit_initialization_mode)
                }
            }
            $crate::export_fmi3!(@refused fmi3EnterEventMode() => NO_EVENT_MODE);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: Instance3) -> c_int {
                unsafe { $crate::ffi::simple::<M>(c, "fmi3Terminate", Instance::terminate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: Instance3) -> c_int {
                unsafe { $crate::ffi::simple::<M>(c, "fmi3Reset", Instance::reset) }
            }

            // Getting and setting variable values

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *mut f64,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::get_float64::<M>(c, vr, n_vr, v, n_v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *mut i32,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::get::<M, i32>(c, "fmi3GetInt32", "Int32", vr, n_vr, v, n_v, Instance::get_integer) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *mut bool,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::get::<M, bool>(c, "fmi3GetBoolean", "Boolean", vr, n_vr, v, n_v, Instance::get_boolean) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *mut *const c_char,
                n_v: usize,
            ) -> c_int {
                unsafe {
                    ffi::get::<M, *const c_char>(c, "fmi3GetString", "String", vr, n_vr, v, n_v, Instance::get_string)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *const f64,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::set::<M, f64>(c, "fmi3SetFloat64", "Float64", vr, n_vr, v, n_v, Instance::set_real) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *const i32,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::set::<M, i32>(c, "fmi3SetInt32", "Int32", vr, n_vr, v, n_v, Instance::set_integer) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *const Fmi3Boolean,
                n_v: usize,
            ) -> c_int {
                unsafe {
                    ffi::set::<M, Fmi3Boolean>(c, "fmi3SetBoolean", "Boolean", vr, n_vr, v, n_v, ffi::set_boolean_bytes)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                v: *const *const c_char,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::set_string::<M>(c, vr, n_vr, v, n_v) }
            }

            // Types without variables: every value reference is a type error.
            $crate::export_fmi3!(@absent Float32 f32: fmi3GetFloat32, fmi3SetFloat32);
            $crate::export_fmi3!(@absent Int8 i8: fmi3GetInt8, fmi3SetInt8);
            $crate::export_fmi3!(@absent UInt8 u8: fmi3GetUInt8, fmi3SetUInt8);
            $crate::export_fmi3!(@absent Int16 i16: fmi3GetInt16, fmi3SetInt16);
            $crate::export_fmi3!(@absent UInt16 u16: fmi3GetUInt16, fmi3SetUInt16);
            $crate::export_fmi3!(@absent UInt32 u32: fmi3GetUInt32, fmi3SetUInt32);
            $crate::export_fmi3!(@absent Int64 i64: fmi3GetInt64, fmi3SetInt64);
            $crate::export_fmi3!(@absent UInt64 u64: fmi3GetUInt64, fmi3SetUInt64);

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                _sizes: *mut usize,
                _v: *mut *const u8,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::absent_type::<M>(c, "fmi3GetBinary", "Binary", false, vr, n_vr, n_v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: Instance3,
                vr: *const u32,
                n_vr: usize,
                _sizes: *const usize,
                _v: *const *const u8,
                n_v: usize,
            ) -> c_int {
                unsafe { ffi::absent_type::<M>(c, "fmi3SetBinary", "Binary", true, vr, n_vr, n_v) }
            }
            $crate::export_fmi3!(@refused fmi3GetClock(_vr: *const u32, _n_vr: usize, _v: *mut bool) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3SetClock(_vr: *const u32, _n_vr: usize, _v: *const Fmi3Boolean) => NO_CLOCKS);

            // Getting variable dependency information

            $crate::export_fmi3!(@refused fmi3GetNumberOfVariableDependencies(_vr: u32, _n: *mut usize) => "providesPerElementDependencies is false: the dependencies are the ModelStructure of \
                         modelDescription.xml");
            $crate::export_fmi3!(@refused fmi3GetVariableDependencies(_dependent: u32, _element_of_dependent: *mut usize, _independents: *mut u32, _element_of_independents: *mut usize, _kinds: *mut c_int, _n: usize) => "providesPerElementDependencies is false: the dependencies are the ModelStructure of \
                         modelDescription.xml");

            // Getting and setting the internal FMU state (the 2.0 implementation)

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: Instance3, s: *mut *mut c_void) -> c_int {
                unsafe { $crate::ffi::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Instance3, s: *mut c_void) -> c_int {
                unsafe { $crate::ffi::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Instance3, s: *mut *mut c_void) -> c_int {
                unsafe { $crate::ffi::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: Instance3,
                s: *mut c_void,
                size: *mut usize,
            ) -> c_int {
                unsafe { $crate::ffi::serialized_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: Instance3,
                s: *mut c_void,
                bytes: *mut u8,
                size: usize,
            ) -> c_int {
                unsafe { $crate::ffi::serialize::<M>(c, s, bytes.cast(), size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: Instance3,
                bytes: *const u8,
                size: usize,
                s: *mut *mut c_void,
            ) -> c_int {
                unsafe { $crate::ffi::deserialize::<M>(c, bytes.cast(), size, s) }
            }

            // Getting partial derivatives

            $crate::export_fmi3!(@refused fmi3GetDirectionalDerivative(_unknowns: *const u32, _n_unknowns: usize, _knowns: *const u32, _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize) => "providesDirectionalDerivatives is false");
            $crate::export_fmi3!(@refused fmi3GetAdjointDerivative(_unknowns: *const u32, _n_unknowns: usize, _knowns: *const u32, _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize) => "providesAdjointDerivatives is false");

            // Entering and exiting the Configuration or Reconfiguration Mode

            $crate::export_fmi3!(@refused fmi3EnterConfigurationMode() => NO_CONFIGURATION);
            $crate::export_fmi3!(@refused fmi3ExitConfigurationMode() => NO_CONFIGURATION);

            // Clock related functions

            $crate::export_fmi3!(@refused fmi3GetIntervalDecimal(_vr: *const u32, _n_vr: usize, _intervals: *mut f64, _qualifiers: *mut c_int) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3GetIntervalFraction(_vr: *const u32, _n_vr: usize, _counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut c_int) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3GetShiftDecimal(_vr: *const u32, _n_vr: usize, _shifts: *mut f64) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3GetShiftFraction(_vr: *const u32, _n_vr: usize, _counters: *mut u64, _resolutions: *mut u64) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3SetIntervalDecimal(_vr: *const u32, _n_vr: usize, _intervals: *const f64) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3SetIntervalFraction(_vr: *const u32, _n_vr: usize, _counters: *const u64, _resolutions: *const u64) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3SetShiftDecimal(_vr: *const u32, _n_vr: usize, _shifts: *const f64) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3SetShiftFraction(_vr: *const u32, _n_vr: usize, _counters: *const u64, _resolutions: *const u64) => NO_CLOCKS);
            $crate::export_fmi3!(@refused fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates is false");
            $crate::export_fmi3!(@refused fmi3UpdateDiscreteStates(_discrete_states_need_update: *mut bool, _terminate_simulation: *mut bool, _nominals_changed: *mut bool, _values_changed: *mut bool, _next_event_time_defined: *mut bool, _next_event_time: *mut f64) => NO_EVENT_MODE);

            // Functions for Model Exchange

            $crate::export_fmi3!(@refused fmi3EnterContinuousTimeMode() => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3CompletedIntegratorStep(_no_set_prior: Fmi3Boolean, _enter_event_mode: *mut bool, _terminate_simulation: *mut bool) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3SetTime(_time: f64) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3SetContinuousStates(_x: *const f64, _n: usize) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3GetContinuousStateDerivatives(_dx: *mut f64, _n: usize) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3GetEventIndicators(_z: *mut f64, _n: usize) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3GetContinuousStates(_x: *mut f64, _n: usize) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3GetNominalsOfContinuousStates(_x: *mut f64, _n: usize) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3GetNumberOfEventIndicators(_n: *mut usize) => CO_SIMULATION_ONLY);
            $crate::export_fmi3!(@refused fmi3GetNumberOfContinuousStates(_n: *mut usize) => CO_SIMULATION_ONLY);

            // Functions for Co-Simulation

            $crate::export_fmi3!(@refused fmi3EnterStepMode() => "hasEventMode is false: fmi3ExitInitializationMode enters Step Mode directly");
            $crate::export_fmi3!(@refused fmi3GetOutputDerivatives(_vr: *const u32, _n_vr: usize, _orders: *const i32, _v: *mut f64, _n_v: usize) => "maxOutputDerivativeOrder is 0");
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: Instance3,
                t: f64,
                h: f64,
                no_set_prior: Fmi3Boolean,
                event_handling_needed: *mut bool,
                terminate_simulation: *mut bool,
                early_return: *mut bool,
                last_successful_time: *mut f64,
            ) -> c_int {
                unsafe {
                    ffi::do_step::<M>(
                        c,
                        t,
                        h,
                        no_set_prior,
                        event_handling_needed,
                        terminate_simulation,
                        early_return,
                        last_successful_time,
                    )
                }
            }

            // Functions for Scheduled Execution

            $crate::export_fmi3!(@refused fmi3ActivateModelPartition(_clock: u32, _time: f64) => "this FMU is co-simulation only (no Scheduled Execution)");
        }
    };
}
