//! [`export_fmi2!`](crate::export_fmi2): the `#[no_mangle] extern "C"` names
//! of the FMI 2.0 Co-Simulation API, expanded in a model's `cdylib`.
//!
//! A macro is the one way to give a generic implementation unmangled C
//! names in another crate: each generated function is a single forward to
//! its generic counterpart in [`crate::fmi2::ffi`], where all the checking is.

/// Exports the FMI 2.0 common, Co-Simulation and Model Exchange functions for a [`Model`](crate::Model).
///
/// Invoke it once, in the crate that builds the FMU's shared library, inside
/// a module of its own:
///
/// ```ignore
/// pub mod fmi {
///     fmi_export::export_fmi2!(crate::MyModel);
/// }
/// ```
///
/// The module then holds the 44 `fmi2…` functions (a model without Model
/// Exchange refuses its functions and its instantiation) and re-exports
/// [`types`](crate::fmi2::types), so Rust tests can call them in-process.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        pub use $crate::fmi2::types;

        /// `fmi2GetTypesPlatform`: `"default"`.
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::os::raw::c_char {
            $crate::fmi2::ffi::fmi2GetTypesPlatform()
        }

        /// `fmi2GetVersion`: `"2.0"`.
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::os::raw::c_char {
            $crate::fmi2::ffi::fmi2GetVersion()
        }

        $crate::__forward_fmi2! { $model;
            fmi2SetDebugLogging(c: $crate::fmi2::types::fmi2Component, loggingOn: $crate::fmi2::types::fmi2Boolean, nCategories: usize, categories: *const $crate::fmi2::types::fmi2String) -> $crate::fmi2::types::fmi2Status;
            fmi2Instantiate(instanceName: $crate::fmi2::types::fmi2String, fmuType: $crate::fmi2::types::fmi2Type, fmuGUID: $crate::fmi2::types::fmi2String, fmuResourceLocation: $crate::fmi2::types::fmi2String, functions: *const $crate::fmi2::types::fmi2CallbackFunctions, visible: $crate::fmi2::types::fmi2Boolean, loggingOn: $crate::fmi2::types::fmi2Boolean) -> $crate::fmi2::types::fmi2Component;
            fmi2FreeInstance(c: $crate::fmi2::types::fmi2Component) -> ();
            fmi2SetupExperiment(c: $crate::fmi2::types::fmi2Component, toleranceDefined: $crate::fmi2::types::fmi2Boolean, tolerance: $crate::fmi2::types::fmi2Real, startTime: $crate::fmi2::types::fmi2Real, stopTimeDefined: $crate::fmi2::types::fmi2Boolean, stopTime: $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2EnterInitializationMode(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2ExitInitializationMode(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2Terminate(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2Reset(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2GetReal(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *mut $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2GetInteger(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *mut $crate::fmi2::types::fmi2Integer) -> $crate::fmi2::types::fmi2Status;
            fmi2GetBoolean(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *mut $crate::fmi2::types::fmi2Boolean) -> $crate::fmi2::types::fmi2Status;
            fmi2GetString(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *mut $crate::fmi2::types::fmi2String) -> $crate::fmi2::types::fmi2Status;
            fmi2SetReal(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *const $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2SetInteger(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *const $crate::fmi2::types::fmi2Integer) -> $crate::fmi2::types::fmi2Status;
            fmi2SetBoolean(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *const $crate::fmi2::types::fmi2Boolean) -> $crate::fmi2::types::fmi2Status;
            fmi2SetString(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, value: *const $crate::fmi2::types::fmi2String) -> $crate::fmi2::types::fmi2Status;
            fmi2GetFMUstate(c: $crate::fmi2::types::fmi2Component, FMUstate: *mut $crate::fmi2::types::fmi2FMUstate) -> $crate::fmi2::types::fmi2Status;
            fmi2SetFMUstate(c: $crate::fmi2::types::fmi2Component, FMUstate: $crate::fmi2::types::fmi2FMUstate) -> $crate::fmi2::types::fmi2Status;
            fmi2FreeFMUstate(c: $crate::fmi2::types::fmi2Component, FMUstate: *mut $crate::fmi2::types::fmi2FMUstate) -> $crate::fmi2::types::fmi2Status;
            fmi2SerializedFMUstateSize(c: $crate::fmi2::types::fmi2Component, FMUstate: $crate::fmi2::types::fmi2FMUstate, size: *mut usize) -> $crate::fmi2::types::fmi2Status;
            fmi2SerializeFMUstate(c: $crate::fmi2::types::fmi2Component, FMUstate: $crate::fmi2::types::fmi2FMUstate, serializedState: *mut $crate::fmi2::types::fmi2Byte, size: usize) -> $crate::fmi2::types::fmi2Status;
            fmi2DeSerializeFMUstate(c: $crate::fmi2::types::fmi2Component, serializedState: *const $crate::fmi2::types::fmi2Byte, size: usize, FMUstate: *mut $crate::fmi2::types::fmi2FMUstate) -> $crate::fmi2::types::fmi2Status;
            fmi2GetDirectionalDerivative(c: $crate::fmi2::types::fmi2Component, vUnknown_ref: *const $crate::fmi2::types::fmi2ValueReference, nUnknown: usize, vKnown_ref: *const $crate::fmi2::types::fmi2ValueReference, nKnown: usize, dvKnown: *const $crate::fmi2::types::fmi2Real, dvUnknown: *mut $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2SetRealInputDerivatives(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, order: *const $crate::fmi2::types::fmi2Integer, value: *const $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2GetRealOutputDerivatives(c: $crate::fmi2::types::fmi2Component, vr: *const $crate::fmi2::types::fmi2ValueReference, nvr: usize, order: *const $crate::fmi2::types::fmi2Integer, value: *mut $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2DoStep(c: $crate::fmi2::types::fmi2Component, currentCommunicationPoint: $crate::fmi2::types::fmi2Real, communicationStepSize: $crate::fmi2::types::fmi2Real, noSetFMUStatePriorToCurrentPoint: $crate::fmi2::types::fmi2Boolean) -> $crate::fmi2::types::fmi2Status;
            fmi2CancelStep(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2GetStatus(c: $crate::fmi2::types::fmi2Component, s: $crate::fmi2::types::fmi2StatusKind, value: *mut $crate::fmi2::types::fmi2Status) -> $crate::fmi2::types::fmi2Status;
            fmi2GetRealStatus(c: $crate::fmi2::types::fmi2Component, s: $crate::fmi2::types::fmi2StatusKind, value: *mut $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2GetIntegerStatus(c: $crate::fmi2::types::fmi2Component, s: $crate::fmi2::types::fmi2StatusKind, value: *mut $crate::fmi2::types::fmi2Integer) -> $crate::fmi2::types::fmi2Status;
            fmi2GetBooleanStatus(c: $crate::fmi2::types::fmi2Component, s: $crate::fmi2::types::fmi2StatusKind, value: *mut $crate::fmi2::types::fmi2Boolean) -> $crate::fmi2::types::fmi2Status;
            fmi2GetStringStatus(c: $crate::fmi2::types::fmi2Component, s: $crate::fmi2::types::fmi2StatusKind, value: *mut $crate::fmi2::types::fmi2String) -> $crate::fmi2::types::fmi2Status;
            fmi2EnterEventMode(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2NewDiscreteStates(c: $crate::fmi2::types::fmi2Component, eventInfo: *mut $crate::fmi2::types::fmi2EventInfo) -> $crate::fmi2::types::fmi2Status;
            fmi2EnterContinuousTimeMode(c: $crate::fmi2::types::fmi2Component) -> $crate::fmi2::types::fmi2Status;
            fmi2CompletedIntegratorStep(c: $crate::fmi2::types::fmi2Component, noSetFMUStatePriorToCurrentPoint: $crate::fmi2::types::fmi2Boolean, enterEventMode: *mut $crate::fmi2::types::fmi2Boolean, terminateSimulation: *mut $crate::fmi2::types::fmi2Boolean) -> $crate::fmi2::types::fmi2Status;
            fmi2SetTime(c: $crate::fmi2::types::fmi2Component, time: $crate::fmi2::types::fmi2Real) -> $crate::fmi2::types::fmi2Status;
            fmi2SetContinuousStates(c: $crate::fmi2::types::fmi2Component, x: *const $crate::fmi2::types::fmi2Real, nx: usize) -> $crate::fmi2::types::fmi2Status;
            fmi2GetEventIndicators(c: $crate::fmi2::types::fmi2Component, eventIndicators: *mut $crate::fmi2::types::fmi2Real, ni: usize) -> $crate::fmi2::types::fmi2Status;
            fmi2GetContinuousStates(c: $crate::fmi2::types::fmi2Component, x: *mut $crate::fmi2::types::fmi2Real, nx: usize) -> $crate::fmi2::types::fmi2Status;
            fmi2GetDerivatives(c: $crate::fmi2::types::fmi2Component, derivatives: *mut $crate::fmi2::types::fmi2Real, nx: usize) -> $crate::fmi2::types::fmi2Status;
            fmi2GetNominalsOfContinuousStates(c: $crate::fmi2::types::fmi2Component, x_nominal: *mut $crate::fmi2::types::fmi2Real, nx: usize) -> $crate::fmi2::types::fmi2Status;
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
            #[doc = concat!(" `", stringify!($name), "` (FMI 2.0): see `fmi_export::fmi2::ffi::", stringify!($name), "`.")]
            ///
            /// # Safety
            /// The FMI 2.0 contract of this function (valid or NULL
            /// pointers, arrays as long as announced, one thread per instance).
            #[no_mangle]
            #[allow(non_snake_case)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                // SAFETY: the arguments are passed on unchanged, under the
                // same FMI 2.0 contract that the generic function requires.
                unsafe { $crate::fmi2::ffi::$name::<$model>($($arg),*) }
            }
        )*
    };
}
