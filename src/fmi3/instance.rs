//! One FMI 3.0 instance: the engine instance it drives (which logs into the master's
//! fmi3LogMessageCallback, naming the FMI 3.0 function of each call), its FMI 3.0 variable
//! table, and scratch buffers sized at instantiation so get/set of arrays allocates nothing.

use super::state_machine::{Call, State};
use super::types::{Fmi3InstanceEnvironment, LogMessage, Status};
use super::variables::Fmi3Variables;
use crate::engine::handle::Guarded;
use crate::engine::instance::Instance as Engine;
use crate::engine::logger::{Log, Sink};
use crate::engine::model::ModelSpec;
use crate::engine::state_machine::State as EngineState;
use std::ffi::{c_void, CStr, CString};
use std::sync::Arc;

/// The master's fmi3LogMessageCallback as the engine's sink: the messages as the engine wrote
/// them (each names the FMI 3.0 function the binding passed it), no instance name (the master
/// knows it from its environment pointer).
struct MessageSink {
    environment: Fmi3InstanceEnvironment,
    callback: Option<LogMessage>,
}

// SAFETY: the instance environment is an opaque pointer owned by the master, handed back
// unchanged; FMI lets a master drive different instances from different threads.
unsafe impl Send for MessageSink {}
// SAFETY: as for Send: nothing is read through the pointer here.
unsafe impl Sync for MessageSink {}

impl Sink for MessageSink {
    fn emit(&self, _instance_name: &CStr, status: Status, category: &str, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        let category = CString::new(category).unwrap_or_default();
        // SAFETY: the master promised a valid callback for the lifetime of the instance; both
        // strings are NUL-terminated and outlive the call.
        unsafe {
            callback(
                self.environment,
                status,
                category.as_ptr(),
                message.as_ptr(),
            )
        };
    }
}

/// The interface type the instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// fmi3InstantiateCoSimulation.
    CoSimulation,
    /// fmi3InstantiateModelExchange (a model with continuous states).
    ModelExchange,
    /// The engine steps one sample period per fmi3ActivateModelPartition of the sample clock.
    ScheduledExecution,
}

/// What an fmi3Instance points to (inside the engine's busy guard).
pub struct Instance {
    /// The engine instance that holds the values and the model.
    pub engine: Engine,
    /// The interface type it was instantiated as.
    pub kind: Kind,
    /// Scheduled Execution: the value reference (engine's) of the sample-period parameter.
    pub period_vr: Option<u32>,
    /// fmi3GetIntervalDecimal has reported the interval since initialization.
    pub interval_reported: bool,
    /// The activationTime of the last fmi3ActivateModelPartition, as the master gave it.
    pub activation_time: Option<f64>,
    /// The FMI 3.0 view of the variables (arrays, value references).
    pub vars: Fmi3Variables,
    /// The engine's value references of one get/set (arrays expanded).
    pub scratch_vrs: Vec<u32>,
    /// Int32/Int64/Boolean values on their way to or from the engine's i32 calls.
    pub scratch_ints: Vec<i32>,
}

impl Guarded for Instance {
    const MAGIC: u64 = 0x544f_4d33_4649_4d33; // "FMI3MOT"
    fn log(&self) -> &Log {
        &self.engine.log
    }
    fn owner_id(&self) -> u64 {
        self.engine.id
    }
    fn is_fatal(&self) -> bool {
        self.engine.is_fatal()
    }
    fn make_fatal(&mut self) {
        self.engine.make_fatal();
    }
}

impl Instance {
    /// A new instance of `spec` for `kind`, logging through the master's callback.
    pub fn new(
        spec: &'static ModelSpec,
        name: CString,
        logging_on: bool,
        (environment, log_message): (*mut c_void, Option<LogMessage>),
        kind: Kind,
    ) -> Instance {
        let sink = Arc::new(MessageSink {
            environment,
            callback: log_message,
        });
        let mut engine = Engine::new(spec, Log::new(sink, name, logging_on));
        engine.model_exchange = kind == Kind::ModelExchange;
        let period_vr = engine.iface.sample_period().map(|v| v.value_reference);
        let vars = Fmi3Variables::new(engine.iface);
        // One more slot for `time`; enough for any call that names each variable once.
        let n = vars.scalars + 1;
        Instance {
            engine,
            kind,
            period_vr,
            interval_reported: false,
            activation_time: None,
            vars,
            scratch_vrs: Vec::with_capacity(n),
            scratch_ints: Vec::with_capacity(n),
        }
    }

    /// The FMI 3.0 state, derived from the engine's (which the FMI 3.0 guard keeps in step).
    pub fn state(&self) -> State {
        match self.engine.state {
            EngineState::Instantiated => State::Instantiated,
            EngineState::InitializationMode => State::InitializationMode,
            EngineState::StepComplete if self.kind == Kind::ScheduledExecution => {
                State::ClockActivationMode
            }
            EngineState::StepComplete => State::StepMode,
            EngineState::StepFailed | EngineState::StepCanceled => State::StepDiscarded,
            EngineState::Terminated => State::Terminated,
            EngineState::Fatal => State::Fatal,
            EngineState::EventMode => State::EventMode,
            EngineState::ContinuousTimeMode => State::ContinuousTimeMode,
            _ => State::Error,
        }
    }

    /// The sample period (Scheduled Execution), read from the engine's parameter values.
    pub fn sample_period(&self) -> Option<f64> {
        self.period_vr.map(|vr| self.engine.parameter_value(vr))
    }

    /// `time`: in Scheduled Execution the last activation time (the engine has stepped one
    /// period past it: the master's activationTime, unless an FMU state restored since moved
    /// the engine elsewhere), else the engine's time.
    pub fn time(&self) -> f64 {
        let t = self.engine.time();
        if self.kind != Kind::ScheduledExecution || t <= self.engine.start_time() {
            return t;
        }
        let Some(p) = self.sample_period() else {
            return t;
        };
        match self.activation_time {
            Some(a) if (t - p - a).abs() <= 1e-6 * p => a,
            _ => t - p,
        }
    }

    /// Log an error and enter the error state (as the engine does).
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
