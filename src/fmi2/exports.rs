//! The 34 FMI 2.0 functions with C linkage. Each converts C pointers to Rust slices (refusing
//! null arrays), runs the operation inside `catch_unwind` so no panic crosses the C boundary,
//! and maps the result to an fmi2Status.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::instance::{Instance, Snapshot, INSTANCE_MAGIC, SNAPSHOT_MAGIC};
use super::logger::{emit, Log};
use super::serialization;
use super::state_machine::{Call, State};
use super::types::*;
use crate::models::registry;
use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f` on the instance behind `c`, or answers fmi2Error for a null/stale component.
fn with_instance(
    c: Fmi2Component,
    function: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    if c.is_null() {
        return Status::Error;
    }
    let p = c as *mut Instance;
    // SAFETY: a non-null component is a pointer we returned from fmi2Instantiate. Reading the
    // magic word before forming a reference catches the common misuse of a freed or foreign
    // pointer (best effort: a wild pointer cannot be detected in general).
    if unsafe { std::ptr::addr_of!((*p).magic).read_unaligned() } != INSTANCE_MAGIC {
        return Status::Error;
    }
    let inst = unsafe { &mut *p };
    if inst.state == State::Fatal && function != "fmi2FreeInstance" {
        return Status::Fatal;
    }
    if inst.log.tracing() {
        inst.log.log(Status::Ok, function);
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(status) => status,
        Err(_) => {
            inst.state = State::Fatal;
            inst.log.log(
                Status::Fatal,
                &format!("{function}: internal error (panic caught); the instance is unusable"),
            );
            Status::Fatal
        }
    }
}

/// A slice from a C array, or None if the pointer is null while n > 0.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

fn null_array(inst: &mut Instance, function: &str) -> Status {
    inst.fail(&format!("{function}: null array with nvr > 0"))
}

// ---------------------------------------------------------------- inquiry

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Status {
    with_instance(c, "fmi2SetDebugLogging", |inst| {
        if let Err(s) = inst.guard(Call::SetDebugLogging, "fmi2SetDebugLogging") {
            return s;
        }
        let Some(ptrs) = slice(categories, n) else {
            return inst.fail("fmi2SetDebugLogging: null categories with nCategories > 0");
        };
        let mut names = Vec::with_capacity(n);
        for &p in ptrs {
            if p.is_null() {
                return inst.fail("fmi2SetDebugLogging: null category name");
            }
            names.push(CStr::from_ptr(p).to_string_lossy().into_owned());
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        match inst.log.set_categories(logging_on != FMI2_FALSE, &refs) {
            Ok(()) => Status::Ok,
            Err(e) => inst.fail(&e),
        }
    })
}

// ---------------------------------------------------------------- life cycle

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    _resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // Copy the callbacks now: the struct is only guaranteed valid during this call.
        let callbacks = if functions.is_null() {
            CallbackFunctions {
                logger: None,
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: std::ptr::null_mut(),
            }
        } else {
            *functions
        };
        let name = if instance_name.is_null() {
            None
        } else {
            Some(CStr::from_ptr(instance_name).to_owned())
        };
        let report = |msg: &str| {
            let fallback = CString::new("?").unwrap_or_default();
            emit(
                &callbacks,
                name.as_ref().unwrap_or(&fallback),
                Status::Error,
                "logStatusError",
                msg,
            );
        };
        let Some(name) = name.clone().filter(|n| !n.as_bytes().is_empty()) else {
            report("fmi2Instantiate: instanceName must be a non-empty string");
            return std::ptr::null_mut();
        };
        if functions.is_null() {
            report("fmi2Instantiate: functions (fmi2CallbackFunctions) is null");
            return std::ptr::null_mut();
        }
        if fmu_type != FMI2_CO_SIMULATION {
            report("fmi2Instantiate: only fmi2CoSimulation is supported (this FMU has no Model Exchange interface)");
            return std::ptr::null_mut();
        }
        if guid.is_null() {
            report("fmi2Instantiate: fmuGUID is null");
            return std::ptr::null_mut();
        }
        let guid = CStr::from_ptr(guid).to_string_lossy();
        let Some(spec) = registry::by_guid(&guid) else {
            report(&format!(
                "fmi2Instantiate: GUID {guid} matches no model of this binary (modelDescription.xml and binary disagree)"
            ));
            return std::ptr::null_mut();
        };
        let inst = Box::new(Instance::new(
            spec,
            Log::new(callbacks, name, logging_on != FMI2_FALSE),
        ));
        Box::into_raw(inst) as Fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let inst = c as *mut Instance;
        if (*inst).magic == INSTANCE_MAGIC {
            (*inst).magic = 0;
            drop(Box::from_raw(inst));
        }
    }));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Status {
    with_instance(c, "fmi2SetupExperiment", |inst| {
        let tol = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
        let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        inst.setup_experiment(tol, start_time, stop)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Status {
    with_instance(
        c,
        "fmi2EnterInitializationMode",
        Instance::enter_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Status {
    with_instance(
        c,
        "fmi2ExitInitializationMode",
        Instance::exit_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Status {
    with_instance(c, "fmi2Terminate", Instance::terminate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Status {
    with_instance(c, "fmi2Reset", Instance::reset)
}

// ---------------------------------------------------------------- get / set

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2Real,
) -> Status {
    with_instance(c, "fmi2GetReal", |inst| {
        match (slice(vr, n), slice_mut(value, n)) {
            (Some(vr), Some(out)) => inst.get_real(vr, out),
            _ => null_array(inst, "fmi2GetReal"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2Integer,
) -> Status {
    with_instance(c, "fmi2GetInteger", |inst| {
        match (slice(vr, n), slice_mut(value, n)) {
            (Some(vr), Some(out)) => inst.get_integer(vr, out),
            _ => null_array(inst, "fmi2GetInteger"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2Boolean,
) -> Status {
    with_instance(c, "fmi2GetBoolean", |inst| {
        match (slice(vr, n), slice_mut(value, n)) {
            (Some(vr), Some(out)) => inst.get_boolean(vr, out),
            _ => null_array(inst, "fmi2GetBoolean"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2String,
) -> Status {
    with_instance(c, "fmi2GetString", |inst| {
        if let Err(s) = inst.guard(Call::Get, "fmi2GetString") {
            return s;
        }
        match (slice(vr, n), slice_mut(value, n)) {
            (Some(vr), Some(_)) => match vr.first() {
                None => Status::Ok,
                Some(bad) => inst.fail(&format!("fmi2GetString: unknown value reference {bad} (this model has no String variables)")),
            },
            _ => null_array(inst, "fmi2GetString"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Real,
) -> Status {
    with_instance(c, "fmi2SetReal", |inst| {
        match (slice(vr, n), slice(value, n)) {
            (Some(vr), Some(v)) => inst.set_real(vr, v),
            _ => null_array(inst, "fmi2SetReal"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Integer,
) -> Status {
    with_instance(c, "fmi2SetInteger", |inst| {
        match (slice(vr, n), slice(value, n)) {
            (Some(vr), Some(v)) => inst.set_integer(vr, v),
            _ => null_array(inst, "fmi2SetInteger"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Boolean,
) -> Status {
    with_instance(c, "fmi2SetBoolean", |inst| {
        match (slice(vr, n), slice(value, n)) {
            (Some(vr), Some(v)) => inst.set_boolean(vr, v),
            _ => null_array(inst, "fmi2SetBoolean"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2String,
) -> Status {
    with_instance(c, "fmi2SetString", |inst| {
        if let Err(s) = inst.guard(Call::Set, "fmi2SetString") {
            return s;
        }
        match (slice(vr, n), slice(value, n)) {
            (Some(vr), Some(_)) => match vr.first() {
                None => Status::Ok,
                Some(bad) => inst.fail(&format!("fmi2SetString: unknown value reference {bad} (this model has no String variables)")),
            },
            _ => null_array(inst, "fmi2SetString"),
        }
    })
}

// ---------------------------------------------------------------- FMU state

unsafe fn snapshot_ref<'a>(state: Fmi2FmuState) -> Option<&'a mut Snapshot> {
    if state.is_null() {
        return None;
    }
    let p = state as *mut Snapshot;
    (std::ptr::addr_of!((*p).magic).read_unaligned() == SNAPSHOT_MAGIC).then(|| &mut *p)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    with_instance(c, "fmi2GetFMUstate", |inst| {
        if let Err(s) = inst.guard(Call::GetFmuState, "fmi2GetFMUstate") {
            return s;
        }
        if state.is_null() {
            return inst.fail("fmi2GetFMUstate: FMUstate pointer is null");
        }
        match snapshot_ref(*state) {
            Some(existing) => inst.snapshot_into(existing),
            None if (*state).is_null() => {
                *state = Box::into_raw(Box::new(inst.snapshot())) as Fmi2FmuState
            }
            None => {
                return inst
                    .fail("fmi2GetFMUstate: *FMUstate is neither null nor a state of this library")
            }
        }
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Status {
    with_instance(c, "fmi2SetFMUstate", |inst| {
        if let Err(s) = inst.guard(Call::SetFmuState, "fmi2SetFMUstate") {
            return s;
        }
        match snapshot_ref(state) {
            Some(s) if s.model_identifier_matches(inst) => {
                inst.restore(s);
                Status::Ok
            }
            Some(_) => inst.fail("fmi2SetFMUstate: the state belongs to another model"),
            None => inst.fail("fmi2SetFMUstate: FMUstate is null or not a state of this library"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    with_instance(c, "fmi2FreeFMUstate", |inst| {
        if let Err(s) = inst.guard(Call::FreeFmuState, "fmi2FreeFMUstate") {
            return s;
        }
        if state.is_null() {
            return inst.fail("fmi2FreeFMUstate: FMUstate pointer is null");
        }
        if (*state).is_null() {
            return Status::Ok;
        }
        match snapshot_ref(*state) {
            Some(s) => {
                s.magic = 0;
                drop(Box::from_raw(s as *mut Snapshot));
                *state = std::ptr::null_mut();
                Status::Ok
            }
            None => inst.fail("fmi2FreeFMUstate: not a state of this library"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Status {
    with_instance(c, "fmi2SerializedFMUstateSize", |inst| {
        if let Err(s) = inst.guard(Call::SerializedFmuStateSize, "fmi2SerializedFMUstateSize") {
            return s;
        }
        match (snapshot_ref(state), size.is_null()) {
            (Some(s), false) => {
                *size = serialization::serialize(s, inst.spec.guid()).len();
                Status::Ok
            }
            _ => inst.fail("fmi2SerializedFMUstateSize: FMUstate or size is null or invalid"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Status {
    with_instance(c, "fmi2SerializeFMUstate", |inst| {
        if let Err(s) = inst.guard(Call::SerializeFmuState, "fmi2SerializeFMUstate") {
            return s;
        }
        let Some(s) = snapshot_ref(state) else {
            return inst
                .fail("fmi2SerializeFMUstate: FMUstate is null or not a state of this library");
        };
        let data = serialization::serialize(s, inst.spec.guid());
        if size < data.len() || bytes.is_null() {
            return inst.fail(&format!("fmi2SerializeFMUstate: buffer of {size} bytes is null or smaller than the {} needed", data.len()));
        }
        std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len());
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Status {
    with_instance(c, "fmi2DeSerializeFMUstate", |inst| {
        if let Err(s) = inst.guard(Call::DeSerializeFmuState, "fmi2DeSerializeFMUstate") {
            return s;
        }
        if state.is_null() {
            return inst.fail("fmi2DeSerializeFMUstate: FMUstate pointer is null");
        }
        let Some(buf) = slice(bytes as *const u8, size) else {
            return inst.fail("fmi2DeSerializeFMUstate: serializedState is null");
        };
        match serialization::deserialize(buf, inst.spec, inst.spec.guid()) {
            Ok(snap) => {
                if let Some(old) = snapshot_ref(*state) {
                    *old = snap;
                } else {
                    *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
                }
                Status::Ok
            }
            Err(e) => inst.fail(&format!("fmi2DeSerializeFMUstate: {e}")),
        }
    })
}

// ---------------------------------------------------------------- unsupported optional parts

fn unsupported(inst: &mut Instance, call: Call, function: &str, what: &str) -> Status {
    if let Err(s) = inst.guard(call, function) {
        return s;
    }
    inst.fail(&format!("{function}: {what} is not supported by this FMU"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Status {
    with_instance(c, "fmi2GetDirectionalDerivative", |inst| {
        unsupported(
            inst,
            Call::GetDirectionalDerivative,
            "fmi2GetDirectionalDerivative",
            "providesDirectionalDerivative",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Status {
    with_instance(c, "fmi2SetRealInputDerivatives", |inst| {
        unsupported(
            inst,
            Call::SetRealInputDerivatives,
            "fmi2SetRealInputDerivatives",
            "canInterpolateInputs",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Status {
    with_instance(c, "fmi2GetRealOutputDerivatives", |inst| {
        unsupported(
            inst,
            Call::GetRealOutputDerivatives,
            "fmi2GetRealOutputDerivatives",
            "maxOutputDerivativeOrder > 0",
        )
    })
}

// ---------------------------------------------------------------- co-simulation

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    t: Fmi2Real,
    h: Fmi2Real,
    _no_set_prior: Fmi2Boolean,
) -> Status {
    with_instance(c, "fmi2DoStep", |inst| inst.do_step(t, h))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Status {
    with_instance(c, "fmi2CancelStep", |inst| {
        // fmi2DoStep never returns fmi2Pending, so there is never a step to cancel.
        match inst.guard(Call::CancelStep, "fmi2CancelStep") {
            Err(s) => s,
            Ok(()) => Status::Ok,
        }
    })
}

fn status_query(
    inst: &mut Instance,
    function: &str,
    kind: c_int,
    answer: impl FnOnce(&Instance, c_int) -> bool,
) -> Status {
    if let Err(s) = inst.guard(Call::GetStatus, function) {
        return s;
    }
    if answer(inst, kind) {
        Status::Ok
    } else {
        inst.log.log(
            Status::Discard,
            &format!("{function}: status kind {kind} is not available"),
        );
        Status::Discard
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Status,
) -> Status {
    with_instance(c, "fmi2GetStatus", |inst| {
        if value.is_null() {
            return inst.fail("fmi2GetStatus: value is null");
        }
        status_query(inst, "fmi2GetStatus", kind, |inst, kind| {
            if kind == FMI2_DO_STEP_STATUS {
                *value = if inst.state == State::StepFailed {
                    Status::Discard
                } else {
                    Status::Ok
                };
                true
            } else {
                false
            }
        })
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Real,
) -> Status {
    with_instance(c, "fmi2GetRealStatus", |inst| {
        if value.is_null() {
            return inst.fail("fmi2GetRealStatus: value is null");
        }
        status_query(inst, "fmi2GetRealStatus", kind, |inst, kind| {
            if kind == FMI2_LAST_SUCCESSFUL_TIME {
                *value = inst.last_successful_time();
                true
            } else {
                false
            }
        })
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Integer,
) -> Status {
    with_instance(c, "fmi2GetIntegerStatus", |inst| {
        if value.is_null() {
            return inst.fail("fmi2GetIntegerStatus: value is null");
        }
        status_query(inst, "fmi2GetIntegerStatus", kind, |_, _| false)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Status {
    with_instance(c, "fmi2GetBooleanStatus", |inst| {
        if value.is_null() {
            return inst.fail("fmi2GetBooleanStatus: value is null");
        }
        status_query(inst, "fmi2GetBooleanStatus", kind, |inst, kind| {
            if kind == FMI2_TERMINATED {
                // After a discarded (diverged) step the slave cannot go on: ask the master to stop.
                *value = if inst.state == State::StepFailed {
                    FMI2_TRUE
                } else {
                    FMI2_FALSE
                };
                true
            } else {
                false
            }
        })
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2String,
) -> Status {
    with_instance(c, "fmi2GetStringStatus", |inst| {
        if value.is_null() {
            return inst.fail("fmi2GetStringStatus: value is null");
        }
        status_query(inst, "fmi2GetStringStatus", kind, |_, _| false)
    })
}
