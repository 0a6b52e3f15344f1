//! The sampled adaptive TS-fuzzy MRAC: PDC law (Eq. 11) with gains adapted by Eq. 23 in the
//! link-side coordinates of docs/formulation.md §4–§7. Everything constant is computed
//! in `new`, so `step` does arithmetic only (no allocation, no fallible calls).

use super::adaptation::AdaptiveLaw;
use super::config::{ControllerConfig, Estimator};
use super::differentiator::link_coordinates;
use super::estimator::{Eso, EsoDesign};
use super::fuzzy::RuleBase;
use super::lyapunov::{scaled_solution, unit_solution, Mat4};
use super::reference::{advance_foh, companion_coefficients, reference_input};
use super::state::ControllerState;
use super::MAX_RULES;

/// Outputs of one controller step, all at the sample instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerOutput {
    /// Torque to hold over the step (N·m), after saturation.
    pub u: f64,
    /// Link tracking error x1 − x_m1 (rad).
    pub e1: f64,
    /// Tracking part eᵀPe of the Lyapunov function.
    pub v: f64,
    /// Link-side coordinates used by the law.
    pub z: [f64; 4],
    /// Lumped-disturbance estimate f̂ of the ESO (0 with the differencing estimator).
    pub f_hat: f64,
}

/// Adaptive TS-fuzzy model-reference controller.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    rules: RuleBase,
    /// Companion coefficients c of the reference model.
    c: [f64; 4],
    /// P of the scaled reference model.
    p: Mat4,
    /// B_mᵀP, the last row of P.
    pb: [f64; 4],
    law: AdaptiveLaw,
    eso: Eso,
    /// b0 of the ESO: the disturbance compensation divides f̂ by it.
    eso_input_gain: f64,
    k0: [[f64; 4]; MAX_RULES],
    l0: [f64; MAX_RULES],
    /// Mutable state; public so the FMI layer can snapshot it.
    pub state: ControllerState,
}

impl Controller {
    /// Validate the configuration, solve the Lyapunov equation and precompute the initial gains.
    pub fn new(config: ControllerConfig) -> Result<Self, String> {
        config.validate()?;
        let rules = RuleBase::new(config.fuzzy_model, config.omega_sector);
        let w = config.omega0;
        let c = companion_coefficients(w);
        let p1 = unit_solution(&config.q1_diag)?;
        let p = scaled_solution(&p1, w);
        let pb = [
            p1[(3, 0)],
            p1[(3, 1)] / w,
            p1[(3, 2)] / (w * w),
            p1[(3, 3)] / (w * w * w),
        ];
        let (k0, l0) = matching_gains(&config, &rules, &c);
        let b_hat = config.nominal.input_gain();
        let law = AdaptiveLaw::new(config.gamma_bar, w, b_hat, config.sigma, config.normalized)
            .with_rules(rules.n_rules());
        let (eso, eso_input_gain) = build_observer(&config, &rules)?;
        let state = ControllerState::initial(k0, l0);
        Ok(Self {
            config,
            rules,
            c,
            p,
            pb,
            law,
            eso,
            eso_input_gain,
            k0,
            l0,
            state,
        })
    }

    /// Change the tuning (adaptation on/off, γ̄, σ, normalisation, torque limit, disturbance
    /// compensation) in the middle of a run, keeping gains, reference model and estimator. The
    /// design fields (rule base, ω0, Q1, nominal plant, Ω, estimator and its design, sample
    /// period) define the initial gains, P and the observer, so they may not change here.
    pub fn retune(&mut self, config: ControllerConfig) -> Result<(), String> {
        let c = &self.config;
        let same_design = config.fuzzy_model == c.fuzzy_model
            && config.omega0 == c.omega0
            && config.q1_diag == c.q1_diag
            && config.nominal == c.nominal
            && config.omega_sector == c.omega_sector
            && config.estimator == c.estimator
            && config.eso_bandwidth == c.eso_bandwidth
            && config.eso_stiffness == c.eso_stiffness
            && config.sample_period == c.sample_period
            && config.reference_from_plant == c.reference_from_plant;
        if !same_design {
            return Err(
                "only adaptive, gammaBar, sigma, normalized, uMax and disturbanceCompensation can change during a run"
                    .into(),
            );
        }
        config.validate()?;
        self.law = AdaptiveLaw::new(
            config.gamma_bar,
            config.omega0,
            config.nominal.input_gain(),
            config.sigma,
            config.normalized,
        )
        .with_rules(self.rules.n_rules());
        self.config = config;
        Ok(())
    }

