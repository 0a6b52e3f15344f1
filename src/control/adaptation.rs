//! The adaptive law, Eq. 23 with the signs and ω0 scaling of docs/formulation.md §6 (D8). The
//! rates are a pure function so that the sampled controller (forward Euler) and the
//! continuous-time Lyapunov test integrate exactly the same law.

use super::MAX_RULES;

/// Gains of the adaptive law, fixed at construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveLaw {
    /// γ = γ̄·ω0⁵/b̂: makes γ̄ dimensionless across ω0 and plant scale.
    pub gamma: f64,
    /// Γ_φ = diag(1, ω0⁻², ω0⁻⁴, ω0⁻⁶): equalises the regressor components of z.
    pub gamma_phi: [f64; 4],
    /// γ_r = ω0⁻⁸: the same equalisation for r ~ ω0⁴·qd.
    pub gamma_r: f64,
    /// σ-modification rate toward the initial gains.
    pub sigma: f64,
    /// Normalise by 1 + zᵀΓ_φz + γ_r r².
    pub normalized: bool,
    /// Rules in use: rows beyond stay exactly 0 (EFM has 2 of the MAX_RULES rows), so skip them.
    pub rules: usize,
}

/// Time derivatives of the gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainRates {
    /// K̇_j.
    pub k: [[f64; 4]; MAX_RULES],
    /// L̇_j.
    pub l: [f64; MAX_RULES],
}

impl AdaptiveLaw {
    /// Scaled law for reference bandwidth ω0 and nominal input gain b̂.
    pub fn new(gamma_bar: f64, omega0: f64, b_hat: f64, sigma: f64, normalized: bool) -> Self {
        let w2 = omega0.powi(-2);
        Self {
            gamma: gamma_bar * omega0.powi(5) / b_hat,
            gamma_phi: [1.0, w2, w2 * w2, w2 * w2 * w2],
            gamma_r: w2 * w2 * w2 * w2,
            sigma,
            normalized,
            rules: MAX_RULES,
        }
    }

    /// The same law restricted to the first `rules` rule rows.
    pub fn with_rules(self, rules: usize) -> Self {
        Self {
            rules: rules.min(MAX_RULES),
            ..self
        }
    }

    /// K̇_j = γ m_j s Γ_φ z / n − σ(K_j − K_j(0)), L̇_j = −γ γ_r m_j s r / n − σ(L_j − L_j(0)),
    /// with s = B_mᵀPe. Rules with m_j = 0 only leak.
    #[allow(clippy::too_many_arguments)]
    pub fn rates(
        &self,
        m: &[f64; MAX_RULES],
        s: f64,
        z: &[f64; 4],
        r: f64,
        k: &[[f64; 4]; MAX_RULES],
        l: &[f64; MAX_RULES],
        k0: &[[f64; 4]; MAX_RULES],
        l0: &[f64; MAX_RULES],
    ) -> GainRates {
        // 1/n, n ≥ 1: one division for every rule.
        let inv_n = if self.normalized {
            let zz: f64 = (0..4).map(|i| self.gamma_phi[i] * z[i] * z[i]).sum();
            1.0 / (1.0 + zz + self.gamma_r * r * r)
        } else {
            1.0
        };
        let mut out = GainRates {
            k: [[0.0; 4]; MAX_RULES],
            l: [0.0; MAX_RULES],
        };
        for j in 0..self.rules {
            let g = self.gamma * m[j] * s * inv_n;
            for i in 0..4 {
                out.k[j][i] = g * self.gamma_phi[i] * z[i] - self.sigma * (k[j][i] - k0[j][i]);
            }
            out.l[j] = -g * self.gamma_r * r - self.sigma * (l[j] - l0[j]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leakage_pulls_toward_initial_gains_and_zero_error_is_rest() {
        let law = AdaptiveLaw::new(100.0, 20.0, 2.0e5, 0.1, true);
        let k0 = [[1.0, 2.0, 3.0, 4.0]; MAX_RULES];
        let l0 = [5.0; MAX_RULES];
        let r = law.rates(&[0.5, 0.5, 0.0], 0.0, &[1.0; 4], 1.0, &k0, &l0, &k0, &l0);
        assert_eq!(r.k, [[0.0; 4]; MAX_RULES]);
        assert_eq!(r.l, [0.0; MAX_RULES]);
        let k = [[2.0, 2.0, 3.0, 4.0]; MAX_RULES];
        let r = law.rates(&[1.0, 0.0, 0.0], 0.0, &[1.0; 4], 1.0, &k, &l0, &k0, &l0);
        assert!((r.k[0][0] + 0.1).abs() < 1e-15);
    }

    #[test]
    fn scaling_factors() {
        let law = AdaptiveLaw::new(100.0, 20.0, 2.0e5, 0.0, false);
        assert!((law.gamma - 100.0 * 3.2e6 / 2.0e5).abs() < 1e-9);
        assert!((law.gamma_phi[3] - 20f64.powi(-6)).abs() < 1e-20);
        assert!((law.gamma_r - 20f64.powi(-8)).abs() < 1e-22);
    }
}
