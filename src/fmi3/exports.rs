//! Every FMI 3.0 function with C linkage (fmi3Functions.h): the common and Co-Simulation ones,
//! Model Exchange (for a model with states), and the optional ones this layer does not provide,
//! which log and answer fmi3Error; Scheduled Execution is in `scheduled_execution.rs`. Each body
//! runs inside `catch_unwind`; a caught panic answers fmi3Fatal.
//!
//! The fmi3Instantiate* functions need the model table; the crate root generates them with
//! `fmi3_instantiate!(TABLE)`, so this layer never names a model.

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use super::instance::{Instance, Kind};
use super::state_machine::Call;
use super::types::LogMessage;
pub use super::types::{Fmi3FmuState, Fmi3Instance, SizeT, Status};
use super::value_references::TIME_VR;
use super::variables::Fmi3Variable;
use crate::engine::c_arrays::{fits, slice, slice_mut};
use crate::engine::handle::{self, Handle};
use crate::engine::instance::Snapshot;
use crate::engine::model::ModelSpec;
use crate::engine::serialization;
use crate::engine::states;
use crate::fmi::vocabulary::BaseType;
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

type Vr = super::types::Fmi3ValueReference;

/// Runs `f` on the instance behind `c`, or answers fmi3Error for a null or unknown instance
/// or one busy in another call, and fmi3Fatal after a fatal error (`engine::handle::call`, as
/// in the FMI 2.0 binding).
///
/// # Safety
/// `c` is null or an instance from fmi3Instantiate* (possibly freed since: the magic word
/// catches that common misuse, best effort).
unsafe fn with_instance(
    c: Fmi3Instance,
    function: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe { handle::call(c, function, f) }
}

/// `with_instance` after the FMI 3.0 guard of `call`.
pub(super) unsafe fn guarded(
    c: Fmi3Instance,
    call: Call,
    function: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: forwarded under the caller's contract.
    unsafe {
        with_instance(c, function, |inst| match inst.guard(call, function) {
            Ok(()) => f(inst),
            Err(s) => s,
        })
    }
}

// ---------------------------------------------------------------- inquiry and life cycle

/// `fmi3GetVersion` of fmi3Functions.h.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Fmi3Instance,
    logging_on: bool,
    n: SizeT,
    categories: *const *const c_char,
) -> Status {
    let function = "fmi3SetDebugLogging";
    // SAFETY: FMI requires categories to hold n NUL-terminated strings (each checked for null).
    unsafe {
        guarded(c, Call::SetDebugLogging, function, |inst| {
            let Some(ptrs) = slice(categories, n) else {
                return inst.fail("fmi3SetDebugLogging: null categories with nCategories > 0");
            };
            if ptrs.iter().any(|p| p.is_null()) {
                return inst.fail("fmi3SetDebugLogging: null category name");
            }
            let names: Vec<String> = ptrs
                .iter()
                .map(|&p| CStr::from_ptr(p).to_string_lossy().into_owned())
                .collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            match inst.engine.log.set_categories(function, logging_on, &refs) {
                Ok(()) => Status::Ok,
                Err(e) => inst.fail(&e),
            }
        })
    }
}

/// The arguments of fmi3InstantiateCoSimulation that it reads.
pub struct InstantiateArgs {
    /// The interface type to create.
    pub kind: Kind,
    /// instanceName.
    pub name: *const c_char,
    /// instantiationToken.
    pub token: *const c_char,
    /// eventModeUsed (refused: this layer has no event mode in Co-Simulation).
    pub event_mode_used: bool,
    /// earlyReturnAllowed (ignored: steps never return early).
    pub early_return_allowed: bool,
    /// loggingOn.
    pub logging_on: bool,
    /// instanceEnvironment, handed back to the logger.
    pub environment: *mut c_void,
    /// logMessage.
    pub log_message: Option<LogMessage>,
}

impl InstantiateArgs {
    /// The arguments every fmi3Instantiate* has (Co-Simulation adds its two event flags).
    pub fn new(
        kind: Kind,
        (name, token): (*const c_char, *const c_char),
        logging_on: bool,
        environment: *mut c_void,
        log_message: Option<LogMessage>,
    ) -> Self {
        InstantiateArgs {
            kind,
            name,
            token,
            event_mode_used: false,
            early_return_allowed: false,
            logging_on,
            environment,
            log_message,
        }
    }
}

