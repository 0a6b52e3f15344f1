//! Online identification of the link side's spring gain κ = k/I and of the rotor inertia J in the band
//! of the spring mode (docs/formulation.md §7d).
//!
//! The link obeys I q̈1 = k δ − M(t) g L sin q1 − b1 q̇1. Below the spring mode the gravity
//! term dominates k δ and is collinear with I q̈1 along a slow trajectory, so I cannot be told
//! apart from the (time-varying) mass there. In the band of the spring mode the gravity and
//! friction terms are negligible and q̈1 = κ δ holds: filtering both sides by a band-pass
//! F(s) = λh⁴ λl² s⁴ / ((s + λh)⁴ (s + λl)²) / λh⁴ (four high-pass and two low-pass sections),
//!
//! ```text
//! s²F(q1) = κ · F(δ) + ε
//! ```
//!
//! with s²F proper, so nothing is differentiated. The spring band is excited by the torque the
//! loop applies (and strongly so when a wrong κ starts to destabilise the spring mode, which is
//! when the estimate matters).
//!
//! The link encoder's rounding n1 enters both sides (in s²F(q1) and, with the opposite sign, in
//! F(δ)), and least squares would turn that correlation into a bias toward a large κ whenever the
//! band is quiet. κ is therefore estimated with an instrumental variable, the motor angle in the
//! same band, F(q2): it follows δ in the spring band (the link moves about a tenth of the motor
//! there) and its rounding is independent of n1. With exponential forgetting,
//!
//! ```text
//! κ̂ = Σ λⁱ s²F(q1)·F(q2) / Σ λⁱ F(δ)·F(q2)
//! ```
//!
//! with a small, never-forgotten weight on k̂/Î (the current k̂, the designer's Î) in both sums (a quiet band says
//! nothing, and the estimate stays a continuous function of the data), projected (clipped) onto
//! the declared bounds.
//!
//! Every section is a first-order Tustin section: cheap (three products) and exactly the filter
//! the argument uses.

/// Magnitude below which a filter word or a forgetting sum is flushed to exactly 0. With its input
/// held (an arm at rest, or a benchmark's held inputs) every high-pass section decays
/// geometrically (by about 0.95 per sample), and after some 14,000 samples the words are
/// subnormal numbers, whose arithmetic is many times slower, and never reach 0 on their own: they
/// settle on ±5e-323. A section with signal carries far more than this: the encoders' rounding is
/// 1e-4 rad for 16 bits, the rounding of exact sensors' angles 1e-17 rad, and the sums start at
/// their priors (1e-2 for Σ a², a never-forgotten 3e-4 in κ̂): a word below 1e-150 is more than 130
/// decades below any of them and is flushed only after the band has been quiet for thousands of
/// samples (the sums, which forget by e^(−h/memory) per sample, after hours). Its square, 1e-300,
/// is still a normal number, so no product of two words of the update is subnormal either.
const FLUSH_BELOW: f64 = 1e-150;

/// `x`, or 0 when |x| < [`FLUSH_BELOW`] (branch-free).
#[inline(always)]
fn flush(x: f64) -> f64 {
    if x.abs() < FLUSH_BELOW {
        0.0
    } else {
        x
    }
}

/// Number of first-order sections per signal: four high-pass, two low-pass (or differentiating).
const SECTIONS: usize = 6;
/// The first four of them are the high-pass sections.
const HIGH_PASS: usize = 4;

/// Design constants, fixed at initialization.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertiaId {
    /// High-pass section y = hp_a·y⁻ + hp_b·(x − x⁻).
    hp_a: f64,
    hp_b: f64,
    /// Low-pass section y = lp_a·y⁻ + lp_b·(x + x⁻).
    lp_a: f64,
    lp_b: f64,
    /// Differentiating low-pass λl s/(s + λl): y = lp_a·y⁻ + dl_b·(x − x⁻).
    dl_b: f64,
    forget: f64,
    /// PRIOR_WEIGHT/Î, with Î the designer's: the prior weight pulls κ̂ toward k̂/Î with the
    /// current k̂.
    prior_per_k: f64,
    kappa_min: f64,
    kappa_max: f64,
}

