//! The plant FMU `FlexibleJoint`: torque input held over the communication step, true state
//! outputs x[1..4] and what the sensors measure of them, y[1..4], at every communication point.
//! The state lives in the output values; the sensors' memory (noise generator, previous angles)
//! is the only internal state. In Model Exchange the master's integrator owns x[1..4] (the
//! continuous states, with derivatives `der(x[i])`), u and M(t) are continuous in time, and the
//! sampled sensor outputs y keep their initial values (the sensors are a Co-Simulation feature).

use super::declarations::{
    FlexibleJointVars, PlantFrictionVars, PlantPhysicsVars, PlantStartVars, PLANT_START,
};
use super::sensor_io::{read_sensors, write_measured};
use crate::engine::model::{Model, StepError};
use crate::engine::values::Values;
use crate::plant::sensor::{SensorConfig, Sensors, STATE_LEN as SENSOR_LEN};
use crate::plant::{advance, effective_max_step, substep_count, FlexibleJointParams};

/// More internal steps than this in one communication step is a master's mistake, not a request.
pub const MAX_SUBSTEPS_PER_STEP: u64 = 1_000_000;

/// The plant FMU `FlexibleJoint`: the arm, its integrator and its sensors.
#[derive(Clone)]
pub struct FlexibleJointModel {
    vars: FlexibleJointVars,
    params: FlexibleJointParams,
    max_step: f64,
    sensors: Sensors,
}

impl Default for FlexibleJointModel {
    fn default() -> Self {
        Self::new()
    }
}

impl FlexibleJointModel {
    /// The plant with its declared defaults.
    pub fn new() -> Self {
        Self {
            vars: FlexibleJointVars::new(),
            params: FlexibleJointParams::default(),
            max_step: PLANT_START.max_internal_step.real_start(),
            sensors: Sensors::new(SensorConfig::default()),
        }
    }
}

/// Read and check the plant parameters (shared with the closed-loop model).
pub fn read_plant_parameters(
    v: &Values,
    par: &PlantPhysicsVars,
    friction: &PlantFrictionVars,
    start: &PlantStartVars,
) -> Result<(FlexibleJointParams, f64, [f64; 4]), String> {
    let params = FlexibleJointParams {
        link_inertia: v.real(par.i),
        rotor_inertia: v.real(par.j),
        length: v.real(par.l),
        gravity: v.real(par.g),
        stiffness: v.real(par.k),
        mass_mean: v.real(par.m0),
        mass_amplitude: v.real(par.mamp),
        mass_frequency: v.real(par.mfreq),
        link_damping: v.real(friction.link_damping),
        motor_damping: v.real(friction.motor_damping),
        coulomb_torque: v.real(friction.coulomb),
        coulomb_velocity: v.real(friction.coulomb_velocity),
    };
    params.validate()?;
    let max_step = v.real(start.max_internal_step);
    PLANT_START.max_internal_step.check(max_step)?;
    let x0 = start.x0.map(|r| v.real(r));
    Ok((params, max_step, x0))
}

/// Refuse a step that would need an absurd number of internal steps.
pub fn check_substeps(h: f64, max_step: f64) -> Result<(), StepError> {
    let n = substep_count(h, max_step);
    if n > MAX_SUBSTEPS_PER_STEP {
        return Err(StepError::Error(format!(
            "step size {h} s would need {n} internal steps of at most maxInternalStep = {max_step} s (limit {MAX_SUBSTEPS_PER_STEP})"
        )));
    }
    Ok(())
}

impl FlexibleJointModel {
    /// der(x) at time t for the torque held in `v` (in Co-Simulation: at the communication point).
    fn write_derivatives(&self, v: &mut Values, t: f64, x: &[f64; 4]) {
        let dx = self.params.derivatives(t, x, v.real(self.vars.u.u));
        for (r, d) in self.vars.der.der_x.iter().zip(dx) {
            v.set_real(*r, d);
        }
    }
}

impl Model for FlexibleJointModel {
    fn initialize(&mut self, v: &mut Values, start_time: f64) -> Result<(), String> {
        let (params, max_step, x0) =
            read_plant_parameters(v, &self.vars.physics, &self.vars.friction, &self.vars.start)?;
        let mut sensors = read_sensors(v, &self.vars.sensors)?;
        let y = sensors.start(&x0);
        self.params = params;
        self.max_step = max_step;
        self.sensors = sensors;
        for (r, x) in self.vars.out.x.iter().zip(x0) {
            v.set_real(*r, x);
        }
        v.set_real(self.vars.out.m, params.mass(start_time));
        write_measured(v, &self.vars.measured, &y);
        self.write_derivatives(v, start_time, &x0);
        Ok(())
    }

    fn evaluate(&mut self, v: &mut Values, t: f64) -> Result<(), String> {
        let x = self.vars.out.x.map(|r| v.real(r));
        v.set_real(self.vars.out.m, self.params.mass(t));
        self.write_derivatives(v, t, &x);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        check_substeps(h, effective_max_step(&self.params, self.max_step))?;
        let x = self.vars.out.x.map(|r| v.real(r));
        let next = advance(&self.params, t, &x, v.real(self.vars.u.u), h, self.max_step);
        if next.iter().any(|c| !c.is_finite()) {
            return Err(StepError::Discard {
                message: format!("plant state became non-finite in [{t}, {}]", t + h),
                last_successful_time: t,
            });
        }
        let y = self.sensors.measure(&next, h);
        for (r, x) in self.vars.out.x.iter().zip(next) {
            v.set_real(*r, x);
        }
        v.set_real(self.vars.out.m, self.params.mass(t + h));
        write_measured(v, &self.vars.measured, &y);
        self.write_derivatives(v, t + h, &next);
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        self.params =
            read_plant_parameters(v, &self.vars.physics, &self.vars.friction, &self.vars.start)?.0;
        Ok(())
    }

    fn internal_len(&self) -> usize {
        SENSOR_LEN
    }

    fn save_internal(&self, out: &mut [f64]) {
        match out.get_mut(..SENSOR_LEN) {
            Some(words) => {
                let mut buf = [0.0; SENSOR_LEN];
                self.sensors.save(&mut buf);
                words.copy_from_slice(&buf);
            }
            None => out.iter_mut().for_each(|x| *x = 0.0),
        }
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        _start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        let words: &[f64; SENSOR_LEN] = buf
            .try_into()
            .map_err(|_| format!("plant state has {} words, expected {SENSOR_LEN}", buf.len()))?;
        if initialized {
            let (params, max_step, _) = read_plant_parameters(
                v,
                &self.vars.physics,
                &self.vars.friction,
                &self.vars.start,
            )?;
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