/// fmi3InstantiateCoSimulation / ModelExchange / ScheduledExecution for a model table; generated by
/// `fmi3_instantiate!`.
///
/// # Safety
/// Each string null or NUL-terminated; `log_message` null or a valid callback.
pub unsafe fn instantiate(table: &'static [ModelSpec], a: InstantiateArgs) -> Fmi3Instance {
    let function = match a.kind {
        Kind::CoSimulation => "fmi3InstantiateCoSimulation",
        Kind::ModelExchange => "fmi3InstantiateModelExchange",
        Kind::ScheduledExecution => "fmi3InstantiateScheduledExecution",
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let report = |msg: &str| {
            let msg = msg.replace("fmi3InstantiateCoSimulation", function);
            if let Some(log) = a.log_message {
                let m = std::ffi::CString::new(msg).unwrap_or_default();
                // SAFETY: the master's callback with its own environment; strings NUL-terminated.
                unsafe {
                    log(
                        a.environment,
                        Status::Error,
                        c"logStatusError".as_ptr(),
                        m.as_ptr(),
                    )
                };
            }
        };
        // SAFETY: null or NUL-terminated (caller's contract).
        let owned =
            |s: *const c_char| unsafe { (!s.is_null()).then(|| CStr::from_ptr(s).to_owned()) };
        let Some(name) = owned(a.name).filter(|n| !n.as_bytes().is_empty()) else {
            report("fmi3InstantiateCoSimulation: instanceName must be a non-empty string");
            return std::ptr::null_mut();
        };
        if a.event_mode_used {
            report("fmi3InstantiateCoSimulation: eventModeUsed = true is not supported (hasEventMode = false)");
            return std::ptr::null_mut();
        }
        if a.early_return_allowed {
            report("fmi3InstantiateCoSimulation: earlyReturnAllowed = true is not supported (mightReturnEarlyFromDoStep = false)");
            return std::ptr::null_mut();
        }
        let Some(token) = owned(a.token) else {
            report("fmi3InstantiateCoSimulation: instantiationToken is null");
            return std::ptr::null_mut();
        };
        let token = token.to_string_lossy();
        let Some(spec) = ModelSpec::find(table, &token) else {
            report(&format!("fmi3InstantiateCoSimulation: instantiationToken {token} matches no model of this binary (modelDescription.xml and binary disagree)"));
            return std::ptr::null_mut();
        };
        if a.kind == Kind::ModelExchange && !(spec.interface)().has_model_exchange() {
            report(&format!(
                "fmi3InstantiateCoSimulation: {} has no Model Exchange interface (Co-Simulation only)",
                spec.model_identifier
            ));
            return std::ptr::null_mut();
        }
        let log = (a.environment, a.log_message);
        if a.kind == Kind::ScheduledExecution && (spec.interface)().sample_period().is_none() {
            report(&format!(
                "fmi3InstantiateCoSimulation: {} is not a sampled-data model (no Scheduled Execution interface)",
                spec.model_identifier
            ));
            return std::ptr::null_mut();
        }
        let inst = Instance::new(spec, name, a.logging_on, log, a.kind);
        Box::into_raw(Box::new(Handle::new(inst))) as Fmi3Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// fmi3Instantiate* for a model table and a resolver of the instantiation tokens the table
/// does not know (a model generated from a file in the FMU's resources); generated by
/// `fmi3_instantiate!`.
///
/// # Safety
/// As [`instantiate`]; `resource_path` null or NUL-terminated.
pub unsafe fn instantiate_with(
    table: &'static [ModelSpec],
    resolver: Option<crate::engine::model::Resolver>,
    resource_path: *const c_char,
    a: InstantiateArgs,
) -> Fmi3Instance {
    let resolved = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or NUL-terminated (caller's contract).
        let owned = |s: *const c_char| unsafe {
            (!s.is_null()).then(|| CStr::from_ptr(s).to_string_lossy().into_owned())
        };
        let (Some(resolve), Some(token)) = (resolver, owned(a.token)) else {
            return Ok(None);
        };
        if ModelSpec::find(table, &token).is_some() {
            return Ok(None);
        }
        let folder = owned(resource_path).map(std::path::PathBuf::from);
        resolve(&token, folder.as_deref())
            .map(Some)
            .map_err(|e| format!("instantiationToken {token} matches no model of this binary: {e}"))
    }));
    match resolved {
        // SAFETY: the caller's contract, unchanged.
        Ok(Ok(Some(spec))) => unsafe { instantiate(std::slice::from_ref(spec), a) },
        Ok(Ok(None)) => unsafe { instantiate(table, a) },
        Ok(Err(e)) => {
            let function = match a.kind {
                Kind::CoSimulation => "fmi3InstantiateCoSimulation",
                Kind::ModelExchange => "fmi3InstantiateModelExchange",
                Kind::ScheduledExecution => "fmi3InstantiateScheduledExecution",
            };
            if let Some(log) = a.log_message {
                let m = std::ffi::CString::new(format!("{function}: {e}")).unwrap_or_default();
                // SAFETY: the master's callback with its own environment; strings NUL-terminated.
                unsafe {
                    log(
                        a.environment,
                        Status::Error,
                        c"logStatusError".as_ptr(),
                        m.as_ptr(),
                    )
                };
            }
            std::ptr::null_mut()
        }
        Err(_) => std::ptr::null_mut(),
    }
}

