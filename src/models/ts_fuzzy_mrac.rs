//! The controller FMU `TsFuzzyMrac`, a sampled-data controller: fmi2DoStep(t, h) samples the
//! inputs set at t, computes the torque for [t, t+h], updates the gains and the reference model,
//! and exposes that torque as `u`. A master sets the inputs, steps the controller, reads `u` and
//! hands it to the plant for the same interval (controller first, then plant).

use super::controller_io;
use super::declarations::TsFuzzyMracVars;
use crate::control::{Controller, ControllerState};
use crate::fmi2::model::{Model, StepError};
use crate::fmi2::values::Values;

/// One sample per step: a period beyond this is a master's mistake, refused as the plant
/// refuses a step of more than 1e7 internal steps (1000 s at the default maxInternalStep).
pub const MAX_SAMPLE_PERIOD: f64 = 1e3;

#[derive(Clone)]
pub struct TsFuzzyMracModel {
    vars: TsFuzzyMracVars,
    controller: Option<Controller>,
}

impl Default for TsFuzzyMracModel {
    fn default() -> Self {
        Self::new()
    }
}

impl TsFuzzyMracModel {
    pub fn new() -> Self {
        Self {
            vars: TsFuzzyMracVars::new(),
            controller: None,
        }
    }

    fn inputs(&self, v: &Values) -> ([f64; 4], [f64; 5]) {
        (
            self.vars.inp.x.map(|r| v.real(r)),
            self.vars.inp.qd.map(|r| v.real(r)),
        )
    }
}

impl Model for TsFuzzyMracModel {
    /// Builds the controller (Lyapunov solve, initial gains) and starts the reference model at
    /// the trajectory inputs and the differentiator at the measured state set so far.
    fn initialize(&mut self, v: &mut Values, _start_time: f64) -> Result<(), String> {
        let mut c = controller_io::build(v, &self.vars.par)?;
        let (x, qd) = self.inputs(v);
        controller_io::start(&mut c, v, &self.vars.par, &x, &qd);
        let out = controller_io::initial_output(&c, &x);
        controller_io::write_outputs(v, &self.vars.out, &c.state, &out);
        self.controller = Some(c);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        if h > MAX_SAMPLE_PERIOD {
            return Err(StepError::Error(format!(
                "step size {h} s exceeds the longest sample period {MAX_SAMPLE_PERIOD} s"
            )));
        }
        let (x, qd) = self.inputs(v);
        let Some(c) = self.controller.as_mut() else {
            return Err(StepError::Error("controller not initialized".into()));
        };
        let saved = c.state;
        let out = c.step(&x, &qd, h);
        if !out.u.is_finite() || !out.v.is_finite() || !controller_io::state_is_finite(&c.state) {
            c.state = saved;
            return Err(StepError::Discard {
                message: format!("controller diverged at t = {t}: torque, gains or reference state became non-finite; outputs keep their last finite values"),
                last_successful_time: t,
            });
        }
        controller_io::write_outputs(v, &self.vars.out, &c.state, &out);
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        let config = controller_io::read_config(v, &self.vars.par)?;
        match self.controller.as_mut() {
            Some(c) => c.retune(config),
            None => Ok(()),
        }
    }

    fn internal_len(&self) -> usize {
        ControllerState::LEN
    }

    fn save_internal(&self, out: &mut [f64]) {
        match &self.controller {
            Some(c) if out.len() >= ControllerState::LEN => c.state.write_to(out),
            _ => out.iter_mut().for_each(|x| *x = 0.0),
        }
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        _start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        if buf.len() != ControllerState::LEN {
            return Err(format!(
                "controller state has {} words, expected {}",
                buf.len(),
                ControllerState::LEN
            ));
        }
        self.controller = if initialized {
            let mut c = controller_io::build(v, &self.vars.par)?;
            c.state = ControllerState::read_from(buf);
            Some(c)
        } else {
            None
        };
        Ok(())
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}
