//! The FMI 3.0 Co-Simulation state machine as an allowed-states mask per function (after the
//! Reference-FMUs' fmi3Functions.c). Event mode is never entered (eventModeUsed is refused),
//! so the states are those of CS without events; `StepDiscarded` is step mode after a
//! discarded fmi3DoStep, where only reading, fmi3Terminate and the recoveries are legal.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepMode = 1 << 2,
    StepDiscarded = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
    Fatal = 1 << 6,
}

impl State {
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepMode => "StepMode",
            State::StepDiscarded => "StepMode (after a discarded step)",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }
}

const INSTANTIATED: u32 = State::Instantiated as u32;
const INIT: u32 = State::InitializationMode as u32;
const STEP: u32 = State::StepMode as u32;
const DISCARDED: u32 = State::StepDiscarded as u32;
const TERMINATED: u32 = State::Terminated as u32;
const ERROR: u32 = State::Error as u32;
const ALIVE: u32 = INSTANTIATED | INIT | STEP | DISCARDED | TERMINATED | ERROR;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    Reset,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Get,
    Set,
    FmuState,
    DoStep,
    /// Every optional function this FMU does not provide: refused in any state, with a log line.
    Unsupported,
}

impl Call {
    pub fn allowed(self) -> u32 {
        match self {
            Call::SetDebugLogging | Call::Reset | Call::FmuState | Call::Unsupported => ALIVE,
            Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => STEP | DISCARDED,
            Call::Get => INIT | STEP | DISCARDED | TERMINATED | ERROR,
            Call::Set => INSTANTIATED | INIT | STEP,
            Call::DoStep => STEP,
        }
    }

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
    }
}