/// Generates the exported fmi3Instantiate* functions for a table of `ModelSpec`s.
#[macro_export]
macro_rules! fmi3_instantiate {
    ($table:expr) => {
        $crate::fmi3_instantiate!(@with $table, None);
    };
    ($table:expr, $resolver:expr) => {
        $crate::fmi3_instantiate!(@with $table, Some($resolver));
    };
    (@with $table:expr, $resolver:expr) => {
        /// `fmi3InstantiateCoSimulation` of fmi3Functions.h.
        #[no_mangle]
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instance_name: *const ::std::ffi::c_char,
            instantiation_token: *const ::std::ffi::c_char,
            resource_path: *const ::std::ffi::c_char,
            _visible: bool,
            logging_on: bool,
            event_mode_used: bool,
            early_return_allowed: bool,
            _required_intermediate_variables: *const u32,
            _n_required_intermediate_variables: $crate::fmi3::types::SizeT,
            instance_environment: *mut ::std::ffi::c_void,
            log_message: Option<$crate::fmi3::types::LogMessage>,
            _intermediate_update: *mut ::std::ffi::c_void,
        ) -> *mut ::std::ffi::c_void {
            let args = $crate::fmi3::exports::InstantiateArgs {
                event_mode_used,
                early_return_allowed,
                ..$crate::fmi3::exports::InstantiateArgs::new(
                    $crate::fmi3::instance::Kind::CoSimulation,
                    (instance_name, instantiation_token),
                    logging_on,
                    instance_environment,
                    log_message,
                )
            };
            let table: &'static [$crate::engine::model::ModelSpec] = $table;
            let resolver: Option<$crate::engine::model::Resolver> = $resolver;
            // SAFETY: the master's arguments, forwarded under the same contract.
            unsafe { $crate::fmi3::exports::instantiate_with(table, resolver, resource_path, args) }
        }

        /// `fmi3InstantiateModelExchange` of fmi3Functions.h.
        #[no_mangle]
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub unsafe extern "C" fn fmi3InstantiateModelExchange(
            instance_name: *const ::std::ffi::c_char,
            instantiation_token: *const ::std::ffi::c_char,
            resource_path: *const ::std::ffi::c_char,
            _visible: bool,
            logging_on: bool,
            instance_environment: *mut ::std::ffi::c_void,
            log_message: Option<$crate::fmi3::types::LogMessage>,
        ) -> *mut ::std::ffi::c_void {
            let args = $crate::fmi3::exports::InstantiateArgs::new(
                $crate::fmi3::instance::Kind::ModelExchange,
                (instance_name, instantiation_token),
                logging_on,
                instance_environment,
                log_message,
            );
            let table: &'static [$crate::engine::model::ModelSpec] = $table;
            let resolver: Option<$crate::engine::model::Resolver> = $resolver;
            // SAFETY: the master's arguments, forwarded under the same contract.
            unsafe { $crate::fmi3::exports::instantiate_with(table, resolver, resource_path, args) }
        }

        /// Scheduled Execution of a sampled-data model; the preemption callbacks are not needed
        /// (one model partition, no output clocks).
        #[no_mangle]
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
            instance_name: *const ::std::ffi::c_char,
            instantiation_token: *const ::std::ffi::c_char,
            resource_path: *const ::std::ffi::c_char,
            _visible: bool,
            logging_on: bool,
            instance_environment: *mut ::std::ffi::c_void,
            log_message: Option<$crate::fmi3::types::LogMessage>,
            _clock_update: *mut ::std::ffi::c_void,
            _lock_preemption: *mut ::std::ffi::c_void,
            _unlock_preemption: *mut ::std::ffi::c_void,
        ) -> *mut ::std::ffi::c_void {
            let args = $crate::fmi3::exports::InstantiateArgs::new(
                $crate::fmi3::instance::Kind::ScheduledExecution,
                (instance_name, instantiation_token),
                logging_on,
                instance_environment,
                log_message,
            );
            let table: &'static [$crate::engine::model::ModelSpec] = $table;
            let resolver: Option<$crate::engine::model::Resolver> = $resolver;
            // SAFETY: the master's arguments, forwarded under the same contract.
            unsafe { $crate::fmi3::exports::instantiate_with(table, resolver, resource_path, args) }
        }
    };
}

/// `fmi3FreeInstance` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    // SAFETY: null, or an instance from fmi3Instantiate* (checked by its magic word); freed
    // now, or by the call in progress when it returns (a logger that frees its instance).
    let _ = catch_unwind(AssertUnwindSafe(|| unsafe { handle::free::<Instance>(c) }));
}

/// `fmi3EnterInitializationMode` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Status {
    let tol = tolerance_defined.then_some(tolerance);
    let stop = stop_time_defined.then_some(stop_time);
    let function = "fmi3EnterInitializationMode";
    // SAFETY: the master's instance; the other arguments are plain values.
    unsafe {
        guarded(c, Call::EnterInitializationMode, function, |inst| {
            // A clock's last tick may fall on the stop time: its activation steps the
            // engine one period past it, so Scheduled Execution does not bound the engine.
            let stop = stop.filter(|_| inst.kind != Kind::ScheduledExecution);
            inst.interval_reported = false;
            inst.activation_time = None;
            match inst
                .engine
                .setup_experiment(function, tol, start_time, stop)
            {
                Status::Ok => inst.engine.enter_initialization_mode(function),
                s => s,
            }
        })
    }
}

macro_rules! life_cycle {
    ($($name:ident => $call:ident, $op:ident;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance) -> Status {
            // SAFETY: the master's instance, checked by `with_instance`.
            let function = stringify!($name);
            unsafe { guarded(c, Call::$call, function, |inst| inst.engine.$op(function)) }
        }
    )*};
}

life_cycle! {
    fmi3ExitInitializationMode => ExitInitializationMode, exit_initialization_mode;
    fmi3Terminate => Terminate, terminate;
    fmi3Reset => Reset, reset;
}

