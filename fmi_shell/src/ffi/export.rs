//! [`export_fmu!`](crate::export_fmu): the `#[no_mangle]` FMI 2.0 functions of one FMU, each a
//! one-line call into the generic functions of [`crate::ffi`].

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
