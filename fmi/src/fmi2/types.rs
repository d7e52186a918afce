//! The C types of the FMI 2.0 standard (`fmi2TypesPlatform.h`,
//! `fmi2FunctionTypes.h`), named exactly as there so that the header cbindgen
//! generates from our exports reads like the official one.
//!
//! Enumerations the importer passes *in* (`fmi2Type`, `fmi2StatusKind`) are
//! plain `c_int`s here: a Rust enum receiving an out-of-range value would be
//! undefined behaviour, so they are checked by value.
#![allow(non_camel_case_types, non_snake_case)]

use std::os::raw::{c_char, c_int, c_uint, c_void};

/// Pointer to an FMU instance.
pub type fmi2Component = *mut c_void;
/// Pointer to the importer's environment, passed back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// Value reference of a variable.
pub type fmi2ValueReference = c_uint;
/// Real number.
pub type fmi2Real = f64;
/// Integer.
pub type fmi2Integer = c_int;
/// Boolean (`fmi2True` = 1, `fmi2False` = 0).
pub type fmi2Boolean = c_int;
/// Character.
pub type fmi2Char = c_char;
/// Zero-terminated string.
pub type fmi2String = *const fmi2Char;
/// Byte of a serialized FMU state.
pub type fmi2Byte = c_char;
/// `fmi2ModelExchange` (0) or `fmi2CoSimulation` (1).
pub type fmi2Type = c_int;
/// `fmi2DoStepStatus` (0), `fmi2PendingStatus` (1), `fmi2LastSuccessfulTime` (2), `fmi2Terminated` (3).
pub type fmi2StatusKind = c_int;

/// `fmi2ModelExchange` value of [`fmi2Type`].
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
/// `fmi2CoSimulation` value of [`fmi2Type`].
pub const FMI2_CO_SIMULATION: fmi2Type = 1;
/// `fmi2True`.
pub const FMI2_TRUE: fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: fmi2Boolean = 0;

/// Status returned by every FMI function.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi2Status {
    /// All well.
    fmi2OK = 0,
    /// Done, but something was questionable (logged).
    fmi2Warning = 1,
    /// Not done as asked; the importer may retry differently.
    fmi2Discard = 2,
    /// Refused or failed (logged).
    fmi2Error = 3,
    /// The instance is irreparably corrupted.
    fmi2Fatal = 4,
    /// Asynchronous step still running (never returned here).
    fmi2Pending = 5,
}

/// The importer's logger function: `(env, instanceName, status, category,
/// message, ...)`; `message` is a printf format, so we escape every `%`.
pub type fmi2LoggerFunction = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
/// The importer's logger, possibly NULL.
pub type fmi2CallbackLogger = Option<fmi2LoggerFunction>;
/// The importer's allocator (unused: `canNotUseMemoryManagementFunctions`).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// The importer's deallocator (unused).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// Asynchronous step notification (unused).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// Callbacks passed to `fmi2Instantiate`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// Logger (may be NULL in practice).
    pub logger: fmi2CallbackLogger,
    /// Allocator.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Deallocator.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Step-finished notification.
    pub stepFinished: fmi2StepFinished,
    /// Environment pointer for the callbacks.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// What `fmi2NewDiscreteStates` reports (Model Exchange).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model asks to end the simulation.
    pub terminateSimulation: fmi2Boolean,
    /// The nominal values of the continuous states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The values of the continuous states changed (re-read them).
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` holds the time of the next time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// Time of the next time event, if defined.
    pub nextEventTime: fmi2Real,
}