/// `fmi3DoStep` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    t: f64,
    h: f64,
    _no_set_fmu_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    let function = "fmi3DoStep";
    // SAFETY: FMI requires the four outputs to be writable (checked for null first).
    unsafe {
        guarded(c, Call::DoStep, function, |inst| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return inst.fail("fmi3DoStep: null output argument");
            }
            let status = inst.engine.do_step(function, t, h);
            event_handling_needed.write(false);
            early_return.write(false);
            // After a discarded (diverged) step the FMU cannot go on: ask the master to stop.
            terminate_simulation.write(status == Status::Discard);
            last_successful_time.write(inst.engine.last_successful_time());
            status
        })
    }
}

// ---------------------------------------------------------------- get and set

/// Marks `time` among the engine value references of an fmi3GetFloat64.
const TIME_SLOT: u32 = u32::MAX;

/// How one FMI 3.0 type reaches the engine: its variables and the engine call that moves the
/// values of the value references in `inst.scratch_vrs`.
trait Fmi3Type: Copy {
    const NAME: &'static str;
    /// Whether `time` (a Float64) is read through this type.
    const HAS_TIME: bool = false;
    fn holds(v: &Fmi3Variable) -> bool;
    fn get(inst: &mut Instance, function: &str, vrs: &[u32], out: &mut [Self]) -> Status;
    fn set(inst: &mut Instance, function: &str, vrs: &[u32], vals: &[Self]) -> Status;
}

impl Fmi3Type for f64 {
    const NAME: &'static str = "Float64";
    const HAS_TIME: bool = true;
    fn holds(v: &Fmi3Variable) -> bool {
        v.base == BaseType::Real
    }
    fn get(inst: &mut Instance, function: &str, vrs: &[u32], out: &mut [f64]) -> Status {
        if !vrs.contains(&TIME_SLOT) {
            return inst.engine.get_real(function, vrs, out);
        }
        for (o, &r) in out.iter_mut().zip(vrs) {
            let s = if r == TIME_SLOT {
                *o = inst.time();
                Status::Ok
            } else {
                inst.engine
                    .get_real(function, &[r], std::slice::from_mut(o))
            };
            if s != Status::Ok {
                return s;
            }
        }
        Status::Ok
    }
    fn set(inst: &mut Instance, function: &str, vrs: &[u32], vals: &[f64]) -> Status {
        if vrs.contains(&TIME_SLOT) {
            return inst.fail(&format!(
                "{function}: time (the independent variable) cannot be set"
            ));
        }
        inst.engine.set_real(function, vrs, vals)
    }
}

/// Int32 (Integer variables), Int64 (enumerations, as FMI 3.0 prescribes) and Boolean, through
/// the engine's i32 calls and the instance's i32 scratch buffer.
macro_rules! integer_like {
    ($($T:ty: $name:literal, $holds:expr, $get:ident, $set:ident, $from:expr, $to:expr;)*) => {$(
        impl Fmi3Type for $T {
            const NAME: &'static str = $name;
            fn holds(v: &Fmi3Variable) -> bool {
                $holds(v)
            }
            fn get(inst: &mut Instance, function: &str, vrs: &[u32], out: &mut [$T]) -> Status {
                let mut buf = std::mem::take(&mut inst.scratch_ints);
                buf.clear();
                buf.resize(vrs.len(), 0);
                let s = inst.engine.$get(function, vrs, &mut buf);
                if s == Status::Ok {
                    for (o, &b) in out.iter_mut().zip(&buf) {
                        *o = $from(b);
                    }
                }
                inst.scratch_ints = buf;
                s
            }
            fn set(inst: &mut Instance, function: &str, vrs: &[u32], vals: &[$T]) -> Status {
                let mut buf = std::mem::take(&mut inst.scratch_ints);
                buf.clear();
                let mut bad = None;
                for &x in vals {
                    match $to(x) {
                        Some(b) => buf.push(b),
                        None => {
                            bad = Some(x);
                            break;
                        }
                    }
                }
                let s = match bad {
                    Some(x) => inst.fail(&format!(
                        "{function}: value {x} is out of range; nothing was set"
                    )),
                    None => inst.engine.$set(function, vrs, &buf),
                };
                inst.scratch_ints = buf;
                s
            }
        }
    )*};
}

integer_like! {
    i32: "Int32", |v: &Fmi3Variable| v.base == BaseType::Integer && !v.enumeration,
        get_integer, set_integer, |b: i32| b, |x: i32| Some(x);
    i64: "Int64", |v: &Fmi3Variable| v.enumeration,
        get_integer, set_integer, |b: i32| b as i64, |x: i64| i32::try_from(x).ok();
    bool: "Boolean", |v: &Fmi3Variable| v.base == BaseType::Boolean,
        get_boolean, set_boolean, |b: i32| b != 0, |x: bool| Some(x as i32);
}

