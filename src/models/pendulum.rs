//! The plant FMUs `Pendulum` (torque input, state [angle, velocity]) and `MotorPendulum` (voltage
//! input, state [angle, velocity, armature current]), built like `FlexibleJoint`: the input held
//! over the communication step, the true state in the outputs x[..], what a 16-bit encoder and a
//! velocity sensor measure of it in y[1..2] (the sensor chain of `plant::sensor`, fed the pendulum
//! angle as its link angle), and in Model Exchange the master's integrator owns x[..] with the
//! derivatives der(x[..]); the sampled y keep their initial values there, as in `FlexibleJoint`.

use super::declarations::{
    MotorPendulumVars, PendulumMeasuredVars, PendulumPhysicsVars, PendulumSensorVars, PendulumVars,
    MOTOR_PENDULUM_START, PENDULUM_START, VELOCITY_SENSOR,
};
use super::flexible_joint::check_substeps;
use crate::engine::model::{Model, StepError};
use crate::engine::values::Values;
use crate::fmi::declaration::RealVar;
use crate::plant::defaults as d;
use crate::plant::sensor::{SensorConfig, Sensors, VelocitySensor, STATE_LEN as SENSOR_LEN};
use crate::plant::{MotorPendulumParams, PendulumParams};

/// The sensor chain of the pendulum's sensor parameters (refused: the first bad one).
fn read_sensors(v: &Values, s: &PendulumSensorVars) -> Result<Sensors, String> {
    let counts = v.integer(s.counts);
    d::PENDULUM_COUNTS.check(counts)?;
    let item = v.integer(s.velocity);
    let velocity = VelocitySensor::from_item(item)
        .ok_or_else(|| VELOCITY_SENSOR.refusal("velocitySensor", item))?;
    let config =
        SensorConfig::from_parameters(counts, 0, velocity, v.real(s.noise), v.integer(s.seed))?;
    Ok(Sensors::new(config))
}

/// The sensors' view of a pendulum state: its angle and velocity as the chain's link channel.
#[inline]
fn sensed(x: &[f64]) -> [f64; 4] {
    [x[0], x[1], 0.0, 0.0]
}

fn write_measured(v: &mut Values, o: &PendulumMeasuredVars, y: &[f64; 4]) {
    v.set_real(o.y[0], y[0]);
    v.set_real(o.y[1], y[1]);
}

fn read_pendulum(v: &Values, p: &PendulumPhysicsVars) -> PendulumParams {
    PendulumParams {
        inertia: v.real(p.j),
        damping: v.real(p.b),
        mass: v.real(p.m),
        gravity: v.real(p.g),
        length: v.real(p.l),
    }
}

fn write_all(v: &mut Values, handles: &[RealVar], x: &[f64]) {
    for (r, x) in handles.iter().zip(x) {
        v.set_real(*r, *x);
    }
}

fn save_sensors(sensors: &Sensors, out: &mut [f64]) {
    match out.get_mut(..SENSOR_LEN) {
        Some(words) => {
            let mut buf = [0.0; SENSOR_LEN];
            sensors.save(&mut buf);
            words.copy_from_slice(&buf);
        }
        None => out.iter_mut().for_each(|x| *x = 0.0),
    }
}

fn sensor_words(buf: &[f64]) -> Result<&[f64; SENSOR_LEN], String> {
    buf.try_into()
        .map_err(|_| format!("plant state has {} words, expected {SENSOR_LEN}", buf.len()))
}

fn non_finite(t: f64, h: f64) -> StepError {
    StepError::Discard {
        message: format!("plant state became non-finite in [{t}, {}]", t + h),
        last_successful_time: t,
    }
}

/// The plant FMU `Pendulum`.
#[derive(Clone)]
pub struct PendulumModel {
    vars: PendulumVars,
    params: PendulumParams,
    max_step: f64,
    sensors: Sensors,
}

impl Default for PendulumModel {
    fn default() -> Self {
        Self {
            vars: PendulumVars::new(),
            params: PendulumParams::default(),
            max_step: PENDULUM_START.max_internal_step.real_start(),
            sensors: Sensors::new(SensorConfig::default()),
        }
    }
}

impl PendulumModel {
    fn read_parameters(&self, v: &Values) -> Result<(PendulumParams, f64), String> {
        let params = read_pendulum(v, &self.vars.physics);
        params.validate()?;
        let max_step = v.real(self.vars.start.max_internal_step);
        PENDULUM_START.max_internal_step.check(max_step)?;
        Ok((params, max_step))
    }

    fn state(&self, v: &Values) -> [f64; 2] {
        self.vars.out.x.map(|r| v.real(r))
    }

    fn write_derivatives(&self, v: &mut Values, x: &[f64; 2]) {
        let dx = self.params.derivatives(x, v.real(self.vars.u.u));
        write_all(v, &self.vars.der.der_x, &dx);
    }
}

