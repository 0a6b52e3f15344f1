//! Online identification of the joint stiffness from the motor side of the joint
//! (docs/formulation.md §7c). The rotor obeys
//!
//! ```text
//! J q̈2 + b2 q̇2 + τc(q̇2) + k (q2 − q1) = u
//! ```
//!
//! which is linear in k and holds whatever the link does (mass, gravity, link friction never
//! enter it). Filtering every signal by F(s) = λ²/(s + λ)² gives F\[u\] − Ĵ s²F\[q2\] = k F\[δ\] + ε
//! without differentiating a measurement (s²F is proper). The friction is part of the regression:
//!
//! ```text
//! F[u] − Ĵ s²F[q2] = k F[δ] + τc F[σ(q̇2)] + ε,   σ(v) = tanh(v/v̂c)
//! ```
//!
//! with q̇2 the motor observer's velocity and v̂c the controller's Coulomb velocity scale; ε
//! collects the viscous friction (smooth, left to the low-passed lumped term of the motor side:
//! its regressor, q̇2, is nearly collinear with σ over a half period) and the rotor-inertia error.
//! θ = [k, τc] is estimated by recursive least squares with exponential forgetting, a covariance
//! bounded per parameter (no wind-up when the arm stands still) and projection onto the declared
//! box [kMin, kMax] × [0, tauCoulombMax] (the clip of each component). τc starts at 0 with a small
//! covariance that the forgetting opens over the memory: until the arm has moved both ways, a
//! Coulomb torque cannot be told from a stiffness error. Without friction identification the
//! regression is in k alone.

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
    /// Its reciprocal, by which the covariance is divided every sample.
    inv_forget: f64,
    k_min: f64,
    k_max: f64,
    rotor_inertia: f64,
    /// Identify τc too (else the regression is in k alone).
    friction: bool,
    /// Upper bound of τc (the lower bound is 0).
    tc_max: f64,
    /// 1/v̂c of σ(v) = tanh(v/v̂c).
    inv_vc: f64,
    /// [`p_bounds`](Self::p_bounds), computed once.
    bounds: [f64; 2],
}

/// The friction part of the identifier's design: bounds and the Coulomb velocity scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionDesign {
    /// Identify the motor's Coulomb friction with k.
    pub identify: bool,
    /// Largest Coulomb torque τc (N·m).
    pub tc_max: f64,
    /// Velocity scale v̂c of the smooth sign tanh(v/v̂c) (rad/s).
    pub velocity: f64,
}

/// The identifier's memory: four filters, the estimates and their covariance.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StiffnessIdState {
    /// Filter states of q2, δ, u and σ(q̇2): [F x, sF x] each.
    pub filters: [[f64; 2]; 4],
    /// Estimate k̂ (N·m/rad).
    pub k_hat: f64,
    /// Estimate of the motor's Coulomb friction τ̂c (N·m).
    pub tau_c: f64,
    /// Covariance of [k̂, τ̂c] (normalised): P11, P12, P22.
    pub p: [f64; 3],
}

/// Words of [`StiffnessIdState`] in the controller's flat state.
pub const STATE_LEN: usize = 8 + 1 + 1 + 3;

impl StiffnessIdState {
    /// Append the words in a fixed order.
    pub fn write(&self, put: &mut impl FnMut(f64)) {
        self.filters.iter().flatten().for_each(|&v| put(v));
        put(self.k_hat);
        put(self.tau_c);
        self.p.iter().for_each(|&v| put(v));
    }