/// Fills `inst.scratch_vrs` with the engine value references behind `vrs` (each array
/// expanded to its elements, `time` as TIME_SLOT), refusing an unknown value
/// reference, one of another type, and an nValues that is not the number of values they hold.
fn expand<T: Fmi3Type>(
    inst: &mut Instance,
    function: &str,
    vrs: &[Vr],
    n_values: SizeT,
) -> Result<(), Status> {
    let mut out = std::mem::take(&mut inst.scratch_vrs);
    out.clear();
    let mut problem = None;
    for &vr in vrs {
        if vr == TIME_VR && T::HAS_TIME {
            out.push(TIME_SLOT);
            continue;
        }
        match inst.vars.find(vr) {
            Some(v) if T::holds(v) => out.extend(v.first..v.first + v.count() as u32),
            Some(v) => {
                problem = Some(format!(
                    "{function}: value reference {vr} is {}, not a {} variable",
                    v.name,
                    T::NAME
                ));
                break;
            }
            None => {
                problem = Some(format!(
                    "{function}: unknown value reference {vr} (no {} variable has it; an array has the value reference of its first element)",
                    T::NAME
                ));
                break;
            }
        }
    }
    if problem.is_none() && out.len() != n_values {
        problem = Some(format!(
            "{function}: nValues = {n_values}, but the {} value references hold {} values (an array counts its elements)",
            vrs.len(),
            out.len()
        ));
    }
    inst.scratch_vrs = out;
    match problem {
        Some(msg) => Err(inst.fail(&msg)),
        None => Ok(()),
    }
}

/// The engine value references behind the master's (vr, nvr), checked against nValues, in the
/// instance's scratch buffer taken out of it (`run_with` puts it back).
///
/// # Safety
/// `vr` is null or holds nvr elements (FMI's contract).
unsafe fn engine_vrs<T: Fmi3Type>(
    inst: &mut Instance,
    function: &str,
    (vr, nvr): (*const Vr, SizeT),
    n_values: SizeT,
) -> Result<Vec<u32>, Status> {
    // SAFETY: the caller's contract; null with nvr > 0 is refused by `slice`.
    let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
        return Err(inst.fail(&format!(
            "{function}: null valueReferences with nValueReferences > 0"
        )));
    };
    expand::<T>(inst, function, vrs, n_values)?;
    Ok(std::mem::take(&mut inst.scratch_vrs))
}

/// Runs `f` with the engine value references and gives the scratch buffer back.
fn run_with(
    inst: &mut Instance,
    vrs: Vec<u32>,
    f: impl FnOnce(&mut Instance, &[u32]) -> Status,
) -> Status {
    let s = f(inst, &vrs);
    inst.scratch_vrs = vrs;
    s
}

/// The body of every fmi3GetXXX of a type with variables.
///
/// # Safety
/// `vr` and `values` are null or hold nvr and nValues elements (FMI's contract).
unsafe fn get_values<T: Fmi3Type>(
    c: Fmi3Instance,
    function: &'static str,
    vr: (*const Vr, SizeT),
    (values, n_values): (*mut T, SizeT),
) -> Status {
    // SAFETY: forwarded under the caller's contract; null arrays are refused by `slice_mut`.
    unsafe {
        guarded(c, Call::Get, function, |inst| {
            match engine_vrs::<T>(inst, function, vr, n_values) {
                Ok(vrs) => run_with(inst, vrs, |inst, vrs| match slice_mut(values, n_values) {
                    Some(out) => T::get(inst, function, vrs, out),
                    None => inst.fail(&format!("{function}: null values with nValues > 0")),
                }),
                Err(s) => s,
            }
        })
    }
}

/// The body of every fmi3SetXXX of a type with variables.
///
/// # Safety
/// `vr` and `values` are null or hold nvr and nValues elements (FMI's contract).
unsafe fn set_values<T: Fmi3Type>(
    c: Fmi3Instance,
    function: &'static str,
    vr: (*const Vr, SizeT),
    (values, n_values): (*const T, SizeT),
) -> Status {
    // SAFETY: forwarded under the caller's contract; null arrays are refused by `slice`.
    unsafe {
        guarded(c, Call::Set, function, |inst| {
            match engine_vrs::<T>(inst, function, vr, n_values) {
                Ok(vrs) => run_with(inst, vrs, |inst, vrs| match slice(values, n_values) {
                    Some(vals) => T::set(inst, function, vrs, vals),
                    None => inst.fail(&format!("{function}: null values with nValues > 0")),
                }),
                Err(s) => s,
            }
        })
    }
}

/// The exported get/set pair of each type with variables.
macro_rules! get_set {
    ($($get:ident, $set:ident: $T:ty;)*) => {$(
        #[doc = concat!("`", stringify!($get), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: Fmi3Instance,
            vr: *const Vr,
            nvr: SizeT,
            values: *mut $T,
            n_values: SizeT,
        ) -> Status {
            // SAFETY: the master's arrays, checked for null by `get_values`.
            unsafe { get_values(c, stringify!($get), (vr, nvr), (values, n_values)) }
        }

        #[doc = concat!("`", stringify!($set), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: Fmi3Instance,
            vr: *const Vr,
            nvr: SizeT,
            values: *const $T,
            n_values: SizeT,
        ) -> Status {
            // SAFETY: the master's arrays, checked for null by `set_values`.
            unsafe { set_values(c, stringify!($set), (vr, nvr), (values, n_values)) }
        }
    )*};
}

get_set! {
    fmi3GetFloat64, fmi3SetFloat64: f64;
    fmi3GetInt32, fmi3SetInt32: i32;
    fmi3GetInt64, fmi3SetInt64: i64;
    fmi3GetBoolean, fmi3SetBoolean: bool;
}

