//! Takagi–Sugeno rule bases for the gravity term sin(x1): rule j models it as g_j·x1, and the
//! normalised weights m_j blend the rules. Weights are total functions of x1 (any f64), lie in
//! [0, 1] and sum to 1, so the PDC law is a convex blend everywhere.

use super::config::FuzzyModel;
use super::MAX_RULES;
use std::f64::consts::PI;

/// Rule slopes and membership shapes of one rule base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RuleBase {
    model: FuzzyModel,
    /// α = sin(Ω)/Ω: the smallest slope of the sector [−Ω, Ω] (docs/formulation.md D6).
    alpha: f64,
    /// Ω, the sector half-width.
    omega: f64,
}

impl RuleBase {
    /// Rule base for `model`; `omega_sector` must lie in (0, π) (checked by the config).
    pub fn new(model: FuzzyModel, omega_sector: f64) -> Self {
        Self {
            model,
            alpha: omega_sector.sin() / omega_sector,
            omega: omega_sector,
        }
    }

    /// Number of rules actually used (≤ MAX_RULES).
    pub fn n_rules(&self) -> usize {
        match self.model {
            FuzzyModel::Efm => 2,
            FuzzyModel::Lfm => 3,
        }
    }

    /// Slope g_j of rule j's linear model sin(x1) ≈ g_j·x1; unused entries are 0.
    pub fn slopes(&self) -> [f64; MAX_RULES] {
        match self.model {
            FuzzyModel::Efm => [1.0, self.alpha, 0.0],
            FuzzyModel::Lfm => [-1.0, 1.0, -1.0],
        }
    }

    /// Normalised weights m_j(x1) = μ_j/Σμ; unused entries are 0.
    pub fn weights(&self, x1: f64) -> [f64; MAX_RULES] {
        self.weights_by(x1, f64::sin)
    }

    /// [`weights`](Self::weights) with `sin_x1` = `x1.sin()` given by a caller that needs the
    /// sine anyway (the same value, so the same weights, without a second `sin`).
    #[inline]
    pub fn weights_with_sin(&self, x1: f64, sin_x1: f64) -> [f64; MAX_RULES] {
        self.weights_by(x1, |_| sin_x1)
    }

    #[inline]
    fn weights_by(&self, x1: f64, sin: impl FnOnce(f64) -> f64) -> [f64; MAX_RULES] {
        let mu = match self.model {
            FuzzyModel::Efm => self.efm_memberships(x1, sin),
            FuzzyModel::Lfm => lfm_memberships(x1),
        };
        let sum: f64 = mu.iter().sum();
        // Both rule bases' memberships are [w, 1 − w, 0] or [0, 1 − w, w] with w in [0, 1], whose
        // floating-point sum is exactly 1 (1 − w is exact for w ≥ 1/2; below, its rounding error
        // is at most 2⁻⁵⁴, which w + (1 − w) rounds away): the quotients would be μ itself.
        if sum == 1.0 {
            mu
        } else if sum > 0.0 {
            [mu[0] / sum, mu[1] / sum, mu[2] / sum]
        } else {
            // Only reachable for NaN input: propagate it instead of inventing a rule.
            [f64::NAN; MAX_RULES]
        }
    }

    /// μ1 = (sinc x1 − α)/(1 − α) (docs/formulation.md D6). Outside the sector the sinc is saturated at α
    /// (rule 2 fully active) rather than clipped, because sin(x)/x exceeds α again beyond π
    /// (e.g. at x ≈ 7.7) and a clipped sinc would switch rule 1 back on far from the origin.
    #[inline]
    fn efm_memberships(&self, x1: f64, sin: impl FnOnce(f64) -> f64) -> [f64; MAX_RULES] {
        let s = if x1.abs() >= self.omega {
            self.alpha
        } else if x1 == 0.0 {
            1.0
        } else {
            (sin(x1) / x1).clamp(self.alpha, 1.0)
        };
        let mu1 = ((s - self.alpha) / (1.0 - self.alpha)).clamp(0.0, 1.0);
        [mu1, 1.0 - mu1, 0.0]
    }
}

