//! The controller FMU `TsFuzzyMrac`, a sampled-data controller designed for `controlPeriod`. It
//! samples on the grid t_start + n·controlPeriod: the fmi2DoStep(t, h) whose t reaches the next
//! grid instant samples the inputs set at t, computes the torque for the period that follows,
//! updates the gains, the reference model and the estimator, and exposes the torque as `u`;
//! other steps (shorter than the period) hold it. A step longer than the period would skip
//! samples the design needs, so it is refused. The first sample is the first fmi2DoStep, so it
//! does not matter whether a master set the inputs during or after initialization mode.
//! A master sets the inputs, steps the controller, reads `u` and hands it to the plant for the
//! same interval (controller first, then plant).

use super::controller_io::{self, ControllerVars};
use super::declarations::TsFuzzyMracVars;
use crate::control::{Controller, ControllerState};
use crate::engine::model::{Model, StepError};
use crate::engine::values::Values;

#[derive(Clone)]
struct Running {
    controller: Controller,
    period: f64,
    start_time: f64,
    /// Index of the next sample (at start_time + next_sample·period).
    next_sample: u64,
}

/// The controller FMU `TsFuzzyMrac`.
#[derive(Clone)]
pub struct TsFuzzyMracModel {
    vars: TsFuzzyMracVars,
    io: ControllerVars,
    running: Option<Running>,
}

impl Default for TsFuzzyMracModel {
    fn default() -> Self {
        Self::new()
    }
}

/// Words of internal state beyond the controller's: the sample counter.
const EXTRA_LEN: usize = 1;

impl TsFuzzyMracModel {
    /// The controller before initialization (no run yet).
    pub fn new() -> Self {
        let vars = TsFuzzyMracVars::new();
        Self {
            io: ControllerVars {
                par: vars.par,
                estimator: vars.estimator,
                out: vars.out,
                estimate: vars.estimate,
                robust: vars.robust,
                identified: vars.identified,
                inertias: vars.inertias,
                friction: vars.friction_id,
                standstill: vars.standstill,
            },
            vars,
            running: None,
        }
    }

    fn inputs(&self, v: &Values) -> ([f64; 4], [f64; 5]) {
        (
            self.vars.inp.x.map(|r| v.real(r)),
            self.vars.inp.qd.map(|r| v.real(r)),
        )
    }

    fn build(&self, v: &Values, start_time: f64) -> Result<Running, String> {
        let period = v.real(self.vars.sampling.period);
        Ok(Running {
            controller: controller_io::build(v, &self.io, period)?,
            period,
            start_time,
            next_sample: 0,
        })
    }
}

impl Model for TsFuzzyMracModel {
    /// Builds the controller (Lyapunov solve, initial gains, observer design); the outputs show
    /// where the first sample would start from with the inputs set so far.
    fn initialize(&mut self, v: &mut Values, start_time: f64) -> Result<(), String> {
        let r = self.build(v, start_time)?;
        let (x, qd) = self.inputs(v);
        let (state, out) = controller_io::initial_output(&r.controller, &x, &qd);
        controller_io::write_outputs(v, &self.io, &state, &out);
        self.running = Some(r);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        let (x, qd) = self.inputs(v);
        let Some(r) = self.running.as_mut() else {
            return Err(StepError::Error("controller not initialized".into()));
        };
        let due = controller_io::sample_due(t, h, r.period, r.start_time, r.next_sample).map_err(
            |refusal| {
                StepError::Error(format!(
                    "{refusal}, or set controlPeriod (this design tolerates up to {} s)",
                    r.controller.config().max_sample_period()
                ))
            },
        )?;
        if !due {
            return Ok(()); // between samples: the torque is held
        }
        // A sample whose torque, outputs or new state would not be finite is not taken. An
        // accepted one writes its outputs inside the check, from the output and the new state
        // just computed (the commit only makes that buffer current), rather than returning the
        // output and reading the state again afterwards: about 30 instructions per sample less.
        let io = &self.io;
        let (_, accepted) = r.controller.step_if(&x, &qd, r.period, |out, state| {
            let finite =
                controller_io::output_is_finite(out) && controller_io::state_is_finite(state);
            if finite {
                controller_io::write_outputs(v, io, state, out);
            }
            finite
        });
        if !accepted {
            return Err(StepError::Discard {
                message: format!("controller diverged at t = {t}: torque, gains, reference or estimator state became non-finite; outputs keep their last finite values"),
                last_successful_time: t,
            });
        }
        r.next_sample = controller_io::next_sample_after(t, r.period, r.start_time, r.next_sample);
        Ok(())
    }

    /// A sample writes the outputs only when every one is finite (`step_if`), other steps and
    /// refused ones write nothing, and the first step always samples (over the initial outputs).
    fn step_checks_itself(&self) -> bool {
        true
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        let period = v.real(self.vars.sampling.period);
        let config = controller_io::read_config(v, &self.io, period)?;
        match self.running.as_mut() {
            Some(r) => r.controller.retune(config),
            None => Ok(()),
        }
    }

    fn internal_len(&self) -> usize {
        ControllerState::LEN + EXTRA_LEN
    }

    fn save_internal(&self, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        if let (Some(r), true) = (&self.running, out.len() >= self.internal_len()) {
            r.controller
                .state()
                .write_to(&mut out[..ControllerState::LEN]);
            out[ControllerState::LEN] = r.next_sample as f64;
        }
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        controller_io::check_state_len(buf, self.internal_len(), "controller")?;
        if !initialized {
            self.running = None;
            return Ok(());
        }
        let mut r = self.build(v, start_time)?;
        *r.controller.state_mut() = ControllerState::read_from(&buf[..ControllerState::LEN])?;
        r.next_sample = controller_io::sample_counter(buf[ControllerState::LEN], "controller")?;
        self.running = Some(r);
        Ok(())
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    /// The sample counter's `as u64` of a sample index is the `as u64` of its floor, whatever
    /// the f64 (negative, fractional, huge, infinite, NaN).
    #[test]
    fn truncating_cast_is_the_floor_for_the_counter() {
        for v in [
            0.0,
            -0.0,
            0.999_999_999,
            1.0,
            1.5,
            12_345.000_000_001,
            -0.5,
            -1.0,
            -7.25,
            4.5e15,
            1.9e19,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert_eq!(v as u64, v.floor() as u64, "{v}");
        }
    }
}