/// Types no model uses: any value reference is unknown; an empty call is legal.
macro_rules! no_variables {
    ($($name:ident($($arg:ident: $t:ty),*) => $call:ident;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, vr: *const Vr, nvr: SizeT, $($arg: $t),*) -> Status {
            let function = stringify!($name);
            $(let _ = $arg;)*
            // SAFETY: FMI requires vr to hold nvr elements; values are never touched.
            unsafe {
                guarded(c, Call::$call, function, |inst| match slice(vr, nvr) {
                    Some([]) => Status::Ok,
                    Some([bad, ..]) => inst.fail(&format!("{function}: unknown value reference {bad} (this model has no variables of this type)")),
                    None => inst.fail(&format!("{function}: null array with nValueReferences > 0")),
                })
            }
        }
    )*};
}

no_variables! {
    fmi3GetFloat32(_v: *mut f32, _n: SizeT) => Get;
    fmi3GetInt8(_v: *mut i8, _n: SizeT) => Get;
    fmi3GetUInt8(_v: *mut u8, _n: SizeT) => Get;
    fmi3GetInt16(_v: *mut i16, _n: SizeT) => Get;
    fmi3GetUInt16(_v: *mut u16, _n: SizeT) => Get;
    fmi3GetUInt32(_v: *mut u32, _n: SizeT) => Get;
    fmi3GetUInt64(_v: *mut u64, _n: SizeT) => Get;
    fmi3GetString(_v: *mut *const c_char, _n: SizeT) => Get;
    fmi3GetBinary(_sizes: *mut SizeT, _v: *mut *const u8, _n: SizeT) => Get;
    fmi3GetClock(_v: *mut bool) => Get;
    fmi3SetFloat32(_v: *const f32, _n: SizeT) => Set;
    fmi3SetInt8(_v: *const i8, _n: SizeT) => Set;
    fmi3SetUInt8(_v: *const u8, _n: SizeT) => Set;
    fmi3SetInt16(_v: *const i16, _n: SizeT) => Set;
    fmi3SetUInt16(_v: *const u16, _n: SizeT) => Set;
    fmi3SetUInt32(_v: *const u32, _n: SizeT) => Set;
    fmi3SetUInt64(_v: *const u64, _n: SizeT) => Set;
    fmi3SetString(_v: *const *const c_char, _n: SizeT) => Set;
    fmi3SetBinary(_sizes: *const SizeT, _v: *const *const u8, _n: SizeT) => Set;
    fmi3SetClock(_v: *const bool) => Set;
}

// ---------------------------------------------------------------- FMU state

/// `fmi3GetFMUState` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Status {
    let function = "fmi3GetFMUState";
    // SAFETY: FMI requires state to point to null or to a state from this library; its value
    // is only looked up in the registry, never dereferenced.
    unsafe {
        guarded(c, Call::FmuState, function, |inst| {
            if state.is_null() {
                return inst.fail("fmi3GetFMUState: FMUState pointer is null");
            }
            if (*state).is_null() {
                let snap = inst.engine.snapshot();
                return match states::insert(inst.engine.id, Box::new(snap), "fmi3FreeFMUState") {
                    Ok(token) => {
                        *state = token;
                        Status::Ok
                    }
                    Err(e) => inst.fail(&format!("{function}: {e}")),
                };
            }
            with_snapshot(inst, *state, function, |inst, s| {
                inst.engine.snapshot_into(s);
                Status::Ok
            })
        })
    }
}

fn with_snapshot(
    inst: &mut Instance,
    state: Fmi3FmuState,
    function: &str,
    f: impl FnOnce(&mut Instance, &mut Snapshot) -> Status,
) -> Status {
    match states::take(state, inst.engine.id, inst.engine.spec.model_identifier) {
        Ok(mut snap) => {
            let status = f(inst, &mut snap);
            states::put_back(state, snap);
            status
        }
        Err(r) => inst.fail(&format!("{function}: {}", r.message())),
    }
}

/// `fmi3SetFMUState` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> Status {
    let function = "fmi3SetFMUState";
    // SAFETY: the master's instance; state is only looked up in the registry.
    unsafe {
        guarded(c, Call::FmuState, function, |inst| {
            with_snapshot(inst, state, function, |inst, s| {
                if !inst.engine.accepts_state(s.state) {
                    return inst
                        .fail("fmi3SetFMUState: the state belongs to the other interface type (Model Exchange / Co-Simulation)");
                }
                inst.engine.restore(s);
                Status::Ok
            })
        })
    }
}

/// `fmi3FreeFMUState` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Status {
    let function = "fmi3FreeFMUState";
    // SAFETY: FMI requires state to point to null or to a state from this library.
    unsafe {
        guarded(c, Call::FmuState, function, |inst| {
            if state.is_null() {
                return inst.fail("fmi3FreeFMUState: FMUState pointer is null");
            }
            if (*state).is_null() {
                return Status::Ok;
            }
            match states::remove(*state, inst.engine.id, inst.engine.spec.model_identifier) {
                Ok(()) => {
                    *state = std::ptr::null_mut();
                    Status::Ok
                }
                Err(r) => inst.fail(&format!("{function}: {}", r.message())),
            }
        })
    }
}

/// `fmi3SerializedFMUStateSize` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut SizeT,
) -> Status {
    let function = "fmi3SerializedFMUStateSize";
    // SAFETY: FMI requires size to be writable (checked for null).
    unsafe {
        guarded(c, Call::FmuState, function, |inst| {
            if size.is_null() {
                return inst.fail("fmi3SerializedFMUStateSize: size is null");
            }
            with_snapshot(inst, state, function, |inst, s| {
                *size = serialization::serialize(s, inst.engine.spec.guid).len();
                Status::Ok
            })
        })
    }
}

