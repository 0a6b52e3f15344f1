//! The closed-loop FMU `FlexibleJointMrac`: plant + controller + trajectory generator. The
//! controller samples on its own fixed grid t0 + n·controlPeriod, whatever communication step the
//! master uses, so the trajectory does not depend on the master's step (a step that is not a
//! multiple of the period only splits the plant integration at the communication point). The
//! controller is fed what the sensor model measures of the plant at each sample instant.

use super::controller_io::{self, ControllerVars, GRID_TOLERANCE};
use super::declarations::{ClosedLoopVars, RUN_METRICS, TRAJECTORY, TRAJECTORY_PARAMETERS};
use super::flexible_joint::{check_substeps, read_plant_parameters};
use super::run_metrics::RunMetrics;
use super::sensor_io::{read_sensors, write_measured};
use crate::control::{Controller, ControllerState, Trajectory};
use crate::engine::model::{Model, StepError};
use crate::engine::values::Values;
use crate::plant::sensor::{Sensors, STATE_LEN as SENSOR_LEN};
use crate::plant::{advance, FlexibleJointParams};

#[derive(Clone)]
struct Running {
    plant: FlexibleJointParams,
    max_step: f64,
    controller: Controller,
    trajectory: Trajectory,
    period: f64,
    start_time: f64,
    /// Plant state and the time it belongs to.
    x: [f64; 4],
    time: f64,
    /// Index of the next controller sample (at start_time + next_sample·period).
    next_sample: u64,
    /// Torque held since the last sample.
    u: f64,
    sensors: Sensors,
    /// The measurement at the latest sample instant (the next sample uses it).
    y: [f64; 4],
    /// The run's metrics so far (only read from the loop: the loop never reads them).
    metrics: RunMetrics,
}

/// More controller samples than this in one communication step is a master's (or a
/// controlPeriod's) mistake: refuse it instead of running for hours.
const MAX_SAMPLES_PER_STEP: f64 = 1e6;

fn check_samples(h: f64, period: f64) -> Result<(), StepError> {
    let n = h / period;
    if n > MAX_SAMPLES_PER_STEP {
        return Err(StepError::Error(format!(
            "step size {h} s would need {n:.3e} controller samples of controlPeriod = {period} s (limit {MAX_SAMPLES_PER_STEP:e})"
        )));
    }
    Ok(())
}

/// The closed-loop FMU `FlexibleJointMrac`: plant, sensors, controller and trajectory.
#[derive(Clone)]
pub struct FlexibleJointMracModel {
    vars: ClosedLoopVars,
    io: ControllerVars,
    running: Option<Running>,
}

impl Default for FlexibleJointMracModel {
    fn default() -> Self {
        Self::new()
    }
}

/// Words of internal state beyond the controller's: x (4), time, next_sample, u, the sensors'
/// memory, the latest measurement y (4), the run metrics.
const EXTRA_LEN: usize = 7 + SENSOR_LEN + 4 + RunMetrics::LEN;
/// Where the run metrics start among those words.
const METRICS_AT: usize = 7 + SENSOR_LEN + 4;

fn read_trajectory(v: &Values, vars: &ClosedLoopVars) -> Result<(Trajectory, f64), String> {
    let t = &vars.trajectory;
    let amp = v.real(t.amp);
    let freq = v.real(t.freq);
    let rise = v.real(t.rise_time);
    // Checked whatever the trajectory, so the declared range is the enforced one.
    TRAJECTORY_PARAMETERS.rise_time.check(rise)?;
    let trajectory = match v.integer(t.kind) {
        1 => Trajectory::Regulation,
        2 => Trajectory::Sine { amp, freq },
        3 => Trajectory::SmoothStep {
            amp,
            duration: rise,
        },
        other => return Err(TRAJECTORY.refusal("parameter trajectory", other)),
    };
    let period = v.real(t.control_period);
    TRAJECTORY_PARAMETERS.control_period.check(period)?;
    Ok((trajectory, period))
}

