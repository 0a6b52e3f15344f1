//! Turning the C arguments of the FMI functions into Rust: the instance behind a component,
//! slices from C arrays (refusing null), FMU-state pointers, and the bodies that the families
//! of exports (get/set, status queries) share. Every unsafe operation is here or in
//! `exports.rs`, each in its own block with the reason it holds.

use super::handle::Handle;
use super::logger::{emit, Fmi2Logger};
use super::types::*;
pub use crate::engine::c_arrays::{fits, slice, slice_mut};
use crate::engine::handle;
use crate::engine::instance::{Instance, Snapshot};
use crate::engine::logger::Log;
use crate::engine::model::{ModelSpec, Resolver};
use crate::engine::state_machine::Call;
use crate::engine::states;
use std::ffi::{c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

/// Runs `f` on the instance behind `c`, or answers fmi2Error for a null/stale component or an
/// instance busy in another call (see `handle.rs`).
///
/// # Safety
/// `c` is null or a pointer returned by `fmi2Instantiate` (possibly freed since: the magic
/// word catches that common misuse, best effort).
pub unsafe fn with_instance(
    c: Fmi2Component,
    function: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe { handle::call(c, function, f) }
}

/// Refuse a count that cannot describe an array (fmi2Error naming it).
pub fn too_large(inst: &mut Instance, function: &str, n: usize) -> Status {
    inst.fail(&format!(
        "{function}: count {n} is too large for an array (exceeds isize::MAX bytes)"
    ))
}

/// Refuse a null array with a non-zero count.
pub fn null_array(inst: &mut Instance, function: &str) -> Status {
    inst.fail(&format!("{function}: null array with nvr > 0"))
}

/// fmi2GetXXX: value references in, values out.
///
/// # Safety
/// `c` as for `with_instance`; `vr` and `value` null or holding n elements.
pub unsafe fn get<T>(
    c: Fmi2Component,
    function: &'static str,
    (vr, n, value): (*const Fmi2ValueReference, usize, *mut T),
    op: fn(&mut Instance, &str, &[u32], &mut [T]) -> Status,
) -> Status {
    // SAFETY: the caller (the export) passes the master's component and arrays of n elements.
    unsafe {
        with_instance(c, function, |inst| {
            if !(fits::<T>(n) && fits::<Fmi2ValueReference>(n)) {
                return too_large(inst, function, n);
            }
            match (slice(vr, n), slice_mut(value, n)) {
                (Some(vr), Some(out)) => op(inst, function, vr, out),
                _ => null_array(inst, function),
            }
        })
    }
}

/// fmi2SetXXX: value references and values in.
///
/// # Safety
/// `c` as for `with_instance`; `vr` and `value` null or holding n elements.
pub unsafe fn set<T>(
    c: Fmi2Component,
    function: &'static str,
    (vr, n, value): (*const Fmi2ValueReference, usize, *const T),
    op: fn(&mut Instance, &str, &[u32], &[T]) -> Status,
) -> Status {
    // SAFETY: the caller (the export) passes the master's component and arrays of n elements.
    unsafe {
        with_instance(c, function, |inst| {
            if !(fits::<T>(n) && fits::<Fmi2ValueReference>(n)) {
                return too_large(inst, function, n);
            }
            match (slice(vr, n), slice(value, n)) {
                (Some(vr), Some(v)) => op(inst, function, vr, v),
                _ => null_array(inst, function),
            }
        })
    }
}

/// fmi2GetString / fmi2SetString: no model has String variables, so any reference is unknown.
///
/// # Safety
/// `c` as for `with_instance`; `vr` null or holding n elements.
pub unsafe fn no_string_variables(
    c: Fmi2Component,
    call: Call,
    function: &'static str,
    (vr, n): (*const Fmi2ValueReference, usize),
    null_values: bool,
) -> Status {
    // SAFETY: the caller's component and array.
    unsafe {
        with_state_call(c, call, function, |inst| {
            if !fits::<Fmi2String>(n) {
                return too_large(inst, function, n);
            }
            match (slice(vr, n), null_values) {
                (Some([]), false) => Status::Ok,
                (Some([bad, ..]), false) => inst.fail(&format!(
                "{function}: unknown value reference {bad} (this model has no String variables)"
            )),
                _ => null_array(inst, function),
            }
        })
    }
}

/// fmi2GetXXXStatus: `answer` gives the value of a status kind, or None if it is not available.
///
/// # Safety
/// `c` as for `with_instance`; `value` null or writable.
pub unsafe fn status_query<T>(
    c: Fmi2Component,
    function: &'static str,
    kind: c_int,
    value: *mut T,
    answer: fn(&Instance, c_int) -> Option<T>,
) -> Status {
    // SAFETY: the caller's component; value is written only when non-null.
    unsafe {
        with_instance(c, function, |inst| {
            if value.is_null() {
                return inst.fail(&format!("{function}: value is null"));
            }
            if let Err(s) = inst.guard(Call::GetStatus, function) {
                return s;
            }
            match answer(inst, kind) {
                Some(v) => {
                    value.write(v);
                    Status::Ok
                }
                None => {
                    let msg = format!("{function}: status kind {kind} is not available");
                    inst.log.log(Status::Discard, &msg);
                    Status::Discard
                }
            }
        })
    }
}

/// Runs `f` on the snapshot of a live state owned by this instance (taken out of the registry
/// for the duration, so no lock is held while `f` logs), or refuses the state with a message.
pub fn with_snapshot(
    inst: &mut Instance,
    state: Fmi2FmuState,
    function: &str,
    f: impl FnOnce(&mut Instance, &mut Snapshot) -> Status,
) -> Status {
    match states::take(state, inst.id, inst.spec.model_identifier) {
        Ok(mut snap) => {
            let status = f(inst, &mut snap);
            states::put_back(state, snap);
            status
        }
        Err(refusal) => inst.fail(&format!("{function}: {}", refusal.message())),
    }
}

/// Registers a new state of this instance in `*out`, or refuses it beyond the per-instance
/// limit.
///
/// # Safety
/// `out` is writable.
pub unsafe fn register(
    inst: &mut Instance,
    snap: Snapshot,
    out: *mut Fmi2FmuState,
    function: &str,
) -> Status {
    match states::insert(inst.id, Box::new(snap), "fmi2FreeFMUstate") {
        Ok(token) => {
            // SAFETY: the caller's contract.
            unsafe { *out = token };
            Status::Ok
        }
        Err(e) => inst.fail(&format!("{function}: {e}")),
    }
}

/// Runs `f` after the state-machine guard of `call`.
///
/// # Safety
/// `c` as for `with_instance`.
pub unsafe fn with_state_call(
    c: Fmi2Component,
    call: Call,
    function: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: the master's component, checked by `with_instance`.
    unsafe {
        with_instance(c, function, |inst| match inst.guard(call, function) {
            Err(s) => s,
            Ok(()) => f(inst),
        })
    }
}

/// The arguments of fmi2Instantiate that it reads: instanceName, fmuType, fmuGUID, functions,
/// loggingOn.
pub type InstantiateArgs = (
    Fmi2String,
    c_int,
    Fmi2String,
    *const CallbackFunctions,
    Fmi2Boolean,
);

/// fmi2Instantiate for a model table; generated by `fmi2_instantiate!`.
///
/// # Safety
/// The arguments of fmi2Instantiate: each string null or NUL-terminated, `functions` null or
/// valid for the duration of the call.
pub unsafe fn instantiate(table: &'static [ModelSpec], args: InstantiateArgs) -> Fmi2Component {
    // SAFETY: the caller's contract, unchanged.
    unsafe { instantiate_with(table, None, std::ptr::null(), args) }
}

/// The folder of an fmi2 resource location URI (`file:///dir/resources`, `file:/dir`,
/// `file://localhost/dir`, percent-encoded), or None for another scheme.
pub fn resource_folder(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = match rest.strip_prefix("//") {
        Some(r) => &r[r.find('/')?..], // authority (empty or localhost) up to the path
        None => rest,
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let mut path = String::from_utf8(out).ok()?;
    // file:///C:/dir on Windows
    if cfg!(windows) && path.len() > 2 && path.as_bytes()[2] == b':' {
        path.remove(0);
    }
    Some(std::path::PathBuf::from(path))
}

/// fmi2Instantiate for a model table and a resolver of the GUIDs the table does not know (a
/// model generated from a file in the FMU's resources); generated by `fmi2_instantiate!`.
///
/// # Safety
/// As [`instantiate`]; `resources` (fmuResourceLocation) null or NUL-terminated.
pub unsafe fn instantiate_with(
    table: &'static [ModelSpec],
    resolver: Option<Resolver>,
    resources: Fmi2String,
    (instance_name, fmu_type, guid, functions, logging_on): InstantiateArgs,
) -> Fmi2Component {
    // SAFETY: null or NUL-terminated (caller's contract); copied now.
    let resources = unsafe {
        (!resources.is_null()).then(|| CStr::from_ptr(resources).to_string_lossy().into_owned())
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // Copy the callbacks now: the struct is only guaranteed valid during this call.
        // SAFETY: null or valid for this call (caller's contract); both strings likewise.
        let (callbacks, name, guid) = unsafe {
            let callbacks = functions.as_ref().copied().unwrap_or(CallbackFunctions {
                logger: None,
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: std::ptr::null_mut(),
            });
            let owned = |s: Fmi2String| (!s.is_null()).then(|| CStr::from_ptr(s).to_owned());
            (callbacks, owned(instance_name), owned(guid))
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
        if fmu_type != FMI2_CO_SIMULATION && fmu_type != FMI2_MODEL_EXCHANGE {
            report(&format!("fmi2Instantiate: fmuType {fmu_type} is neither fmi2ModelExchange nor fmi2CoSimulation"));
            return std::ptr::null_mut();
        }
        let Some(guid) = guid else {
            report("fmi2Instantiate: fmuGUID is null");
            return std::ptr::null_mut();
        };
        let guid = guid.to_string_lossy();
        let spec = match (ModelSpec::find(table, &guid), resolver) {
            (Some(spec), _) => spec,
            (None, Some(resolve)) => {
                let folder = resources.as_deref().and_then(resource_folder);
                match resolve(&guid, folder.as_deref()) {
                    Ok(spec) => spec,
                    Err(e) => {
                        report(&format!(
                            "fmi2Instantiate: GUID {guid} matches no model of this binary: {e}"
                        ));
                        return std::ptr::null_mut();
                    }
                }
            }
            (None, None) => {
                report(&format!(
                    "fmi2Instantiate: GUID {guid} matches no model of this binary (modelDescription.xml and binary disagree)"
                ));
                return std::ptr::null_mut();
            }
        };
        let model_exchange = fmu_type == FMI2_MODEL_EXCHANGE;
        if model_exchange && !(spec.interface)().has_model_exchange() {
            report(&format!(
                "fmi2Instantiate: {} has no Model Exchange interface (only fmi2CoSimulation)",
                spec.model_identifier
            ));
            return std::ptr::null_mut();
        }
        let log = Log::new(
            Arc::new(Fmi2Logger(callbacks)),
            name,
            logging_on != FMI2_FALSE,
        );
        let mut inst = Instance::new(spec, log);
        inst.model_exchange = model_exchange;
        Box::into_raw(Box::new(Handle::new(inst))) as Fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}