/// `fmi3SerializeFMUState` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut u8,
    size: SizeT,
) -> Status {
    let function = "fmi3SerializeFMUState";
    // SAFETY: FMI requires bytes to hold size bytes; we write only after checking the length.
    unsafe {
        guarded(c, Call::FmuState, function, |inst| {
            with_snapshot(inst, state, function, |inst, s| {
                let data = serialization::serialize(s, inst.engine.spec.guid);
                if size < data.len() || bytes.is_null() {
                    return inst.fail(&format!("fmi3SerializeFMUState: buffer of {size} bytes is null or smaller than the {} needed", data.len()));
                }
                std::ptr::copy_nonoverlapping(data.as_ptr(), bytes, data.len());
                Status::Ok
            })
        })
    }
}

/// `fmi3DeserializeFMUState` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Fmi3Instance,
    bytes: *const u8,
    size: SizeT,
    state: *mut Fmi3FmuState,
) -> Status {
    let function = "fmi3DeserializeFMUState";
    // SAFETY: FMI requires bytes to hold size bytes and state to point to null or our state.
    unsafe {
        guarded(c, Call::FmuState, function, |inst| {
            if state.is_null() {
                return inst.fail("fmi3DeserializeFMUState: FMUState pointer is null");
            }
            if !fits::<u8>(size) {
                return inst.fail("fmi3DeserializeFMUState: size is too large");
            }
            let Some(buf) = slice(bytes, size) else {
                return inst.fail("fmi3DeserializeFMUState: serializedState is null");
            };
            if !(*state).is_null() && !states::is_live(*state) {
                return inst.fail(&format!(
                    "{function}: {}",
                    states::Refusal::Unknown.message()
                ));
            }
            let spec = inst.engine.spec;
            match serialization::deserialize(buf, spec, spec.guid) {
                Ok(snap) if (*state).is_null() => {
                    match states::insert(inst.engine.id, Box::new(snap), "fmi3FreeFMUState") {
                        Ok(token) => {
                            *state = token;
                            Status::Ok
                        }
                        Err(e) => inst.fail(&format!("{function}: {e}")),
                    }
                }
                Ok(snap) => with_snapshot(inst, *state, function, |_, old| {
                    *old = snap;
                    Status::Ok
                }),
                Err(e) => inst.fail(&format!("{function}: {e}")),
            }
        })
    }
}

// ---------------------------------------------------------------- not provided

/// Optional functions this FMU does not provide: a log line and fmi3Error in every state.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $t:ty),*) => $what:literal;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, $($arg: $t),*) -> Status {
            let function = stringify!($name);
            $(let _ = $arg;)*
            // SAFETY: the master's instance; the other arguments are never read.
            unsafe {
                guarded(c, Call::Unsupported, function, |inst| {
                    inst.fail(&format!("{function}: {} is not supported by this FMU", $what))
                })
            }
        }
    )*};
}

type P = *mut c_void;

unsupported! {
    fmi3EnterStepMode() => "event mode (hasEventMode = false)";
    fmi3EnterConfigurationMode() => "configuration mode (no structural parameters)";
    fmi3ExitConfigurationMode() => "configuration mode (no structural parameters)";
    fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates";
    fmi3GetNumberOfVariableDependencies(_vr: Vr, _n: P) => "variable dependency information";
    fmi3GetVariableDependencies(_vr: Vr, _a: P, _b: P, _k: P, _d: P, _n: SizeT) => "variable dependency information";
    fmi3GetDirectionalDerivative(_a: P, _b: SizeT, _k: P, _d: SizeT, _e: P, _f: SizeT, _g: P, _h: SizeT) => "providesDirectionalDerivatives";
    fmi3GetAdjointDerivative(_a: P, _b: SizeT, _k: P, _d: SizeT, _e: P, _f: SizeT, _g: P, _h: SizeT) => "providesAdjointDerivatives";
    fmi3GetOutputDerivatives(_vr: P, _nvr: SizeT, _orders: P, _v: P, _n: SizeT) => "maxOutputDerivativeOrder > 0";
    fmi3GetIntervalFraction(_vr: P, _n: SizeT, _a: P, _b: P, _q: P) => "clocks";
    fmi3GetShiftFraction(_vr: P, _n: SizeT, _a: P, _b: P) => "clocks";
    fmi3SetIntervalDecimal(_vr: P, _n: SizeT, _a: P) => "clocks";
    fmi3SetIntervalFraction(_vr: P, _n: SizeT, _a: P, _b: P) => "clocks";
    fmi3SetShiftDecimal(_vr: P, _n: SizeT, _a: P) => "clocks";
    fmi3SetShiftFraction(_vr: P, _n: SizeT, _a: P, _b: P) => "clocks";
}

// ---------------------------------------------------------------- Model Exchange (the plant)

/// `fmi3SetTime` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, time: f64) -> Status {
    // SAFETY: the master's instance; time is a plain value.
    unsafe {
        guarded(c, Call::SetTime, "fmi3SetTime", |i| {
            i.engine.set_time("fmi3SetTime", time)
        })
    }
}

