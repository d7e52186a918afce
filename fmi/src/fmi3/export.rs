//! [`export_fmi3!`](crate::export_fmi3): the `#[no_mangle] extern "C"` names
//! of the FMI 3.0 API (Model Exchange, Co-Simulation and the refusals of
//! what does not apply), expanded in a model's `cdylib`.
//!
//! As for FMI 2.0, each generated function is a single forward to its
//! generic counterpart in [`crate::fmi3::ffi`], where all the checking is.

/// Exports every FMI 3.0 function for a [`Model`](crate::Model).
///
/// Invoke it once, in the crate that builds the FMU's shared library, inside
/// a module of its own (it may sit beside [`export_fmi2!`](crate::export_fmi2)'s
/// module: the names differ, so one library serves both versions):
///
/// ```ignore
/// pub mod fmi3 {
///     fmi_export::export_fmi3!(crate::MyModel);
/// }
/// ```
///
/// The module then holds the 75 `fmi3…` functions and re-exports
/// [`types`](crate::fmi3::types), so Rust tests can call them in-process.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        pub use $crate::fmi3::types;

        /// `fmi3GetVersion`: `"3.0"`.
        #[no_mangle]
        pub extern "C" fn fmi3GetVersion() -> *const ::std::os::raw::c_char {
            $crate::fmi3::ffi::fmi3GetVersion()
        }

        $crate::__forward_fmi3! { $model;
            fmi3SetDebugLogging(instance: $crate::fmi3::types::fmi3Instance, loggingOn: $crate::fmi3::types::fmi3Boolean, nCategories: usize, categories: *const $crate::fmi3::types::fmi3String) -> $crate::fmi3::types::fmi3Status;
            fmi3InstantiateModelExchange(instanceName: $crate::fmi3::types::fmi3String, instantiationToken: $crate::fmi3::types::fmi3String, resourcePath: $crate::fmi3::types::fmi3String, visible: $crate::fmi3::types::fmi3Boolean, loggingOn: $crate::fmi3::types::fmi3Boolean, instanceEnvironment: $crate::fmi3::types::fmi3InstanceEnvironment, logMessage: $crate::fmi3::types::fmi3LogMessageCallback) -> $crate::fmi3::types::fmi3Instance;
            fmi3InstantiateCoSimulation(instanceName: $crate::fmi3::types::fmi3String, instantiationToken: $crate::fmi3::types::fmi3String, resourcePath: $crate::fmi3::types::fmi3String, visible: $crate::fmi3::types::fmi3Boolean, loggingOn: $crate::fmi3::types::fmi3Boolean, eventModeUsed: $crate::fmi3::types::fmi3Boolean, earlyReturnAllowed: $crate::fmi3::types::fmi3Boolean, requiredIntermediateVariables: *const $crate::fmi3::types::fmi3ValueReference, nRequiredIntermediateVariables: usize, instanceEnvironment: $crate::fmi3::types::fmi3InstanceEnvironment, logMessage: $crate::fmi3::types::fmi3LogMessageCallback, intermediateUpdate: $crate::fmi3::types::fmi3IntermediateUpdateCallback) -> $crate::fmi3::types::fmi3Instance;
            fmi3InstantiateScheduledExecution(instanceName: $crate::fmi3::types::fmi3String, instantiationToken: $crate::fmi3::types::fmi3String, resourcePath: $crate::fmi3::types::fmi3String, visible: $crate::fmi3::types::fmi3Boolean, loggingOn: $crate::fmi3::types::fmi3Boolean, instanceEnvironment: $crate::fmi3::types::fmi3InstanceEnvironment, logMessage: $crate::fmi3::types::fmi3LogMessageCallback, clockUpdate: $crate::fmi3::types::fmi3ClockUpdateCallback, lockPreemption: $crate::fmi3::types::fmi3LockPreemptionCallback, unlockPreemption: $crate::fmi3::types::fmi3UnlockPreemptionCallback) -> $crate::fmi3::types::fmi3Instance;
            fmi3FreeInstance(instance: $crate::fmi3::types::fmi3Instance) -> ();
            fmi3EnterInitializationMode(instance: $crate::fmi3::types::fmi3Instance, toleranceDefined: $crate::fmi3::types::fmi3Boolean, tolerance: $crate::fmi3::types::fmi3Float64, startTime: $crate::fmi3::types::fmi3Float64, stopTimeDefined: $crate::fmi3::types::fmi3Boolean, stopTime: $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3ExitInitializationMode(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3EnterEventMode(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3Terminate(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3Reset(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3GetFloat32(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Float32, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetFloat64(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Float64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetInt8(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Int8, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetUInt8(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3UInt8, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetInt16(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Int16, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetUInt16(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3UInt16, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetInt32(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Int32, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetUInt32(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3UInt32, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetInt64(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Int64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetUInt64(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3UInt64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetBoolean(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Boolean, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetString(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3String, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetBinary(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut $crate::fmi3::types::fmi3Binary, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetClock(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *mut $crate::fmi3::types::fmi3Clock) -> $crate::fmi3::types::fmi3Status;
            fmi3SetFloat32(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Float32, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetFloat64(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Float64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetInt8(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Int8, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetUInt8(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3UInt8, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetInt16(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Int16, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetUInt16(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3UInt16, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetInt32(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Int32, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetUInt32(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3UInt32, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetInt64(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Int64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetUInt64(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3UInt64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetBoolean(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Boolean, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetString(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3String, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetBinary(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const $crate::fmi3::types::fmi3Binary, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SetClock(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, values: *const $crate::fmi3::types::fmi3Clock) -> $crate::fmi3::types::fmi3Status;
            fmi3GetNumberOfVariableDependencies(instance: $crate::fmi3::types::fmi3Instance, valueReference: $crate::fmi3::types::fmi3ValueReference, nDependencies: *mut usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetVariableDependencies(instance: $crate::fmi3::types::fmi3Instance, dependent: $crate::fmi3::types::fmi3ValueReference, elementIndicesOfDependent: *mut usize, independents: *mut $crate::fmi3::types::fmi3ValueReference, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut $crate::fmi3::types::fmi3DependencyKind, nDependencies: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetFMUState(instance: $crate::fmi3::types::fmi3Instance, FMUState: *mut $crate::fmi3::types::fmi3FMUState) -> $crate::fmi3::types::fmi3Status;
            fmi3SetFMUState(instance: $crate::fmi3::types::fmi3Instance, FMUState: $crate::fmi3::types::fmi3FMUState) -> $crate::fmi3::types::fmi3Status;
            fmi3FreeFMUState(instance: $crate::fmi3::types::fmi3Instance, FMUState: *mut $crate::fmi3::types::fmi3FMUState) -> $crate::fmi3::types::fmi3Status;
            fmi3SerializedFMUStateSize(instance: $crate::fmi3::types::fmi3Instance, FMUState: $crate::fmi3::types::fmi3FMUState, size: *mut usize) -> $crate::fmi3::types::fmi3Status;
            fmi3SerializeFMUState(instance: $crate::fmi3::types::fmi3Instance, FMUState: $crate::fmi3::types::fmi3FMUState, serializedState: *mut $crate::fmi3::types::fmi3Byte, size: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3DeserializeFMUState(instance: $crate::fmi3::types::fmi3Instance, serializedState: *const $crate::fmi3::types::fmi3Byte, size: usize, FMUState: *mut $crate::fmi3::types::fmi3FMUState) -> $crate::fmi3::types::fmi3Status;
            fmi3GetDirectionalDerivative(instance: $crate::fmi3::types::fmi3Instance, unknowns: *const $crate::fmi3::types::fmi3ValueReference, nUnknowns: usize, knowns: *const $crate::fmi3::types::fmi3ValueReference, nKnowns: usize, seed: *const $crate::fmi3::types::fmi3Float64, nSeed: usize, sensitivity: *mut $crate::fmi3::types::fmi3Float64, nSensitivity: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetAdjointDerivative(instance: $crate::fmi3::types::fmi3Instance, unknowns: *const $crate::fmi3::types::fmi3ValueReference, nUnknowns: usize, knowns: *const $crate::fmi3::types::fmi3ValueReference, nKnowns: usize, seed: *const $crate::fmi3::types::fmi3Float64, nSeed: usize, sensitivity: *mut $crate::fmi3::types::fmi3Float64, nSensitivity: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3EnterConfigurationMode(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3ExitConfigurationMode(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3GetIntervalDecimal(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, intervals: *mut $crate::fmi3::types::fmi3Float64, qualifiers: *mut $crate::fmi3::types::fmi3IntervalQualifier) -> $crate::fmi3::types::fmi3Status;
            fmi3GetIntervalFraction(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, counters: *mut $crate::fmi3::types::fmi3UInt64, resolutions: *mut $crate::fmi3::types::fmi3UInt64, qualifiers: *mut $crate::fmi3::types::fmi3IntervalQualifier) -> $crate::fmi3::types::fmi3Status;
            fmi3GetShiftDecimal(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, shifts: *mut $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3GetShiftFraction(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, counters: *mut $crate::fmi3::types::fmi3UInt64, resolutions: *mut $crate::fmi3::types::fmi3UInt64) -> $crate::fmi3::types::fmi3Status;
            fmi3SetIntervalDecimal(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, intervals: *const $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3SetIntervalFraction(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, counters: *const $crate::fmi3::types::fmi3UInt64, resolutions: *const $crate::fmi3::types::fmi3UInt64) -> $crate::fmi3::types::fmi3Status;
            fmi3SetShiftDecimal(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, shifts: *const $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3SetShiftFraction(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, counters: *const $crate::fmi3::types::fmi3UInt64, resolutions: *const $crate::fmi3::types::fmi3UInt64) -> $crate::fmi3::types::fmi3Status;
            fmi3EvaluateDiscreteStates(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3UpdateDiscreteStates(instance: $crate::fmi3::types::fmi3Instance, discreteStatesNeedUpdate: *mut $crate::fmi3::types::fmi3Boolean, terminateSimulation: *mut $crate::fmi3::types::fmi3Boolean, nominalsOfContinuousStatesChanged: *mut $crate::fmi3::types::fmi3Boolean, valuesOfContinuousStatesChanged: *mut $crate::fmi3::types::fmi3Boolean, nextEventTimeDefined: *mut $crate::fmi3::types::fmi3Boolean, nextEventTime: *mut $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3EnterContinuousTimeMode(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3CompletedIntegratorStep(instance: $crate::fmi3::types::fmi3Instance, noSetFMUStatePriorToCurrentPoint: $crate::fmi3::types::fmi3Boolean, enterEventMode: *mut $crate::fmi3::types::fmi3Boolean, terminateSimulation: *mut $crate::fmi3::types::fmi3Boolean) -> $crate::fmi3::types::fmi3Status;
            fmi3SetTime(instance: $crate::fmi3::types::fmi3Instance, time: $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3SetContinuousStates(instance: $crate::fmi3::types::fmi3Instance, continuousStates: *const $crate::fmi3::types::fmi3Float64, nContinuousStates: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetContinuousStateDerivatives(instance: $crate::fmi3::types::fmi3Instance, derivatives: *mut $crate::fmi3::types::fmi3Float64, nContinuousStates: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetEventIndicators(instance: $crate::fmi3::types::fmi3Instance, eventIndicators: *mut $crate::fmi3::types::fmi3Float64, nEventIndicators: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetContinuousStates(instance: $crate::fmi3::types::fmi3Instance, continuousStates: *mut $crate::fmi3::types::fmi3Float64, nContinuousStates: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetNominalsOfContinuousStates(instance: $crate::fmi3::types::fmi3Instance, nominals: *mut $crate::fmi3::types::fmi3Float64, nContinuousStates: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetNumberOfEventIndicators(instance: $crate::fmi3::types::fmi3Instance, nEventIndicators: *mut usize) -> $crate::fmi3::types::fmi3Status;
            fmi3GetNumberOfContinuousStates(instance: $crate::fmi3::types::fmi3Instance, nContinuousStates: *mut usize) -> $crate::fmi3::types::fmi3Status;
            fmi3EnterStepMode(instance: $crate::fmi3::types::fmi3Instance) -> $crate::fmi3::types::fmi3Status;
            fmi3GetOutputDerivatives(instance: $crate::fmi3::types::fmi3Instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference, nValueReferences: usize, orders: *const $crate::fmi3::types::fmi3Int32, values: *mut $crate::fmi3::types::fmi3Float64, nValues: usize) -> $crate::fmi3::types::fmi3Status;
            fmi3DoStep(instance: $crate::fmi3::types::fmi3Instance, currentCommunicationPoint: $crate::fmi3::types::fmi3Float64, communicationStepSize: $crate::fmi3::types::fmi3Float64, noSetFMUStatePriorToCurrentPoint: $crate::fmi3::types::fmi3Boolean, eventHandlingNeeded: *mut $crate::fmi3::types::fmi3Boolean, terminateSimulation: *mut $crate::fmi3::types::fmi3Boolean, earlyReturn: *mut $crate::fmi3::types::fmi3Boolean, lastSuccessfulTime: *mut $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
            fmi3ActivateModelPartition(instance: $crate::fmi3::types::fmi3Instance, clockReference: $crate::fmi3::types::fmi3ValueReference, activationTime: $crate::fmi3::types::fmi3Float64) -> $crate::fmi3::types::fmi3Status;
        }
    };
}

/// One `#[no_mangle] extern "C"` forward per listed function (used by
/// [`export_fmi3!`](crate::export_fmi3)).
#[doc(hidden)]
#[macro_export]
macro_rules! __forward_fmi3 {
    ($model:ty; $( $name:ident ( $($arg:ident : $ty:ty),* ) -> $ret:ty ; )*) => {
        $(
            #[doc = concat!(" `", stringify!($name), "` (FMI 3.0): see `fmi_export::fmi3::ffi::", stringify!($name), "`.")]
            ///
            /// # Safety
            /// The FMI 3.0 contract of this function (valid or NULL
            /// pointers, arrays as long as announced, one thread per instance).
            #[no_mangle]
            #[allow(non_snake_case, clippy::too_many_arguments)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                // SAFETY: the arguments are passed on unchanged, under the
                // same FMI 3.0 contract that the generic function requires.
                unsafe { $crate::fmi3::ffi::$name::<$model>($($arg),*) }
            }
        )*
    };
}
