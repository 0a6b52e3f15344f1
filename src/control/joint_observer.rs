//! Observers that use both encoders (docs/formulation.md §7b). The spring deflection δ = q2 − q1
//! is measured, so the spring torque k̂·δ is a *known input* of each side of the joint, not a
//! coupling through unknown states:
//!
//! ```text
//! link:  q̈1 = β + d1,   β = (k̂ δ − M̂ĝL̂ sin q1)/Î      (d1: mass variation, friction, k̂ error)
//! motor: q̈2 = α + d2,   α = (u − k̂ δ)/Ĵ               (d2: friction, Ĵ and k̂ error)
//! ```
//!
//! Each side is a chain of integrators [q, q̇, d, ḋ, d̈] driven by its known input, whatever k̂ is:
//! the discrete matrices and the Kalman gains do not depend on the plant, are computed once, and an
//! identified stiffness only rescales an input. The lumped terms d1, d2 are extended states
//! (d̈ modelled as integrated white noise), as in an ESO.

use nalgebra::{SMatrix, SVector};

use super::riccati::{discretize, kalman_gain};

/// States per side: angle, velocity, lumped acceleration disturbance and its two rates.
pub const N: usize = 6;
type Mat = SMatrix<f64, N, N>;

/// Rows of Γ the known acceleration enters (angle and velocity); the rest are +0.0 for a chain.
const CHAIN_INPUT_ROWS: usize = 2;

/// Design inputs of one side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SideDesign {
    /// Sample period h (s).
    pub period: f64,
    /// Bandwidth ωo (rad/s): with the angle alone the error poles sit near ωo.
    pub bandwidth: f64,
    /// Standard deviation of the angle measurement (rad); only its ratio to `velocity_noise`
    /// matters.
    pub angle_noise: f64,
    /// Standard deviation of the velocity measurement (rad/s), or None when it is not used.
    pub velocity_noise: Option<f64>,
}

/// One side's discrete observer: ξ⁻ = Φξ + Γa (a the mean known acceleration over the
/// interval), ξ = ξ⁻ + M (y − Cξ⁻) with y = \[q\] or \[q, q̇\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SideObserver {
    phi: [[f64; N]; N],
    gamma: [f64; N],
    /// Gain on the angle innovation.
    gain_q: [f64; N],
    /// Gain on the velocity innovation (zeros when the velocity is not measured).
    gain_v: [f64; N],
    uses_velocity: bool,
    /// Φ is upper triangular (every entry below the diagonal +0.0) and Γ is +0.0 below its first
    /// two rows, as the chain's discretisation gives (with the first row, Γ's first entry and the
    /// first angle gain non-zero): `update` then skips those products (the result is the same to
    /// the bit, see `update_chain`).
    chain_structure: bool,
}