impl Model for PendulumModel {
    fn initialize(&mut self, v: &mut Values, _start_time: f64) -> Result<(), String> {
        let (params, max_step) = self.read_parameters(v)?;
        let mut sensors = read_sensors(v, &self.vars.sensors)?;
        let x0 = self.vars.start.x0.map(|r| v.real(r));
        let y = sensors.start(&sensed(&x0));
        self.params = params;
        self.max_step = max_step;
        self.sensors = sensors;
        write_all(v, &self.vars.out.x, &x0);
        write_measured(v, &self.vars.measured, &y);
        self.write_derivatives(v, &x0);
        Ok(())
    }

    fn evaluate(&mut self, v: &mut Values, _t: f64) -> Result<(), String> {
        let x = self.state(v);
        self.write_derivatives(v, &x);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        check_substeps(h, self.params.max_substep(self.max_step))?;
        let x = self.state(v);
        let next = self
            .params
            .advance(&x, v.real(self.vars.u.u), h, self.max_step);
        if next.iter().any(|c| !c.is_finite()) {
            return Err(non_finite(t, h));
        }
        let y = self.sensors.measure(&sensed(&next), h);
        write_all(v, &self.vars.out.x, &next);
        write_measured(v, &self.vars.measured, &y);
        self.write_derivatives(v, &next);
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        self.params = self.read_parameters(v)?.0;
        Ok(())
    }

    fn internal_len(&self) -> usize {
        SENSOR_LEN
    }

    fn save_internal(&self, out: &mut [f64]) {
        save_sensors(&self.sensors, out);
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        _start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        let words = sensor_words(buf)?;
        if initialized {
            let (params, max_step) = self.read_parameters(v)?;
            let mut sensors = read_sensors(v, &self.vars.sensors)?;
            sensors.restore(words)?;
            self.params = params;
            self.max_step = max_step;
            self.sensors = sensors;
        }
        Ok(())
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

/// The plant FMU `MotorPendulum`.
#[derive(Clone)]
pub struct MotorPendulumModel {
    vars: MotorPendulumVars,
    params: MotorPendulumParams,
    max_step: f64,
    sensors: Sensors,
}

impl Default for MotorPendulumModel {
    fn default() -> Self {
        Self {
            vars: MotorPendulumVars::new(),
            params: MotorPendulumParams::default(),
            max_step: MOTOR_PENDULUM_START.max_internal_step.real_start(),
            sensors: Sensors::new(SensorConfig::default()),
        }
    }
}

impl MotorPendulumModel {
    fn read_parameters(&self, v: &Values) -> Result<(MotorPendulumParams, f64), String> {
        let motor = &self.vars.motor;
        let params = MotorPendulumParams {
            pendulum: read_pendulum(v, &self.vars.physics),
            resistance: v.real(motor.ra),
            inductance: v.real(motor.la),
            torque_constant: v.real(motor.kt),
        };
        params.validate()?;
        let max_step = v.real(self.vars.start.max_internal_step);
        MOTOR_PENDULUM_START.max_internal_step.check(max_step)?;
        Ok((params, max_step))
    }

    fn state(&self, v: &Values) -> [f64; 3] {
        self.vars.out.x.map(|r| v.real(r))
    }

    fn write_derivatives(&self, v: &mut Values, x: &[f64; 3]) {
        let dx = self.params.derivatives(x, v.real(self.vars.v.v));
        write_all(v, &self.vars.der.der_x, &dx);
    }
}

impl Model for MotorPendulumModel {
    fn initialize(&mut self, v: &mut Values, _start_time: f64) -> Result<(), String> {
        let (params, max_step) = self.read_parameters(v)?;
        let mut sensors = read_sensors(v, &self.vars.sensors)?;
        let x0 = self.vars.start.x0.map(|r| v.real(r));
        let y = sensors.start(&sensed(&x0));
        self.params = params;
        self.max_step = max_step;
        self.sensors = sensors;
        write_all(v, &self.vars.out.x, &x0);
        write_measured(v, &self.vars.measured, &y);
        self.write_derivatives(v, &x0);
        Ok(())
    }

    fn evaluate(&mut self, v: &mut Values, _t: f64) -> Result<(), String> {
        let x = self.state(v);
        self.write_derivatives(v, &x);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        check_substeps(h, self.params.max_substep(self.max_step))?;
        let x = self.state(v);
        let next = self
            .params
            .advance(&x, v.real(self.vars.v.v), h, self.max_step);
        if next.iter().any(|c| !c.is_finite()) {
            return Err(non_finite(t, h));
        }
        let y = self.sensors.measure(&sensed(&next), h);
        write_all(v, &self.vars.out.x, &next);
        write_measured(v, &self.vars.measured, &y);
        self.write_derivatives(v, &next);
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        self.params = self.read_parameters(v)?.0;
        Ok(())
    }

    fn internal_len(&self) -> usize {
        SENSOR_LEN
    }

    fn save_internal(&self, out: &mut [f64]) {
        save_sensors(&self.sensors, out);
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        _start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        let words = sensor_words(buf)?;
        if initialized {
            let (params, max_step) = self.read_parameters(v)?;
            let mut sensors = read_sensors(v, &self.vars.sensors)?;
            sensors.restore(words)?;
            self.params = params;
            self.max_step = max_step;
            self.sensors = sensors;
        }
        Ok(())
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}