/// Triangles centred at −π, 0, π, saturated outside [−π, π] (docs/formulation.md D7).
fn lfm_memberships(x1: f64) -> [f64; MAX_RULES] {
    let x = x1.clamp(-PI, PI);
    if x <= 0.0 {
        let w = -x / PI;
        [w, 1.0 - w, 0.0]
    } else {
        let w = x / PI;
        [0.0, 1.0 - w, w]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Vec<f64> {
        let mut xs: Vec<f64> = (-20_000..=20_000).map(|i| i as f64 * 1e-3).collect();
        xs.extend([
            0.0, -0.0, PI, -PI, 10.0, -10.0, 1e-300, -1e-300, 2.85, -2.85, 7.725, 1e9,
        ]);
        xs
    }

    #[test]
    fn alpha_is_sinc_of_the_sector_edge() {
        let rb = RuleBase::new(FuzzyModel::Efm, 2.85);
        assert!((rb.slopes()[1] - 0.10087).abs() < 5e-6);
    }

    #[test]
    fn efm_reproduces_sine_on_the_sector() {
        let rb = RuleBase::new(FuzzyModel::Efm, 2.85);
        let g = rb.slopes();
        for i in -2850..=2850 {
            let x = i as f64 * 1e-3;
            let m = rb.weights(x);
            let blended: f64 = (0..MAX_RULES).map(|j| m[j] * g[j] * x).sum();
            assert!(
                (blended - x.sin()).abs() < 1e-12,
                "x = {x}: {blended} vs {}",
                x.sin()
            );
        }
    }

    #[test]
    fn lfm_is_exact_at_the_rule_centres() {
        let rb = RuleBase::new(FuzzyModel::Lfm, 2.85);
        assert_eq!(rb.weights(-PI), [1.0, 0.0, 0.0]);
        assert_eq!(rb.weights(0.0), [0.0, 1.0, 0.0]);
        assert_eq!(rb.weights(PI), [0.0, 0.0, 1.0]);
        assert_eq!(rb.weights(PI / 2.0), [0.0, 0.5, 0.5]);
    }

    #[test]
    fn weights_are_a_partition_of_unity() {
        for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
            let rb = RuleBase::new(model, 2.85);
            for x in grid() {
                let m = rb.weights(x);
                let sum: f64 = m.iter().sum();
                assert!((sum - 1.0).abs() < 1e-15, "{model:?} x = {x}: sum {sum}");
                for (j, &w) in m.iter().enumerate() {
                    assert!((0.0..=1.0).contains(&w), "{model:?} x = {x}: m[{j}] = {w}");
                    if j >= rb.n_rules() {
                        assert_eq!(w, 0.0);
                    }
                }
            }
        }
    }

    /// The weights from a sine the caller computed are the weights, bit for bit.
    #[test]
    fn weights_with_the_callers_sine_are_the_same() {
        for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
            let rb = RuleBase::new(model, 2.85);
            for x in grid() {
                let (a, b) = (rb.weights(x), rb.weights_with_sin(x, x.sin()));
                assert_eq!(
                    a.map(f64::to_bits),
                    b.map(f64::to_bits),
                    "{model:?} x = {x}"
                );
            }
        }
    }

    #[test]
    fn efm_is_rule_two_outside_the_sector() {
        let rb = RuleBase::new(FuzzyModel::Efm, 2.85);
        for x in [2.85, 3.0, PI, 7.725, -10.0] {
            assert_eq!(rb.weights(x), [0.0, 1.0, 0.0], "x = {x}");
        }
        assert_eq!(rb.weights(0.0), [1.0, 0.0, 0.0]);
        assert_eq!(rb.weights(1e-300), [1.0, 0.0, 0.0]);
    }

    /// The memberships of both rule bases sum to exactly 1 in floating point, so the weights
    /// skip the quotients: μ_j/Σμ would be μ_j bit for bit. Checked on the grid and on every
    /// w = 1 − i·2⁻²⁰ and w = i·2⁻⁴⁰ scale of the partition [w, 1 − w] and on pseudo-random w.
    #[test]
    fn memberships_sum_to_exactly_one() {
        for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
            let rb = RuleBase::new(model, 2.85);
            for x in grid() {
                let mu = match model {
                    FuzzyModel::Efm => rb.efm_memberships(x, f64::sin),
                    FuzzyModel::Lfm => lfm_memberships(x),
                };
                let sum: f64 = mu.iter().sum();
                assert_eq!(sum, 1.0, "{model:?} x = {x}");
                assert_eq!(
                    rb.weights(x).map(f64::to_bits),
                    mu.map(|m| (m / sum).to_bits()),
                    "{model:?} x = {x}"
                );
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut ws: Vec<f64> = (0..1_000_000)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect();
        ws.extend((0..=1 << 20).map(|i| 1.0 - i as f64 / (1u64 << 20) as f64));
        ws.extend((0..100_000).map(|i| i as f64 * 2f64.powi(-40)));
        ws.extend([f64::MIN_POSITIVE, 5e-324, 0.5, 0.5 - f64::EPSILON / 4.0]);
        for w in ws {
            for mu in [[w, 1.0 - w, 0.0], [0.0, 1.0 - w, w]] {
                assert_eq!(mu.iter().sum::<f64>(), 1.0, "w = {w:e}");
            }
        }
    }
}