impl SideObserver {
    /// Discretise the chain at h and solve the steady-state Kalman gain.
    pub fn new(d: &SideDesign) -> Result<Self, String> {
        let (h, w) = (d.period, d.bandwidth);
        if !(h > 0.0 && w > 0.0 && d.angle_noise > 0.0) {
            return Err("observer design needs period, bandwidth and angle noise > 0".into());
        }
        // Time-scaled coordinates ξ̃_i = ξ_i / ωo^i keep every matrix O(1).
        let scale = |i: usize| w.powi(-(i as i32));
        let mut at = Mat::zeros();
        for i in 0..N - 1 {
            at[(i, i + 1)] = w;
        }
        let mut bt = SVector::<f64, N>::zeros();
        bt[1] = scale(1);
        // Process noise on ḋ's derivative, density q = ωo^(2N)·R·h (R the angle variance):
        // places the angle-only error poles near ωo (Butterworth pattern).
        let r_q = d.angle_noise * d.angle_noise;
        let q = w.powi(2 * N as i32) * r_q * h * scale(N - 1) * scale(N - 1);

        let (phi, gam, qd) = discretize::<N, { N + 1 }, { 2 * N }>(&at, &bt, q, h);

        let mut out = SideObserver {
            phi: [[0.0; N]; N],
            gamma: [0.0; N],
            gain_q: [0.0; N],
            gain_v: [0.0; N],
            uses_velocity: d.velocity_noise.is_some(),
            chain_structure: false,
        };
        // Measurement rows in scaled coordinates: q = ξ̃1, q̇ = ωo ξ̃2.
        let (gq, gv) = match d.velocity_noise {
            None => {
                let mut c = SMatrix::<f64, 1, N>::zeros();
                c[0] = 1.0;
                let r = SMatrix::<f64, 1, 1>::new(r_q);
                let m = kalman_gain(&phi, &qd, &c, &r, "joint observer")?;
                (m.column(0).into_owned(), SVector::<f64, N>::zeros())
            }
            Some(sv) => {
                // An exact tachometer is trusted to the angle noise per radian of a period.
                let sv = sv.max(1e-3 * d.angle_noise / h);
                let mut c = SMatrix::<f64, 2, N>::zeros();
                c[(0, 0)] = 1.0;
                c[(1, 1)] = w;
                let r = SMatrix::<f64, 2, 2>::new(r_q, 0.0, 0.0, sv * sv);
                let m = kalman_gain(&phi, &qd, &c, &r, "joint observer")?;
                (m.column(0).into_owned(), m.column(1).into_owned())
            }
        };
        for i in 0..N {
            for k in 0..N {
                out.phi[i][k] = phi[(i, k)] / scale(i) * scale(k);
            }
            out.gamma[i] = gam[i] / scale(i);
            out.gain_q[i] = gq[i] / scale(i);
            out.gain_v[i] = gv[i] / scale(i);
        }
        let zero = |v: &f64| v.to_bits() == 0; // +0.0 exactly
        let nonzero = |v: &f64| v.is_finite() && *v != 0.0;
        out.chain_structure = (0..N).all(|i| out.phi[i][..i].iter().all(zero))
            && out.gamma[CHAIN_INPUT_ROWS..].iter().all(zero)
            && (out.uses_velocity || out.gain_v.iter().all(zero))
            && out.phi[0].iter().all(nonzero)
            && nonzero(&out.gamma[0])
            && nonzero(&out.gain_q[0]);
        Ok(out)
    }

    /// One sample: predict with the known acceleration `a` over the interval, correct with the
    /// measured angle `q` and (when used) velocity `v`.
    #[inline]
    pub fn update(&self, xi: &[f64; N], a: f64, q: f64, v: f64) -> [f64; N] {
        let mut out = [0.0; N];
        self.update_into(xi, a, q, v, &mut out);
        out
    }

    /// [`update`](Self::update) into `dst`. Inlined with the chain, whose result is stored
    /// straight into `dst`: returned through memory, it was written word by word and read back
    /// two words at a time, and each such load waited for the stores to complete.
    #[inline(always)]
    pub fn update_into(&self, xi: &[f64; N], a: f64, q: f64, v: f64, dst: &mut [f64; N]) {
        if self.chain_structure {
            if let Some(out) = self.update_chain(xi, a, q, v) {
                *dst = out;
                return;
            }
        }
        *dst = self.update_dense(xi, a, q, v);
    }

    /// [`update`](Self::update) of a chain: the products with the +0.0 entries of Φ below the
    /// diagonal, of Γ below its first rows and (without the velocity) of the velocity gain are
    /// left out, which leaves every result as the dense form gives it, bit for bit, or falls
    /// back to the dense form. Proof: with ξ and a finite, a left-out product is a signed zero,
    /// and adding a zero to a sum that is not zero leaves it unchanged (a sum is also unchanged
    /// by a leading −0.0, where the dense form's fold starts); so where every row's short sum is
    /// not zero the dense rows are the short ones. The velocity correction gv·iv of the dense form
    /// without the velocity is (+0)·(+0) = +0, kept as the `+ 0.0` (it turns a −0 correction into
    /// +0). A ξ or an a that is not finite makes the first result non-finite (every entry of Φ's
    /// first row, Γ's first and the first angle gain are non-zero and finite, checked at
    /// construction), and the dense form is then taken. `None` where the dense form is to be taken.
    #[inline(always)]
    fn update_chain(&self, xi: &[f64; N], a: f64, q: f64, v: f64) -> Option<[f64; N]> {
        let mut s = [0.0; N];
        for (i, (si, row)) in s.iter_mut().zip(&self.phi).enumerate() {
            let mut acc = row[i] * xi[i];
            for k in i + 1..N {
                acc += row[k] * xi[k];
            }
            *si = acc;
        }
        if s.contains(&0.0) {
            return None;
        }
        let mut pred = s;
        for i in 0..CHAIN_INPUT_ROWS {
            pred[i] = self.gamma[i] * a + s[i];
        }
        let iq = q - pred[0];
        let mut out = pred;
        if self.uses_velocity {
            let iv = v - pred[1];
            for ((o, gq), gv) in out.iter_mut().zip(&self.gain_q).zip(&self.gain_v) {
                *o += gq * iq + gv * iv;
            }
        } else {
            for (o, gq) in out.iter_mut().zip(&self.gain_q) {
                *o += gq * iq + 0.0;
            }
        }
        if !out[0].is_finite() {
            return None;
        }
        Some(out)
    }