    /// The configuration the controller was built from.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Number of rules of the selected rule base.
    pub fn n_rules(&self) -> usize {
        self.rules.n_rules()
    }

    /// K_j(0), L_j(0): the nominal matching gains.
    pub fn initial_gains(&self) -> ([[f64; 4]; MAX_RULES], [f64; MAX_RULES]) {
        (self.k0, self.l0)
    }

    /// Companion coefficients c of the reference model.
    pub fn reference_coefficients(&self) -> [f64; 4] {
        self.c
    }

    /// B_mᵀP, the weight of the error in the adaptive law.
    pub fn error_weight(&self) -> [f64; 4] {
        self.pb
    }

    /// The scaled adaptive law in use (also when adaptation is off).
    pub fn adaptive_law(&self) -> &AdaptiveLaw {
        &self.law
    }

    /// Rule weights m_j(x1).
    pub fn weights(&self, x1: f64) -> [f64; MAX_RULES] {
        self.rules.weights(x1)
    }

    /// Gains back to their initial values; the next `step` is the first sample of a run.
    pub fn reset(&mut self) {
        self.state = ControllerState::initial(self.k0, self.l0);
    }

    /// The reference-model state a run starts from: on the trajectory, or (referenceFromPlant)
    /// at the measured link angle and velocity, so e(0) = 0.
    pub fn initial_reference(&self, x: &[f64; 4], qd: &[f64; 5]) -> [f64; 4] {
        if self.config.reference_from_plant {
            [x[0], x[1], 0.0, 0.0]
        } else {
            [qd[0], qd[1], qd[2], qd[3]]
        }
    }

    /// eᵀPe.
    #[inline]
    pub fn tracking_energy(&self, e: &[f64; 4]) -> f64 {
        let mut v = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                v += e[i] * self.p[(i, j)] * e[j];
            }
        }
        v
    }

    /// One sample at period h > 0 (the caller's responsibility; with the ESO, h is the design
    /// period it was discretised at): estimate z from the measurement x, advance the reference
    /// model to this sample, compute the torque for the interval that follows, adapt.
    /// The first sample after `reset` primes the estimator and the reference model from x and qd.
    pub fn step(&mut self, x: &[f64; 4], qd: &[f64; 5], h: f64) -> ControllerOutput {
        let st = self.state;
        let r = reference_input(&self.c, qd);
        let m = self.rules.weights(x[0]);
        let mut next = st;
        let z = if !st.started {
            next.xm = self.initial_reference(x, qd);
            next.xi = [x[0], x[1], 0.0, 0.0, 0.0, 0.0];
            next.started = true;
            [x[0], x[1], 0.0, 0.0]
        } else {
            next.xm = advance_foh(&self.c, &st.xm, st.r_prev, r, h);
            match self.config.estimator {
                Estimator::Eso => {
                    next.xi = self.eso.update(&st.xi, st.u_prev, x[0], &m);
                    [x[0], next.xi[1], next.xi[2], next.xi[3]]
                }
                Estimator::Differences => link_coordinates(x, st.x2_prev, st.z3_prev, h),
            }
        };
        let f_hat = match self.config.estimator {
            Estimator::Eso => next.xi[4],
            Estimator::Differences => 0.0,
        };
        let e = [
            z[0] - next.xm[0],
            z[1] - next.xm[1],
            z[2] - next.xm[2],
            z[3] - next.xm[3],
        ];
        let n = self.rules.n_rules();
        let mut u_free = pdc_torque(&m, &st.k, &st.l, &z, r, n);
        if self.config.disturbance_compensation {
            u_free -= f_hat / self.eso_input_gain;
        }
        let u_max = self.config.u_max;
        let u = u_free.clamp(-u_max, u_max);

        // Anti-windup: a clamped sample says nothing about the gains' fitness.
        if self.config.adaptive && u_free.abs() <= u_max {
            let s: f64 = (0..4).map(|i| self.pb[i] * e[i]).sum();
            let d = self
                .law
                .rates(&m, s, &z, r, &st.k, &st.l, &self.k0, &self.l0);
            for j in 0..n {
                for i in 0..4 {
                    next.k[j][i] += h * d.k[j][i];
                }
                next.l[j] += h * d.l[j];
            }
        }
        next.x2_prev = z[1];
        next.z3_prev = z[2];
        next.u_prev = u;
        next.r_prev = r;
        self.state = next;

        ControllerOutput {
            u,
            e1: e[0],
            v: self.tracking_energy(&e),
            z,
            f_hat,
        }
    }
}

