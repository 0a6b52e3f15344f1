//! The 34 FMI 2.0 functions with C linkage. Each converts C pointers to Rust slices (refusing
//! null arrays), runs the operation inside `catch_unwind` so no panic crosses the C boundary,
//! and maps the result to an fmi2Status. Families of functions that differ only in their C
//! type (get/set, status queries, unsupported parts) are stamped from one body each.
//!
//! `fmi2Instantiate` is the one function that needs the model table; the crate root generates
//! it with `fmi2_instantiate!(TABLE)`, so this layer never names a model.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::ffi::*;
use super::types::*;
use crate::engine::handle;
use crate::engine::instance::Instance;
use crate::engine::serialization;
use crate::engine::state_machine::{Call, State};
use crate::engine::states;
use std::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

macro_rules! get_set {
    ($($get:ident, $set:ident: $T:ty => $getter:ident, $setter:ident;)*) => {$(
        #[doc = concat!("`", stringify!($get), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: SizeT,
            value: *mut $T,
        ) -> Status {
            // SAFETY: FMI requires vr and value to hold n elements; `get` checks null.
            unsafe { get(c, stringify!($get), (vr, n, value), Instance::$getter) }
        }

        #[doc = concat!("`", stringify!($set), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: SizeT,
            value: *const $T,
        ) -> Status {
            // SAFETY: FMI requires vr and value to hold n elements; `set` checks null.
            unsafe { set(c, stringify!($set), (vr, n, value), Instance::$setter) }
        }
    )*};
}

get_set! {
    fmi2GetReal, fmi2SetReal: Fmi2Real => get_real, set_real;
    fmi2GetInteger, fmi2SetInteger: Fmi2Integer => get_integer, set_integer;
    fmi2GetBoolean, fmi2SetBoolean: Fmi2Boolean => get_boolean, set_boolean;
}

/// fmi2GetString / fmi2SetString: no model has String variables, so any reference is unknown.
macro_rules! no_strings {
    ($($name:ident($ptr:ty) => $call:ident;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: SizeT,
            value: $ptr,
        ) -> Status {
            let null = n > 0 && value.is_null();
            // SAFETY: FMI requires vr to hold n elements; value is only checked for null.
            unsafe { no_string_variables(c, Call::$call, stringify!($name), (vr, n), null) }
        }
    )*};
}

no_strings! {
    fmi2GetString(*mut Fmi2String) => Get;
    fmi2SetString(*const Fmi2String) => Set;
}

// ---------------------------------------------------------------- inquiry and life cycle

/// `fmi2GetTypesPlatform` of fmi2Functions.h.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion` of fmi2Functions.h.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: SizeT,
    categories: *const Fmi2String,
) -> Status {
    let function = "fmi2SetDebugLogging";
    // SAFETY: FMI requires categories to hold n NUL-terminated strings (each checked for null).
    unsafe {
        with_state_call(c, Call::SetDebugLogging, function, |inst| {
            if !fits::<Fmi2String>(n) {
                return too_large(inst, function, n);
            }
            let Some(ptrs) = slice(categories, n) else {
                return inst.fail("fmi2SetDebugLogging: null categories with nCategories > 0");
            };
            if ptrs.iter().any(|p| p.is_null()) {
                return inst.fail("fmi2SetDebugLogging: null category name");
            }
            let names: Vec<String> = ptrs
                .iter()
                .map(|&p| CStr::from_ptr(p).to_string_lossy().into_owned())
                .collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            match inst
                .log
                .set_categories(function, logging_on != FMI2_FALSE, &refs)
            {
                Ok(()) => Status::Ok,
                Err(e) => inst.fail(&e),
            }
        })
    }
}

/// Generates the exported `fmi2Instantiate` for a table of `ModelSpec`s.
#[macro_export]
macro_rules! fmi2_instantiate {
    ($table:expr) => {
        $crate::fmi2_instantiate!(@with $table, None);
    };
    ($table:expr, $resolver:expr) => {
        $crate::fmi2_instantiate!(@with $table, Some($resolver));
    };
    (@with $table:expr, $resolver:expr) => {
        /// `fmi2Instantiate` of fmi2Functions.h.
        #[no_mangle]
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::fmi2::types::Fmi2String,
            fmu_type: ::std::ffi::c_int,
            guid: $crate::fmi2::types::Fmi2String,
            resource_location: $crate::fmi2::types::Fmi2String,
            functions: *const $crate::fmi2::types::CallbackFunctions,
            _visible: $crate::fmi2::types::Fmi2Boolean,
            logging_on: $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Component {
            let table: &'static [$crate::engine::model::ModelSpec] = $table;
            let resolver: Option<$crate::engine::model::Resolver> = $resolver;
            // SAFETY: the master's arguments, forwarded unchanged under the same contract.
            let args = (instance_name, fmu_type, guid, functions, logging_on);
            unsafe { $crate::fmi2::ffi::instantiate_with(table, resolver, resource_location, args) }
        }
    };
}

