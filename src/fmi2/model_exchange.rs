//! The ten FMI 2.0 Model Exchange functions with C linkage, for models whose interface declares
//! state derivatives (`fmi2Instantiate` refuses fmi2ModelExchange for the others, so these
//! functions only ever see an instance that has states). Same conventions as `exports.rs`:
//! C arrays become slices (null refused when n > 0), every body runs inside `catch_unwind`.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::ffi::*;
use super::types::*;
use crate::engine::instance::Instance;

/// fmi2EventInfo of fmi2FunctionTypes.h.
#[repr(C)]
pub struct EventInfo {
    /// Always false: no discrete states.
    pub new_discrete_states_needed: Fmi2Boolean,
    /// Always false: the model never asks to stop.
    pub terminate_simulation: Fmi2Boolean,
    /// Always false.
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    /// Always false.
    pub values_of_continuous_states_changed: Fmi2Boolean,
    /// Always false: no time events.
    pub next_event_time_defined: Fmi2Boolean,
    /// Unused (no time event).
    pub next_event_time: Fmi2Real,
}

/// `fmi2SetTime` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: Fmi2Real) -> Status {
    // SAFETY: the master's component, checked by `with_instance`; time is a plain value.
    unsafe { with_instance(c, "fmi2SetTime", |inst| inst.set_time("fmi2SetTime", time)) }
}

/// `fmi2SetContinuousStates` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: Fmi2Component,
    x: *const Fmi2Real,
    nx: SizeT,
) -> Status {
    let function = "fmi2SetContinuousStates";
    // SAFETY: FMI requires x to hold nx elements; `slice` refuses null with nx > 0.
    unsafe {
        with_instance(c, function, |inst| match slice(x, nx) {
            Some(x) => inst.set_continuous_states(function, x),
            None => null_array(inst, function),
        })
    }
}

/// The functions that fill an array of nx reals: states, derivatives, nominals.
macro_rules! real_vectors {
    ($($name:ident => $op:expr;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi2Component, out: *mut Fmi2Real, n: SizeT) -> Status {
            let function = stringify!($name);
            // SAFETY: FMI requires out to hold n writable elements; null refused when n > 0.
            unsafe {
                with_instance(c, function, |inst| match slice_mut(out, n) {
                    Some(out) => $op(inst, function, out),
                    None => null_array(inst, function),
                })
            }
        }
    )*};
}

real_vectors! {
    fmi2GetContinuousStates => Instance::get_continuous_states;
    fmi2GetDerivatives => Instance::get_derivatives;
    fmi2GetNominalsOfContinuousStates => Instance::get_nominals;
}

/// `fmi2GetEventIndicators` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: Fmi2Component,
    _indicators: *mut Fmi2Real,
    ni: SizeT,
) -> Status {
    // SAFETY: the master's component; the array is never written (the model has none).
    unsafe {
        let function = "fmi2GetEventIndicators";
        with_instance(c, function, |inst| inst.get_event_indicators(function, ni))
    }
}

/// `fmi2EnterEventMode` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Status {
    // SAFETY: the master's component, checked by `with_instance`.
    let function = "fmi2EnterEventMode";
    // SAFETY: as above.
    unsafe { with_instance(c, function, |inst| inst.enter_event_mode(function)) }
}

/// `fmi2EnterContinuousTimeMode` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Status {
    // SAFETY: the master's component, checked by `with_instance`.
    let function = "fmi2EnterContinuousTimeMode";
    // SAFETY: as above.
    unsafe {
        with_instance(c, function, |inst| {
            inst.enter_continuous_time_mode(function)
        })
    }
}

/// `fmi2NewDiscreteStates` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Fmi2Component, info: *mut EventInfo) -> Status {
    let function = "fmi2NewDiscreteStates";
    // SAFETY: FMI requires info to be writable (checked for null before the write).
    unsafe {
        with_instance(c, function, |inst| {
            if info.is_null() {
                return inst.fail("fmi2NewDiscreteStates: fmi2EventInfo pointer is null");
            }
            let status = inst.new_discrete_states(function);
            if status == Status::Ok {
                info.write(EventInfo {
                    new_discrete_states_needed: FMI2_FALSE,
                    terminate_simulation: FMI2_FALSE,
                    nominals_of_continuous_states_changed: FMI2_FALSE,
                    values_of_continuous_states_changed: FMI2_FALSE,
                    next_event_time_defined: FMI2_FALSE,
                    next_event_time: 0.0,
                });
            }
            status
        })
    }
}

/// `fmi2CompletedIntegratorStep` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _no_set_fmu_state_prior: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Status {
    let function = "fmi2CompletedIntegratorStep";
    // SAFETY: FMI requires both flags to be writable (checked for null before the writes).
    unsafe {
        with_instance(c, function, |inst| {
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return inst.fail("fmi2CompletedIntegratorStep: null output flag");
            }
            let status = inst.completed_integrator_step(function);
            if status == Status::Ok {
                enter_event_mode.write(FMI2_FALSE);
                terminate_simulation.write(FMI2_FALSE);
            }
            status
        })
    }
}
