//! The call-sequence rules of FMI 2.0 Co-Simulation (standard §4.2.4) as data: one mask of
//! allowed instance states per function, checked in one place before dispatch.

use std::fmt;

/// The state of one instance in the Co-Simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// After `fmi2Error`: only getters, `fmi2Reset` and `fmi2FreeInstance` are allowed.
    Error,
    /// After `fmi2Fatal`: only `fmi2FreeInstance`.
    Fatal,
}

impl State {
    const fn bit(self) -> u16 {
        1 << self as u16
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "Initialization Mode",
            State::StepComplete => "Step Complete",
            State::StepFailed => "Step Failed",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        };
        f.write_str(s)
    }
}

/// Every instance function of the FMI 2.0 common and Co-Simulation API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

const INSTANTIATED: u16 = State::Instantiated.bit();
const INIT: u16 = State::InitializationMode.bit();
const STEP_COMPLETE: u16 = State::StepComplete.bit();
const STEP_FAILED: u16 = State::StepFailed.bit();
const TERMINATED: u16 = State::Terminated.bit();
const ERROR: u16 = State::Error.bit();
const FATAL: u16 = State::Fatal.bit();
const ANY_BUT_FATAL: u16 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;

impl Call {
    /// The states in which this function may be called.
    const fn allowed(self) -> u16 {
        match self {
            Call::SetDebugLogging => ANY_BUT_FATAL,
            Call::FreeInstance => ANY_BUT_FATAL | FATAL,
            Call::SetupExperiment | Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => STEP_COMPLETE | STEP_FAILED,
            Call::Reset => ANY_BUT_FATAL,
            Call::Get => INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR,
            Call::Set => INSTANTIATED | INIT | STEP_COMPLETE,
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeSerializeFmuState => ANY_BUT_FATAL,
            Call::GetDirectionalDerivative => INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR,
            Call::SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            Call::GetRealOutputDerivatives => STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR,
            Call::DoStep => STEP_COMPLETE,
            // Steps never run asynchronously here, so there is never a step to cancel.
            Call::CancelStep => 0,
            Call::GetStatus => STEP_COMPLETE | STEP_FAILED | TERMINATED,
        }
    }

    pub fn is_allowed_in(self, state: State) -> bool {
        self.allowed() & state.bit() != 0
    }

    /// The C name, for messages.
    pub fn c_name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::Get => "fmi2Get*",
            Call::Set => "fmi2Set*",
            Call::GetFmuState => "fmi2GetFMUstate",
            Call::SetFmuState => "fmi2SetFMUstate",
            Call::FreeFmuState => "fmi2FreeFMUstate",
            Call::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFmuState => "fmi2SerializeFMUstate",
            Call::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2Get*Status",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(!Call::DoStep.is_allowed_in(State::Instantiated));
        assert!(!Call::DoStep.is_allowed_in(State::InitializationMode));
        assert!(Call::DoStep.is_allowed_in(State::StepComplete));
        assert!(!Call::DoStep.is_allowed_in(State::Error));
    }

    #[test]
    fn fatal_allows_only_free_instance() {
        for call in [
            Call::Get,
            Call::Set,
            Call::Reset,
            Call::DoStep,
            Call::SetDebugLogging,
            Call::GetFmuState,
        ] {
            assert!(!call.is_allowed_in(State::Fatal), "{call:?}");
        }
        assert!(Call::FreeInstance.is_allowed_in(State::Fatal));
    }
}
