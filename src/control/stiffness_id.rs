//! Online identification of the joint stiffness from the motor side of the joint
//! (docs/formulation.md §7c). The rotor obeys
//!
//! ```text
//! J q̈2 + b2 q̇2 + τc(q̇2) + k (q2 − q1) = u
//! ```
//!
//! which is linear in k and holds whatever the link does (mass, gravity, link friction never
//! enter it). Filtering every signal by F(s) = λ²/(s + λ)² gives F\[u\] − Ĵ s²F\[q2\] = k F\[δ\] + ε
//! without differentiating a measurement (s²F is proper), where ε collects the friction and the
//! rotor-inertia error, small and nearly uncorrelated with δ. The scalar k is then estimated by
//! recursive least squares with exponential forgetting, a bounded covariance (no wind-up when the
//! arm stands still) and projection onto the declared interval [kMin, kMax] — for a scalar the
//! projection is the clip, which never increases the distance to a true k inside the interval.

/// Design constants of the identifier, fixed at initialization.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessId {
    /// Exact discretisation of the filter state [F x, sF x] over one period with the input held
    /// at its interval mean: w⁺ = A w + B x̄.
    a: [[f64; 2]; 2],
    b: [f64; 2],
    lambda: f64,
    /// Forgetting factor per sample.
    forget: f64,
    /// Covariance bound (N·m/rad)² per unit residual variance.
    p_max: f64,
    k_min: f64,
    k_max: f64,
    rotor_inertia: f64,
}

/// The identifier's memory: three filters, the estimate and its covariance.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StiffnessIdState {
    /// Filter states of q2, δ and u: [F x, sF x] each.
    pub filters: [[f64; 2]; 3],
    /// Estimate k̂ (N·m/rad).
    pub k_hat: f64,
    /// Covariance of k̂ (normalised).
    pub p: f64,
}

impl StiffnessId {
    /// Filter bandwidth λ (rad/s), forgetting time constant (s), period h (s), bounds and the
    /// nominal rotor inertia Ĵ.
    pub fn new(
        lambda: f64,
        memory: f64,
        h: f64,
        (k_min, k_max): (f64, f64),
        rotor_inertia: f64,
    ) -> Self {
        // w1' = w2, w2' = λ²(x − w1) − 2λw2: a double pole at −λ. ZOH exact solution.
        let e = (-lambda * h).exp();
        let lh = lambda * h;
        let a = [
            [e * (1.0 + lh), h * e],
            [-lambda * lambda * h * e, e * (1.0 - lh)],
        ];
        let b = [1.0 - e * (1.0 + lh), lambda * lambda * h * e];
        Self {
            a,
            b,
            lambda,
            forget: (-h / memory).exp(),
            p_max: P_MAX,
            k_min,
            k_max,
            rotor_inertia,
        }
    }

    /// The state at the first sample of a run: filters at rest at the measured values (so a
    /// standing start is no transient), k̂ = the designer's k̂, covariance at its bound.
    pub fn start(&self, k_hat: f64, q2: f64, delta: f64, u: f64) -> StiffnessIdState {
        StiffnessIdState {
            filters: [[q2, 0.0], [delta, 0.0], [u, 0.0]],
            k_hat: k_hat.clamp(self.k_min, self.k_max),
            p: self.p_max,
        }
    }

    #[inline]
    fn filter(&self, w: &[f64; 2], x: f64) -> [f64; 2] {
        [
            self.a[0][0] * w[0] + self.a[0][1] * w[1] + self.b[0] * x,
            self.a[1][0] * w[0] + self.a[1][1] * w[1] + self.b[1] * x,
        ]
    }

    /// One sample: the interval means of q2 and δ, the torque u held over the interval, and the
    /// values of q2 at the sample (for s²F q2). Returns the updated state.
    #[inline]
    pub fn update(
        &self,
        s: &StiffnessIdState,
        q2_mean: f64,
        delta_mean: f64,
        u_held: f64,
        q2_now: f64,
    ) -> StiffnessIdState {
        let fq = self.filter(&s.filters[0], q2_mean);
        let fd = self.filter(&s.filters[1], delta_mean);
        let fu = self.filter(&s.filters[2], u_held);
        let l = self.lambda;
        let q2_dd = l * l * (q2_now - fq[0]) - 2.0 * l * fq[1];
        let y = fu[0] - self.rotor_inertia * q2_dd;
        let phi = fd[0];
        let denom = self.forget + phi * phi * s.p;
        let g = s.p * phi / denom;
        let k_hat = (s.k_hat + g * (y - phi * s.k_hat)).clamp(self.k_min, self.k_max);
        let p = ((s.p - g * phi * s.p) / self.forget).min(self.p_max);
        StiffnessIdState {
            filters: [fq, fd, fu],
            k_hat,
            p,
        }
    }
}

/// Covariance bound: an excitation of δ ≈ 1e-2 rad over a few hundred samples already moves k̂
/// by the whole residual; without excitation the estimate stays where it is.
const P_MAX: f64 = 1e4;

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotor driven by a rich torque against a known link motion: k̂ converges to the true k
    /// from either end of the interval (an independent simulation of the motor equation).
    #[test]
    fn converges_to_the_true_stiffness() {
        for (k, start) in [(14.0, 28.0), (56.0, 28.0), (31.0, 60.0), (31.0, 16.0)] {
            let (j, h) = (0.004, 1e-3);
            let id = StiffnessId::new(20.0, 2.0, h, (5.0, 120.0), j);
            let q1 = |t: f64| 0.5 * (t).sin();
            // motor angle chosen, torque from the motor equation (exact second derivative)
            let q2 = |t: f64| q1(t) + 0.04 * (t).sin() + 0.01 * (9.0 * t).sin();
            let q2dd = |t: f64| -0.5 * t.sin() - 0.04 * t.sin() - 0.81 * (9.0 * t).sin();
            let mut s = id.start(start, q2(0.0), q2(0.0) - q1(0.0), 0.0);
            let mut t = 0.0;
            for _ in 0..5000 {
                let t1 = t + h;
                let tm = t + 0.5 * h;
                let u = j * q2dd(tm) + k * (q2(tm) - q1(tm));
                let qm = 0.5 * (q2(t) + q2(t1));
                let dm = 0.5 * (q2(t) - q1(t) + q2(t1) - q1(t1));
                s = id.update(&s, qm, dm, u, q2(t1));
                t = t1;
            }
            assert!(
                (s.k_hat - k).abs() < 0.01 * k,
                "k {k} from {start}: {}",
                s.k_hat
            );
        }
    }
}
