//! Every message of a refused call names the function the master called, in its own standard:
//! the engine under both bindings takes the name from the binding (issue 18). Before, the engine
//! wrote FMI 2.0 names and the FMI 3.0 sink rewrote them by text, which named the wrong function
//! for, e.g., fmi3SetInt64 (written "fmi3SetInt32") and the FMU-state limit (fmi3FreeFMUstate,
//! not fmi3FreeFMUState).
//! Each case provokes one refusal of the engine itself (not of the binding's own checks) and
//! checks the message's first word; no message of an FMI 3.0 instance may name an fmi2 function.

#[path = "common/linked.rs"]
mod linked;

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::null_mut;
use tsfuzzy_fmu::engine::states::MAX_PER_INSTANCE;
use tsfuzzy_fmu::fmi::vocabulary::BaseType;
use tsfuzzy_fmu::fmi2::exports as fmi2;
use tsfuzzy_fmu::fmi2::types::{
    CallbackFunctions, Logger, Status, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_TRUE,
};
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::value_references::fmi3_vr;
use tsfuzzy_fmu::models::registry;
use tsfuzzy_fmu::{fmi2Instantiate, fmi3InstantiateCoSimulation};

/// Collects the messages of an FMI 3.0 instance (the environment is a `RefCell<Vec<String>>`).
unsafe extern "C" fn collect(env: *mut c_void, _: Status, _: *const c_char, msg: *const c_char) {
    // SAFETY: the environment is the test's vector, alive for the instance's life; the message
    // is a NUL-terminated string for the duration of the call.
    unsafe {
        let lines = &*(env as *const RefCell<Vec<String>>);
        lines
            .borrow_mut()
            .push(CStr::from_ptr(msg).to_string_lossy().into_owned());
    }
}

/// The FMI 3.0 value reference of `name` in the model `id`.
fn vr3(id: &str, name: &str) -> u32 {
    let spec = registry::by_identifier(id).unwrap();
    fmi3_vr((spec.interface)().by_name(name).unwrap())
}

/// Runs `f` on a fresh FMI 3.0 Co-Simulation instance of `id` in initialization mode and
/// returns the status of `f` with every message logged during it.
fn fmi3_call(id: &str, f: impl FnOnce(*mut c_void) -> Status) -> (Status, Vec<String>) {
    let spec = registry::by_identifier(id).unwrap();
    let (name, token) = (
        CString::new("names").unwrap(),
        CString::new(spec.guid).unwrap(),
    );
    let lines = Box::new(RefCell::new(Vec::<String>::new()));
    let env = &*lines as *const RefCell<Vec<String>> as *mut c_void;
    // SAFETY: valid strings and callback; the environment outlives the instance, freed once.
    let status = unsafe {
        let c = fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            true,
            false,
            false,
            std::ptr::null(),
            0,
            env,
            Some(collect),
            null_mut(),
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Status::Ok
        );
        lines.borrow_mut().clear();
        let s = f(c);
        fmi3FreeInstance(c);
        s
    };
    (status, lines.into_inner())
}

/// The calls of one case, on an instance in initialization mode.
type Call = Box<dyn FnOnce(*mut c_void) -> Status>;

