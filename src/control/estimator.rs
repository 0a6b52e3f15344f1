//! Extended-state observer (ESO) for the link-side coordinates z = [q1, q̇1, q̈1, q⃛1], fed by the
//! measured link angle alone. Differencing the sampled velocity twice amplifies sensor noise by
//! 1/h² and biases the adaptive law (the noise enters both the error and the regressor); the ESO
//! integrates instead of differentiating, and carries the model mismatch in two extra states.
//!
//! Model of rule j: ξ = [z1, z2, z3, z4, f, ḟ], ξ̇_i = ξ_{i+1} (i = 1…5), ξ̇_4 = a_j·z + f + b0·u,
//! ξ̇_6 = w (white noise), with a_j the nominal last row of the rule (see `controller::rule_row`)
//! and b0 = k_b/(ÎĴ) from an upper bound k_b of the stiffness (b0 must not underestimate b).
//! Each rule is discretised by zero-order hold at the sample period, its steady-state Kalman gain
//! (current-estimator form, measurement y = z1) designed once, and the rules are blended by the
//! TS weights at every sample. Everything here runs at construction; `update` is arithmetic only.

use nalgebra::{SMatrix, SVector};

use super::riccati::{discretize, kalman_gain};
use super::MAX_RULES;

/// Number of observer states.
pub const N: usize = 6;
type Mat = SMatrix<f64, N, N>;
type Vec6 = SVector<f64, N>;

/// Design inputs of the observer, all known to the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EsoDesign {
    /// Sample period h (s).
    pub period: f64,
    /// Observer bandwidth ωo (rad/s): the Kalman design places the error poles near ωo.
    pub bandwidth: f64,
    /// Input gain b0 = k_b/(ÎĴ) (1/(kg·m²·s²)... per N·m).
    pub input_gain: f64,
    /// Last rows a_j = [a_j1, 0, a_j3, 0] of the nominal rules; unused rows are ignored.
    pub rows: [[f64; 4]; MAX_RULES],
    /// Rules in use.
    pub rules: usize,
}

/// Per-rule discrete observer: ξ⁻ = Φ ξ + Γ u, ξ = ξ⁻ + M (y − ξ⁻_1).
#[derive(Clone, Copy, Debug, PartialEq)]
struct RuleObserver {
    phi: [[f64; N]; N],
    gamma: [f64; N],
    gain: [f64; N],
}

/// The blended ESO with its precomputed per-rule matrices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eso {
    rules: [RuleObserver; MAX_RULES],
    n_rules: usize,
}

impl Eso {
    /// Discretise each rule and solve its Kalman gain. Fails only on non-convergence (a design
    /// outside any sensible range, e.g. ωo·h ≫ 1).
    pub fn new(d: &EsoDesign) -> Result<Self, String> {
        if !(d.period > 0.0 && d.bandwidth > 0.0 && d.input_gain > 0.0) {
            return Err("observer design needs period, bandwidth and input gain > 0".into());
        }
        let empty = RuleObserver {
            phi: [[0.0; N]; N],
            gamma: [0.0; N],
            gain: [0.0; N],
        };
        let mut rules = [empty; MAX_RULES];
        let n_rules = d.rules.min(MAX_RULES);
        for (j, rule) in rules.iter_mut().enumerate().take(n_rules) {
            *rule = design_rule(d, &d.rows[j])?;
        }
        Ok(Self { rules, n_rules })
    }

    /// One sample: predict every rule from ξ with the torque u applied since the last sample,
    /// blend by the weights m, correct with the measured link angle y.
    #[inline]
    pub fn update(&self, xi: &[f64; N], u: f64, y: f64, m: &[f64; MAX_RULES]) -> [f64; N] {
        let mut pred = [0.0; N];
        let mut gain = [0.0; N];
        for (rule, &w) in self.rules.iter().zip(m).take(self.n_rules) {
            if w == 0.0 {
                continue;
            }
            for i in 0..N {
                let row = &rule.phi[i];
                let mut s = rule.gamma[i] * u;
                for k in 0..N {
                    s += row[k] * xi[k];
                }
                pred[i] += w * s;
                gain[i] += w * rule.gain[i];
            }
        }
        let innovation = y - pred[0];
        let mut out = pred;
        for i in 0..N {
            out[i] += gain[i] * innovation;
        }
        out
    }

