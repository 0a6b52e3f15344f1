//! The FMI 3.0 state machine as an allowed-states mask per function (after the Reference-FMUs'
//! fmi3Functions.c). Co-Simulation never enters event mode (eventModeUsed is refused);
//! `StepDiscarded` is step mode after a discarded fmi3DoStep, where only reading, fmi3Terminate
//! and the recoveries are legal. Model Exchange (the plant) uses event and continuous-time mode,
//! Scheduled Execution (the controller) clock-activation mode.

/// An FMI 3.0 state (one bit each, so a set of states is a mask).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// After instantiation or reset.
    Instantiated = 1 << 0,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Co-Simulation: ready for the next fmi3DoStep.
    StepMode = 1 << 2,
    /// Step mode after a discarded fmi3DoStep.
    StepDiscarded = 1 << 3,
    /// After fmi3Terminate.
    Terminated = 1 << 4,
    /// After an error: only the recoveries, reading and free.
    Error = 1 << 5,
    /// After a caught panic: every call answers fmi3Fatal.
    Fatal = 1 << 6,
    /// Model Exchange: event mode.
    EventMode = 1 << 7,
    /// Model Exchange: the master integrates the continuous states.
    ContinuousTimeMode = 1 << 8,
    /// Scheduled Execution after initialization: model partitions are activated.
    ClockActivationMode = 1 << 9,
}

impl State {
    /// The standard's name of the state, for messages.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepMode => "StepMode",
            State::StepDiscarded => "StepMode (after a discarded step)",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
            State::ClockActivationMode => "ClockActivationMode",
        }
    }
}

const INSTANTIATED: u32 = State::Instantiated as u32;
const INIT: u32 = State::InitializationMode as u32;
const STEP: u32 = State::StepMode as u32;
const DISCARDED: u32 = State::StepDiscarded as u32;
const TERMINATED: u32 = State::Terminated as u32;
const ERROR: u32 = State::Error as u32;
const EVENT: u32 = State::EventMode as u32;
const CONTINUOUS: u32 = State::ContinuousTimeMode as u32;
const CLOCK: u32 = State::ClockActivationMode as u32;
const ME_RUNNING: u32 = EVENT | CONTINUOUS;
/// After initialization, in any interface type.
const RUNNING: u32 = STEP | ME_RUNNING | CLOCK;
const ALIVE: u32 = INSTANTIATED | INIT | DISCARDED | TERMINATED | ERROR | RUNNING;

/// The FMI 3.0 functions that act on an instance, each with its allowed states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// fmi3SetDebugLogging.
    SetDebugLogging,
    /// fmi3Reset.
    Reset,
    /// fmi3EnterInitializationMode.
    EnterInitializationMode,
    /// fmi3ExitInitializationMode.
    ExitInitializationMode,
    /// fmi3Terminate.
    Terminate,
    /// fmi3Get* of variable values.
    Get,
    /// fmi3Set* of variable values.
    Set,
    /// fmi3Get/Set/Free/Serialize/DeserializeFMUState.
    FmuState,
    /// fmi3DoStep.
    DoStep,
    /// fmi3SetTime.
    SetTime,
    /// fmi3SetContinuousStates.
    SetContinuousStates,
    /// fmi3CompletedIntegratorStep.
    CompletedIntegratorStep,
    /// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators.
    GetContinuousStates,
    /// fmi3GetNominalsOfContinuousStates.
    GetNominals,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    GetNumbers,
    /// fmi3EnterEventMode.
    EnterEventMode,
    /// fmi3UpdateDiscreteStates.
    UpdateDiscreteStates,
    /// fmi3EnterContinuousTimeMode.
    EnterContinuousTimeMode,
    /// fmi3ActivateModelPartition (Scheduled Execution).
    ActivateModelPartition,
    /// fmi3GetIntervalDecimal, fmi3GetShiftDecimal.
    GetClockTiming,
    /// Every optional function this FMU does not provide: refused in any state, with a log line.
    Unsupported,
}

impl Call {
    /// The mask of the states the function is allowed in.
    pub fn allowed(self) -> u32 {
        match self {
            Call::SetDebugLogging
            | Call::Reset
            | Call::FmuState
            | Call::Unsupported
            | Call::GetNumbers => ALIVE,
            Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => RUNNING | DISCARDED,
            Call::Get => INIT | RUNNING | DISCARDED | TERMINATED | ERROR,
            Call::Set => INSTANTIATED | INIT | RUNNING,
            Call::DoStep => STEP,
            Call::SetTime | Call::EnterEventMode => ME_RUNNING,
            Call::SetContinuousStates | Call::CompletedIntegratorStep => CONTINUOUS,
            Call::GetContinuousStates => INIT | ME_RUNNING | TERMINATED | ERROR,
            Call::GetNominals => INSTANTIATED | ME_RUNNING | TERMINATED | ERROR,
            Call::UpdateDiscreteStates | Call::EnterContinuousTimeMode => EVENT,
            Call::ActivateModelPartition => CLOCK,
            Call::GetClockTiming => INIT | CLOCK,
        }
    }

    /// Whether the function is allowed in `state`.
    pub fn is_allowed_in(self, state: State) -> bool {
        self.allowed() & state as u32 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_table_spot_checks() {
        assert!(Call::DoStep.is_allowed_in(State::StepMode));
        assert!(!Call::DoStep.is_allowed_in(State::StepDiscarded));
        assert!(!Call::DoStep.is_allowed_in(State::InitializationMode));
        assert!(!Call::Set.is_allowed_in(State::Error));
        assert!(Call::Reset.is_allowed_in(State::Error));
        assert!(!Call::Reset.is_allowed_in(State::Fatal));
        assert!(Call::Terminate.is_allowed_in(State::StepDiscarded));
        assert!(!Call::Terminate.is_allowed_in(State::Instantiated));
        assert!(!Call::DoStep.is_allowed_in(State::EventMode));
        assert!(Call::SetContinuousStates.is_allowed_in(State::ContinuousTimeMode));
        assert!(!Call::SetContinuousStates.is_allowed_in(State::EventMode));
        assert!(!Call::UpdateDiscreteStates.is_allowed_in(State::StepMode));
        assert!(Call::ActivateModelPartition.is_allowed_in(State::ClockActivationMode));
        assert!(!Call::ActivateModelPartition.is_allowed_in(State::StepMode));
        assert!(!Call::DoStep.is_allowed_in(State::ClockActivationMode));
        assert!(Call::Terminate.is_allowed_in(State::ClockActivationMode));
    }
}