    /// Inverse of [`write`](Self::write).
    pub fn read(next: &mut impl FnMut() -> f64) -> Self {
        let mut s = Self::default();
        s.filters.iter_mut().flatten().for_each(|v| *v = next());
        s.k_hat = next();
        s.tau_c = next();
        s.p.iter_mut().for_each(|v| *v = next());
        s
    }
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
        friction: FrictionDesign,
    ) -> Self {
        // w1' = w2, w2' = λ²(x − w1) − 2λw2: a double pole at −λ. ZOH exact solution.
        let e = (-lambda * h).exp();
        let lh = lambda * h;
        let a = [
            [e * (1.0 + lh), h * e],
            [-lambda * lambda * h * e, e * (1.0 - lh)],
        ];
        let b = [1.0 - e * (1.0 + lh), lambda * lambda * h * e];
        let forget = (-h / memory).exp();
        let mut id = Self {
            a,
            b,
            lambda,
            forget,
            inv_forget: 1.0 / forget,
            k_min,
            k_max,
            rotor_inertia,
            friction: friction.identify,
            tc_max: friction.tc_max,
            inv_vc: 1.0 / friction.velocity,
            bounds: [0.0; 2],
        };
        id.bounds = id.p_bounds();
        id
    }

    /// σ(v) = tanh(v/v̂c), the shape of the Coulomb friction. Beyond |v/v̂c| = 20 the library
    /// call is skipped: tanh there is 1 − 2e^(−2|x|)/(1 + e^(−2|x|)) with 2e^(−40) = 8.5e-18,
    /// less than half the spacing of the doubles below 1 (1.1e-16), so its rounded value is ±1
    /// exactly (most samples of a motion faster than 20 v̂c, 0.2 rad/s by default). Below
    /// 2⁻²⁷ it is skipped too: the rounded value is x itself (a motor at rest).
    #[inline]
    pub fn coulomb_shape(&self, v: f64) -> f64 {
        let x = v * self.inv_vc;
        if x.abs() > 20.0 {
            1.0f64.copysign(x)
        } else if x.abs() < TANH_IS_X {
            x
        } else {
            x.tanh()
        }
    }

    /// The state at the first sample of a run: filters at rest at the measured values (so a
    /// standing start is no transient), k̂ = the designer's k̂, covariance at its bound.
    pub fn start(&self, k_hat: f64, q2: f64, delta: f64, u: f64) -> StiffnessIdState {
        let [pk, pc] = self.p_bounds();
        StiffnessIdState {
            filters: [[q2, 0.0], [delta, 0.0], [u, 0.0], [0.0, 0.0]],
            k_hat: k_hat.clamp(self.k_min, self.k_max),
            tau_c: 0.0,
            p: [pk, 0.0, COULOMB_PRIOR * pc],
        }
    }

    /// Per-parameter covariance bounds: P_MAX for k; for τc, P_MAX scaled by the squared ratio
    /// of the typical regressors (δ ≈ 0.03 rad against σ ≈ 1), so that the same excitation can
    /// move either; 0 when the friction is not identified.
    fn p_bounds(&self) -> [f64; 2] {
        let f = if self.friction { 1.0 } else { 0.0 };
        [P_MAX, f * P_MAX * DELTA_SCALE * DELTA_SCALE]
    }

    #[inline]
    fn filter(&self, w: &[f64; 2], x: f64) -> [f64; 2] {
        [
            self.a[0][0] * w[0] + self.a[0][1] * w[1] + self.b[0] * x,
            self.a[1][0] * w[0] + self.a[1][1] * w[1] + self.b[1] * x,
        ]
    }

    /// One sample: the interval means of q2, δ and of the motor velocity, the torque u held over
    /// the interval, and the value of q2 at the sample (for s²F q2). Returns the updated state.
    #[inline]
    pub fn update(
        &self,
        s: &StiffnessIdState,
        q2_mean: f64,
        delta_mean: f64,
        u_held: f64,
        q2_now: f64,
        v2_mean: f64,
    ) -> StiffnessIdState {
        let fq = self.filter(&s.filters[0], q2_mean);
        let fd = self.filter(&s.filters[1], delta_mean);
        let fu = self.filter(&s.filters[2], u_held);
        let fs = self.filter(&s.filters[3], self.coulomb_shape(v2_mean));
        let l = self.lambda;
        let q2_dd = l * l * (q2_now - fq[0]) - 2.0 * l * fq[1];
        let y = fu[0] - self.rotor_inertia * q2_dd;
        let phi = [fd[0], fs[0]];
        let [p11, p12, p22] = s.p;
        let pphi = [p11 * phi[0] + p12 * phi[1], p12 * phi[0] + p22 * phi[1]];
        // denom ≥ forget > 0 (P is positive semi-definite): one division for the gain Pφ/denom.
        let denom = self.forget + phi[0] * pphi[0] + phi[1] * pphi[1];
        let gain = {
            let inv = 1.0 / denom;
            [pphi[0] * inv, pphi[1] * inv]
        };
        let err = y - (phi[0] * s.k_hat + phi[1] * s.tau_c);
        let k_hat = (s.k_hat + gain[0] * err).clamp(self.k_min, self.k_max);
        let tau_c = (s.tau_c + gain[1] * err).clamp(0.0, self.tc_max);
        // P⁺ = (P − PφφᵀP/denom)/λ, each diagonal bounded (its row and column scaled with it,
        // so P stays positive semi-definite).
        let mut p = [
            (p11 - gain[0] * pphi[0]) * self.inv_forget,
            (p12 - gain[0] * pphi[1]) * self.inv_forget,
            (p22 - gain[1] * pphi[1]) * self.inv_forget,
        ];
        let [b1, b2] = self.bounds;
        // A diagonal above its bound is set to it, P12 scaled by the square roots of both
        // ratios (one quotient and one root whichever diagonals are bounded; 1 for the other).
        let (over1, over2) = (p[0] > b1, p[2] > b2);
        if over1 || over2 {
            let (n1, d1) = if over1 { (b1, p[0]) } else { (1.0, 1.0) };
            let (n2, d2) = if over2 { (b2, p[2]) } else { (1.0, 1.0) };
            p[1] *= ((n1 * n2) / (d1 * d2)).sqrt();
            if over1 {
                p[0] = b1;
            }
            if over2 {
                p[2] = b2;
            }
        }
        StiffnessIdState {
            filters: [fq, fd, fu, fs],
            k_hat,
            tau_c,
            p,
        }
    }
}

