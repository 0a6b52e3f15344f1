//! Reading controller parameters from an FMU's values and writing its outputs back: shared by
//! the controller FMU and the closed-loop FMU so both expose the controller identically.

use super::declarations::{
    ControllerOutputVars, ControllerParameterVars, EstimatorOutputVars, EstimatorVars,
    FrictionIdVars, IdentificationOutputVars, InertiaIdVars, RobustVars, StandstillVars, ESTIMATOR,
    FUZZY_MODEL, GAIN_ROWS,
};
use crate::control::{
    Controller, ControllerConfig, ControllerOutput, ControllerState, Estimator, FuzzyModel,
    NominalPlant,
};
use crate::engine::values::Values;

/// Where a model keeps the controller's variables.
#[derive(Clone, Copy, Debug)]
pub struct ControllerVars {
    /// The controller's parameters.
    pub par: ControllerParameterVars,
    /// The estimator's parameters.
    pub estimator: EstimatorVars,
    /// Torque, reference model, error, Lyapunov value and gains.
    pub out: ControllerOutputVars,
    /// What the estimator sees (zHat, fHat).
    pub estimate: EstimatorOutputVars,
    /// The encoder estimator's and the stiffness identifier's parameters.
    pub robust: RobustVars,
    /// The identified stiffness.
    pub identified: IdentificationOutputVars,
    /// The inertia identification's bounds, switch and estimates.
    pub inertias: InertiaIdVars,
    /// The Coulomb friction identification's bound, model, switch and estimate.
    pub friction: FrictionIdVars,
    /// The standstill band and the weight of the fast link-side lumped terms.
    pub standstill: StandstillVars,
}

/// The configuration from the parameters; `period` is the model's control period.
pub fn read_config(
    v: &Values,
    c: &ControllerVars,
    period: f64,
) -> Result<ControllerConfig, String> {
    let (p, e, rb) = (&c.par, &c.estimator, &c.robust);
    let item = v.integer(p.fuzzy_model);
    let fuzzy_model = FuzzyModel::from_item(item)
        .ok_or_else(|| FUZZY_MODEL.refusal("parameter fuzzyModel", item))?;
    let item = v.integer(e.kind);
    let estimator =
        Estimator::from_item(item).ok_or_else(|| ESTIMATOR.refusal("parameter estimator", item))?;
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
        estimator,
        eso_bandwidth: v.real(e.bandwidth),
        eso_stiffness: v.real(e.stiffness),
        disturbance_compensation: v.boolean(e.compensation),
        sample_period: period,
        reference_from_plant: v.boolean(p.reference_from_plant),
        observer_bandwidth: v.real(rb.bandwidth),
        use_tachometers: v.boolean(rb.use_tachometers),
        tachometer_noise: v.real(rb.tachometer_noise),
        angle_noise: v.real(rb.angle_noise),
        identify_stiffness: v.boolean(rb.identify),
        k_min: v.real(rb.k_min),
        k_max: v.real(rb.k_max),
        identification_bandwidth: v.real(rb.id_bandwidth),
        identification_memory: v.real(rb.id_memory),
        identify_inertias: v.boolean(c.inertias.identify),
        i_min: v.real(c.inertias.i_min),
        i_max: v.real(c.inertias.i_max),
        j_min: v.real(c.inertias.j_min),
        j_max: v.real(c.inertias.j_max),
        startup_time: v.real(rb.startup_time),
        identify_friction: v.boolean(c.friction.identify),
        tau_coulomb_max: v.real(c.friction.tc_max),
        coulomb_velocity_hat: v.real(c.friction.velocity),
        standstill_band: v.real(c.standstill.band),
    };
    config.validate()?;
    Ok(config)
}

/// A controller (Lyapunov solve, initial gains, observer design), reset: its first `step` is
/// the first sample of the run.
pub fn build(v: &Values, c: &ControllerVars, period: f64) -> Result<Controller, String> {
    let mut controller = Controller::new(read_config(v, c, period)?)?;
    controller.reset();
    Ok(controller)
}