/// The identifier's memory: the three filter cascades (input and each section's output at the
/// last sample), the two forgetting sums and the estimate.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct InertiaIdState {
    /// Cascade of q1 (ending in s²F(q1)): [input, section outputs…].
    pub q1: [f64; SECTIONS + 1],
    /// Cascade of δ (ending in F(δ)).
    pub delta: [f64; SECTIONS + 1],
    /// Cascade of q2 (ending in F(q2), the instrument).
    pub q2: [f64; SECTIONS + 1],
    /// Cascade of q2 ending in s²F(q2) (the rotor's acceleration in the band).
    pub q2dd: [f64; SECTIONS + 1],
    /// Cascade of the held torque (ending in F(u)).
    pub u: [f64; SECTIONS + 1],
    /// Σ λⁱ F(u)·s²F(q2) (N·m·rad/s²).
    pub s_ua: f64,
    /// Σ λⁱ F(δ)·s²F(q2) (rad²/s²).
    pub s_da: f64,
    /// Σ λⁱ (s²F(q2))² ((rad/s²)²).
    pub s_aa: f64,
    /// Estimate Ĵ of the rotor inertia (kg·m²).
    pub j_hat: f64,
    /// Σ λⁱ s²F(q1)·F(q2) (rad²/s²).
    pub s_yz: f64,
    /// Σ λⁱ F(δ)·F(q2) (rad²).
    pub s_pz: f64,
    /// Estimate κ̂ = k/I (1/s²).
    pub kappa: f64,
}

/// Words of [`InertiaIdState`] in the controller's flat state layout.
pub const STATE_LEN: usize = 5 * (SECTIONS + 1) + 3 + 4;

/// Weight of the prior k̂/Î in both sums (rad²), never forgotten. A 16-bit loop puts about 5e-4 of
/// F(δ)F(q2) into the sums over one memory, an exact-sensor loop 1e-5: the prior keeps a quiet band
/// from throwing κ̂ about, keeps the estimate a continuous function of the data, and keeps two
/// masters whose inputs differ in the last bit (Rust's and numpy's sin of qd) within 1e-9 rad of
/// each other; the price is a pull toward Î of a few per cent on arms far from it.
const PRIOR_WEIGHT: f64 = 3e-4;
/// Weight of the prior Ĵ in Σ (s²F(q2))² ((rad/s²)²).
const J_PRIOR: f64 = 1e-2;

impl InertiaId {
    /// Band edges λh (high-pass, rad/s) and λl (low-pass, rad/s), forgetting time constant
    /// `memory` (s), period h (s) and the bounds of κ.
    pub fn new(
        lambda_h: f64,
        lambda_l: f64,
        memory: f64,
        h: f64,
        (kappa_min, kappa_max): (f64, f64),
        link_inertia_prior: f64,
    ) -> Self {
        let w = 2.0 / h;
        let (dh, dl) = (w + lambda_h, w + lambda_l);
        Self {
            hp_a: (w - lambda_h) / dh,
            hp_b: w / dh,
            lp_a: (w - lambda_l) / dl,
            lp_b: lambda_l / dl,
            dl_b: lambda_l * w / dl,
            forget: (-h / memory).exp(),
            prior_per_k: PRIOR_WEIGHT / link_inertia_prior,
            kappa_min,
            kappa_max,
        }
    }

    /// The state at the first sample: filters at rest at the measured values, κ̂ at its prior.
    pub fn start(
        &self,
        kappa: f64,
        q1: f64,
        delta: f64,
        q2: f64,
        u: f64,
        j: f64,
    ) -> InertiaIdState {
        let kappa = kappa.clamp(self.kappa_min, self.kappa_max);
        let mut s = InertiaIdState {
            kappa,
            j_hat: j,
            s_ua: j * J_PRIOR,
            s_aa: J_PRIOR,
            s_yz: 0.0,
            s_pz: 0.0,
            ..Default::default()
        };
        // At rest every high-pass output is 0; the inputs are the measurements.
        s.q1[0] = q1;
        s.delta[0] = delta;
        s.q2[0] = q2;
        s.q2dd[0] = q2;
        s.u[0] = u;
        s
    }

