//! One FMU instance: the state machine, the variable values, the model, and every operation a
//! master can ask for, in safe Rust. The bindings turn C pointers into slices and call these
//! methods, each with the name of the C function the master called (`function`), which every
//! message of the call starts with: fmi2DoStep under FMI 2.0, fmi3DoStep under FMI 3.0.

use super::logger::Log;
use super::model::{Model, ModelSpec, StepError};
use super::state_machine::{Call, State};
use super::values::{check_integer, Directory, Values};
use super::Status;
use crate::fmi::interface::{Interface, Variable};
use crate::fmi::vocabulary::{BaseType, Causality};

/// Everything that affects the future of an instance: what fmi2GetFMUstate saves.
pub struct Snapshot {
    /// The model whose state this is (a state is restored only into an instance of it).
    pub model_identifier: &'static str,
    /// The life-cycle state at the snapshot.
    pub state: State,
    /// Whether initialization had completed.
    pub initialized: bool,
    /// The FMU's time.
    pub time: f64,
    /// The start time of the experiment.
    pub start_time: f64,
    /// The stop time, if the master set one.
    pub stop_time: Option<f64>,
    /// The time up to which the outputs are valid (after a discarded step: its start).
    pub last_successful_time: f64,
    /// Every variable's value.
    pub values: Values,
    /// The model's own state (beyond `values`).
    pub model: Box<dyn Model>,
}

impl Snapshot {
    /// Whether the snapshot was taken of `inst`'s model.
    pub fn model_identifier_matches(&self, inst: &Instance) -> bool {
        self.model_identifier == inst.spec.model_identifier
    }
}

/// One instance of a model: what a master's handle stands for, in either standard.
pub struct Instance {
    /// Unique for the life of the process (never reused, unlike an address): owns FMU states.
    pub id: u64,
    /// The model's table entry (identity, GUID, interface, constructor).
    pub spec: &'static ModelSpec,
    /// The model's interface: every variable with its value reference.
    pub iface: &'static Interface,
    directory: Directory,
    /// Where messages go (the master's logger, filtered by category).
    pub log: Log,
    /// The life-cycle state (`state_machine`).
    pub state: State,
    initialized: bool,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    last_successful_time: f64,
    values: Values,
    /// The real values before the step in progress: a step that would expose a non-finite
    /// value puts them back (sized once here, so fmi2DoStep does not allocate).
    step_backup: Vec<f64>,
    model: Box<dyn Model>,
    /// Instantiated as fmi2ModelExchange (only for a model whose interface has states).
    pub model_exchange: bool,
    /// Model Exchange: (state, derivative) value references, in state-vector order.
    states: Vec<(u32, u32)>,
}

/// Relative tolerance for matching the master's communication point with the FMU's time.
pub const TIME_TOLERANCE: f64 = 1e-8;

impl Instance {
    /// A fresh instance of `spec` in the instantiated state, with start values.
    pub fn new(spec: &'static ModelSpec, log: Log) -> Self {
        let iface = (spec.interface)();
        let values = Values::from_start(iface);
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Instance {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            spec,
            iface,
            directory: Directory::new(iface),
            log,
            state: State::Instantiated,
            initialized: false,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            step_backup: values.reals.clone(),
            values,
            model: (spec.create)(),
            model_exchange: false,
            states: iface.states(),
        }
    }

    /// Log an error and enter the error state: from here only the standard's recoveries
    /// (fmi2Reset, fmi2SetFMUstate, fmi2FreeInstance) and fmi2Get for debugging are legal.
    pub fn fail(&mut self, message: &str) -> Status {
        self.log.log(Status::Error, message);
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        Status::Error
    }

    /// Refuse a call the state machine forbids in the current state.
    pub fn guard(&mut self, call: Call, function: &str) -> Result<(), Status> {
        if call.is_allowed_in(self.state) {
            Ok(())
        } else {
            let msg = format!(
                "illegal call sequence: {function} in state {}",
                self.state.name()
            );
            Err(self.fail(&msg))
        }
    }

