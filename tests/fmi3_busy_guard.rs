//! The FMI 3.0 layer's busy guard: a master's fmi3LogMessageCallback that calls back into the
//! instance being reported on gets fmi3Error and a message (never a second mutable use of the
//! instance); one that frees its own instance has the free deferred until the reporting call
//! returns; an fmi2Component handed to an fmi3 function is refused by the magic word.

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::null_mut;
use std::sync::Mutex;
use tsfuzzy_fmu::engine::states;
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::types::Status;
use tsfuzzy_fmu::fmi3InstantiateCoSimulation;
use tsfuzzy_fmu::models::registry::MODELS;

#[derive(Default)]
struct Env {
    instance: *mut c_void,
    /// What the callback does on the first Error message.
    action: Action,
    done: bool,
    reentered: Option<Status>,
    /// Action::Free: an FMU state of the instance, and whether it was still live right after
    /// the logger's fmi3FreeInstance (the free deferred, nothing dropped yet).
    state: Option<*mut c_void>,
    live_after_free: Option<bool>,
    messages: Vec<String>,
}

#[derive(Default, PartialEq)]
enum Action {
    #[default]
    Nothing,
    CallBack,
    Free,
}

static LOCK: Mutex<()> = Mutex::new(());

unsafe extern "C" fn log(
    env: *mut c_void,
    status: Status,
    _cat: *const c_char,
    msg: *const c_char,
) {
    let env = unsafe { &mut *(env as *mut Env) };
    env.messages.push(
        unsafe { CStr::from_ptr(msg) }
            .to_string_lossy()
            .into_owned(),
    );
    if status != Status::Error || env.done {
        return;
    }
    env.done = true;
    match env.action {
        Action::CallBack => {
            let mut t = 0.0;
            let vr = [3000u32];
            env.reentered =
                Some(unsafe { fmi3GetFloat64(env.instance, vr.as_ptr(), 1, &mut t, 1) });
        }
        Action::Free => {
            unsafe { fmi3FreeInstance(env.instance) };
            env.live_after_free = env.state.map(states::is_live);
        }
        Action::Nothing => {}
    }
}

fn instantiate(env: &mut Env) -> *mut c_void {
    let name = CString::new("busy").unwrap();
    let token = CString::new(MODELS[0].guid).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            env as *mut Env as *mut c_void,
            Some(log),
            null_mut(),
        )
    };
    assert!(!c.is_null());
    env.instance = c;
    c
}

#[test]
fn a_logger_calling_back_into_its_instance_is_refused_as_busy() {
    let _g = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut env = Env {
        action: Action::CallBack,
        ..Env::default()
    };
    let c = instantiate(&mut env);
    // fmi3DoStep before initialization: an illegal call, reported through the logger.
    let (mut a, mut b, mut d, mut t) = (false, false, false, 0.0);
    let s = unsafe { fmi3DoStep(c, 0.0, 1e-3, true, &mut a, &mut b, &mut d, &mut t) };
    assert_eq!(s, Status::Error);
    assert_eq!(env.reentered, Some(Status::Error));
    assert!(
        env.messages
            .iter()
            .any(|m| m.contains("fmi3GetFloat64") && m.contains("busy in another call")),
        "{:?}",
        env.messages
    );
    // After the refused calls the instance works normally.
    unsafe {
        assert_eq!(fmi3Reset(c), Status::Ok);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Status::Ok
        );
        assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
        assert_eq!(
            fmi3DoStep(c, 0.0, 1e-3, true, &mut a, &mut b, &mut d, &mut t),
            Status::Ok
        );
        fmi3FreeInstance(c);
    }
}

#[test]
fn a_logger_freeing_its_instance_defers_the_free() {
    let _g = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut env = Env {
        action: Action::Free,
        ..Env::default()
    };
    let c = instantiate(&mut env);
    // An FMU state, freed with its instance: live until the instance is really freed.
    let mut state = null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(c, &mut state) }, Status::Ok);
    assert!(states::is_live(state));
    env.state = Some(state);
    let (mut a, mut b, mut d, mut t) = (false, false, false, 0.0);
    let s = unsafe { fmi3DoStep(c, 0.0, 1e-3, true, &mut a, &mut b, &mut d, &mut t) };
    // The reporting call finished on a live instance, then freed it.
    assert_eq!(s, Status::Error);
    assert!(env.done);
    assert_eq!(
        env.live_after_free,
        Some(true),
        "fmi3FreeInstance from the logger freed the instance during the call reporting on it"
    );
    assert!(
        !states::is_live(state),
        "the deferred free was lost: the instance (and its FMU state) outlived the call"
    );
}

#[test]
fn an_fmi2_component_is_not_an_fmi3_instance() {
    let _g = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    use tsfuzzy_fmu::fmi2::exports::fmi2FreeInstance;
    use tsfuzzy_fmu::fmi2::types::{CallbackFunctions, FMI2_CO_SIMULATION};
    use tsfuzzy_fmu::fmi2Instantiate;
    let name = CString::new("fmi2").unwrap();
    let guid = CString::new(MODELS[0].guid).unwrap();
    let callbacks = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    };
    unsafe {
        let c2 = fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c2.is_null());
        assert_eq!(fmi3Reset(c2), Status::Error);
        fmi3FreeInstance(c2); // refused: not ours to free
        fmi2FreeInstance(c2);
    }
}