/// `fmi3SetContinuousStates` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    c: Fmi3Instance,
    x: *const f64,
    nx: SizeT,
) -> Status {
    let function = "fmi3SetContinuousStates";
    // SAFETY: FMI requires x to hold nx elements; null refused when nx > 0.
    unsafe {
        guarded(c, Call::SetContinuousStates, function, |inst| {
            match slice(x, nx) {
                Some(x) => inst.engine.set_continuous_states(function, x),
                None => inst.fail("fmi3SetContinuousStates: null array with nContinuousStates > 0"),
            }
        })
    }
}

/// The functions that fill an array of nx reals: states, derivatives, nominals.
macro_rules! real_vectors {
    ($($name:ident => $call:ident, $op:ident;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, out: *mut f64, n: SizeT) -> Status {
            let function = stringify!($name);
            // SAFETY: FMI requires out to hold n writable elements; null refused when n > 0.
            unsafe {
                guarded(c, Call::$call, function, |inst| match slice_mut(out, n) {
                    Some(out) => inst.engine.$op(function, out),
                    None => inst.fail(&format!("{function}: null array with n > 0")),
                })
            }
        }
    )*};
}

real_vectors! {
    fmi3GetContinuousStates => GetContinuousStates, get_continuous_states;
    fmi3GetContinuousStateDerivatives => GetContinuousStates, get_derivatives;
    fmi3GetNominalsOfContinuousStates => GetNominals, get_nominals;
}

/// `fmi3GetEventIndicators` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    c: Fmi3Instance,
    _indicators: *mut f64,
    ni: SizeT,
) -> Status {
    // SAFETY: the master's instance; the array is never written (the model has none).
    unsafe {
        guarded(
            c,
            Call::GetContinuousStates,
            "fmi3GetEventIndicators",
            |inst| {
                inst.engine
                    .get_event_indicators("fmi3GetEventIndicators", ni)
            },
        )
    }
}

/// fmi3GetNumberOfContinuousStates / fmi3GetNumberOfEventIndicators.
macro_rules! counts {
    ($($name:ident => $count:expr;)*) => {$(
        #[doc = concat!("`", stringify!($name), "` of fmi3Functions.h.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, n: *mut SizeT) -> Status {
            let function = stringify!($name);
            // SAFETY: FMI requires n to be writable (checked for null).
            unsafe {
                guarded(c, Call::GetNumbers, function, |inst| {
                    if n.is_null() {
                        return inst.fail(&format!("{function}: null pointer"));
                    }
                    n.write($count(inst));
                    Status::Ok
                })
            }
        }
    )*};
}

counts! {
    fmi3GetNumberOfContinuousStates => |inst: &Instance| inst.engine.iface.states().len();
    fmi3GetNumberOfEventIndicators => |_: &Instance| 0;
}

/// `fmi3EnterEventMode` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Status {
    let function = "fmi3EnterEventMode";
    // SAFETY: the master's instance, checked by `with_instance`.
    unsafe {
        with_instance(c, function, |inst| {
            if !inst.engine.model_exchange {
                return inst.fail("fmi3EnterEventMode: event mode is not supported by this FMU in Co-Simulation (hasEventMode = false)");
            }
            match inst.guard(Call::EnterEventMode, function) {
                Ok(()) => inst.engine.enter_event_mode(function),
                Err(s) => s,
            }
        })
    }
}

/// `fmi3EnterContinuousTimeMode` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Status {
    let function = "fmi3EnterContinuousTimeMode";
    // SAFETY: the master's instance, checked by `with_instance`.
    unsafe {
        guarded(c, Call::EnterContinuousTimeMode, function, |inst| {
            inst.engine.enter_continuous_time_mode(function)
        })
    }
}

/// `fmi3UpdateDiscreteStates` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Fmi3Instance,
    discrete_states_need_update: *mut bool,
    terminate_simulation: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_time_defined: *mut bool,
    next_event_time: *mut f64,
) -> Status {
    let function = "fmi3UpdateDiscreteStates";
    // SAFETY: FMI requires the six outputs to be writable (checked for null first).
    unsafe {
        guarded(c, Call::UpdateDiscreteStates, function, |inst| {
            let flags = [
                discrete_states_need_update,
                terminate_simulation,
                nominals_changed,
                values_changed,
                next_event_time_defined,
            ];
            if flags.iter().any(|p| p.is_null()) || next_event_time.is_null() {
                return inst.fail("fmi3UpdateDiscreteStates: null output argument");
            }
            let status = inst.engine.new_discrete_states(function);
            if status == Status::Ok {
                flags.iter().for_each(|p| p.write(false));
                next_event_time.write(0.0);
            }
            status
        })
    }
}

/// `fmi3CompletedIntegratorStep` of fmi3Functions.h.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: Fmi3Instance,
    _no_set_fmu_state_prior: bool,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> Status {
    let function = "fmi3CompletedIntegratorStep";
    // SAFETY: FMI requires both flags to be writable (checked for null first).
    unsafe {
        guarded(c, Call::CompletedIntegratorStep, function, |inst| {
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return inst.fail("fmi3CompletedIntegratorStep: null output flag");
            }
            let status = inst.engine.completed_integrator_step(function);
            if status == Status::Ok {
                enter_event_mode.write(false);
                terminate_simulation.write(false);
            }
            status
        })
    }
}