/// `fmi2FreeInstance` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    // Frees the instance and the FMU states it still owns; deferred to the end of the call in
    // progress if there is one (a logger that frees its own instance).
    // SAFETY: a component from fmi2Instantiate (or null), checked by its magic word.
    let _ = catch_unwind(AssertUnwindSafe(|| unsafe { handle::free::<Instance>(c) }));
}

/// `fmi2SetupExperiment` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Status {
    let tol = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
    let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
    // SAFETY: the master's component; the other arguments are plain values.
    unsafe {
        with_instance(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment("fmi2SetupExperiment", tol, start_time, stop)
        })
    }
}

/// Functions that take only the component and run one `Instance` operation.
macro_rules! component_only {
    ($($name:ident => $op:expr;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi2Component) -> Status {
            // SAFETY: the master's component, checked by `with_instance`.
            let function = stringify!($name);
            unsafe { with_instance(c, function, |inst| $op(inst, function)) }
        }
    )*};
}

component_only! {
    fmi2EnterInitializationMode => Instance::enter_initialization_mode;
    fmi2ExitInitializationMode => Instance::exit_initialization_mode;
    fmi2Terminate => Instance::terminate;
    fmi2Reset => Instance::reset;
    // fmi2DoStep never returns fmi2Pending, so there is never a step to cancel.
    fmi2CancelStep => |inst: &mut Instance, function| {
        inst.guard(Call::CancelStep, function).map_or_else(|s| s, |()| Status::Ok)
    };
}

/// `fmi2DoStep` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    t: Fmi2Real,
    h: Fmi2Real,
    _no_set_prior: Fmi2Boolean,
) -> Status {
    // SAFETY: the master's component; t and h are plain values.
    unsafe { with_instance(c, "fmi2DoStep", |inst| inst.do_step("fmi2DoStep", t, h)) }
}

// ---------------------------------------------------------------- FMU state

/// `fmi2GetFMUstate` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    let function = "fmi2GetFMUstate";
    // SAFETY: FMI requires state to point to null or to a state from this library; its value
    // is only looked up in the registry, never dereferenced.
    unsafe {
        with_state_call(c, Call::GetFmuState, function, |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate: FMUstate pointer is null");
            }
            if (*state).is_null() {
                let snap = inst.snapshot();
                return register(inst, snap, state, function);
            }
            with_snapshot(inst, *state, function, |inst, existing| {
                inst.snapshot_into(existing);
                Status::Ok
            })
        })
    }
}

/// `fmi2SetFMUstate` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Status {
    let function = "fmi2SetFMUstate";
    // SAFETY: the master's component; state is only looked up in the registry.
    unsafe {
        with_state_call(c, Call::SetFmuState, function, |inst| {
            with_snapshot(inst, state, function, |inst, s| {
                if !inst.accepts_state(s.state) {
                    let msg = format!("{function}: a state saved in {} belongs to the other interface type (Model Exchange / Co-Simulation)", s.state.name());
                    return inst.fail(&msg);
                }
                inst.restore(s);
                Status::Ok
            })
        })
    }
}

/// `fmi2FreeFMUstate` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    let function = "fmi2FreeFMUstate";
    // SAFETY: FMI requires state to point to null or to a state from this library; its value
    // is only looked up in the registry (a stale or copied pointer is not found), never read.
    unsafe {
        with_state_call(c, Call::FreeFmuState, function, |inst| {
            if state.is_null() {
                return inst.fail("fmi2FreeFMUstate: FMUstate pointer is null");
            }
            if (*state).is_null() {
                return Status::Ok;
            }
            match states::remove(*state, inst.id, inst.spec.model_identifier) {
                Ok(()) => {
                    *state = std::ptr::null_mut();
                    Status::Ok
                }
                Err(r) => inst.fail(&format!("{function}: {}", r.message())),
            }
        })
    }
}

/// `fmi2SerializedFMUstateSize` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut SizeT,
) -> Status {
    let function = "fmi2SerializedFMUstateSize";
    // SAFETY: FMI requires size to be writable (checked for null); state is looked up.
    unsafe {
        with_state_call(c, Call::SerializedFmuStateSize, function, |inst| {
            if size.is_null() {
                return inst.fail("fmi2SerializedFMUstateSize: size is null");
            }
            with_snapshot(inst, state, function, |inst, s| {
                *size = serialization::serialize(s, inst.spec.guid).len();
                Status::Ok
            })
        })
    }
}

