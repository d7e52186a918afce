//! [`export_fmi2!`](crate::export_fmi2): the `#[no_mangle] extern "C"` names
//! of the FMI 2.0 Co-Simulation API, expanded in a model's `cdylib`.
//!
//! A macro is the one way to give a generic implementation unmangled C
//! names in another crate: each generated function is a single forward to
//! its generic counterpart in [`crate::ffi`], where all the checking is.

/// Exports the FMI 2.0 common and Co-Simulation functions for a [`Model`](crate::Model).
///
/// Invoke it once, in the crate that builds the FMU's shared library, inside
/// a module of its own:
///
/// ```ignore
/// pub mod fmi {
///     fmi2_export::export_fmi2!(crate::MyModel);
/// }
/// ```
///
/// The module then holds the 34 `fmi2…` functions and re-exports
/// [`types`](crate::types), so Rust tests can call them in-process.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        pub use $crate::types;

        /// `fmi2GetTypesPlatform`: `"default"`.
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::os::raw::c_char {
            $crate::ffi::fmi2GetTypesPlatform()
        }

        /// `fmi2GetVersion`: `"2.0"`.
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::os::raw::c_char {
            $crate::ffi::fmi2GetVersion()
        }

        $crate::__forward_fmi2! { $model;
            fmi2SetDebugLogging(c: $crate::types::fmi2Component, loggingOn: $crate::types::fmi2Boolean, nCategories: usize, categories: *const $crate::types::fmi2String) -> $crate::types::fmi2Status;
            fmi2Instantiate(instanceName: $crate::types::fmi2String, fmuType: $crate::types::fmi2Type, fmuGUID: $crate::types::fmi2String, fmuResourceLocation: $crate::types::fmi2String, functions: *const $crate::types::fmi2CallbackFunctions, visible: $crate::types::fmi2Boolean, loggingOn: $crate::types::fmi2Boolean) -> $crate::types::fmi2Component;
            fmi2FreeInstance(c: $crate::types::fmi2Component) -> ();
            fmi2SetupExperiment(c: $crate::types::fmi2Component, toleranceDefined: $crate::types::fmi2Boolean, tolerance: $crate::types::fmi2Real, startTime: $crate::types::fmi2Real, stopTimeDefined: $crate::types::fmi2Boolean, stopTime: $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2EnterInitializationMode(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status;
            fmi2ExitInitializationMode(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status;
            fmi2Terminate(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status;
            fmi2Reset(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status;
            fmi2GetReal(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *mut $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2GetInteger(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *mut $crate::types::fmi2Integer) -> $crate::types::fmi2Status;
            fmi2GetBoolean(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *mut $crate::types::fmi2Boolean) -> $crate::types::fmi2Status;
            fmi2GetString(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *mut $crate::types::fmi2String) -> $crate::types::fmi2Status;
            fmi2SetReal(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *const $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2SetInteger(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *const $crate::types::fmi2Integer) -> $crate::types::fmi2Status;
            fmi2SetBoolean(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *const $crate::types::fmi2Boolean) -> $crate::types::fmi2Status;
            fmi2SetString(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *const $crate::types::fmi2String) -> $crate::types::fmi2Status;
            fmi2GetFMUstate(c: $crate::types::fmi2Component, FMUstate: *mut $crate::types::fmi2FMUstate) -> $crate::types::fmi2Status;
            fmi2SetFMUstate(c: $crate::types::fmi2Component, FMUstate: $crate::types::fmi2FMUstate) -> $crate::types::fmi2Status;
            fmi2FreeFMUstate(c: $crate::types::fmi2Component, FMUstate: *mut $crate::types::fmi2FMUstate) -> $crate::types::fmi2Status;
            fmi2SerializedFMUstateSize(c: $crate::types::fmi2Component, FMUstate: $crate::types::fmi2FMUstate, size: *mut usize) -> $crate::types::fmi2Status;
            fmi2SerializeFMUstate(c: $crate::types::fmi2Component, FMUstate: $crate::types::fmi2FMUstate, serializedState: *mut $crate::types::fmi2Byte, size: usize) -> $crate::types::fmi2Status;
            fmi2DeSerializeFMUstate(c: $crate::types::fmi2Component, serializedState: *const $crate::types::fmi2Byte, size: usize, FMUstate: *mut $crate::types::fmi2FMUstate) -> $crate::types::fmi2Status;
            fmi2GetDirectionalDerivative(c: $crate::types::fmi2Component, vUnknown_ref: *const $crate::types::fmi2ValueReference, nUnknown: usize, vKnown_ref: *const $crate::types::fmi2ValueReference, nKnown: usize, dvKnown: *const $crate::types::fmi2Real, dvUnknown: *mut $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2SetRealInputDerivatives(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, order: *const $crate::types::fmi2Integer, value: *const $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2GetRealOutputDerivatives(c: $crate::types::fmi2Component, vr: *const $crate::types::fmi2ValueReference, nvr: usize, order: *const $crate::types::fmi2Integer, value: *mut $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2DoStep(c: $crate::types::fmi2Component, currentCommunicationPoint: $crate::types::fmi2Real, communicationStepSize: $crate::types::fmi2Real, noSetFMUStatePriorToCurrentPoint: $crate::types::fmi2Boolean) -> $crate::types::fmi2Status;
            fmi2CancelStep(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status;
            fmi2GetStatus(c: $crate::types::fmi2Component, s: $crate::types::fmi2StatusKind, value: *mut $crate::types::fmi2Status) -> $crate::types::fmi2Status;
            fmi2GetRealStatus(c: $crate::types::fmi2Component, s: $crate::types::fmi2StatusKind, value: *mut $crate::types::fmi2Real) -> $crate::types::fmi2Status;
            fmi2GetIntegerStatus(c: $crate::types::fmi2Component, s: $crate::types::fmi2StatusKind, value: *mut $crate::types::fmi2Integer) -> $crate::types::fmi2Status;
            fmi2GetBooleanStatus(c: $crate::types::fmi2Component, s: $crate::types::fmi2StatusKind, value: *mut $crate::types::fmi2Boolean) -> $crate::types::fmi2Status;
            fmi2GetStringStatus(c: $crate::types::fmi2Component, s: $crate::types::fmi2StatusKind, value: *mut $crate::types::fmi2String) -> $crate::types::fmi2Status;
        }
    };
}

/// One `#[no_mangle] extern "C"` forward per listed function (used by
/// [`export_fmi2!`](crate::export_fmi2)).
#[doc(hidden)]
#[macro_export]
macro_rules! __forward_fmi2 {
    ($model:ty; $( $name:ident ( $($arg:ident : $ty:ty),* ) -> $ret:ty ; )*) => {
        $(
            #[doc = concat!(" `", stringify!($name), "` (FMI 2.0): see `fmi2_export::ffi::", stringify!($name), "`.")]
            ///
            /// # Safety
            /// The FMI 2.0 contract of this function (valid or NULL
            /// pointers, arrays as long as announced, one thread per instance).
            #[no_mangle]
            #[allow(non_snake_case)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                // SAFETY: the arguments are passed on unchanged, under the
                // same FMI 2.0 contract that the generic function requires.
                unsafe { $crate::ffi::$name::<$model>($($arg),*) }
            }
        )*
    };
}