#[test]
fn fmi3_refusals_name_the_fmi3_function_called() {
    let estimator = vr3("TsFuzzyMrac", "estimator");
    let u_max = vr3("TsFuzzyMrac", "uMax");
    let omega0 = vr3("TsFuzzyMrac", "omega0");
    let cases: Vec<(&str, &str, Call)> = vec![
        // An enumeration item the type does not have: the engine's range check.
        (
            "fmi3SetInt64",
            "TsFuzzyMrac",
            Box::new(move |c| unsafe { fmi3SetInt64(c, &estimator, 1, &7i64, 1) }),
        ),
        // A non-finite Real: the engine's check.
        (
            "fmi3SetFloat64",
            "TsFuzzyMrac",
            Box::new(move |c| unsafe { fmi3SetFloat64(c, &u_max, 1, &f64::NAN, 1) }),
        ),
        // A parameter out of its declared range: the model's check at the exit.
        (
            "fmi3ExitInitializationMode",
            "TsFuzzyMrac",
            Box::new(move |c| unsafe {
                assert_eq!(fmi3SetFloat64(c, &omega0, 1, &-1.0, 1), Status::Ok);
                fmi3ExitInitializationMode(c)
            }),
        ),
        // A non-positive step: the engine's step checks.
        (
            "fmi3DoStep",
            "FlexibleJoint",
            Box::new(|c| unsafe {
                assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
                let (mut a, mut b, mut d, mut t) = (false, false, false, 0.0);
                fmi3DoStep(c, 0.0, -1.0, true, &mut a, &mut b, &mut d, &mut t)
            }),
        ),
        // An unknown log category: the engine's logger.
        (
            "fmi3SetDebugLogging",
            "FlexibleJoint",
            Box::new(|c| unsafe {
                let category = c"noSuchCategory".as_ptr();
                fmi3SetDebugLogging(c, true, 1, &category)
            }),
        ),
        // A stop time before the start time: the engine's experiment checks.
        (
            "fmi3EnterInitializationMode",
            "FlexibleJoint",
            Box::new(|c| unsafe {
                assert_eq!(fmi3Reset(c), Status::Ok);
                fmi3EnterInitializationMode(c, false, 0.0, 1.0, true, 0.5)
            }),
        ),
        // One FMU state beyond the per-instance limit: the engine's registry names the
        // function that frees them.
        (
            "fmi3GetFMUState",
            "FlexibleJoint",
            Box::new(|c| unsafe {
                for _ in 0..MAX_PER_INSTANCE {
                    let mut state = null_mut();
                    assert_eq!(fmi3GetFMUState(c, &mut state), Status::Ok);
                }
                fmi3GetFMUState(c, &mut null_mut())
            }),
        ),
    ];
    let mut wrong = Vec::new();
    for (function, id, f) in cases {
        let (status, mut lines) = fmi3_call(id, f);
        lines.retain(|l| l.contains(' ')); // not the call trace (loggingOn), only messages
        let errors: Vec<&String> = lines
            .iter()
            .filter(|l| !l.starts_with("fmi3") || l.contains("fmi2"))
            .collect();
        let named = lines
            .iter()
            .any(|l| l.starts_with(&format!("{function}: ")));
        let freeing = "free some with fmi3FreeFMUState";
        let named =
            named && (function != "fmi3GetFMUState" || lines.iter().any(|l| l.contains(freeing)));
        if status != Status::Error || !named || !errors.is_empty() {
            wrong.push(format!("{id} {function}: {status:?}, messages {lines:?}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The FMI 2.0 logger, non-variadic: the binding always calls it with "%s" and the message as
/// the one variadic argument, which the C calling convention passes as this sixth argument
/// (tests/fmi2_defects.rs relies on the same).
unsafe extern "C" fn collect2(
    env: *mut c_void,
    _: *const c_char,
    _: Status,
    _: *const c_char,
    _: *const c_char,
    msg: *const c_char,
) {
    // SAFETY: as for `collect`.
    unsafe { collect(env, Status::Ok, std::ptr::null(), msg) }
}

#[test]
fn fmi2_refusals_name_the_fmi2_function_called() {
    let spec = registry::by_identifier("TsFuzzyMrac").unwrap();
    let estimator = (spec.interface)().by_name("estimator").unwrap();
    assert_eq!(estimator.var_type.base(), BaseType::Integer);
    let lines = Box::new(RefCell::new(Vec::<String>::new()));
    type Plain = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        Status,
        *const c_char,
        *const c_char,
        *const c_char,
    );
    // SAFETY: see `collect2`: the variadic call passes the message where the plain one reads it.
    let logger = unsafe { std::mem::transmute::<Plain, Logger>(collect2) };
    let callbacks = CallbackFunctions {
        logger: Some(logger),
        component_environment: &*lines as *const RefCell<Vec<String>> as *mut c_void,
        ..linked::null_callbacks()
    };
    let guid = CString::new(spec.guid).unwrap();
    // SAFETY: valid strings and callbacks that outlive the instance, freed once; arrays of one
    // element.
    unsafe {
        let c = fmi2Instantiate(
            c"names".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi2::fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 1.0, FMI2_TRUE, 0.5),
            Status::Error
        );
        assert_eq!(fmi2::fmi2Reset(c), Status::Ok);
        assert_eq!(fmi2::fmi2EnterInitializationMode(c), Status::Ok);
        let vr = estimator.value_reference;
        assert_eq!(fmi2::fmi2SetInteger(c, &vr, 1, &7), Status::Error);
        fmi2::fmi2FreeInstance(c);
    }
    let lines = lines.into_inner();
    for function in ["fmi2SetupExperiment", "fmi2SetInteger"] {
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with(&format!("{function}: "))),
            "{function}: {lines:?}"
        );
    }
    assert!(lines.iter().all(|l| !l.contains("fmi3")), "{lines:?}");
}