    /// [`update`](Self::update) with every product of the dense matrices.
    #[inline]
    fn update_dense(&self, xi: &[f64; N], a: f64, q: f64, v: f64) -> [f64; N] {
        let mut pred = [0.0; N];
        for ((p, row), g) in pred.iter_mut().zip(&self.phi).zip(&self.gamma) {
            *p = g * a + row.iter().zip(xi).map(|(r, x)| r * x).sum::<f64>();
        }
        let iq = q - pred[0];
        let iv = if self.uses_velocity { v - pred[1] } else { 0.0 };
        let mut out = pred;
        for ((o, gq), gv) in out.iter_mut().zip(&self.gain_q).zip(&self.gain_v) {
            *o += gq * iq + gv * iv;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(velocity_noise: Option<f64>) -> SideDesign {
        SideDesign {
            period: 1e-3,
            bandwidth: 150.0,
            angle_noise: 2.8e-5,
            velocity_noise,
        }
    }

    /// A known input plus an unknown acceleration that is a cubic in time: the chain with a
    /// double-integrator disturbance model reproduces q̇ and d of the analytic solution.
    #[test]
    fn recovers_velocity_and_the_unknown_acceleration() {
        for vn in [None, Some(1e-2)] {
            let obs = SideObserver::new(&design(vn)).unwrap();
            let h = 1e-3;
            let a = 2.0; // known acceleration
            let d = |t: f64| 3.0 * t; // unknown acceleration, linear in t
            let q = |t: f64| 0.5 * a * t * t + 0.5 * t * t * t; // ∫∫(a + 3t)
            let v = |t: f64| a * t + 1.5 * t * t;
            let mut xi = [0.0; N];
            let mut t = 0.0;
            for _ in 0..3000 {
                t += h;
                xi = obs.update(&xi, a, q(t), v(t));
            }
            assert!(
                (xi[1] - v(t)).abs() < 1e-6 * v(t),
                "{vn:?}: v {} vs {}",
                xi[1],
                v(t)
            );
            assert!(
                (xi[2] - d(t)).abs() < 1e-4 * d(t),
                "{vn:?}: d {} vs {}",
                xi[2],
                d(t)
            );
            assert!((xi[3] - 3.0).abs() < 1e-3, "{vn:?}: d' {}", xi[3]);
        }
    }

    /// The chain form of the update is the dense one bit for bit: random states with signed
    /// zeros, exact cancellations (ξ = 0 rows), huge and non-finite entries, both designs.
    #[test]
    fn chain_update_is_the_dense_update_bit_for_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for vn in [None, Some(1e-2)] {
            let obs = SideObserver::new(&design(vn)).unwrap();
            assert!(obs.chain_structure, "{vn:?}");
            let special = [0.0, -0.0, 1e300, -1e300, f64::INFINITY, f64::NAN, 5e-324];
            for n in 0..200_000 {
                let mut word = || {
                    let r = next();
                    match r % 8 {
                        0 => special[(r >> 8) as usize % special.len()],
                        1 => 0.0,
                        2 => -0.0,
                        _ => {
                            ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
                                * 10f64.powi((r % 7) as i32 - 3)
                        }
                    }
                };
                let xi: [f64; N] = std::array::from_fn(|_| word());
                let (a, q, v) = (word(), word(), word());
                let (c, d) = (obs.update(&xi, a, q, v), obs.update_dense(&xi, a, q, v));
                for i in 0..N {
                    assert!(
                        c[i].to_bits() == d[i].to_bits() || (c[i].is_nan() && d[i].is_nan()),
                        "{vn:?} case {n}: row {i}: {} vs {} (xi {xi:?}, a {a}, q {q}, v {v})",
                        c[i],
                        d[i]
                    );
                }
            }
        }
    }
}
