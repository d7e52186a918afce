//! The C types of the FMI 3.0 standard (`fmi3PlatformTypes.h`,
//! `fmi3FunctionTypes.h`), named exactly as there so that the header
//! cbindgen generates from our exports reads like the official one.
//!
//! `fmi3Boolean` and `fmi3Clock` are C `bool`s; they are received here as
//! `u8` (same size and passing convention), so that an importer passing a
//! byte other than 0 or 1 is read as "true" instead of being undefined
//! behaviour in Rust. Enumerations the FMU writes (`fmi3DependencyKind`,
//! `fmi3IntervalQualifier`) are `c_int`s.
#![allow(non_camel_case_types, non_snake_case)]

use std::os::raw::{c_char, c_int, c_void};

/// Pointer to an FMU instance.
pub type fmi3Instance = *mut c_void;
/// Pointer to the importer's environment, passed back to its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// Pointer to a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// Value reference of a variable.
pub type fmi3ValueReference = u32;
/// 32-bit floating point.
pub type fmi3Float32 = f32;
/// 64-bit floating point.
pub type fmi3Float64 = f64;
/// 8-bit signed integer.
pub type fmi3Int8 = i8;
/// 8-bit unsigned integer.
pub type fmi3UInt8 = u8;
/// 16-bit signed integer.
pub type fmi3Int16 = i16;
/// 16-bit unsigned integer.
pub type fmi3UInt16 = u16;
/// 32-bit signed integer.
pub type fmi3Int32 = i32;
/// 32-bit unsigned integer.
pub type fmi3UInt32 = u32;
/// 64-bit signed integer.
pub type fmi3Int64 = i64;
/// 64-bit unsigned integer.
pub type fmi3UInt64 = u64;
/// C `bool` (read as a byte: non-zero is true).
pub type fmi3Boolean = u8;
/// Character.
pub type fmi3Char = c_char;
/// Zero-terminated UTF-8 string.
pub type fmi3String = *const fmi3Char;
/// Byte of binary data or of a serialized FMU state.
pub type fmi3Byte = u8;
/// Binary value (length passed separately).
pub type fmi3Binary = *const fmi3Byte;
/// Clock value (C `bool`, read as a byte).
pub type fmi3Clock = u8;
/// `fmi3DependencyKind` (C enum).
pub type fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier` (C enum).
pub type fmi3IntervalQualifier = c_int;

/// `fmi3True`.
pub const FMI3_TRUE: fmi3Boolean = 1;
/// `fmi3False`.
pub const FMI3_FALSE: fmi3Boolean = 0;

/// Status returned by every FMI 3.0 function.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi3Status {
    /// All well.
    fmi3OK = 0,
    /// Done, but something was questionable (logged).
    fmi3Warning = 1,
    /// Not done as asked; the importer may retry differently.
    fmi3Discard = 2,
    /// Refused or failed (logged).
    fmi3Error = 3,
    /// The instance is irreparably corrupted.
    fmi3Fatal = 4,
}

/// The importer's message callback: `(env, status, category, message)`;
/// the message is plain text (no format, no variadic arguments).
pub type fmi3LogMessageFunction =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
/// The importer's message callback, possibly NULL.
pub type fmi3LogMessageCallback = Option<fmi3LogMessageFunction>;
/// Intermediate-update callback of Co-Simulation (never called: early
/// return and intermediate variables are not supported).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// Clock-update callback of Scheduled Execution (not supported).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// Preemption lock callback of Scheduled Execution (not supported).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// Preemption unlock callback of Scheduled Execution (not supported).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