    /// Run one cascade: four high-pass sections, then two low-pass (`differentiate` false) or
    /// two differentiating low-pass sections.
    #[inline]
    fn cascade(
        &self,
        old: &[f64; SECTIONS + 1],
        x: f64,
        differentiate: bool,
    ) -> [f64; SECTIONS + 1] {
        let mut new = [0.0; SECTIONS + 1];
        new[0] = x;
        for i in 0..SECTIONS {
            let (xn, xo, yo) = (new[i], old[i], old[i + 1]);
            new[i + 1] = if i < HIGH_PASS {
                self.hp_a * yo + self.hp_b * (xn - xo)
            } else if differentiate {
                self.lp_a * yo + self.dl_b * (xn - xo)
            } else {
                self.lp_a * yo + self.lp_b * (xn + xo)
            };
        }
        new
    }

    /// The two cascades of q2 (ending in F(q2) and in s²F(q2)). Their input and four high-pass
    /// sections are the same arithmetic on the same numbers whenever those words of the two
    /// states are the same (always, from `start`, unless a state was restored with other
    /// words): then they are computed once, with the same result bit for bit.
    #[inline]
    fn q2_cascades(
        &self,
        old_z: &[f64; SECTIONS + 1],
        old_a: &[f64; SECTIONS + 1],
        x: f64,
    ) -> ([f64; SECTIONS + 1], [f64; SECTIONS + 1]) {
        let z = self.cascade(old_z, x, false);
        let shared = old_z[..=HIGH_PASS]
            .iter()
            .zip(&old_a[..=HIGH_PASS])
            .all(|(p, q)| p.to_bits() == q.to_bits());
        if !shared {
            return (z, self.cascade(old_a, x, true));
        }
        let mut a = z;
        for i in HIGH_PASS..SECTIONS {
            a[i + 1] = self.lp_a * old_a[i + 1] + self.dl_b * (a[i] - old_a[i]);
        }
        (z, a)
    }

    /// The five cascades of one sample [q1, δ, q2 → F(q2), q2 → s²F(q2), u], computed section
    /// by section across the cascades: each section is the operation of [`cascade`](Self::cascade)
    /// on the same operands, and the cascades are independent chains, so only the order in which
    /// independent operations are written changes (the processor can then run the five chains
    /// side by side instead of one after the other), not a bit of any result. The two cascades of
    /// q2 share their high-pass sections when those words of the two states agree, as in
    /// [`q2_cascades`](Self::q2_cascades); otherwise they are computed apart.
    #[inline(always)]
    fn cascades(
        &self,
        s: &InertiaIdState,
        [q1, delta, q2, u]: [f64; 4],
    ) -> [[f64; SECTIONS + 1]; 5] {
        let shared = s.q2[..=HIGH_PASS]
            .iter()
            .zip(&s.q2dd[..=HIGH_PASS])
            .all(|(p, q)| p.to_bits() == q.to_bits());
        if !shared {
            let (fz, fa) = self.q2_cascades(&s.q2, &s.q2dd, q2);
            return [
                self.cascade(&s.q1, q1, true),
                self.cascade(&s.delta, delta, false),
                fz,
                fa,
                self.cascade(&s.u, u, false),
            ];
        }
        let (a, b) = (self.hp_a, self.hp_b);
        let (mut fq, mut fd, mut fz, mut fu) = (
            [0.0; SECTIONS + 1],
            [0.0; SECTIONS + 1],
            [0.0; SECTIONS + 1],
            [0.0; SECTIONS + 1],
        );
        (fq[0], fd[0], fz[0], fu[0]) = (q1, delta, q2, u);
        for i in 0..HIGH_PASS {
            fq[i + 1] = a * s.q1[i + 1] + b * (fq[i] - s.q1[i]);
            fd[i + 1] = a * s.delta[i + 1] + b * (fd[i] - s.delta[i]);
            fz[i + 1] = a * s.q2[i + 1] + b * (fz[i] - s.q2[i]);
            fu[i + 1] = a * s.u[i + 1] + b * (fu[i] - s.u[i]);
        }
        let mut fa = fz;
        let (a, lp, dl) = (self.lp_a, self.lp_b, self.dl_b);
        for i in HIGH_PASS..SECTIONS {
            fq[i + 1] = a * s.q1[i + 1] + dl * (fq[i] - s.q1[i]);
            fd[i + 1] = a * s.delta[i + 1] + lp * (fd[i] + s.delta[i]);
            fz[i + 1] = a * s.q2[i + 1] + lp * (fz[i] + s.q2[i]);
            fa[i + 1] = a * s.q2dd[i + 1] + dl * (fa[i] - s.q2dd[i]);
            fu[i + 1] = a * s.u[i + 1] + lp * (fu[i] + s.u[i]);
        }
        [fq, fd, fz, fa, fu]
    }