/// True if every word is finite, without a branch per word (so it vectorises): x − x is ±0 for a
/// finite x and NaN for an infinite or NaN one.
#[inline]
fn all_finite(words: &[f64]) -> bool {
    finite_bits(0, words)
}

/// `acc` ORed with the bits of x − x of every word: the bits of ±0 (at most the sign bit) for a
/// finite x, a NaN's exponent bits otherwise. An integer OR, which the compiler vectorises
/// without the comparisons and packing of one Boolean per word.
#[inline]
#[allow(clippy::eq_op)] // x − x is the point: ±0 or NaN
fn or_nan_bits(acc: u64, words: &[f64]) -> u64 {
    words.iter().fold(acc, |acc, &x| acc | (x - x).to_bits())
}

/// Whether the bits ORed by [`or_nan_bits`] (starting from `acc` = 0) come from finite words only:
/// nothing but a sign bit.
#[inline]
fn finite_bits(acc: u64, words: &[f64]) -> bool {
    or_nan_bits(acc, words) << 1 == 0
}

/// False if any word of the state is not finite: the loop has diverged. Every word, the
/// identifiers' filters and sums included: their estimates are projected with `clamp`, which
/// passes a NaN on, but the inertia identifier's denominator is bounded below with `max`, which
/// would swallow one, and an infinite sum drives κ̂ silently to its bound.
pub fn state_is_finite(s: &ControllerState) -> bool {
    let (id, ii) = (&s.id, &s.inertia);
    let arrays: [&[f64]; 13] = [
        s.k.as_flattened(),
        &s.l,
        &s.xm,
        &s.xi,
        &s.link,
        &s.motor,
        id.filters.as_flattened(),
        &id.p,
        &ii.q1,
        &ii.delta,
        &ii.q2,
        &ii.q2dd,
        &ii.u,
    ];
    let acc = arrays.iter().fold(0, |acc, w| or_nan_bits(acc, w));
    finite_bits(
        acc,
        &[
            s.x2_prev,
            s.z3_prev,
            s.u_prev,
            s.r_prev,
            id.k_hat,
            id.tau_c,
            s.beta_prev,
            s.delta_prev,
            s.q2_prev,
            ii.s_ua,
            ii.s_da,
            ii.s_aa,
            ii.j_hat,
            ii.s_yz,
            ii.s_pz,
            ii.kappa,
            s.motor_compensation,
            s.link_static,
            s.blend_offset,
            s.run_time,
        ],
    )
}

/// True if every value `write_outputs` would expose is finite.
pub fn output_is_finite(out: &ControllerOutput) -> bool {
    all_finite(&[
        out.u,
        out.e1,
        out.v,
        out.f_hat,
        out.k_estimate,
        out.inertia_estimates.0,
        out.inertia_estimates.1,
        out.coulomb_estimate,
        out.lumped_weight,
    ]) & all_finite(&out.z)
}

/// The controller's outputs after a sample (or at initialization): torque, reference model,
/// error, Lyapunov value, gains, estimates and identified stiffness.
pub fn write_outputs(
    v: &mut Values,
    c: &ControllerVars,
    s: &ControllerState,
    out: &ControllerOutput,
) {
    let o = &c.out;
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
    for (r, z) in c.estimate.z.iter().zip(out.z) {
        v.set_real(*r, z);
    }
    v.set_real(c.estimate.f, out.f_hat);
    v.set_real(c.identified.k_estimate, out.k_estimate);
    v.set_real(c.inertias.i_estimate, out.inertia_estimates.0);
    v.set_real(c.inertias.j_estimate, out.inertia_estimates.1);
    v.set_real(c.friction.tc_estimate, out.coulomb_estimate);
    v.set_real(c.standstill.weight, out.lumped_weight);
}

/// Outputs before the first sample: zero torque, the gains, and the reference model and
/// estimate the first sample would start from if the inputs stayed as they are now.
pub fn initial_output(
    c: &Controller,
    x: &[f64; 4],
    qd: &[f64; 5],
) -> (ControllerState, ControllerOutput) {
    let mut s = *c.state();
    s.xm = c.initial_reference(x, qd);
    let e = [x[0] - s.xm[0], x[1] - s.xm[1], -s.xm[2], -s.xm[3]];
    let out = ControllerOutput {
        u: 0.0,
        e1: e[0],
        v: c.tracking_energy(&e),
        z: [x[0], x[1], 0.0, 0.0],
        f_hat: 0.0,
        k_estimate: c.stiffness_estimate(),
        inertia_estimates: c.inertia_estimates(),
        coulomb_estimate: c.coulomb_estimate(),
        lumped_weight: c.lumped_weight(qd, &s.xm),
    };
    (s, out)
}