/// Covariance bound: an excitation of δ ≈ 1e-2 rad over a few hundred samples already moves k̂
/// by the whole residual; without excitation the estimate stays where it is.
const P_MAX: f64 = 1e4;

/// Below 2⁻²⁷ the rounded tanh(x) is x itself: the series' next term, x³/3, is less than
/// |x|·2⁻⁵⁵, under half the spacing of the doubles at x (at least |x|·2⁻⁵⁴). glibc's tanh takes
/// expm1(−2|x|) and a division there (a tenth of the held LFM step's time, with the motor at rest)
/// and is one unit in the last place off for about one such x in six
/// (`python/tanh_small_arguments.py`), so x is both cheaper and correctly rounded.
const TANH_IS_X: f64 = 7.450580596923828e-9;

/// Typical spring deflection (rad) in the scaling of the friction's covariance bounds.
const DELTA_SCALE: f64 = 0.03;

/// τc's starting covariance as a fraction of its bound: the forgetting opens it over about
/// ln(1/COULOMB_PRIOR) memories (two with the default 2 s memory: 9 s).
const COULOMB_PRIOR: f64 = 0.01;

#[cfg(test)]
mod tests {
    use super::*;

    const NO_FRICTION: FrictionDesign = FrictionDesign {
        identify: false,
        tc_max: 0.2,
        velocity: 0.01,
    };

    /// Below 2⁻²⁷ the Coulomb shape is x itself, which is the series x − x³/3 rounded (an
    /// independent evaluation), and it is continuous with the library's tanh across the edge.
    #[test]
    fn coulomb_shape_is_x_where_tanh_rounds_to_x() {
        let id = StiffnessId::new(20.0, 2.0, 1e-3, (5.0, 120.0), 0.004, NO_FRICTION);
        let vc = NO_FRICTION.velocity;
        for x in [
            1e-300,
            1e-20,
            1e-12,
            3e-9,
            7.4e-9,
            TANH_IS_X * (1.0 - 1e-16),
        ] {
            for x in [x, -x] {
                let v = x * vc;
                let x = v * id.inv_vc; // the argument as the shape forms it
                assert!(x.abs() < TANH_IS_X);
                assert_eq!(id.coulomb_shape(v).to_bits(), x.to_bits(), "{x}");
                assert_eq!(
                    x - x * x * x / 3.0,
                    x,
                    "{x}: the series does not round to x"
                );
            }
        }
        // v̂c = 1: the argument is v itself, so the edge is met exactly.
        let unit = FrictionDesign {
            velocity: 1.0,
            ..NO_FRICTION
        };
        let id1 = StiffnessId::new(20.0, 2.0, 1e-3, (5.0, 120.0), 0.004, unit);
        let below = TANH_IS_X.next_down();
        assert_eq!(id1.coulomb_shape(below), below);
        let above = id1.coulomb_shape(TANH_IS_X);
        assert!(
            (above - below).abs() <= 2.0 * f64::EPSILON * TANH_IS_X,
            "{below} {above}"
        );
    }

    /// A rotor driven by a rich torque against a known link motion: k̂ converges to the true k
    /// from either end of the interval (an independent simulation of the motor equation).
    #[test]
    fn converges_to_the_true_stiffness() {
        for (k, start) in [(14.0, 28.0), (56.0, 28.0), (31.0, 60.0), (31.0, 16.0)] {
            let (j, h) = (0.004, 1e-3);
            let id = StiffnessId::new(20.0, 2.0, h, (5.0, 120.0), j, NO_FRICTION);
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
                s = id.update(&s, qm, dm, u, q2(t1), 0.0);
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
