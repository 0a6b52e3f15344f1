//! One FMI 3.0 instance: the FMI 2.0 engine instance it drives, the master's FMI 3.0 logger, and
//! the FMI 3.0 state derived from the engine's state. The engine logs through an FMI 2.0 logger
//! that forwards to fmi3LogMessageCallback with the FMI 3.0 name of the function.

use super::state_machine::{Call, State};
use crate::fmi2::instance::Instance as Engine;
use crate::fmi2::logger::Log;
use crate::fmi2::model::ModelSpec;
use crate::fmi2::state_machine::State as EngineState;
use crate::fmi2::types::{CallbackFunctions, Logger, Status};
use std::ffi::{c_char, c_void, CStr, CString};

/// fmi3LogMessageCallback(instanceEnvironment, status, category, message).
pub type LogMessage = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

/// What the forwarding logger needs; boxed so its address is stable for the engine's callbacks.
pub struct Forward {
    pub environment: *mut c_void,
    pub log_message: Option<LogMessage>,
}

/// The engine's messages name FMI 2.0 functions; the master called their FMI 3.0 counterparts.
const RENAMES: &[(&str, &str)] = &[
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"),
    ("fmi2SetInteger", "fmi3SetInt32"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2", "fmi3"),
];

/// The FMI 2.0 logger the engine calls (always with "%s" and the message as the one vararg).
unsafe extern "C" fn forward_message(
    env: *mut c_void,
    _instance_name: *const c_char,
    status: Status,
    category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the Forward boxed in the instance that owns the engine (it outlives the
    // engine); category and message are NUL-terminated strings from `logger::emit`.
    unsafe {
        let f = &*(env as *const Forward);
        let Some(log_message) = f.log_message else {
            return;
        };
        let mut text = CStr::from_ptr(message).to_string_lossy().into_owned();
        for (from, to) in RENAMES {
            text = text.replace(from, to);
        }
        let text = CString::new(text).unwrap_or_default();
        log_message(f.environment, status, category, text.as_ptr());
    }
}

pub struct Instance {
    pub engine: Engine,
    /// Kept alive (and at a fixed address) for the engine's logger.
    _forward: Box<Forward>,
}

impl Instance {
    pub fn new(
        spec: &'static ModelSpec,
        name: CString,
        logging_on: bool,
        forward: Forward,
        model_exchange: bool,
    ) -> Instance {
        let forward = Box::new(forward);
        type Fixed = unsafe extern "C" fn(
            *mut c_void,
            *const c_char,
            Status,
            *const c_char,
            *const c_char,
            *const c_char,
        );
        let fixed: Fixed = forward_message;
        // SAFETY: the engine calls its logger with exactly six arguments (format "%s" and one
        // string); on the x86_64 System V and Windows ABIs a variadic call with these argument
        // types passes them exactly as this fixed-arity function reads them.
        let logger: Logger = unsafe { std::mem::transmute::<Fixed, Logger>(fixed) };
        let callbacks = CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*forward as *const Forward as *mut c_void,
        };
        let mut engine = Engine::new(spec, Log::new(callbacks, name, logging_on));
        engine.model_exchange = model_exchange;
        Instance {
            engine,
            _forward: forward,
        }
    }

    /// The FMI 3.0 state, derived from the engine's (which the FMI 3.0 guard keeps in step).
    pub fn state(&self) -> State {
        match self.engine.state {
            EngineState::Instantiated => State::Instantiated,
            EngineState::InitializationMode => State::InitializationMode,
            EngineState::StepComplete => State::StepMode,
            EngineState::StepFailed | EngineState::StepCanceled => State::StepDiscarded,
            EngineState::Terminated => State::Terminated,
            EngineState::Fatal => State::Fatal,
            EngineState::EventMode => State::EventMode,
            EngineState::ContinuousTimeMode => State::ContinuousTimeMode,
            _ => State::Error,
        }
    }

    pub fn fail(&mut self, message: &str) -> Status {
        self.engine.fail(message)
    }

    /// Refuse a call the FMI 3.0 state machine forbids in the current state.
    pub fn guard(&mut self, call: Call, function: &str) -> Result<(), Status> {
        let state = self.state();
        if call.is_allowed_in(state) {
            return Ok(());
        }
        let msg = format!(
            "illegal call sequence: {function} in state {}",
            state.name()
        );
        Err(self.fail(&msg))
    }
}