    /// One sample with the measured link angle, deflection and motor angle, the torque held over
    /// the interval that ends here, the stiffness estimate k̂ and the bounds of Ĵ.
    #[inline]
    pub fn update(
        &self,
        s: &InertiaIdState,
        input: [f64; 4],
        k: f64,
        bounds: (f64, f64),
    ) -> InertiaIdState {
        let mut next = InertiaIdState::default();
        self.update_into(s, &mut next, input, k, bounds);
        next
    }

    /// [`update`](Self::update), writing every word of the new state into `next`.
    #[inline]
    pub fn update_into(
        &self,
        s: &InertiaIdState,
        next: &mut InertiaIdState,
        input: [f64; 4],
        k: f64,
        (j_min, j_max): (f64, f64),
    ) {
        let [fq, fd, fz, fa, fu] = self.cascades(s, input);
        let a = fa[SECTIONS];
        let s_ua = flush(self.forget * s.s_ua + fu[SECTIONS] * a);
        let s_da = flush(self.forget * s.s_da + fd[SECTIONS] * a);
        let s_aa = flush(self.forget * s.s_aa + a * a);
        let (y, phi, z) = (fq[SECTIONS], fd[SECTIONS], fz[SECTIONS]);
        let s_yz = flush(self.forget * s.s_yz + y * z);
        let s_pz = flush(self.forget * s.s_pz + phi * z);
        // Ĵ = (s_ua − k̂ s_da)/s_aa and κ̂ = (s_yz + k̂ w/Î)/max(s_pz + w, w) with one division,
        // 1/(s_aa·d): d ≥ w = 3e-4 and s_aa ≥ FLUSH_BELOW unless 0, so the product is a normal
        // number. A band quiet for hours flushes s_aa to 0 (Ĵ undefined, where the quotient
        // would be 0/0): Ĵ keeps its last value then.
        let d = (s_pz + PRIOR_WEIGHT).max(PRIOR_WEIGHT);
        let n_kappa = s_yz + k * self.prior_per_k;
        let (j_hat, kappa) = if s_aa > 0.0 {
            let inv = 1.0 / (s_aa * d);
            ((s_ua - k * s_da) * d * inv, n_kappa * s_aa * inv)
        } else {
            (s.j_hat, n_kappa / d)
        };
        let j_hat = j_hat.clamp(j_min, j_max);
        let kappa = kappa.clamp(self.kappa_min, self.kappa_max);
        *next = InertiaIdState {
            q1: fq.map(flush),
            delta: fd.map(flush),
            q2: fz.map(flush),
            q2dd: fa.map(flush),
            u: fu.map(flush),
            s_ua,
            s_da,
            s_aa,
            j_hat,
            s_yz,
            s_pz,
            kappa,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spring-band oscillation q1 = a sin ωt with δ = q̈1/κ plus a slow, large gravity-like
    /// deflection, and the torque of the rotor equation: the estimates converge to κ and J (the
    /// slow part is outside the band).
    #[test]
    fn recovers_kappa_and_j_from_a_spring_band_oscillation_under_a_slow_offset() {
        let h = 1e-3;
        let kappa = 1100.0;
        let id = InertiaId::new(50.0, 150.0, 2.0, h, (100.0, 1e4), 0.06);
        let w = 120.0;
        // A burst of the spring mode (the link moves 0.5 mrad, the deflection 6.5 mrad): its sums
        // outweigh the prior weight by about 200, so the prior k/Î = 31/0.06 pulls by < 0.5 %.
        const A: f64 = 5e-4;
        let q1 = |t: f64| A * (w * t).sin() + 0.5 * (1.0 - t.cos());
        // δ carries the spring part (q̈1/κ of the fast motion) and a slow gravity deflection.
        let delta = |t: f64| -A * w * w * (w * t).sin() / kappa + 0.04 * (1.0 - t.cos());
        let q2 = |t: f64| q1(t) + delta(t);
        // The rotor's torque from its equation J q̈2 + k δ = u (q̈2 of the fast part exact; the
        // slow part's is 0.54 cos t), held over each interval at its mid-point value.
        let (j, k) = (0.0031, 31.0);
        let q2dd = |t: f64| -A * w * w * (w * t).sin() * (1.0 - w * w / kappa) + 0.54 * t.cos();
        let u = |t: f64| j * q2dd(t) + k * delta(t);
        let mut s = id.start(500.0, q1(0.0), delta(0.0), q2(0.0), u(0.0), 0.004);
        for i in 1..8000 {
            let t = i as f64 * h;
            s = id.update(
                &s,
                [q1(t), delta(t), q2(t), u(t - 0.5 * h)],
                k,
                (0.002, 0.008),
            );
        }
        assert!((s.kappa / kappa - 1.0).abs() < 0.03, "kappa {}", s.kappa);
        assert!((s.j_hat / j - 1.0).abs() < 0.03, "J {}", s.j_hat);
    }

    /// The two q2 cascades computed together are the two computed apart, bit for bit, whether
    /// their shared words agree (as from `start`) or not (a restored state).
    #[test]
    fn shared_q2_cascades_are_the_separate_ones() {
        let id = InertiaId::new(50.0, 150.0, 10.0, 1e-3, (100.0, 1e4), 0.03);
        let mut s = id.start(900.0, 0.5, 0.03, 0.53, 0.0, 0.004);
        for i in 1..3000 {
            let t = i as f64 * 1e-3;
            let q2 = 0.53 * (t).sin() + 1e-3 * (90.0 * t).sin();
            let (z, a) = id.q2_cascades(&s.q2, &s.q2dd, q2);
            let (z0, a0) = (id.cascade(&s.q2, q2, false), id.cascade(&s.q2dd, q2, true));
            assert_eq!(z.map(f64::to_bits), z0.map(f64::to_bits), "{i}");
            assert_eq!(a.map(f64::to_bits), a0.map(f64::to_bits), "{i}");
            let mut other = s.q2dd;
            other[i % (SECTIONS + 1)] += 1e-9;
            let (z, a) = id.q2_cascades(&s.q2, &other, q2);
            assert_eq!(z.map(f64::to_bits), z0.map(f64::to_bits), "{i}");
            let a1 = id.cascade(&other, q2, true);
            assert_eq!(a.map(f64::to_bits), a1.map(f64::to_bits), "{i}");
            s = id.update(&s, [0.5 * t.sin(), 0.03, q2, 0.1], 31.0, (0.002, 0.008));
        }
    }

    /// With the inputs held, every filter word and sum goes to exactly 0 instead of decaying
    /// into subnormal numbers (which the words of a textbook cascade do within 15,000 samples),
    /// and the estimates stay finite.
    #[test]
    fn held_inputs_flush_to_zero_not_subnormal() {
        let id = InertiaId::new(50.0, 150.0, 0.02, 1e-3, (100.0, 1e4), 0.03);
        let mut s = id.start(900.0, 0.5, 0.03, 0.53, 0.1, 0.004);
        let input = [0.51, 0.025, 0.535, 0.2];
        for _ in 0..100_000 {
            s = id.update(&s, input, 31.0, (0.002, 0.008));
            let words = [s.q1, s.delta, s.q2, s.q2dd, s.u];
            assert!(words.iter().flatten().all(|v| !v.is_subnormal()));
            let sums = [s.s_ua, s.s_da, s.s_aa, s.s_yz, s.s_pz];
            assert!(sums.iter().all(|v| !v.is_subnormal()));
            assert!(s.j_hat.is_finite() && s.kappa.is_finite());
        }
        let words = [s.q1, s.delta, s.q2, s.q2dd, s.u];
        assert!(
            words.iter().all(|w| w[1..].iter().all(|&v| v == 0.0)),
            "{words:?}"
        );
        assert_eq!([s.s_ua, s.s_da, s.s_aa, s.s_yz, s.s_pz], [0.0; 5]);
        // the words of the textbook cascade do become subnormal on the same input
        let mut w = s.q1;
        w[1] = 1e-3;
        let mut seen = false;
        for _ in 0..15_000 {
            let mut new = [0.0; SECTIONS + 1];
            new[0] = input[0];
            for i in 0..HIGH_PASS {
                new[i + 1] = id.hp_a * w[i + 1] + id.hp_b * (new[i] - w[i]);
            }
            w = new;
            seen |= w.iter().any(|v| v.is_subnormal());
        }
        assert!(seen);
    }
}
