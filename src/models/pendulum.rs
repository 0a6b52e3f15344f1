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
use crate::fmi::declaration::{Decl, RealVar};
use crate::plant::defaults as d;
use crate::plant::sensor::{SensorConfig, Sensors, VelocitySensor, STATE_LEN as SENSOR_LEN};
use crate::plant::{HeldInputPlant, MotorPendulumParams, PendulumParams};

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

/// The handles the shared code reads and writes, of a pendulum plant of N states.
#[derive(Clone, Copy, Debug)]
pub struct PlantHandles<const N: usize> {
    /// The input held over the communication step (torque or voltage).
    pub input: RealVar,
    /// The state outputs x[1..N].
    pub x: [RealVar; N],
    /// The initial state x0[1..N].
    pub x0: [RealVar; N],
    /// The derivatives der(x[1..N]) (Model Exchange).
    pub der_x: [RealVar; N],
    /// `maxInternalStep`.
    pub max_internal_step: RealVar,
    /// The sensor parameters.
    pub sensors: PendulumSensorVars,
    /// The measured outputs y[1..2].
    pub measured: PendulumMeasuredVars,
}

/// What `Pendulum` and `MotorPendulum` differ in, implemented by each one's handles: the number
/// N of states, the input, the parameter block and the dynamics. The rest (sensors, stepping,
/// Model Exchange, FMU state) is [`PendulumPlantModel`]'s, one code for both.
pub trait PendulumPlant<const N: usize>: Clone + Send + 'static {
    /// The plant's parameters (domain layer), which integrate themselves.
    type Params: HeldInputPlant<N> + Clone + Default + Send;
    /// The declaration of `maxInternalStep` (start value and range).
    const MAX_INTERNAL_STEP: Decl;
    /// The model's handles, placed as declared.
    fn placed() -> Self;
    /// The handles of the shared code.
    fn handles(&self) -> PlantHandles<N>;
    /// The parameters as set, not validated.
    fn read_params(&self, v: &Values) -> Self::Params;
}

impl PendulumPlant<2> for PendulumVars {
    type Params = PendulumParams;
    const MAX_INTERNAL_STEP: Decl = PENDULUM_START.max_internal_step;
    fn placed() -> Self {
        PendulumVars::new()
    }
    fn handles(&self) -> PlantHandles<2> {
        PlantHandles {
            input: self.u.u,
            x: self.out.x,
            x0: self.start.x0,
            der_x: self.der.der_x,
            max_internal_step: self.start.max_internal_step,
            sensors: self.sensors,
            measured: self.measured,
        }
    }
    fn read_params(&self, v: &Values) -> PendulumParams {
        read_pendulum(v, &self.physics)
    }
}

impl PendulumPlant<3> for MotorPendulumVars {
    type Params = MotorPendulumParams;
    const MAX_INTERNAL_STEP: Decl = MOTOR_PENDULUM_START.max_internal_step;
    fn placed() -> Self {
        MotorPendulumVars::new()
    }
    fn handles(&self) -> PlantHandles<3> {
        PlantHandles {
            input: self.v.v,
            x: self.out.x,
            x0: self.start.x0,
            der_x: self.der.der_x,
            max_internal_step: self.start.max_internal_step,
            sensors: self.sensors,
            measured: self.measured,
        }
    }
    fn read_params(&self, v: &Values) -> MotorPendulumParams {
        MotorPendulumParams {
            pendulum: read_pendulum(v, &self.physics),
            resistance: v.real(self.motor.ra),
            inductance: v.real(self.motor.la),
            torque_constant: v.real(self.motor.kt),
        }
    }
}

/// A pendulum plant FMU of N states: [`PendulumModel`] or [`MotorPendulumModel`].
#[derive(Clone)]
pub struct PendulumPlantModel<P: PendulumPlant<N>, const N: usize> {
    vars: P,
    h: PlantHandles<N>,
    params: P::Params,
    max_step: f64,
    sensors: Sensors,
}

/// The plant FMU `Pendulum`.
pub type PendulumModel = PendulumPlantModel<PendulumVars, 2>;

/// The plant FMU `MotorPendulum`.
pub type MotorPendulumModel = PendulumPlantModel<MotorPendulumVars, 3>;

impl<P: PendulumPlant<N>, const N: usize> Default for PendulumPlantModel<P, N> {
    fn default() -> Self {
        let vars = P::placed();
        Self {
            h: vars.handles(),
            vars,
            params: P::Params::default(),
            max_step: P::MAX_INTERNAL_STEP.real_start(),
            sensors: Sensors::new(SensorConfig::default()),
        }
    }
}

impl<P: PendulumPlant<N>, const N: usize> PendulumPlantModel<P, N> {
    fn read_parameters(&self, v: &Values) -> Result<(P::Params, f64), String> {
        let params = self.vars.read_params(v);
        params.validate()?;
        let max_step = v.real(self.h.max_internal_step);
        P::MAX_INTERNAL_STEP.check(max_step)?;
        Ok((params, max_step))
    }

    fn state(&self, v: &Values) -> [f64; N] {
        self.h.x.map(|r| v.real(r))
    }

    fn write_derivatives(&self, v: &mut Values, x: &[f64; N]) {
        let dx = self.params.derivatives(x, v.real(self.h.input));
        write_all(v, &self.h.der_x, &dx);
    }
}

impl<P: PendulumPlant<N>, const N: usize> Model for PendulumPlantModel<P, N> {
    fn initialize(&mut self, v: &mut Values, _start_time: f64) -> Result<(), String> {
        let (params, max_step) = self.read_parameters(v)?;
        let mut sensors = read_sensors(v, &self.h.sensors)?;
        let x0 = self.h.x0.map(|r| v.real(r));
        let y = sensors.start(&sensed(&x0));
        self.params = params;
        self.max_step = max_step;
        self.sensors = sensors;
        write_all(v, &self.h.x, &x0);
        write_measured(v, &self.h.measured, &y);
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
            .advance(&x, v.real(self.h.input), h, self.max_step);
        if next.iter().any(|c| !c.is_finite()) {
            return Err(non_finite(t, h));
        }
        let y = self.sensors.measure(&sensed(&next), h);
        write_all(v, &self.h.x, &next);
        write_measured(v, &self.h.measured, &y);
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
            let mut sensors = read_sensors(v, &self.h.sensors)?;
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