/// `fmi2SerializeFMUstate` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: SizeT,
) -> Status {
    let function = "fmi2SerializeFMUstate";
    // SAFETY: FMI requires bytes to hold size bytes; we write only after checking the length.
    unsafe {
        with_state_call(c, Call::SerializeFmuState, function, |inst| {
            with_snapshot(inst, state, function, |inst, s| {
                // The owner check made s a state of this instance's model: its GUID is ours.
                let data = serialization::serialize(s, inst.spec.guid);
                if size < data.len() || bytes.is_null() {
                    return inst.fail(&format!("fmi2SerializeFMUstate: buffer of {size} bytes is null or smaller than the {} needed", data.len()));
                }
                std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len());
                Status::Ok
            })
        })
    }
}

/// `fmi2DeSerializeFMUstate` of fmi2Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: SizeT,
    state: *mut Fmi2FmuState,
) -> Status {
    let function = "fmi2DeSerializeFMUstate";
    // SAFETY: FMI requires bytes to hold size bytes and state to point to null or our state.
    unsafe {
        with_state_call(c, Call::DeSerializeFmuState, function, |inst| {
            if state.is_null() {
                return inst.fail("fmi2DeSerializeFMUstate: FMUstate pointer is null");
            }
            if !fits::<u8>(size) {
                return too_large(inst, function, size);
            }
            let Some(buf) = slice(bytes as *const u8, size) else {
                return inst.fail("fmi2DeSerializeFMUstate: serializedState is null");
            };
            // Refuse a foreign *state before parsing, so a refused call changes nothing.
            if !(*state).is_null() && !states::is_live(*state) {
                return inst.fail(&format!(
                    "{function}: {}",
                    states::Refusal::Unknown.message()
                ));
            }
            match serialization::deserialize(buf, inst.spec, inst.spec.guid) {
                Ok(snap) if (*state).is_null() => register(inst, snap, state, function),
                Ok(snap) => with_snapshot(inst, *state, function, |_, old| {
                    *old = snap;
                    Status::Ok
                }),
                Err(e) => inst.fail(&format!("{function}: {e}")),
            }
        })
    }
}

// ---------------------------------------------------------------- unsupported optional parts

macro_rules! unsupported {
    ($($name:ident($($arg:ident: $t:ty),*) => $call:ident, $what:literal;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi2Component, $($arg: $t),*) -> Status {
            let function = stringify!($name);
            // SAFETY: the master's component; the other arguments are never read.
            unsafe {
                with_state_call(c, Call::$call, function, |inst| {
                    inst.fail(&format!("{function}: {} is not supported by this FMU", $what))
                })
            }
        }
    )*};
}

unsupported! {
    fmi2GetDirectionalDerivative(
        _u: *const Fmi2ValueReference, _nu: SizeT, _k: *const Fmi2ValueReference, _nk: SizeT,
        _dk: *const Fmi2Real, _du: *mut Fmi2Real
    ) => GetDirectionalDerivative, "providesDirectionalDerivative";
    fmi2SetRealInputDerivatives(
        _vr: *const Fmi2ValueReference, _n: SizeT, _order: *const Fmi2Integer, _v: *const Fmi2Real
    ) => SetRealInputDerivatives, "canInterpolateInputs";
    fmi2GetRealOutputDerivatives(
        _vr: *const Fmi2ValueReference, _n: SizeT, _order: *const Fmi2Integer, _v: *mut Fmi2Real
    ) => GetRealOutputDerivatives, "maxOutputDerivativeOrder > 0";
}

// ---------------------------------------------------------------- status queries

macro_rules! status_queries {
    ($($name:ident($T:ty) => $answer:expr;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi2Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi2Component, kind: c_int, value: *mut $T) -> Status {
            // SAFETY: FMI requires value to be writable; `status_query` checks it for null.
            unsafe { status_query(c, stringify!($name), kind, value, $answer) }
        }
    )*};
}

fn failed(inst: &Instance) -> bool {
    inst.state == State::StepFailed
}

status_queries! {
    fmi2GetStatus(Status) => |inst, kind| (kind == FMI2_DO_STEP_STATUS)
        .then(|| if failed(inst) { Status::Discard } else { Status::Ok });
    fmi2GetRealStatus(Fmi2Real) => |inst, kind| (kind == FMI2_LAST_SUCCESSFUL_TIME)
        .then(|| inst.last_successful_time());
    fmi2GetIntegerStatus(Fmi2Integer) => |_, _| None;
    // After a discarded (diverged) step the slave cannot go on: ask the master to stop.
    fmi2GetBooleanStatus(Fmi2Boolean) => |inst, kind| (kind == FMI2_TERMINATED)
        .then(|| if failed(inst) { FMI2_TRUE } else { FMI2_FALSE });
    fmi2GetStringStatus(Fmi2String) => |_, _| None;
}