    /// fmi2SetupExperiment: the experiment's start and (optional) stop time and tolerance, each
    /// check naming the value refused.
    pub fn setup_experiment(
        &mut self,
        function: &str,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        if let Err(s) = self.guard(Call::SetupExperiment, function) {
            return s;
        }
        if !start.is_finite() {
            return self.fail(&format!("{function}: startTime = {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.fail(&format!(
                    "{function}: stopTime = {stop} must be finite and >= startTime = {start}"
                ));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(&format!(
                    "{function}: tolerance = {tol} must be finite and > 0"
                ));
            }
        }
        self.start_time = start;
        self.time = start;
        self.last_successful_time = start;
        self.stop_time = stop;
        Status::Ok
    }

    /// A call whose only effect is a state change.
    fn transition(&mut self, call: Call, function: &str, to: State) -> Status {
        match self.guard(call, function) {
            Err(s) => s,
            Ok(()) => {
                self.state = to;
                Status::Ok
            }
        }
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self, function: &str) -> Status {
        self.transition(
            Call::EnterInitializationMode,
            function,
            State::InitializationMode,
        )
    }

    /// fmi2ExitInitializationMode: the model checks its parameters and precomputes; Co-Simulation
    /// then steps, Model Exchange enters event mode.
    pub fn exit_initialization_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.guard(Call::ExitInitializationMode, function) {
            return s;
        }
        match self.model.initialize(&mut self.values, self.start_time) {
            Ok(()) if self.model_exchange => {
                self.initialized = true;
                self.state = State::EventMode;
                Status::Ok
            }
            Ok(()) => {
                self.initialized = true;
                self.state = State::StepComplete;
                Status::Ok
            }
            Err(e) => self.fail(&format!("{function}: {e}")),
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self, function: &str) -> Status {
        self.transition(Call::Terminate, function, State::Terminated)
    }

    /// fmi2Reset: back to the instantiated state with start values and a fresh model.
    pub fn reset(&mut self, function: &str) -> Status {
        if let Err(s) = self.guard(Call::Reset, function) {
            return s;
        }
        self.state = State::Instantiated;
        self.initialized = false;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.last_successful_time = 0.0;
        self.values = Values::from_start(self.iface);
        self.model = (self.spec.create)();
        Status::Ok
    }

    fn variable(&self, base: BaseType, vr: u32) -> Option<&'static Variable> {
        self.directory.lookup(self.iface, base, vr)
    }

    /// In initialization mode the calculated outputs follow the parameters set so far; in
    /// Model Exchange they follow the time, states and inputs the master set.
    fn refresh_initial_outputs(&mut self) {
        if self.state == State::InitializationMode {
            // A parameter error is reported at fmi2ExitInitializationMode; here outputs keep
            // their previous values.
            let _ = self.model.initialize(&mut self.values, self.start_time);
        } else if self.me_running() {
            // The states and inputs were checked finite when set; an error here leaves the
            // outputs at their previous values, and fmi2GetDerivatives reports it.
            let _ = self.model.evaluate(&mut self.values, self.time);
        }
    }

    fn me_running(&self) -> bool {
        matches!(self.state, State::EventMode | State::ContinuousTimeMode)
    }

    fn check_vrs(&mut self, base: BaseType, vrs: &[u32], function: &str) -> Result<(), Status> {
        if let Some(&bad) = vrs.iter().find(|&&vr| self.variable(base, vr).is_none()) {
            return Err(self.fail(&format!(
                "{function}: unknown value reference {bad} for type {base:?}"
            )));
        }
        Ok(())
    }

    /// fmi2GetXXX: every reference known, then copy out (`read` converts to the C type).
    fn get<T>(
        &mut self,
        base: BaseType,
        function: &str,
        (vrs, out): (&[u32], &mut [T]),
        read: impl Fn(&Values, usize) -> T,
    ) -> Status {
        if let Err(s) = self
            .guard(Call::Get, function)
            .and_then(|_| self.check_vrs(base, vrs, function))
        {
            return s;
        }
        if base == BaseType::Real {
            self.refresh_initial_outputs();
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = read(&self.values, vr as usize);
        }
        Status::Ok
    }

    /// fmi2GetReal: known references, readable state; calculated outputs refreshed first.
    pub fn get_real(&mut self, function: &str, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get(BaseType::Real, function, (vrs, out), |v, i| v.reals[i])
    }

    /// fmi2GetInteger (enumerations too).
    pub fn get_integer(&mut self, function: &str, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get(BaseType::Integer, function, (vrs, out), |v, i| {
            v.integers[i]
        })
    }

    /// Booleans cross the C ABI as fmi2Boolean (int): converted here so every path is guarded.
    pub fn get_boolean(&mut self, function: &str, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get(BaseType::Boolean, function, (vrs, out), |v, i| {
            v.booleans[i] as i32
        })
    }

    /// All checks before any write, so a refused call changes nothing.
    fn check_settable(
        &mut self,
        base: BaseType,
        vrs: &[u32],
        function: &str,
    ) -> Result<(), Status> {
        self.guard(Call::Set, function)?;
        self.check_vrs(base, vrs, function)?;
        let stepping = self.state == State::StepComplete || self.state == State::EventMode;
        let continuous = self.state == State::ContinuousTimeMode;
        for &vr in vrs {
            let Some(var) = self.variable(base, vr) else {
                continue;
            };
            let ok = if continuous {
                var.causality == Causality::Input
            } else if stepping {
                var.settable_while_stepping()
            } else {
                var.settable_before_step()
            };
            if !ok {
                let why = if continuous {
                    "only inputs can be set in continuous-time mode"
                } else if stepping {
                    "only inputs and tunable parameters can be set after initialization"
                } else {
                    "outputs cannot be set"
                };
                return Err(self.fail(&format!(
                    "{function}: variable {} cannot be set in state {}: {why}",
                    var.name,
                    self.state.name()
                )));
            }
        }
        Ok(())
    }

    /// A copy of the values, taken only when a write between steps touches a (tunable)
    /// parameter, so that setting inputs stays allocation-free.
    fn backup_if_tuning(&self, base: BaseType, vrs: &[u32]) -> Option<Values> {
        let tuning = (self.state == State::StepComplete || self.state == State::EventMode)
            && vrs.iter().any(|&vr| {
                self.variable(base, vr)
                    .is_some_and(|v| v.causality == Causality::Parameter)
            });
        tuning.then(|| self.values.clone())
    }

    /// The model checks the retuned parameters; if it refuses them every written value is put
    /// back (and the instance enters the error state, as after any fmi2Error).
    fn commit_tuning(&mut self, previous: Values, function: &str) -> Status {
        match self.model.parameters_changed(&mut self.values) {
            Ok(()) => Status::Ok,
            Err(e) => {
                self.values = previous;
                self.fail(&format!("{function}: {e}; nothing was set"))
            }
        }
    }

    /// fmi2SetXXX: every check (settable, then `check` on each value) before any write, so a
    /// refused call changes nothing; then the write and the model's check of retuned parameters.
    fn set<T: Copy>(
        &mut self,
        base: BaseType,
        function: &str,
        (vrs, vals): (&[u32], &[T]),
        check: impl Fn(&Self, u32, T) -> Result<(), String>,
        write: impl Fn(&mut Values, usize, T),
    ) -> Status {
        if let Err(s) = self.check_settable(base, vrs, function) {
            return s;
        }
        for (&vr, &v) in vrs.iter().zip(vals) {
            if let Err(e) = check(self, vr, v) {
                return self.fail(&format!("{function}: {e}; nothing was set"));
            }
        }
        let backup = self.backup_if_tuning(base, vrs);
        for (&vr, &v) in vrs.iter().zip(vals) {
            write(&mut self.values, vr as usize, v);
        }
        match backup {
            Some(previous) => self.commit_tuning(previous, function),
            None => Status::Ok,
        }
    }

    /// fmi2SetReal: every value finite, every variable settable in this state, before any write.
    pub fn set_real(&mut self, function: &str, vrs: &[u32], vals: &[f64]) -> Status {
        let finite = |inst: &Self, vr, v: f64| {
            if v.is_finite() {
                return Ok(());
            }
            let name = inst
                .variable(BaseType::Real, vr)
                .map_or("?", |v| v.name.as_str());
            Err(format!("value {v} for {name} is not finite"))
        };
        let write = |values: &mut Values, i, v| values.reals[i] = v;
        self.set(BaseType::Real, function, (vrs, vals), finite, write)
    }

    /// Enumerations are range-checked so a master cannot select rule base 7.
    pub fn set_integer(&mut self, function: &str, vrs: &[u32], vals: &[i32]) -> Status {
        let item = |inst: &Self, vr, v| {
            inst.variable(BaseType::Integer, vr)
                .map_or(Ok(()), |var| check_integer(var, v))
        };
        let write = |values: &mut Values, i, v| values.integers[i] = v;
        self.set(BaseType::Integer, function, (vrs, vals), item, write)
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, function: &str, vrs: &[u32], vals: &[i32]) -> Status {
        let write = |values: &mut Values, i, v: i32| values.booleans[i] = v != 0;
        let any = |_: &Self, _, _| Ok(());
        self.set(BaseType::Boolean, function, (vrs, vals), any, write)
    }

    /// fmi2DoStep from communication point `t` (the FMU's time, within `TIME_TOLERANCE`) over `h`:
    /// the model's step, with every real value put back if it fails or computes a non-finite value
    /// (fmi2Discard naming the variable, the outputs valid at `t`).
    pub fn do_step(&mut self, function: &str, t: f64, h: f64) -> Status {
        if let Err(s) = self.guard(Call::DoStep, function) {
            return s;
        }
        if !t.is_finite() || !h.is_finite() {
            return self.fail(&format!(
                "{function}: communication point {t} or step size {h} is not finite"
            ));
        }
        if h <= 0.0 {
            return self.fail(&format!("{function}: step size {h} must be > 0"));
        }
        // The new time must exist and differ from the old one (else time would stop or be inf).
        if !(t + h).is_finite() || t + h <= t {
            return self.fail(&format!(
                "{function}: step size {h} at t = {t} gives no finite later time"
            ));
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(1.0);
        if (t - self.time).abs() > tol {
            return self.fail(&format!(
                "{function}: communication point {t} does not match the FMU's time {}",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return self.fail(&format!(
                    "{function}: step to {} would pass stopTime {stop}",
                    t + h
                ));
            }
        }
        // A model that checks its own step needs neither the copy nor the scan.
        let checked = self.model.step_checks_itself();
        if !checked {
            self.step_backup.clone_from(&self.values.reals);
        }
        match self.model.do_step(&mut self.values, t, h) {
            Ok(()) => {
                if !checked {
                    if let Some(vr) = self.values.reals.iter().position(|v| !v.is_finite()) {
                        return self.discard_non_finite(function, vr, t, h);
                    }
                }
                debug_assert!(
                    self.values.reals.iter().all(|v| v.is_finite()),
                    "{function}: a self-checked step left a non-finite value"
                );
                self.time = t + h;
                self.last_successful_time = self.time;
                Status::Ok
            }
            Err(StepError::Discard {
                message,
                last_successful_time,
            }) => {
                self.log
                    .log(Status::Discard, &format!("{function}: {message}"));
                if !checked {
                    self.values.reals.clone_from(&self.step_backup);
                }
                self.last_successful_time = last_successful_time;
                self.state = State::StepFailed;
                Status::Discard
            }
            Err(StepError::Error(message)) => self.fail(&format!("{function}: {message}")),
        }
    }

    /// A step that computed a non-finite value, whichever model and variable: nothing of it is
    /// exposed (every value goes back to the last successful step) and the master gets
    /// fmi2Discard with the variable's name, so divergence is never reported as fmi2OK.
    fn discard_non_finite(&mut self, function: &str, vr: usize, t: f64, h: f64) -> Status {
        let name = self
            .directory
            .lookup(self.iface, BaseType::Real, vr as u32)
            .map_or("a real variable", |v| v.name.as_str());
        let message = format!(
            "{function}: {name} = {} at t = {} is not finite: the model diverged; every output \
             keeps its value at t = {t}",
            self.values.reals[vr],
            t + h
        );
        self.log.log(Status::Discard, &message);
        self.values.reals.clone_from(&self.step_backup);
        self.last_successful_time = t;
        self.state = State::StepFailed;
        Status::Discard
    }

    // ------------------------------------------------------------ Model Exchange

    /// fmi2SetTime (Model Exchange).
    pub fn set_time(&mut self, function: &str, t: f64) -> Status {
        if let Err(s) = self.me_guard(Call::SetTime, function) {
            return s;
        }
        if !t.is_finite() {
            return self.fail(&format!("{function}: time {t} is not finite"));
        }
        // No stopTime check: an integrator may evaluate the derivatives a little past it.
        self.time = t;
        self.last_successful_time = t;
        Status::Ok
    }

    /// The Model Exchange functions: refused on a Co-Simulation instance whatever its state
    /// (the masks alone would let, say, fmi2GetDerivatives through in initialization mode).
    fn me_guard(&mut self, call: Call, function: &str) -> Result<(), Status> {
        if !self.model_exchange {
            let msg = format!(
                "{function}: a Model Exchange function, but this instance is Co-Simulation"
            );
            return Err(self.fail(&msg));
        }
        self.guard(call, function)
    }

    /// The state vector must have exactly the model's length: a master with another count
    /// read another modelDescription.xml.
    fn check_state_count(&mut self, n: usize, function: &str) -> Result<(), Status> {
        if n == self.states.len() {
            return Ok(());
        }
        let expected = self.states.len();
        Err(self.fail(&format!(
            "{function}: nx = {n}, but this model has {expected} continuous states"
        )))
    }

    /// fmi2SetContinuousStates: exactly the model's number of states, all finite.
    pub fn set_continuous_states(&mut self, function: &str, x: &[f64]) -> Status {
        if let Err(s) = self
            .me_guard(Call::SetContinuousStates, function)
            .and_then(|_| self.check_state_count(x.len(), function))
        {
            return s;
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return self.fail(&format!(
                "{function}: x[{}] = {} is not finite; nothing was set",
                i + 1,
                x[i]
            ));
        }
        for (&(state, _), &v) in self.states.iter().zip(x) {
            self.values.reals[state as usize] = v;
        }
        Status::Ok
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, function: &str, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .me_guard(Call::GetContinuousStates, function)
            .and_then(|_| self.check_state_count(out.len(), function))
        {
            return s;
        }
        self.refresh_initial_outputs();
        for (o, &(state, _)) in out.iter_mut().zip(&self.states) {
            *o = self.values.reals[state as usize];
        }
        Status::Ok
    }

    /// fmi2GetDerivatives at the time, states and inputs the master set; a non-finite derivative is
    /// an error naming it.
    pub fn get_derivatives(&mut self, function: &str, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .me_guard(Call::GetDerivatives, function)
            .and_then(|_| self.check_state_count(out.len(), function))
        {
            return s;
        }
        let evaluated = match self.state {
            State::InitializationMode => self.model.initialize(&mut self.values, self.start_time),
            State::EventMode | State::ContinuousTimeMode => {
                self.model.evaluate(&mut self.values, self.time)
            }
            _ => Ok(()),
        };
        if let Err(e) = evaluated {
            return self.fail(&format!("{function}: {e}"));
        }
        for (o, &(_, der)) in out.iter_mut().zip(&self.states) {
            *o = self.values.reals[der as usize];
        }
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return self.fail(&format!(
                "{function}: derivative {} is not finite at t = {}",
                i + 1,
                self.time
            ));
        }
        Status::Ok
    }

    /// The model has no event indicators: only nz = 0 is accepted.
    pub fn get_event_indicators(&mut self, function: &str, n: usize) -> Status {
        if let Err(s) = self.me_guard(Call::GetContinuousStates, function) {
            return s;
        }
        if n != 0 {
            return self.fail(&format!(
                "{function}: ni = {n}, but this model has no event indicators"
            ));
        }
        Status::Ok
    }

    /// Nominal values: 1 for every state (angles and velocities of order 1).
    pub fn get_nominals(&mut self, function: &str, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .me_guard(Call::GetNominals, function)
            .and_then(|_| self.check_state_count(out.len(), function))
        {
            return s;
        }
        out.iter_mut().for_each(|o| *o = 1.0);
        Status::Ok
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.me_guard(Call::EnterEventMode, function) {
            return s;
        }
        self.state = State::EventMode;
        Status::Ok
    }

    /// No discrete states and no time events: the event iteration ends at once.
    pub fn new_discrete_states(&mut self, function: &str) -> Status {
        self.me_guard(Call::NewDiscreteStates, function)
            .map_or_else(|s| s, |()| Status::Ok)
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.me_guard(Call::EnterContinuousTimeMode, function) {
            return s;
        }
        self.state = State::ContinuousTimeMode;
        Status::Ok
    }

    /// Nothing happens at an integrator step: no event, no request to terminate.
    pub fn completed_integrator_step(&mut self, function: &str) -> Status {
        self.me_guard(Call::CompletedIntegratorStep, function)
            .map_or_else(|s| s, |()| Status::Ok)
    }

    /// A saved state of the other interface type (Model Exchange vs Co-Simulation) cannot be
    /// restored: its state-machine state means nothing here.
    pub fn accepts_state(&self, state: State) -> bool {
        let me_state = matches!(state, State::EventMode | State::ContinuousTimeMode);
        let cs_state = matches!(
            state,
            State::StepComplete | State::StepFailed | State::StepCanceled
        );
        !(me_state && !self.model_exchange || cs_state && self.model_exchange)
    }

    /// Whether a caught panic made the instance unusable (every later call answers Fatal).
    pub fn is_fatal(&self) -> bool {
        self.state == State::Fatal
    }

    /// After a caught panic: every later call answers Fatal.
    pub fn make_fatal(&mut self) {
        self.state = State::Fatal;
    }

    /// The FMU's current time (the FMI 3.0 layer's independent variable).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The current value of a Real parameter, read in place (the FMI 3.0 layer's sample period):
    /// no state check, no refresh of calculated outputs.
    pub fn parameter_value(&self, vr: u32) -> f64 {
        self.values.reals[vr as usize]
    }

    /// The start time of the experiment.
    pub fn start_time(&self) -> f64 {
        self.start_time
    }

    /// The time up to which the outputs are valid (fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// A copy of everything that affects the future of the instance (fmi2GetFMUstate).
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            model_identifier: self.spec.model_identifier,
            state: self.state,
            initialized: self.initialized,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_successful_time: self.last_successful_time,
            values: self.values.clone(),
            model: self.model.box_clone(),
        }
    }

    /// Overwrite `into` with the current state, reusing its allocations where possible.
    pub fn snapshot_into(&self, into: &mut Snapshot) {
        into.state = self.state;
        into.initialized = self.initialized;
        into.time = self.time;
        into.start_time = self.start_time;
        into.stop_time = self.stop_time;
        into.last_successful_time = self.last_successful_time;
        into.values.clone_from(&self.values);
        into.model = self.model.box_clone();
    }

    /// Put the instance back into snapshot `s` (fmi2SetFMUstate; the caller checked its model and
    /// interface type).
    pub fn restore(&mut self, s: &Snapshot) {
        self.state = s.state;
        self.initialized = s.initialized;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.last_successful_time = s.last_successful_time;
        self.values.clone_from(&s.values);
        self.model = s.model.box_clone();
    }
}