/// The fastest natural frequency of q⁗ = a1·q + a3·q̈, i.e. the largest |s| with
/// s⁴ − a3 s² − a1 = 0: |s²| is |a3|/2 + √(a3² + 4a1)/2 for real roots in s², √|a1| otherwise.
fn fastest_mode(a1: f64, a3: f64) -> f64 {
    let r = a3 * a3 + 4.0 * a1;
    let s2 = if r >= 0.0 {
        0.5 * (a3.abs() + r.sqrt())
    } else {
        a1.abs().sqrt()
    };
    s2.sqrt()
}

/// Largest (nominal mode)·(sample period) the observer design accepts; the default arm has
/// about 0.089 (its spring mode, 89 rad/s with k̂ = 28, at 1 ms).
const MAX_MODE_PERIOD: f64 = 1.0;

/// The ESO of the rule base (also built when the differencing estimator is selected, so a
/// design error surfaces at initialization whatever the choice): rows a_j of the nominal rules,
/// b0 = k_b/(ÎĴ).
fn build_observer(config: &ControllerConfig, rules: &RuleBase) -> Result<(Eso, f64), String> {
    let n = &config.nominal;
    let ki = n.stiffness / n.link_inertia;
    let kj = n.stiffness / n.rotor_inertia;
    let slopes = rules.slopes();
    let mut rows = [[0.0; 4]; MAX_RULES];
    for (row, g) in rows.iter_mut().zip(slopes).take(rules.n_rules()) {
        *row = rule_row(g * n.gravity_rate(), ki, kj);
    }
    // The observer integrates the nominal rule models over one period: a nominal mode faster
    // than the sampling cannot be followed (and would make the design ill-conditioned).
    let fastest = rows
        .iter()
        .take(rules.n_rules())
        .map(|a| fastest_mode(a[0], a[2]))
        .fold(0.0, f64::max);
    let limit = MAX_MODE_PERIOD / config.sample_period;
    if fastest.is_nan() || fastest > limit {
        return Err(format!(
            "Ihat, Jhat, khat give a nominal spring mode of about {fastest:.4e} rad/s, faster than controlPeriod = {} s can sample (limit {limit:.4e} rad/s)",
            config.sample_period
        ));
    }
    let b0 = config.eso_stiffness / (n.link_inertia * n.rotor_inertia);
    let eso = Eso::new(&EsoDesign {
        period: config.sample_period,
        bandwidth: config.eso_bandwidth,
        input_gain: b0,
        rows,
        rules: rules.n_rules(),
    })?;
    Ok((eso, b0))
}

/// u = Σ m_j(−K_j·z + L_j r) over the first `rules` rules, before saturation.
#[inline]
pub fn pdc_torque(
    m: &[f64; MAX_RULES],
    k: &[[f64; 4]; MAX_RULES],
    l: &[f64; MAX_RULES],
    z: &[f64; 4],
    r: f64,
    rules: usize,
) -> f64 {
    let mut u = 0.0;
    for j in 0..rules.min(MAX_RULES) {
        let kz: f64 = (0..4).map(|i| k[j][i] * z[i]).sum();
        u += m[j] * (l[j] * r - kz);
    }
    u
}

/// Per rule j, the linear rule model in z is q⁗1 = a_j·z + b̂u with γ_j = g_j·M̂ĝL̂/Î and
/// a_j = [−γ_j k̂/Ĵ, 0, −(γ_j + k̂/Î + k̂/Ĵ), 0]; matching a_j − b̂K_j = −c, b̂L_j = 1 gives
/// K_j(0) = (a_j + c)/b̂, L_j(0) = 1/b̂. Unused rules get zero gains.
fn matching_gains(
    config: &ControllerConfig,
    rules: &RuleBase,
    c: &[f64; 4],
) -> ([[f64; 4]; MAX_RULES], [f64; MAX_RULES]) {
    let n = &config.nominal;
    let b = n.input_gain();
    let ki = n.stiffness / n.link_inertia;
    let kj = n.stiffness / n.rotor_inertia;
    let slopes = rules.slopes();
    let mut k0 = [[0.0; 4]; MAX_RULES];
    let mut l0 = [0.0; MAX_RULES];
    for j in 0..rules.n_rules() {
        let a = rule_row(slopes[j] * n.gravity_rate(), ki, kj);
        for i in 0..4 {
            k0[j][i] = (a[i] + c[i]) / b;
        }
        l0[j] = 1.0 / b;
    }
    (k0, l0)
}

/// Last row a of the link-side rule model for gravity rate γ and spring rates k/I, k/J.
pub fn rule_row(gamma: f64, k_over_i: f64, k_over_j: f64) -> [f64; 4] {
    [-gamma * k_over_j, 0.0, -(gamma + k_over_i + k_over_j), 0.0]
}
