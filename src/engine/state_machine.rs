//! The engine's life cycle: which operation may run in which state, as a bit mask per
//! operation. Its states and masks are those of the FMI 2.0 Co-Simulation and Model Exchange
//! state machine (after the Reference-FMUs' fmi2Functions.c), the finer of the two standards;
//! the FMI 3.0 binding derives its own state from it and guards with its own masks first.

/// A life-cycle state (one bit each, so a set of states is a mask).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// After instantiation or reset: experiment set-up and start values.
    Instantiated = 1 << 0,
    /// Between entering and exiting initialization mode.
    InitializationMode = 1 << 1,
    /// Co-Simulation: ready for the next step.
    StepComplete = 1 << 2,
    /// Co-Simulation: the last step was discarded (outputs valid at its start).
    StepFailed = 1 << 3,
    /// Co-Simulation: a step was canceled (never entered: steps are synchronous).
    StepCanceled = 1 << 4,
    /// After terminate: only reading, reset and free.
    Terminated = 1 << 5,
    /// After an error: only the recoveries (reset, restoring a state), reading and free.
    Error = 1 << 6,
    /// After a caught panic: every call answers Fatal.
    Fatal = 1 << 7,
    /// Never entered: fmi2DoStep is synchronous. Kept so fmi2CancelStep's mask is explicit.
    StepInProgress = 1 << 8,
    /// Model Exchange: after fmi2ExitInitializationMode and fmi2EnterEventMode.
    EventMode = 1 << 9,
    /// Model Exchange: the master integrates the continuous states.
    ContinuousTimeMode = 1 << 10,
}

impl State {
    /// The standard's name of the state, for messages.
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

    /// The state's bit, as stored in a serialized FMU state.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The state a serialized code names (never Fatal nor StepInProgress).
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
    /// fmi2SetDebugLogging.
    SetDebugLogging,
    /// fmi2SetupExperiment.
    SetupExperiment,
    /// fmi2EnterInitializationMode.
    EnterInitializationMode,
    /// fmi2ExitInitializationMode.
    ExitInitializationMode,
    /// fmi2Terminate.
    Terminate,
    /// fmi2Reset.
    Reset,
    /// fmi2GetReal/Integer/Boolean/String.
    Get,
    /// fmi2SetReal/Integer/Boolean/String.
    Set,
    /// fmi2GetFMUstate.
    GetFmuState,
    /// fmi2SetFMUstate.
    SetFmuState,
    /// fmi2FreeFMUstate.
    FreeFmuState,
    /// fmi2SerializedFMUstateSize.
    SerializedFmuStateSize,
    /// fmi2SerializeFMUstate.
    SerializeFmuState,
    /// fmi2DeSerializeFMUstate.
    DeSerializeFmuState,
    /// fmi2GetDirectionalDerivative.
    GetDirectionalDerivative,
    /// fmi2SetRealInputDerivatives.
    SetRealInputDerivatives,
    /// fmi2GetRealOutputDerivatives.
    GetRealOutputDerivatives,
    /// fmi2DoStep.
    DoStep,
    /// fmi2CancelStep.
    CancelStep,
    /// fmi2GetStatus and the typed status queries.
    GetStatus,
    /// fmi2SetTime.
    SetTime,
    /// fmi2SetContinuousStates.
    SetContinuousStates,
    /// fmi2GetContinuousStates, fmi2GetEventIndicators.
    GetContinuousStates,
    /// fmi2GetDerivatives.
    GetDerivatives,
    /// fmi2GetNominalsOfContinuousStates.
    GetNominals,
    /// fmi2EnterEventMode.
    EnterEventMode,
    /// fmi2NewDiscreteStates.
    NewDiscreteStates,
    /// fmi2EnterContinuousTimeMode.
    EnterContinuousTimeMode,
    /// fmi2CompletedIntegratorStep.
    CompletedIntegratorStep,
}

impl Call {
    /// The mask of the states the operation is allowed in.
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

    /// Whether the operation is allowed in `state`.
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
