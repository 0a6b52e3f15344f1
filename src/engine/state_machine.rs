//! The FMI 2.0 Co-Simulation and Model Exchange state machine: which function may be called in which state, as a
//! bit mask per function (after the Reference-FMUs' fmi2Functions.c).

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    StepCanceled = 1 << 4,
    Terminated = 1 << 5,
    Error = 1 << 6,
    Fatal = 1 << 7,
    /// Never entered: fmi2DoStep is synchronous. Kept so fmi2CancelStep's mask is explicit.
    StepInProgress = 1 << 8,
    /// Model Exchange: after fmi2ExitInitializationMode and fmi2EnterEventMode.
    EventMode = 1 << 9,
    /// Model Exchange: the master integrates the continuous states.
    ContinuousTimeMode = 1 << 10,
}

impl State {
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
            State::StepInProgress => "stepInProgress",
            State::EventMode => "eventMode",
            State::ContinuousTimeMode => "continuousTimeMode",
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn from_code(code: u32) -> Option<State> {
        [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
            State::StepFailed,
            State::StepCanceled,
            State::Terminated,
            State::Error,
            State::EventMode,
            State::ContinuousTimeMode,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }
}

const INSTANTIATED: u32 = State::Instantiated as u32;
const INIT: u32 = State::InitializationMode as u32;
const STEP_COMPLETE: u32 = State::StepComplete as u32;
const STEP_FAILED: u32 = State::StepFailed as u32;
const STEP_CANCELED: u32 = State::StepCanceled as u32;
const TERMINATED: u32 = State::Terminated as u32;
const ERROR: u32 = State::Error as u32;
const IN_PROGRESS: u32 = State::StepInProgress as u32;
const EVENT: u32 = State::EventMode as u32;
const CONTINUOUS: u32 = State::ContinuousTimeMode as u32;
/// The two states of a Model Exchange instance after initialization.
const ME_RUNNING: u32 = EVENT | CONTINUOUS;

/// Every state but fatal.
const ALIVE: u32 = INSTANTIATED
    | INIT
    | STEP_COMPLETE
    | STEP_FAILED
    | STEP_CANCELED
    | TERMINATED
    | ERROR
    | ME_RUNNING;
const READABLE: u32 =
    INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | ME_RUNNING;

/// The functions that act on an instance, each with its allowed states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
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
    SetTime,
    SetContinuousStates,
    /// fmi2GetContinuousStates, fmi2GetEventIndicators.
    GetContinuousStates,
    GetDerivatives,
    GetNominals,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
}

impl Call {
    pub fn allowed(self) -> u32 {
        match self {
            Call::SetDebugLogging | Call::Reset => ALIVE,
            Call::SetupExperiment | Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | ME_RUNNING,
            Call::Get => READABLE,
            Call::Set => INSTANTIATED | INIT | STEP_COMPLETE | ME_RUNNING,
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeSerializeFmuState => ALIVE,
            Call::GetDirectionalDerivative => READABLE,
            Call::SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            Call::GetRealOutputDerivatives => {
                STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR
            }
            Call::DoStep => STEP_COMPLETE,
            Call::CancelStep => IN_PROGRESS,
            Call::GetStatus => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED,
            Call::SetTime | Call::EnterEventMode => ME_RUNNING,
            Call::SetContinuousStates | Call::CompletedIntegratorStep => CONTINUOUS,
            Call::GetContinuousStates | Call::GetDerivatives => {
                INIT | ME_RUNNING | TERMINATED | ERROR
            }
            Call::GetNominals => INSTANTIATED | ME_RUNNING | TERMINATED | ERROR,
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => EVENT,
        }
    }

    pub fn is_allowed_in(self, state: State) -> bool {
        self.allowed() & state.code() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_table_spot_checks() {
        assert!(Call::DoStep.is_allowed_in(State::StepComplete));
        assert!(!Call::DoStep.is_allowed_in(State::Instantiated));
        assert!(!Call::DoStep.is_allowed_in(State::InitializationMode));
        assert!(!Call::Set.is_allowed_in(State::Error));
        assert!(Call::Reset.is_allowed_in(State::Error));
        assert!(!Call::Reset.is_allowed_in(State::Fatal));
        assert!(Call::SetFmuState.is_allowed_in(State::Error));
        assert!(!Call::CancelStep.is_allowed_in(State::StepComplete));
        assert!(!Call::Terminate.is_allowed_in(State::Instantiated));
        assert!(Call::Terminate.is_allowed_in(State::ContinuousTimeMode));
        assert!(!Call::DoStep.is_allowed_in(State::EventMode));
        assert!(!Call::SetContinuousStates.is_allowed_in(State::EventMode));
        assert!(Call::SetContinuousStates.is_allowed_in(State::ContinuousTimeMode));
        assert!(!Call::NewDiscreteStates.is_allowed_in(State::ContinuousTimeMode));
        assert!(!Call::GetDerivatives.is_allowed_in(State::StepComplete));
    }
}