    /// Continuous-time error poles of rule j's closed observer, |ln λ|/h, for tests and docs.
    /// Computed in the time-scaled coordinates of the design (with `bandwidth` its ωo): unscaled,
    /// the matrix spans twenty decades and its eigenvalues are not resolved.
    pub fn error_pole_magnitudes(&self, j: usize, period: f64, bandwidth: f64) -> [f64; N] {
        let r = &self.rules[j.min(MAX_RULES - 1)];
        let scale = |i: usize| bandwidth.powi(-(i as i32));
        let phi = Mat::from_fn(|i, k| r.phi[i][k] * scale(i) / scale(k));
        let m = Vec6::from_fn(|i, _| r.gain[i] * scale(i));
        let mut c = SMatrix::<f64, 1, N>::zeros();
        c[0] = 1.0;
        let closed = (Mat::identity() - m * c) * phi;
        let eig = closed.complex_eigenvalues();
        let mut out = [0.0; N];
        for (o, l) in out.iter_mut().zip(eig.iter()) {
            *o = l.ln().norm() / period;
        }
        out
    }
}

/// Design one rule in time-scaled coordinates ξ̃_i = ξ_i/ωo^(i−1), where the chain of integrators
/// has entries ωo and the discrete matrices are O(1) (unscaled, P would span 1…ωo¹⁰).
fn design_rule(d: &EsoDesign, a: &[f64; 4]) -> Result<RuleObserver, String> {
    let w = d.bandwidth;
    let h = d.period;
    let scale = |i: usize| w.powi(-(i as i32));
    let mut at = Mat::zeros();
    for i in 0..N - 1 {
        at[(i, i + 1)] = w;
    }
    // Row 4 (index 3): ξ̇4 = a1 ξ1 + a3 ξ3 + ξ5 + b0 u, scaled by T4/Tk.
    at[(3, 0)] = a[0] * scale(3) / scale(0);
    at[(3, 2)] = a[2] * scale(3) / scale(2);
    at[(3, 4)] = scale(3) / scale(4);
    let mut bt = Vec6::zeros();
    bt[3] = d.input_gain * scale(3);
    // Noise w on ξ̇6 with density q = ωo¹²·R·h (R = 1): in scaled units q̃ = q·T6².
    let q = w.powi(12) * h * scale(5) * scale(5);

    let (phi, gam, qd) = discretize::<N, 7, 12>(&at, &bt, q, h);

    let mut c = SMatrix::<f64, 1, N>::zeros();
    c[0] = 1.0;
    let r = SMatrix::<f64, 1, 1>::new(1.0);
    let gain_scaled: Vec6 = kalman_gain(&phi, &qd, &c, &r, "observer")?
        .column(0)
        .into_owned();

    // Back to physical units: Φ = T⁻¹Φ̃T, Γ = T⁻¹Γ̃, M = T⁻¹M̃ (T = diag(scale)).
    let mut out = RuleObserver {
        phi: [[0.0; N]; N],
        gamma: [0.0; N],
        gain: [0.0; N],
    };
    for i in 0..N {
        for k in 0..N {
            out.phi[i][k] = phi[(i, k)] / scale(i) * scale(k);
        }
        out.gamma[i] = gam[i] / scale(i);
        out.gain[i] = gain_scaled[i] / scale(i);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(bandwidth: f64) -> EsoDesign {
        EsoDesign {
            period: 1e-3,
            bandwidth,
            input_gain: 40.0 / (0.03 * 0.004),
            rows: [
                [
                    -25.7 * 28.0 / 0.004,
                    0.0,
                    -(25.7 + 28.0 / 0.03 + 28.0 / 0.004),
                    0.0,
                ],
                [0.0; 4],
                [0.0; 4],
            ],
            rules: 1,
        }
    }

    #[test]
    fn the_riccati_iteration_converges_over_the_declared_bandwidth_range() {
        for w in [1.0, 10.0, 20.0, 50.0, 150.0, 600.0] {
            assert!(Eso::new(&design(w)).is_ok(), "bandwidth {w}");
        }
    }

    #[test]
    fn error_poles_sit_near_the_bandwidth() {
        let eso = Eso::new(&design(150.0)).unwrap();
        for p in eso.error_pole_magnitudes(0, 1e-3, 150.0) {
            assert!((130.0..170.0).contains(&p), "pole magnitude {p}");
        }
    }

    /// A pure chain of integrators driven by a polynomial: the ESO's z estimates converge to the
    /// analytic derivatives of y = t⁵ (f carries everything beyond the model).
    #[test]
    fn tracks_the_derivatives_of_a_polynomial() {
        let mut d = design(150.0);
        d.rows[0] = [0.0; 4];
        let eso = Eso::new(&d).unwrap();
        let h = d.period;
        let mut xi = [0.0; N];
        let m = [1.0, 0.0, 0.0];
        let mut t = 0.0;
        for _ in 0..2000 {
            t += h;
            xi = eso.update(&xi, 0.0, t.powi(5), &m);
        }
        let exact = [t.powi(5), 5.0 * t.powi(4), 20.0 * t.powi(3), 60.0 * t * t];
        for i in 0..4 {
            let rel = (xi[i] - exact[i]).abs() / exact[i].abs();
            assert!(rel < 1e-3, "z{} = {} vs {}", i + 1, xi[i], exact[i]);
        }
    }
}
