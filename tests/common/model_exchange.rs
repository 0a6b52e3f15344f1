//! The FMI 2.0 Model Exchange functions of the linked library, resolved once, for the ME
//! tests (tests/model_exchange.rs and the misuse fuzzer's ME part).

use super::*;

pub type Vector = unsafe extern "C" fn(Component, *mut Real, usize) -> Status;

#[repr(C)]
#[derive(Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: Boolean,
    pub terminate_simulation: Boolean,
    pub nominals_changed: Boolean,
    pub values_changed: Boolean,
    pub next_event_time_defined: Boolean,
    pub next_event_time: Real,
}

pub struct Me {
    pub set_time: unsafe extern "C" fn(Component, Real) -> Status,
    pub set_states: unsafe extern "C" fn(Component, *const Real, usize) -> Status,
    pub get_states: Vector,
    pub get_derivatives: Vector,
    pub get_nominals: Vector,
    pub get_event_indicators: Vector,
    pub enter_event_mode: unsafe extern "C" fn(Component) -> Status,
    pub enter_continuous: unsafe extern "C" fn(Component) -> Status,
    pub new_discrete_states: unsafe extern "C" fn(Component, *mut EventInfo) -> Status,
    pub completed_step:
        unsafe extern "C" fn(Component, Boolean, *mut Boolean, *mut Boolean) -> Status,
}

pub fn me() -> Me {
    let lib = &api().lib;
    macro_rules! sym {
        ($name:literal) => {
            // SAFETY: our own library's export, with the C signature of fmi2Functions.h.
            unsafe { *lib.get(concat!($name, "\0").as_bytes()).expect($name) }
        };
    }
    Me {
        set_time: sym!("fmi2SetTime"),
        set_states: sym!("fmi2SetContinuousStates"),
        get_states: sym!("fmi2GetContinuousStates"),
        get_derivatives: sym!("fmi2GetDerivatives"),
        get_nominals: sym!("fmi2GetNominalsOfContinuousStates"),
        get_event_indicators: sym!("fmi2GetEventIndicators"),
        enter_event_mode: sym!("fmi2EnterEventMode"),
        enter_continuous: sym!("fmi2EnterContinuousTimeMode"),
        new_discrete_states: sym!("fmi2NewDiscreteStates"),
        completed_step: sym!("fmi2CompletedIntegratorStep"),
    }
}