impl FlexibleJointMracModel {
    /// The closed loop before initialization (no run yet).
    pub fn new() -> Self {
        let vars = ClosedLoopVars::new();
        Self {
            io: ControllerVars {
                par: vars.controller,
                estimator: vars.estimator,
                out: vars.controller_out,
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

    fn build(&self, v: &Values, start_time: f64) -> Result<Running, String> {
        let (plant, max_step, x0) =
            read_plant_parameters(v, &self.vars.physics, &self.vars.friction, &self.vars.start)?;
        let (trajectory, period) = read_trajectory(v, &self.vars)?;
        let controller = controller_io::build(v, &self.io, period)?;
        let mut sensors = read_sensors(v, &self.vars.sensors)?;
        let y = sensors.start(&x0);
        let late_from = v.real(self.vars.metrics.late_from);
        RUN_METRICS.late_from.check(late_from)?;
        // the error at start_time and the initial torque: initialize()
        let metrics = RunMetrics::new(late_from);
        Ok(Running {
            plant,
            max_step,
            controller,
            trajectory,
            period,
            start_time,
            x: x0,
            time: start_time,
            next_sample: 0,
            u: 0.0,
            sensors,
            y,
            metrics,
        })
    }
}

fn write_plant(vars: &ClosedLoopVars, v: &mut Values, r: &Running) {
    let o = &vars.plant_out;
    for (vr, x) in o.x.iter().zip(r.x) {
        v.set_real(*vr, x);
    }
    v.set_real(o.m, r.plant.mass(r.time));
    v.set_real(vars.qd.qd, r.trajectory.sample(r.time)[0]);
    write_measured(v, &vars.measured, &r.y);
    r.metrics.write(v, &vars.metrics);
}

/// The loop diverged at `at` within the step from `last`: the outputs keep their values at `last`.
fn diverged(at: f64, last: f64) -> StepError {
    StepError::Discard {
        message: format!(
            "closed loop diverged at t = {at}: plant state or controller gains became non-finite; outputs keep their values at t = {last}"
        ),
        last_successful_time: last,
    }
}

impl Running {
    fn sample_time(&self, n: u64) -> f64 {
        self.start_time + n as f64 * self.period
    }
}

impl Model for FlexibleJointMracModel {
    fn initialize(&mut self, v: &mut Values, start_time: f64) -> Result<(), String> {
        let mut r = self.build(v, start_time)?;
        let qd = r.trajectory.sample(start_time);
        let (state, out) = controller_io::initial_output(&r.controller, &r.y, &qd);
        let tol = GRID_TOLERANCE * r.period;
        r.metrics.start(start_time, r.x[0] - qd[0], out.u, tol);
        controller_io::write_outputs(v, &self.io, &state, &out);
        write_plant(&self.vars, v, &r);
        self.running = Some(r);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        // In place, without a copy of the running state: a step that fails answers fmi2Discard,
        // after which a master may only read, reset or restore (FMI 2.0, stepFailed), so the
        // half-advanced internal state is never used; the outputs keep their last values.
        let Some(r) = self.running.as_mut() else {
            return Err(StepError::Error("closed loop not initialized".into()));
        };
        check_substeps(h, crate::plant::effective_max_step(&r.plant, r.max_step))?;
        check_samples(h, r.period)?;
        let end = t + h;
        let tol = GRID_TOLERANCE * r.period;
        let mut last_out = None;
        // The step's cost is bounded by its own size: a (restored) sample counter more than one
        // period behind the communication point would make it catch up sample by sample.
        if r.sample_time(r.next_sample) < t - r.period - tol {
            return Err(StepError::Error(format!(
                "the controller's next sample (t = {}) lies behind the communication point {t}: inconsistent restored state",
                r.sample_time(r.next_sample)
            )));
        }
        r.time = t;
        while r.time < end - tol {
            let sample_at = r.sample_time(r.next_sample);
            let sampled = sample_at <= r.time + tol;
            if sampled {
                let qd = r.trajectory.sample(sample_at);
                let out = r.controller.step(&r.y, &qd, r.period);
                if !controller_io::output_is_finite(&out)
                    || !controller_io::state_is_finite(r.controller.state())
                {
                    return Err(diverged(sample_at, t));
                }
                r.u = out.u;
                r.metrics.torque(out.u);
                r.next_sample += 1;
                last_out = Some(out);
            }
            let next = r.sample_time(r.next_sample);
            let at_sample = next < end + tol;
            let inside = next < end - tol;
            let seg_end = if inside { next } else { end };
            // From a sample to the next one inside the step, the plant advances by
            // (t_n + period) - t_n, the length a master stepping at the period gives it: a long
            // communication step is then the same run, bit for bit, as one-period steps at
            // t_k = k * period (a sweep worker reads the run metrics after a few long steps).
            let dt = if sampled && inside {
                (r.time + r.period) - r.time
            } else {
                seg_end - r.time
            };
            let x = advance(&r.plant, r.time, &r.x, r.u, dt, r.max_step);
            if x.iter().any(|c| !c.is_finite()) {
                return Err(diverged(r.time, t));
            }
            r.x = x;
            r.time = seg_end;
            if at_sample {
                r.y = r.sensors.measure(&r.x, r.period);
                let e = r.x[0] - r.trajectory.sample(next)[0];
                r.metrics.error(next, e, tol);
            }
        }
        r.time = end;
        if let Some(out) = last_out {
            controller_io::write_outputs(v, &self.io, r.controller.state(), &out);
        }
        write_plant(&self.vars, v, r);
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        let plant =
            read_plant_parameters(v, &self.vars.physics, &self.vars.friction, &self.vars.start)?.0;
        let period = v.real(self.vars.trajectory.control_period);
        let config = controller_io::read_config(v, &self.io, period)?;
        if let Some(r) = self.running.as_mut() {
            r.controller.retune(config)?;
            r.plant = plant;
        }
        Ok(())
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
            let extra = &mut out[ControllerState::LEN..];
            extra[..4].copy_from_slice(&r.x);
            extra[4] = r.time;
            extra[5] = r.next_sample as f64;
            extra[6] = r.u;
            let mut words = [0.0; SENSOR_LEN];
            r.sensors.save(&mut words);
            extra[7..7 + SENSOR_LEN].copy_from_slice(&words);
            extra[7 + SENSOR_LEN..METRICS_AT].copy_from_slice(&r.y);
            r.metrics.save(&mut extra[METRICS_AT..]);
        }
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        controller_io::check_state_len(buf, self.internal_len(), "closed-loop")?;
        if !initialized {
            self.running = None;
            return Ok(());
        }
        let mut r = self.build(v, start_time)?;
        *r.controller.state_mut() = ControllerState::read_from(&buf[..ControllerState::LEN])?;
        let extra = &buf[ControllerState::LEN..];
        r.x.copy_from_slice(&extra[..4]);
        r.time = extra[4];
        r.next_sample = controller_io::sample_counter(extra[5], "closed-loop")?;
        // The counter must agree with the restored time (a sample or so of rounding either way).
        let expected = (r.time - start_time) / r.period;
        if !(r.time >= start_time && (extra[5] - expected).abs() <= 2.0) {
            return Err(format!(
                "closed-loop state has sample counter {} at t = {} (expected about {expected:.0})",
                extra[5], r.time
            ));
        }
        r.u = extra[6];
        let mut words = [0.0; SENSOR_LEN];
        words.copy_from_slice(&extra[7..7 + SENSOR_LEN]);
        r.sensors.restore(&words)?;
        r.y.copy_from_slice(&extra[7 + SENSOR_LEN..METRICS_AT]);
        r.metrics = RunMetrics::restore(&extra[METRICS_AT..])?;
        self.running = Some(r);
        Ok(())
    }

    /// The closed loop's own clock must be the FMU's time (both are t + h of the same step).
    fn check_restored_time(&self, time: f64) -> Result<(), String> {
        match &self.running {
            Some(r) if (r.time - time).abs() > 1e-9 * time.abs().max(1.0) => Err(format!(
                "closed-loop state is at t = {} but the FMU time is {time}",
                r.time
            )),
            _ => Ok(()),
        }
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}
