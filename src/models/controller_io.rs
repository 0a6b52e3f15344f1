//! Reading controller parameters from an FMU's values and writing its outputs back: shared by
//! the controller FMU and the closed-loop FMU so both expose the controller identically.

use super::declarations::{ControllerOutputVars, ControllerParameterVars, GAIN_ROWS};
use crate::control::{
    Controller, ControllerConfig, ControllerOutput, ControllerState, FuzzyModel, NominalPlant,
};
use crate::fmi2::values::Values;

pub fn read_config(v: &Values, p: &ControllerParameterVars) -> Result<ControllerConfig, String> {
    let item = v.integer(p.fuzzy_model);
    let fuzzy_model = FuzzyModel::from_item(item)
        .ok_or_else(|| format!("parameter fuzzyModel = {item} must be 1 (EFM) or 2 (LFM)"))?;
    let config = ControllerConfig {
        fuzzy_model,
        adaptive: v.boolean(p.adaptive),
        omega0: v.real(p.omega0),
        gamma_bar: v.real(p.gamma_bar),
        sigma: v.real(p.sigma),
        normalized: v.boolean(p.normalized),
        q1_diag: p.q1.map(|r| v.real(r)),
        nominal: NominalPlant {
            link_inertia: v.real(p.ihat),
            rotor_inertia: v.real(p.jhat),
            length: v.real(p.lhat),
            gravity: v.real(p.ghat),
            mass: v.real(p.mhat),
            stiffness: v.real(p.khat),
        },
        omega_sector: v.real(p.omega_sector),
        u_max: v.real(p.u_max),
    };
    config.validate()?;
    Ok(config)
}

/// A controller (Lyapunov solve, initial gains) from the parameters.
pub fn build(v: &Values, p: &ControllerParameterVars) -> Result<Controller, String> {
    Controller::new(read_config(v, p)?)
}

/// Reset the controller at the start of a run: gains to their initial values, the
/// differentiator at the measured state, the reference model at the trajectory (or, with
/// referenceFromPlant, at the measured link angle and velocity).
pub fn start(
    c: &mut Controller,
    v: &Values,
    p: &ControllerParameterVars,
    x: &[f64; 4],
    qd: &[f64; 5],
) {
    c.reset(x, qd);
    if v.boolean(p.reference_from_plant) {
        c.state.xm = [x[0], x[1], 0.0, 0.0];
    }
}

/// True if any gain or reference state is not finite: the loop has diverged.
pub fn state_is_finite(s: &ControllerState) -> bool {
    s.k.iter()
        .flatten()
        .chain(&s.l)
        .chain(&s.xm)
        .all(|x| x.is_finite())
        && s.x2_prev.is_finite()
        && s.z3_prev.is_finite()
}

pub fn write_outputs(
    v: &mut Values,
    o: &ControllerOutputVars,
    s: &ControllerState,
    out: &ControllerOutput,
) {
    v.set_real(o.u, out.u);
    v.set_real(o.e1, out.e1);
    v.set_real(o.v, out.v);
    for (r, x) in o.xm.iter().zip(s.xm) {
        v.set_real(*r, x);
    }
    for j in 0..GAIN_ROWS {
        for i in 0..4 {
            v.set_real(o.k[j][i], s.k[j][i]);
        }
        v.set_real(o.lg[j], s.l[j]);
    }
}

/// Outputs before the first step: zero torque, the initial reference state and gains.
pub fn initial_output(c: &Controller, x: &[f64; 4]) -> ControllerOutput {
    let s = &c.state;
    let e = [x[0] - s.xm[0], x[1] - s.xm[1], -s.xm[2], -s.xm[3]];
    ControllerOutput {
        u: 0.0,
        e1: e[0],
        v: c.tracking_energy(&e),
        z: [x[0], x[1], 0.0, 0.0],
    }
}
