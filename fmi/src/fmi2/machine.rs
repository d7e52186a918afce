//! The FMI 2.0 Co-Simulation calling-sequence state machine (FMI 2.0.4,
//! §4.2.4): which function may be called in which state.
//!
//! `StepInProgress` never occurs (steps are synchronous, so `fmi2DoStep`
//! never returns `fmi2Pending`), and `StartAndEnd` is the absence of an
//! instance; neither is represented.

use std::fmt;

/// The state of one instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode,
    /// Slave initialized, ready for `fmi2DoStep`.
    StepComplete,
    /// A step returned `fmi2Discard` (not produced by this FMU, kept for the table).
    StepFailed,
    /// A step was canceled (not produced by this FMU, kept for the table).
    StepCanceled,
    /// After `fmi2Terminate`.
    Terminated,
    /// A computation failed; recover with `fmi2SetFMUstate` or `fmi2Reset`.
    Error,
}

impl MachineState {
    /// Stable numeric code (used in serialized FMU states).
    pub const fn code(self) -> u32 {
        match self {
            MachineState::Instantiated => 1,
            MachineState::InitializationMode => 2,
            MachineState::StepComplete => 3,
            MachineState::StepFailed => 4,
            MachineState::StepCanceled => 5,
            MachineState::Terminated => 6,
            MachineState::Error => 7,
        }
    }

    /// The state with this code.
    pub const fn from_code(code: u32) -> Option<MachineState> {
        match code {
            1 => Some(MachineState::Instantiated),
            2 => Some(MachineState::InitializationMode),
            3 => Some(MachineState::StepComplete),
            4 => Some(MachineState::StepFailed),
            5 => Some(MachineState::StepCanceled),
            6 => Some(MachineState::Terminated),
            7 => Some(MachineState::Error),
            _ => None,
        }
    }

    /// Whether the plant has been initialized in this state.
    pub const fn is_initialized(self) -> bool {
        !matches!(
            self,
            MachineState::Instantiated | MachineState::InitializationMode
        )
    }

    const fn bit(self) -> u16 {
        1 << self.code()
    }
}

impl fmt::Display for MachineState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            MachineState::Instantiated => "Instantiated",
            MachineState::InitializationMode => "InitializationMode",
            MachineState::StepComplete => "StepComplete",
            MachineState::StepFailed => "StepFailed",
            MachineState::StepCanceled => "StepCanceled",
            MachineState::Terminated => "Terminated",
            MachineState::Error => "Error",
        })
    }
}

/// Every FMI function that takes an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const INSTANTIATED: u16 = MachineState::Instantiated.bit();
const INIT: u16 = MachineState::InitializationMode.bit();
const COMPLETE: u16 = MachineState::StepComplete.bit();
const FAILED: u16 = MachineState::StepFailed.bit();
const CANCELED: u16 = MachineState::StepCanceled.bit();
const TERMINATED: u16 = MachineState::Terminated.bit();
const ERROR: u16 = MachineState::Error.bit();
/// States after initialization in which values can be read.
const READABLE: u16 = INIT | COMPLETE | FAILED | CANCELED | TERMINATED | ERROR;
/// Every state of a live instance.
const ANY: u16 = INSTANTIATED | READABLE;

impl Call {
    /// The C function's name.
    pub const fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the standard allows this call (its state table).
    const fn allowed(self) -> u16 {
        match self {
            Call::SetDebugLogging | Call::Reset => ANY,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => ANY,
            Call::SetupExperiment | Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => COMPLETE | FAILED,
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => READABLE,
            Call::GetDirectionalDerivative => READABLE,
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => {
                INSTANTIATED | INIT | COMPLETE
            }
            Call::SetRealInputDerivatives => INSTANTIATED | INIT | COMPLETE,
            Call::GetRealOutputDerivatives => COMPLETE | FAILED | CANCELED | TERMINATED | ERROR,
            Call::DoStep => COMPLETE,
            // Only in StepInProgress, which never occurs.
            Call::CancelStep => 0,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => COMPLETE | FAILED | TERMINATED,
        }
    }

    /// Whether this call is allowed in `state`.
    pub const fn is_allowed_in(self, state: MachineState) -> bool {
        self.allowed() & state.bit() != 0
    }
}

impl crate::serialize::MachineCode for MachineState {
    fn code(self) -> u32 {
        MachineState::code(self)
    }

    fn from_code(code: u32) -> Option<MachineState> {
        MachineState::from_code(code)
    }

    fn is_initialized(self) -> bool {
        MachineState::is_initialized(self)
    }
}