/// A saved word count must match the model's layout exactly.
pub fn check_state_len(buf: &[f64], expected: usize, what: &str) -> Result<(), String> {
    if buf.len() == expected {
        Ok(())
    } else {
        Err(format!(
            "{what} state has {} words, expected {expected}",
            buf.len()
        ))
    }
}

/// Communication points within this fraction of the period of a grid instant are on it.
pub const GRID_TOLERANCE: f64 = 1e-9;

/// The sample schedule of the sampled-data controller FMUs, one contract for `TsFuzzyMrac` and
/// the generated controllers: the samples fall on the grid start_time + n·period, and the step
/// from t samples when t has reached the next grid instant (sample `next_sample`, within
/// [`GRID_TOLERANCE`]·period). `Ok(true)`: sample now; `Ok(false)`: between samples (the output
/// is held); `Err`: the step h is longer than the period and would skip samples (the start of
/// the refusal's message).
#[inline]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(t < due)`: the comparison the contract states
pub fn sample_due(
    t: f64,
    h: f64,
    period: f64,
    start_time: f64,
    next_sample: u64,
) -> Result<bool, String> {
    let tol = GRID_TOLERANCE * period;
    if h > period + tol {
        return Err(format!(
            "communication step {h} s is longer than controlPeriod = {period} s: the controller samples once per period and would skip samples; step at most {period} s"
        ));
    }
    let due = start_time + next_sample as f64 * period;
    Ok(!(t < due - tol))
}

/// The index of the next sample after the sample at t was taken. A late sample (communication
/// points off the grid) moves the grid on, never back: one sample per step at most, whatever
/// history a restored state carries.
#[inline]
pub fn next_sample_after(t: f64, period: f64, start_time: f64, next_sample: u64) -> u64 {
    // `as u64` truncates toward zero and saturates, so it takes the floor of the values it
    // keeps; a negative one becomes 0 either way: no floor call needed.
    let behind = (t - start_time) / period + GRID_TOLERANCE;
    // (Saturating: a restored start time far in the past makes `behind` huge.)
    next_sample
        .saturating_add(1)
        .max((behind as u64).saturating_add(1))
}

/// A saved sample counter: a whole number a run can have reached.
pub fn sample_counter(word: f64, what: &str) -> Result<u64, String> {
    if (0.0..9.0e15).contains(&word) && word.fract() == 0.0 {
        Ok(word as u64)
    } else {
        Err(format!("{what} state has an invalid sample counter {word}"))
    }
}

#[cfg(test)]
mod tests {
    use super::all_finite;
    use super::state_is_finite;
    use crate::control::ControllerState;

    /// The divergence check sees a NaN or an infinity in every word of the state's flat layout
    /// (all but the `started` flag, which is not a number of the loop).
    #[test]
    fn state_check_covers_every_word() {
        // All zeros is a valid layout (a state before its first sample, `started` = 0).
        let buf = [0.0; ControllerState::LEN];
        assert!(state_is_finite(&ControllerState::read_unchecked(&buf)));
        for i in 0..ControllerState::LEN - 1 {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut b = buf;
                b[i] = bad;
                let s = ControllerState::read_unchecked(&b);
                assert!(!state_is_finite(&s), "word {i} = {bad} not seen");
            }
        }
    }

    /// The branch-free test agrees with `is_finite` on every kind of f64.
    #[test]
    fn all_finite_is_is_finite() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -3.5e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        for x in specials {
            assert_eq!(all_finite(&[x]), x.is_finite(), "{x}");
            assert_eq!(all_finite(&[1.0, x, 2.0]), x.is_finite(), "{x}");
        }
        assert!(all_finite(&[]));
    }
}
