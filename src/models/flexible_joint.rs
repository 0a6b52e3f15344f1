//! The plant FMU `FlexibleJoint`: torque input held over the communication step, state outputs.
//! The state lives in the output values x[1..4], so FMU state needs nothing internal.

use super::declarations::{FlexibleJointVars, PlantPhysicsVars, PlantStartVars, PLANT_START};
use crate::fmi2::model::{Model, StepError};
use crate::fmi2::values::Values;
use crate::plant::{advance, substep_count, FlexibleJointParams};

/// More internal steps than this in one communication step is a master's mistake, not a request.
pub const MAX_SUBSTEPS_PER_STEP: u64 = 10_000_000;

#[derive(Clone)]
pub struct FlexibleJointModel {
    vars: FlexibleJointVars,
    params: FlexibleJointParams,
    max_step: f64,
}

impl Default for FlexibleJointModel {
    fn default() -> Self {
        Self::new()
    }
}

impl FlexibleJointModel {
    pub fn new() -> Self {
        Self {
            vars: FlexibleJointVars::new(),
            params: FlexibleJointParams::default(),
            max_step: PLANT_START.max_internal_step.real_start(),
        }
    }
}

/// Read and check the plant parameters (shared with the closed-loop model).
pub fn read_plant_parameters(
    v: &Values,
    par: &PlantPhysicsVars,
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

impl Model for FlexibleJointModel {
    fn initialize(&mut self, v: &mut Values, start_time: f64) -> Result<(), String> {
        let (params, max_step, x0) =
            read_plant_parameters(v, &self.vars.physics, &self.vars.start)?;
        self.params = params;
        self.max_step = max_step;
        for (r, x) in self.vars.out.x.iter().zip(x0) {
            v.set_real(*r, x);
        }
        v.set_real(self.vars.out.m, params.mass(start_time));
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        check_substeps(h, self.max_step)?;
        let x = self.vars.out.x.map(|r| v.real(r));
        let next = advance(&self.params, t, &x, v.real(self.vars.u.u), h, self.max_step);
        if next.iter().any(|c| !c.is_finite()) {
            return Err(StepError::Discard {
                message: format!("plant state became non-finite in [{t}, {}]", t + h),
                last_successful_time: t,
            });
        }
        for (r, x) in self.vars.out.x.iter().zip(next) {
            v.set_real(*r, x);
        }
        v.set_real(self.vars.out.m, self.params.mass(t + h));
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        self.params = read_plant_parameters(v, &self.vars.physics, &self.vars.start)?.0;
        Ok(())
    }

    fn internal_len(&self) -> usize {
        0
    }

    fn save_internal(&self, _out: &mut [f64]) {}

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        _start_time: f64,
        _buf: &[f64],
    ) -> Result<(), String> {
        if initialized {
            let (params, max_step, _) =
                read_plant_parameters(v, &self.vars.physics, &self.vars.start)?;
            self.params = params;
            self.max_step = max_step;
        }
        Ok(())
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}
