//! The adaptive TS-fuzzy MRAC of any matched single-input plant of order n = 1…8 given by a
//! model file (docs/ts-model.md): the method of [`super::Controller`] with the rules, the
//! memberships, the reference model and the design numbers taken from the file instead of the
//! arm. Rule j: zn' = a_j·z + b_j u in z = [y, y', …, y^(n−1)].
//!
//! - reference model zm' = A_m zm + B_m r, last row −c, poles ω0 × the file's pattern;
//!   r = yd^(n) + c·[yd, …, yd^(n−1)] keeps it on the trajectory; advanced by RK4 with r held
//!   first-order between samples;
//! - P from A_1ᵀP1 + P1A_1 = −I for the ω0 = 1 model, P = ω0^(n−1)·D P1 D, D = diag(ω0^−i);
//! - PDC u = Σ m_j(−K_j z + L_j r), K_j(0) = (a_j + c)/b_j, L_j(0) = 1/b_j, saturated at u_max;
//! - the normalised Lyapunov law K̇_j = γ m_j s Γ_φ z/ν − σ(K_j − K_j(0)),
//!   L̇_j = −γ γ_r m_j s r/ν − σ(L_j − L_j(0)), s = B_mᵀPe, γ = γ̄ ω0^(n+1)/b̂, Γ_φ =
//!   diag(ω0^−2i), γ_r = ω0^−2n, ν = 1 + zᵀΓ_φz + γ_r r², frozen while the input saturates;
//! - an extended-state observer of order n + 2 ([z, f, ḟ]) per rule, blended by the weights,
//!   fed by y (z2…zn and the lumped disturbance f are estimated), input gain b0
//!   (`estimator_input_gain`, default max b_j); derivatives of y the file declares measured
//!   (`[measurements]`) correct it too, the Kalman gains weighing their declared noise against
//!   y's, and an exact one (noise 0) is its own estimate.
//!
//! For order 4, the paper pattern and the LFM rows, every number is computed by the same
//! operations in the same order as [`super::Controller`] with the ESO: the generated controller
//! of examples/ts/flexible_joint_lfm.toml reproduces TsFuzzyMrac bit for bit (tests/ts_generated.rs).
//! Everything is precomputed in [`TsDesign::new`]; [`TsMrac::step`] is arithmetic on fixed-size
//! arrays (no allocation, nothing fallible).

// Index loops: they spell out the arm controller's arithmetic operation for operation.
#![allow(clippy::needless_range_loop)]

use super::riccati::{discretize, kalman_gain};
use super::ts_model::{
    InputGainId, Membership, ModelFileError, Pattern, TsModel, MAX_ORDER, MAX_RULES,
};
use nalgebra::{Const, DimMin, SMatrix, SVector};

/// Largest observer order (n + 2).
pub const MAX_ESO: usize = MAX_ORDER + 2;

/// Largest (fastest rule mode)·(period) the observer design accepts (as the arm's controller).
pub const MAX_MODE_PERIOD: f64 = 1.0;
/// Largest (fastest reference pole)·(period): the arm's ω0·h ≤ 0.08 with its fastest pole 2ω0.
pub const MAX_POLE_PERIOD: f64 = 0.16;
/// Largest (estimator bandwidth)·(period), as the arm's.
pub const MAX_BANDWIDTH_PERIOD: f64 = 0.6;

/// The parameters a run may change: the adaptation, the input limit and the compensation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TsTuning {
    /// Adapt the gains (false: the fixed nominal PDC gains).
    pub adaptive: bool,
    /// γ̄ ≥ 0.
    pub gamma_bar: f64,
    /// σ ≥ 0 (1/s).
    pub sigma: f64,
    /// u_max > 0.
    pub u_max: f64,
    /// Subtract f̂/b0 from the input.
    pub disturbance_compensation: bool,
}

impl TsTuning {
    /// The tuning the file gives (adaptive, no compensation).
    pub fn from_model(m: &TsModel) -> Self {
        Self {
            adaptive: true,
            gamma_bar: m.gamma_bar,
            sigma: m.sigma,
            u_max: m.u_max,
            disturbance_compensation: false,
        }
    }

    /// Refuse values the law cannot use, naming the FMU parameter.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v, open) in [
            ("gammaBar", self.gamma_bar, false),
            ("sigma", self.sigma, false),
            ("uMax", self.u_max, true),
        ] {
            let ok = v.is_finite() && if open { v > 0.0 } else { v >= 0.0 };
            if !ok {
                let op = if open { ">" } else { ">=" };
                return Err(format!("{name} = {v} must be finite and {op} 0"));
            }
        }
        Ok(())
    }
}

/// One rule's discrete observer: ξ⁻ = Φξ + Γu, ξ = ξ⁻ + M(y − ξ⁻_1) (+ Σ_i M_i(y^(k_i) −
/// ξ⁻_(k_i+1)) for the measured derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
struct RuleObserver {
    phi: [[f64; MAX_ESO]; MAX_ESO],
    gamma: [f64; MAX_ESO],
    gain: [f64; MAX_ESO],
    /// The gain columns of the measured derivatives, in the order of `TsDesign::measured`.
    derivative_gain: [[f64; MAX_ESO]; MAX_ORDER],
}

const EMPTY_OBSERVER: RuleObserver = RuleObserver {
    phi: [[0.0; MAX_ESO]; MAX_ESO],
    gamma: [0.0; MAX_ESO],
    gain: [0.0; MAX_ESO],
    derivative_gain: [[0.0; MAX_ESO]; MAX_ORDER],
};

/// The measurement variance in the observer's scaled coordinates that stands in for an exact
/// derivative (declared noise 0) in the gain design, relative to y's 1: the derivative's estimate
/// is then set to the measurement itself.
const EXACT_VARIANCE: f64 = 1e-12;

/// Everything constant of one generated controller, computed once from the model file.
#[derive(Clone, Debug, PartialEq)]
pub struct TsDesign {
    /// n.
    pub n: usize,
    /// Number of rules.
    pub rules: usize,
    memberships: [Membership; MAX_RULES],
    range: (f64, f64),
    /// Companion coefficients c of the reference model (first n).
    pub c: [f64; MAX_ORDER],
    /// P of the reference model.
    pub p: [[f64; MAX_ORDER]; MAX_ORDER],
    /// B_mᵀP, the last row of P.
    pub pb: [f64; MAX_ORDER],
    /// K_j(0).
    pub k0: [[f64; MAX_ORDER]; MAX_RULES],
    /// L_j(0).
    pub l0: [f64; MAX_RULES],
    /// b̂ = max b_j: the law's scale.
    pub b_hat: f64,
    /// The observer's input gain b0 (`estimator_input_gain`, default b̂); the compensation
    /// subtracts f̂/b0.
    pub b0: f64,
    gamma_phi: [f64; MAX_ORDER],
    gamma_r: f64,
    observers: Box<[RuleObserver; MAX_RULES]>,
    /// Number of measured derivatives (0: the observer is fed by y alone).
    pub measured: usize,
    /// Their derivative orders k (y^(k) = z[k+1]), increasing.
    pub measured_order: [usize; MAX_ORDER],
    /// Whether each is exact (declared noise 0): its estimate is the measurement.
    pub measured_exact: [bool; MAX_ORDER],
    /// The identification of the input gain (None: the rules' b as the file gives them).
    pub gain_id: Option<GainIdDesign>,
    /// The design period h (s).
    pub period: f64,
    /// ω0.
    pub omega0: f64,
}

/// The state of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TsState {
    /// K_j.
    pub k: [[f64; MAX_ORDER]; MAX_RULES],
    /// L_j.
    pub l: [f64; MAX_RULES],
    /// Reference-model state.
    pub xm: [f64; MAX_ORDER],
    /// Observer state [z1..zn, f, ḟ].
    pub xi: [f64; MAX_ESO],
    /// Input applied since the last sample.
    pub u_prev: f64,
    /// r at the last sample.
    pub r_prev: f64,
    /// The identification of the input gain: [β, the band-passed w and u (high-pass, then
    /// low-pass: 4 words), the previous w and u, Σ w u, Σ u u] (β = 1 and the rest 0 without it).
    pub gid: [f64; GID_WORDS],
    /// Whether the first sample has been taken.
    pub started: bool,
}

/// The identification's state before the first sample: β = 1.
const GID_START: [f64; GID_WORDS] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];

/// Words of the input-gain identification's state.
pub const GID_WORDS: usize = 9;

/// The identification's prior, in (u_max)² per unit of the forgetting sums: β stays at 1 until
/// the band-passed input carries more than about 1 % of u_max / √(memory/period) RMS.
const GID_PRIOR: f64 = 1e-4;

/// The design of the input-gain identification (docs/ts-model.md, Identification of the input
/// gain): first-order high-pass and low-pass sections (backward Euler) and the forgetting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainIdDesign {
    /// β's range.
    pub range: (f64, f64),
    /// High-pass coefficient 1/(1 + ω_l h).
    pub a_high: f64,
    /// Low-pass coefficient ω_h h/(1 + ω_h h).
    pub a_low: f64,
    /// Forgetting factor exp(−h/memory).
    pub lambda: f64,
}

impl TsState {
    /// Words of the flat layout.
    pub const LEN: usize = MAX_ORDER * MAX_RULES + MAX_RULES + MAX_ORDER + MAX_ESO + GID_WORDS + 3;

    /// Before the first sample: the initial gains.
    pub fn initial(d: &TsDesign) -> Self {
        Self {
            k: d.k0,
            l: d.l0,
            xm: [0.0; MAX_ORDER],
            xi: [0.0; MAX_ESO],
            gid: GID_START,
            u_prev: 0.0,
            r_prev: 0.0,
            started: false,
        }
    }

    /// The flat layout into `out[..LEN]` (shorter `out`: only what fits).
    pub fn write_to(&self, out: &mut [f64]) {
        let words = self
            .k
            .iter()
            .flatten()
            .chain(&self.l)
            .chain(&self.xm)
            .chain(&self.xi)
            .chain(&self.gid)
            .copied()
            .chain([
                self.u_prev,
                self.r_prev,
                if self.started { 1.0 } else { 0.0 },
            ]);
        for (o, w) in out.iter_mut().zip(words) {
            *o = w;
        }
    }

    /// Inverse of `write_to`; refuses a short buffer, non-finite words and a bad flag.
    pub fn read_from(buf: &[f64]) -> Result<Self, String> {
        if buf.len() < Self::LEN {
            return Err(format!(
                "controller state has {} words, expected {}",
                buf.len(),
                Self::LEN
            ));
        }
        if let Some(i) = buf[..Self::LEN].iter().position(|v| !v.is_finite()) {
            return Err(format!("controller state word {i} is not finite"));
        }
        let flag = buf[Self::LEN - 1];
        if flag != 0.0 && flag != 1.0 {
            return Err(format!(
                "controller state: started flag {flag} is not 0 or 1"
            ));
        }
        let mut it = buf.iter().copied();
        let mut next = || it.next().unwrap_or(f64::NAN);
        let mut s = Self {
            k: [[0.0; MAX_ORDER]; MAX_RULES],
            l: [0.0; MAX_RULES],
            xm: [0.0; MAX_ORDER],
            xi: [0.0; MAX_ESO],
            gid: GID_START,
            u_prev: 0.0,
            r_prev: 0.0,
            started: false,
        };
        s.k.iter_mut().flatten().for_each(|v| *v = next());
        s.l.iter_mut().for_each(|v| *v = next());
        s.xm.iter_mut().for_each(|v| *v = next());
        s.xi.iter_mut().for_each(|v| *v = next());
        s.gid.iter_mut().for_each(|v| *v = next());
        s.u_prev = next();
        s.r_prev = next();
        s.started = next() == 1.0;
        Ok(s)
    }

    /// All words finite.
    pub fn is_finite(&self) -> bool {
        self.k
            .iter()
            .flatten()
            .chain(&self.l)
            .chain(&self.xm)
            .chain(&self.xi)
            .chain(&self.gid)
            .all(|v| v.is_finite())
            && self.u_prev.is_finite()
            && self.r_prev.is_finite()
    }
}

/// One sample's outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TsOutput {
    /// The input for the next period, saturated.
    pub u: f64,
    /// y − zm1.
    pub e1: f64,
    /// eᵀPe.
    pub v: f64,
    /// The estimated z.
    pub z: [f64; MAX_ORDER],
    /// The lumped-disturbance estimate f̂.
    pub f_hat: f64,
}

impl TsOutput {
    /// All finite.
    pub fn is_finite(&self) -> bool {
        self.u.is_finite()
            && self.e1.is_finite()
            && self.v.is_finite()
            && self.f_hat.is_finite()
            && self.z.iter().all(|v| v.is_finite())
    }
}

/// Binomial coefficient C(n, k) as f64 (n ≤ 8).
fn binomial(n: usize, k: usize) -> f64 {
    let mut c = 1.0;
    for i in 0..k {
        c = c * (n - i) as f64 / (i + 1) as f64;
    }
    c
}

/// c of the pattern at ω0 (`c[i]` multiplies z_(i+1); the characteristic polynomial is
/// s^n + `c[n−1]` s^(n−1) + … + `c[0]`).
pub fn reference_coefficients(pattern: Pattern, n: usize, w: f64) -> [f64; MAX_ORDER] {
    let mut c = [0.0; MAX_ORDER];
    match pattern {
        Pattern::Paper => {
            // As reference::companion_coefficients, operation for operation.
            let w2 = w * w;
            c[..4].copy_from_slice(&[4.0 * w2 * w2, 10.0 * w2 * w, 10.0 * w2, 5.0 * w]);
        }
        Pattern::Binomial => {
            for (i, ci) in c.iter_mut().enumerate().take(n) {
                *ci = binomial(n, i) * w.powi((n - i) as i32);
            }
        }
        Pattern::Butterworth => {
            // Multiply out the normalised poles (conjugate pairs as real quadratics), then scale.
            let mut poly = [0.0; MAX_ORDER + 1]; // poly[i]: coefficient of s^i
            poly[0] = 1.0;
            let mut deg = 0;
            let mut mul = |f: &[f64]| {
                let mut out = [0.0; MAX_ORDER + 1];
                for (i, &p) in poly.iter().enumerate().take(deg + 1) {
                    for (k, &q) in f.iter().enumerate() {
                        out[i + k] += p * q;
                    }
                }
                poly = out;
                deg += f.len() - 1;
            };
            for k in 0..n / 2 {
                let theta = std::f64::consts::PI * (2 * k + n + 1) as f64 / (2 * n) as f64;
                mul(&[1.0, -2.0 * theta.cos(), 1.0]);
            }
            if n % 2 == 1 {
                mul(&[1.0, 1.0]);
            }
            for (i, ci) in c.iter_mut().enumerate().take(n) {
                *ci = poly[i] * w.powi((n - i) as i32);
            }
        }
    }
    c
}

/// The unit pattern: c at ω0 = 1.
fn unit_coefficients(pattern: Pattern, n: usize) -> [f64; MAX_ORDER] {
    reference_coefficients(pattern, n, 1.0)
}

/// Solve AᵀP + PA = −Q for the ω0 = 1 companion model with Q = I (as lyapunov::solve_lyapunov,
/// generic in n) and return P = ω0^(n−1) D P1 D and the last row of P1 scaled.
#[allow(clippy::type_complexity)]
fn lyapunov<const N: usize, const NN: usize>(
    beta: &[f64; MAX_ORDER],
    w: f64,
) -> Result<([[f64; MAX_ORDER]; MAX_ORDER], [f64; MAX_ORDER]), String>
where
    Const<NN>: DimMin<Const<NN>, Output = Const<NN>>,
{
    type M<const K: usize> = SMatrix<f64, K, K>;
    let mut a = M::<N>::zeros();
    for i in 0..N - 1 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..N {
        a[(N - 1, j)] = -beta[j];
    }
    let q = M::<N>::from_diagonal(&SVector::<f64, N>::from_element(1.0));
    let at = a.transpose();
    let mut big = M::<NN>::zeros();
    for col in 0..N {
        for row in 0..N {
            let eq = col * N + row;
            for k in 0..N {
                big[(eq, col * N + k)] += at[(row, k)];
                big[(eq, k * N + row)] += a[(k, col)];
            }
        }
    }
    let rhs = SVector::<f64, NN>::from_iterator(q.iter().map(|v| -v));
    let sol = big
        .lu()
        .solve(&rhs)
        .ok_or("the Lyapunov equation is singular (reference model not Hurwitz)")?;
    let p = M::<N>::from_iterator(sol.iter().copied());
    let p1 = 0.5 * (p + p.transpose());
    let residual = (at * p1 + p1 * a + q).amax();
    let scale = q.amax().max(1.0);
    if residual.is_nan() || residual > super::lyapunov::RESIDUAL_TOL * scale {
        return Err(format!("Lyapunov residual {residual:e} too large"));
    }
    if p1.cholesky().is_none() {
        return Err("the Lyapunov solution P is not positive definite".into());
    }
    let d = M::<N>::from_diagonal(&SVector::<f64, N>::from_fn(|i, _| w.powi(-(i as i32))));
    let p = w.powi(N as i32 - 1) * d * p1 * d;
    let mut out = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (i, row) in out.iter_mut().enumerate().take(N) {
        for (j, x) in row.iter_mut().enumerate().take(N) {
            *x = p[(i, j)];
        }
    }
    // B_mᵀP = P1's last row / ω0^i (as the arm's controller writes it out for n = 4).
    let mut pb = [0.0; MAX_ORDER];
    pb[0] = p1[(N - 1, 0)];
    let mut div = w;
    for (i, x) in pb.iter_mut().enumerate().take(N).skip(1) {
        *x = p1[(N - 1, i)] / div;
        div *= w;
    }
    Ok((out, pb))
}

/// Per rule, the observer of `estimator::design_rule` generalised to order N = n + 2.
fn observer<const N: usize, const N1: usize, const N2: usize>(
    a: &[f64; MAX_ORDER],
    b0: f64,
    w: f64,
    h: f64,
    measured: &[(usize, f64)],
) -> Result<RuleObserver, String>
where
    Const<N1>: DimMin<Const<N1>, Output = Const<N1>>,
    Const<N2>: DimMin<Const<N2>, Output = Const<N2>>,
{
    let n = N - 2;
    let scale = |i: usize| w.powi(-(i as i32));
    let mut at = SMatrix::<f64, N, N>::zeros();
    for i in 0..N - 1 {
        at[(i, i + 1)] = w;
    }
    for (k, &ak) in a.iter().enumerate().take(n) {
        // (zeros stay +0.0, as in the arm's observer, which sets only its nonzero entries)
        if ak != 0.0 {
            at[(n - 1, k)] = ak * scale(n - 1) / scale(k);
        }
    }
    at[(n - 1, n)] = scale(n - 1) / scale(n);
    let mut bt = SMatrix::<f64, N, 1>::zeros();
    bt[n - 1] = b0 * scale(n - 1);
    let q = w.powi(2 * N as i32) * h * scale(N - 1) * scale(N - 1);
    // The matrix exponential needs moderate finite entries (an infinite norm would never finish
    // its squarings): a design this far out is refused before it.
    let size = (at * h).amax().max((bt * h).amax()).max(q * h);
    if !(size.is_finite() && size <= 1e3) {
        return Err(format!(
            "the scaled observer model has entries of {size:e} per period (rows too fast for the bandwidth and period)"
        ));
    }
    let (phi, gam, qd) = discretize::<N, N1, N2>(&at, &bt, q, h);
    let mut out = EMPTY_OBSERVER;
    if measured.is_empty() {
        let mut c = SMatrix::<f64, 1, N>::zeros();
        c[0] = 1.0;
        let r = SMatrix::<f64, 1, 1>::new(1.0);
        let gain: SMatrix<f64, N, 1> = kalman_gain(&phi, &qd, &c, &r, "observer")?
            .column(0)
            .into_owned();
        for i in 0..N {
            out.gain[i] = gain[i] / scale(i);
        }
    } else {
        // y and the measured derivatives y^(k) = z[k+1], whose scaled state is z[k+1]·w^−k:
        // variance (noise / w^k)² relative to y's 1 (the scale in which the process noise q
        // gives the observer its bandwidth w).
        let p = measured.len() + 1;
        let mut c = nalgebra::DMatrix::<f64>::zeros(p, N);
        let mut r = nalgebra::DMatrix::<f64>::zeros(p, p);
        c[(0, 0)] = 1.0;
        r[(0, 0)] = 1.0;
        for (i, &(k, relative_noise)) in measured.iter().enumerate() {
            c[(i + 1, k)] = 1.0;
            let v = (relative_noise * scale(k)).powi(2);
            if !v.is_finite() {
                return Err(format!(
                    "the measured derivative {k} has a non-finite variance"
                ));
            }
            r[(i + 1, i + 1)] = v.max(EXACT_VARIANCE);
        }
        let phi_d = nalgebra::DMatrix::from_fn(N, N, |i, k| phi[(i, k)]);
        let qd_d = nalgebra::DMatrix::from_fn(N, N, |i, k| qd[(i, k)]);
        let gain = kalman_gain_dyn(&phi_d, &qd_d, &c, &r)?;
        for i in 0..N {
            out.gain[i] = gain[(i, 0)] / scale(i);
            for m in 0..measured.len() {
                // the innovation of z[k+1] is in physical units: undo its scale too
                let k = measured[m].0;
                out.derivative_gain[m][i] = gain[(i, m + 1)] / scale(i) * scale(k);
            }
        }
    }
    for i in 0..N {
        for k in 0..N {
            out.phi[i][k] = phi[(i, k)] / scale(i) * scale(k);
        }
        out.gamma[i] = gam[i] / scale(i);
    }
    Ok(out)
}

/// [`kalman_gain`] for any number of measurements (the design of an observer with measured
/// derivatives; run once at initialisation): the same doubling algorithm on dynamic matrices.
fn kalman_gain_dyn(
    phi: &nalgebra::DMatrix<f64>,
    qd: &nalgebra::DMatrix<f64>,
    c: &nalgebra::DMatrix<f64>,
    r: &nalgebra::DMatrix<f64>,
) -> Result<nalgebra::DMatrix<f64>, String> {
    let n = phi.nrows();
    let identity = nalgebra::DMatrix::<f64>::identity(n, n);
    let r_inv = r
        .clone()
        .try_inverse()
        .ok_or("observer: singular measurement covariance")?;
    let mut a = phi.transpose();
    let mut g = c.transpose() * r_inv * c;
    let mut h = qd.clone();
    for _ in 0..100 {
        let w = (&identity + &g * &h)
            .try_inverse()
            .ok_or("observer Riccati equation: singular doubling step")?;
        let a_next = &a * &w * &a;
        let g_next = &g + &a * &w * &g * a.transpose();
        let h_next = &h + a.transpose() * &h * &w * &a;
        let change = (&h_next - &h).norm();
        a = a_next;
        g = (&g_next + g_next.transpose()) * 0.5;
        h = (&h_next + h_next.transpose()) * 0.5;
        if !h.iter().all(|x| x.is_finite()) {
            break;
        }
        if change <= 1e-13 * h.norm() {
            let s = c * &h * c.transpose() + r;
            let s_inv = s
                .try_inverse()
                .ok_or("observer: singular innovation covariance")?;
            return Ok(&h * c.transpose() * s_inv);
        }
    }
    Err("observer Riccati equation did not converge (with the measured derivatives)".into())
}

/// The fastest mode |λ| of the companion matrix with last row a (largest root modulus of
/// s^n − a_n s^(n−1) − … − a_1), by the eigenvalues of the companion matrix.
fn fastest_mode(a: &[f64], n: usize) -> f64 {
    if !a.iter().take(n).all(|x| x.is_finite()) {
        return f64::NAN;
    }
    // Roots scaled by sigma = max |a_k|^(1/(n-k)) (a bound of their size, up to 2): the scaled
    // polynomial has coefficients of at most 1, which the QR iteration handles well.
    let sigma = (0..n)
        .map(|k| a[k].abs().powf(1.0 / (n - k) as f64))
        .fold(0.0, f64::max);
    if sigma == 0.0 {
        return 0.0;
    }
    if !sigma.is_finite() {
        return f64::NAN;
    }
    let m = nalgebra::DMatrix::<f64>::from_fn(n, n, |i, j| {
        if i + 1 == j {
            1.0
        } else if i == n - 1 {
            a[j] / sigma.powi((n - j) as i32)
        } else {
            0.0
        }
    });
    if !m.iter().all(|x| x.is_finite()) {
        return f64::NAN;
    }
    // Bounded iterations: no hang on a matrix the QR iteration does not reduce; then the
    // bound 2·sigma of the root moduli (Fujiwara) stands in, erring on the safe side.
    let Some(schur) = nalgebra::Schur::try_new(m, 1e-14, 500) else {
        return 2.0 * sigma;
    };
    let mut fastest = 0.0f64;
    for l in schur.complex_eigenvalues().iter() {
        let r = l.norm();
        if r.is_nan() {
            return f64::NAN;
        }
        fastest = fastest.max(r);
    }
    fastest * sigma
}

fn design_error(key: &str, message: String) -> ModelFileError {
    ModelFileError::new(key, message)
}

/// The identification's filters at period h: the band must lie below the observer bandwidth
/// (f̂ follows the plant there) and be sampled (ω_h h ≤ MAX_BANDWIDTH_PERIOD), the memory must
/// hold at least 10 periods.
fn gain_id_design(id: &InputGainId, wo: f64, h: f64) -> Result<GainIdDesign, ModelFileError> {
    let (wl, wh) = id.band;
    if wh >= wo || wh * h > MAX_BANDWIDTH_PERIOD {
        return Err(design_error(
            "adaptation.input_gain_band",
            format!("the band's upper end {wh} rad/s must lie below estimator_bandwidth = {wo} rad/s and times period = {h} s at most {MAX_BANDWIDTH_PERIOD}"),
        ));
    }
    if id.memory < 10.0 * h {
        return Err(design_error(
            "adaptation.input_gain_memory",
            format!(
                "{} s is shorter than 10 periods ({} s)",
                id.memory,
                10.0 * h
            ),
        ));
    }
    Ok(GainIdDesign {
        range: id.range,
        a_high: 1.0 / (1.0 + wl * h),
        a_low: wh * h / (1.0 + wh * h),
        lambda: (-h / id.memory).exp(),
    })
}

impl TsDesign {
    /// The design of a checked model, or the error naming the key that makes it impossible:
    /// a period the observer or the reference model cannot sample, an observer that does not
    /// converge, a reference model without a Lyapunov function. `period` may differ from the
    /// file's (the FMU's controlPeriod parameter).
    pub fn new(m: &TsModel, period: f64) -> Result<Self, ModelFileError> {
        let n = m.order;
        let rules = m.rules.len();
        if !(1..=MAX_ORDER).contains(&n) || !(1..=MAX_RULES).contains(&rules) {
            return Err(design_error(
                "order",
                format!("order {n} or {rules} rules out of range"),
            ));
        }
        if !(period.is_finite() && period > 0.0) {
            return Err(design_error(
                "period",
                format!("must be finite and > 0, got {period}"),
            ));
        }
        let (w, h) = (m.omega0, period);
        // Sampling: the rule modes, the reference poles and the observer bandwidth against h.
        let limit = MAX_MODE_PERIOD / h;
        for (j, r) in m.rules.iter().enumerate() {
            let f = fastest_mode(&r.a[..n], n);
            if f.is_nan() || f > limit {
                return Err(design_error(
                    "period",
                    format!(
                        "rule[{}] has a mode of about {f:.4e} rad/s, faster than period = {h} s can sample (limit {limit:.4e} rad/s)",
                        j + 1
                    ),
                ));
            }
        }
        let c = reference_coefficients(m.pattern, n, w);
        let beta = unit_coefficients(m.pattern, n);
        // |poles| of the unit pattern: 1 (binomial, Butterworth), up to 2 (paper: 1, 2, √2).
        let unit_fastest = if m.pattern == Pattern::Paper {
            2.0
        } else {
            1.0
        };
        if unit_fastest * w * h > MAX_POLE_PERIOD {
            return Err(design_error(
                "period",
                format!(
                    "the reference model's fastest pole {:.4e} rad/s (omega0 = {w}, pattern {}) times period = {h} s is {:.4} > {MAX_POLE_PERIOD}: sample faster or lower omega0",
                    unit_fastest * w,
                    m.pattern.name(),
                    unit_fastest * w * h
                ),
            ));
        }
        let wo = m.estimator_bandwidth;
        if wo * h > MAX_BANDWIDTH_PERIOD {
            return Err(design_error(
                "period",
                format!(
                    "estimator_bandwidth = {wo} rad/s times period = {h} s is {:.4} > {MAX_BANDWIDTH_PERIOD}: sample faster or lower the bandwidth",
                    wo * h
                ),
            ));
        }
        let (p, pb) = match n {
            1 => lyapunov::<1, 1>(&beta, w),
            2 => lyapunov::<2, 4>(&beta, w),
            3 => lyapunov::<3, 9>(&beta, w),
            4 => lyapunov::<4, 16>(&beta, w),
            5 => lyapunov::<5, 25>(&beta, w),
            6 => lyapunov::<6, 36>(&beta, w),
            7 => lyapunov::<7, 49>(&beta, w),
            _ => lyapunov::<8, 64>(&beta, w),
        }
        .map_err(|e| design_error("reference", e))?;
        let b_hat = m.rules.iter().map(|r| r.b).fold(0.0, f64::max);
        let b0 = m.estimator_input_gain.unwrap_or(b_hat);
        let mut k0 = [[0.0; MAX_ORDER]; MAX_RULES];
        let mut l0 = [0.0; MAX_RULES];
        let mut memberships = [Membership::Gaussian([0.0, 1.0]); MAX_RULES];
        let mut observers = Box::new([EMPTY_OBSERVER; MAX_RULES]);
        // The measured derivatives: (k, noise relative to y's), their orders and exactness.
        let mut measured = [(0usize, 0.0f64); MAX_ORDER];
        let mut measured_order = [0usize; MAX_ORDER];
        let mut measured_exact = [false; MAX_ORDER];
        let count = m.measured.len();
        if count > 0 {
            let y_noise = m.y_noise.unwrap_or(f64::NAN);
            if count >= n
                || !(y_noise.is_finite() && y_noise > 0.0)
                || m.measured.iter().any(|d| !(1..n).contains(&d.order))
            {
                return Err(design_error(
                    "measurements",
                    format!("{count} measured derivatives of a plant of order {n}, y_noise {y_noise}: not a checked declaration"),
                ));
            }
            for (i, d) in m.measured.iter().enumerate() {
                measured[i] = (d.order, d.noise / y_noise);
                measured_order[i] = d.order;
                measured_exact[i] = d.noise == 0.0;
            }
        }
        let measured_list = &measured[..count];
        for (j, r) in m.rules.iter().enumerate() {
            for i in 0..n {
                k0[j][i] = (r.a[i] + c[i]) / r.b;
            }
            l0[j] = 1.0 / r.b;
            memberships[j] = r.membership;
            observers[j] = match n {
                1 => observer::<3, 4, 6>(&r.a, b0, wo, h, measured_list),
                2 => observer::<4, 5, 8>(&r.a, b0, wo, h, measured_list),
                3 => observer::<5, 6, 10>(&r.a, b0, wo, h, measured_list),
                4 => observer::<6, 7, 12>(&r.a, b0, wo, h, measured_list),
                5 => observer::<7, 8, 14>(&r.a, b0, wo, h, measured_list),
                6 => observer::<8, 9, 16>(&r.a, b0, wo, h, measured_list),
                7 => observer::<9, 10, 18>(&r.a, b0, wo, h, measured_list),
                _ => observer::<10, 11, 20>(&r.a, b0, wo, h, measured_list),
            }
            .map_err(|e| {
                design_error(
                    if count > 0 {
                        "measurements"
                    } else {
                        "estimator_bandwidth"
                    },
                    format!("rule[{}]: {e} (bandwidth {wo} rad/s, period {h} s)", j + 1),
                )
            })?;
            let finite = observers[j]
                .phi
                .iter()
                .flatten()
                .chain(&observers[j].gamma)
                .chain(&observers[j].gain)
                .chain(observers[j].derivative_gain.iter().flatten())
                .all(|x| x.is_finite());
            if !finite {
                return Err(design_error(
                    "estimator_bandwidth",
                    format!("rule[{}]: the observer design is not finite", j + 1),
                ));
            }
        }
        let gain_id = match m.input_gain_id {
            None => None,
            Some(id) => Some(gain_id_design(&id, wo, h)?),
        };
        let w2 = w.powi(-2);
        let mut gamma_phi = [0.0; MAX_ORDER];
        gamma_phi[0] = 1.0;
        for i in 1..n {
            gamma_phi[i] = if i == 1 { w2 } else { gamma_phi[i - 1] * w2 };
        }
        let gamma_r = if n == 1 { w2 } else { gamma_phi[n - 1] * w2 };
        let design = Self {
            n,
            rules,
            memberships,
            range: m.premise_range,
            c,
            p,
            pb,
            k0,
            l0,
            b_hat,
            b0,
            gamma_phi,
            gamma_r,
            observers,
            measured: count,
            measured_order,
            measured_exact,
            gain_id,
            period: h,
            omega0: w,
        };
        let all_finite = design
            .c
            .iter()
            .chain(design.pb.iter())
            .chain(design.p.iter().flatten())
            .chain(design.k0.iter().flatten())
            .chain(&design.l0)
            .all(|x| x.is_finite());
        if !all_finite {
            return Err(design_error(
                "reference",
                "the design has non-finite gains (omega0 or the rule rows too large)".into(),
            ));
        }
        Ok(design)
    }

    /// Rule weights m_j(y): the memberships at y limited to premise_range, normalised.
    #[inline]
    pub fn weights(&self, y: f64) -> [f64; MAX_RULES] {
        let p = y.clamp(self.range.0, self.range.1);
        let mut mu = [0.0; MAX_RULES];
        for (m, memb) in mu.iter_mut().zip(&self.memberships).take(self.rules) {
            *m = controller_membership(memb, p);
        }
        let sum: f64 = mu.iter().take(self.rules).sum();
        let mut out = [0.0; MAX_RULES];
        if sum > 0.0 {
            for (o, m) in out.iter_mut().zip(mu).take(self.rules) {
                *o = m / sum;
            }
        } else {
            // NaN input (or no rule active outside the checked range): propagate NaN.
            out.iter_mut().take(self.rules).for_each(|o| *o = f64::NAN);
        }
        out
    }

    /// The adaptive law's γ for γ̄.
    pub fn gamma(&self, gamma_bar: f64) -> f64 {
        gamma_bar * self.omega0.powi(self.n as i32 + 1) / self.b_hat
    }

    /// eᵀPe.
    #[inline]
    pub fn tracking_energy(&self, e: &[f64; MAX_ORDER]) -> f64 {
        let mut v = 0.0;
        for i in 0..self.n {
            for j in 0..self.n {
                v += e[i] * self.p[i][j] * e[j];
            }
        }
        v
    }

    /// The observer error poles |ln λ|/h of rule j (for tests).
    pub fn observer_poles(&self, j: usize) -> Vec<f64> {
        let nx = self.n + 2;
        let o = &self.observers[j.min(MAX_RULES - 1)];
        let phi = nalgebra::DMatrix::from_fn(nx, nx, |i, k| o.phi[i][k]);
        let m = nalgebra::DMatrix::from_fn(nx, 1, |i, _| o.gain[i]);
        let mut c = nalgebra::DMatrix::zeros(1, nx);
        c[0] = 1.0;
        let closed = (nalgebra::DMatrix::identity(nx, nx) - m * c) * phi;
        closed
            .complex_eigenvalues()
            .iter()
            .map(|l| l.ln().norm() / self.period)
            .collect()
    }
}

/// μ(p) as the controller evaluates it: the definitions of docs/ts-model.md; a triangle's or
/// trapezoid's sloped side is computed from the end of smaller magnitude (exact when that end
/// is 0, as the arm's LFM triangles compute it).
#[inline]
fn controller_membership(m: &Membership, p: f64) -> f64 {
    match *m {
        Membership::Triangular([l, c, r]) => side_shape(l, c, c, r, p),
        Membership::Trapezoidal([a, b, c, d]) => side_shape(a, b, c, d, p),
        other => other.value(p),
    }
}

#[inline]
fn side_shape(rise: f64, top_lo: f64, top_hi: f64, fall: f64, p: f64) -> f64 {
    if p < top_lo {
        if rise == f64::NEG_INFINITY {
            1.0
        } else if p <= rise {
            0.0
        } else {
            side(p, rise, top_lo)
        }
    } else if p > top_hi {
        if fall == f64::INFINITY {
            1.0
        } else if p >= fall {
            0.0
        } else {
            side(p, fall, top_hi)
        }
    } else {
        1.0
    }
}

/// μ on the side from `foot` (0) to `top` (1), p strictly between them.
#[inline]
fn side(p: f64, foot: f64, top: f64) -> f64 {
    if top.abs() < foot.abs() {
        1.0 - (p - top).abs() / (top - foot).abs()
    } else {
        (p - foot).abs() / (top - foot).abs()
    }
}

/// A generated controller: its design, its tuning and the state of the run.
#[derive(Clone, Debug)]
pub struct TsMrac {
    design: std::sync::Arc<TsDesign>,
    tuning: TsTuning,
    gamma: f64,
    /// The state of the run (public so the FMI layer can save and restore it).
    pub state: TsState,
}

impl TsMrac {
    /// A controller of `design` with `tuning`, before its first sample.
    pub fn new(design: std::sync::Arc<TsDesign>, tuning: TsTuning) -> Result<Self, String> {
        tuning.validate()?;
        let state = TsState::initial(&design);
        let gamma = design.gamma(tuning.gamma_bar);
        Ok(Self {
            design,
            tuning,
            gamma,
            state,
        })
    }

    /// The design.
    pub fn design(&self) -> &TsDesign {
        &self.design
    }

    /// Change the tuning mid-run.
    pub fn retune(&mut self, tuning: TsTuning) -> Result<(), String> {
        tuning.validate()?;
        self.gamma = self.design.gamma(tuning.gamma_bar);
        self.tuning = tuning;
        Ok(())
    }

    /// The outputs before the first sample: the reference model and estimate the first sample
    /// would start from, zero input.
    pub fn initial_output(&self, y: f64, yd: &[f64; MAX_ORDER + 1]) -> (TsState, TsOutput) {
        self.initial_output_measured(y, &[0.0; MAX_ORDER], yd)
    }

    /// [`Self::initial_output`] with the measured derivatives `dy` (`dy[k]` = y^(k) for the
    /// declared k; the others are not read): zHat starts at them.
    pub fn initial_output_measured(
        &self,
        y: f64,
        dy: &[f64; MAX_ORDER],
        yd: &[f64; MAX_ORDER + 1],
    ) -> (TsState, TsOutput) {
        let d = &*self.design;
        let mut s = self.state;
        let mut z = [0.0; MAX_ORDER];
        z[0] = y;
        for &k in d.measured_order.iter().take(d.measured) {
            z[k] = dy[k];
        }
        let mut e = [0.0; MAX_ORDER];
        for i in 0..d.n {
            s.xm[i] = yd[i];
            e[i] = z[i] - s.xm[i];
        }
        let out = TsOutput {
            u: 0.0,
            e1: e[0],
            v: d.tracking_energy(&e),
            z,
            f_hat: 0.0,
        };
        (s, out)
    }

    /// One sample at period h (the design period): y the measured output, yd the reference and
    /// its n derivatives. The first sample primes the observer at [y, 0, …] and the reference
    /// model on the trajectory.
    pub fn step(&mut self, y: f64, yd: &[f64; MAX_ORDER + 1], h: f64) -> TsOutput {
        self.step_measured(y, &[0.0; MAX_ORDER], yd, h)
    }

    /// [`Self::step`] with the measured derivatives `dy` (`dy[k]` = y^(k), read for the declared
    /// k only): the observer corrects with them as well, weighted by their declared noise; an
    /// exact one (noise 0) is the estimate of its z. The first sample primes the observer at them.
    /// With none declared this is [`Self::step`], operation for operation.
    pub fn step_measured(
        &mut self,
        y: f64,
        dy: &[f64; MAX_ORDER],
        yd: &[f64; MAX_ORDER + 1],
        h: f64,
    ) -> TsOutput {
        let d = &*self.design;
        let n = d.n;
        let st = self.state;
        let mut next = st;
        let mut r = yd[n];
        for i in 0..n {
            r += d.c[i] * yd[i];
        }
        let m = d.weights(y);
        let mut z = [0.0; MAX_ORDER];
        z[0] = y;
        if !st.started {
            next.xm = [0.0; MAX_ORDER];
            next.xm[..n].copy_from_slice(&yd[..n]);
            next.xi = [0.0; MAX_ESO];
            next.xi[0] = y;
            for &k in d.measured_order.iter().take(d.measured) {
                next.xi[k] = dy[k];
                z[k] = dy[k];
            }
            next.started = true;
        } else {
            next.xm = advance_foh(&d.c, n, &st.xm, st.r_prev, r, h);
            // with the input gain identified, the observer's b0 is β b0
            let u_obs = if d.gain_id.is_some() {
                st.u_prev * st.gid[0]
            } else {
                st.u_prev
            };
            next.xi = eso_update(d, &st.xi, u_obs, y, dy, &m);
            z[1..n].copy_from_slice(&next.xi[1..n]);
            if let (Some(g), true) = (&d.gain_id, self.tuning.adaptive) {
                next.gid =
                    identify_gain(g, &st.gid, next.xi[n], st.u_prev, d.b0, self.tuning.u_max);
            }
        }
        let f_hat = next.xi[n];
        let mut e = [0.0; MAX_ORDER];
        for i in 0..n {
            e[i] = z[i] - next.xm[i];
        }
        let mut u_free = 0.0;
        for j in 0..d.rules {
            let kz: f64 = (0..n).map(|i| next.k[j][i] * z[i]).sum();
            u_free += m[j] * (next.l[j] * r - kz);
        }
        if self.tuning.disturbance_compensation {
            u_free -= f_hat / d.b0;
        }
        if d.gain_id.is_some() {
            // the matching gains of b_true = β b_j are the file's over β
            u_free /= next.gid[0];
        }
        let u_max = self.tuning.u_max;
        let u = u_free.clamp(-u_max, u_max);
        if self.tuning.adaptive && u_free.abs() <= u_max {
            let s: f64 = (0..n).map(|i| d.pb[i] * e[i]).sum();
            let nu = {
                let zz: f64 = (0..n).map(|i| d.gamma_phi[i] * z[i] * z[i]).sum();
                1.0 + zz + d.gamma_r * r * r
            };
            let sigma = self.tuning.sigma;
            for j in 0..d.rules {
                let g = self.gamma * m[j] * s / nu;
                for i in 0..n {
                    let rate = g * d.gamma_phi[i] * z[i] - sigma * (next.k[j][i] - d.k0[j][i]);
                    next.k[j][i] += h * rate;
                }
                let rate = -g * d.gamma_r * r - sigma * (next.l[j] - d.l0[j]);
                next.l[j] += h * rate;
            }
        }
        next.u_prev = u;
        next.r_prev = r;
        self.state = next;
        TsOutput {
            u,
            e1: e[0],
            v: d.tracking_energy(&e),
            z,
            f_hat,
        }
    }
}

/// One sample of the input-gain identification: w = f̂ + β b0 u_prev is the observer's estimate
/// of b u_prev plus what the rules' a·z misses; in the band both sides are band-passed, and with
/// exponential forgetting and a prior at the file's b0, b̂ = (Σ w u + p b0)/(Σ u u + p),
/// β = b̂/b0 clipped to the declared range.
#[inline]
fn identify_gain(
    g: &GainIdDesign,
    s: &[f64; GID_WORDS],
    f_hat: f64,
    u: f64,
    b0: f64,
    u_max: f64,
) -> [f64; GID_WORDS] {
    let [beta, hw, hu, lw, lu, pw, pu, swu, suu] = *s;
    let w = f_hat + beta * b0 * u;
    let hw = g.a_high * (hw + w - pw);
    let hu = g.a_high * (hu + u - pu);
    let lw = lw + g.a_low * (hw - lw);
    let lu = lu + g.a_low * (hu - lu);
    let swu = g.lambda * swu + lw * lu;
    let suu = g.lambda * suu + lu * lu;
    let prior = GID_PRIOR * u_max * u_max;
    let b_hat = (swu + prior * b0) / (suu + prior);
    let beta = (b_hat / b0).clamp(g.range.0, g.range.1);
    [beta, hw, hu, lw, lu, w, u, swu, suu]
}

/// One blended observer sample (as estimator::Eso::update, generic in the order), with the
/// measured derivatives: the blended gains of y and of each derivative times its innovation; an
/// exact derivative is then its own estimate. Without measured derivatives (`d.measured == 0`)
/// their loops are empty and the arithmetic is the y-only observer's, operation for operation.
#[inline]
fn eso_update(
    d: &TsDesign,
    xi: &[f64; MAX_ESO],
    u: f64,
    y: f64,
    dy: &[f64; MAX_ORDER],
    m: &[f64; MAX_RULES],
) -> [f64; MAX_ESO] {
    let nx = d.n + 2;
    let nm = d.measured;
    let mut pred = [0.0; MAX_ESO];
    let mut gain = [0.0; MAX_ESO];
    let mut dgain = [[0.0; MAX_ESO]; MAX_ORDER];
    for (rule, &w) in d.observers.iter().zip(m).take(d.rules) {
        if w == 0.0 {
            continue;
        }
        for i in 0..nx {
            let row = &rule.phi[i];
            let mut s = rule.gamma[i] * u;
            for k in 0..nx {
                s += row[k] * xi[k];
            }
            pred[i] += w * s;
            gain[i] += w * rule.gain[i];
            for c in 0..nm {
                dgain[c][i] += w * rule.derivative_gain[c][i];
            }
        }
    }
    let innovation = y - pred[0];
    let mut out = pred;
    for i in 0..nx {
        out[i] += gain[i] * innovation;
    }
    for c in 0..nm {
        let k = d.measured_order[c];
        let innovation = dy[k] - pred[k];
        for i in 0..nx {
            out[i] += dgain[c][i] * innovation;
        }
    }
    for c in 0..nm {
        if d.measured_exact[c] {
            let k = d.measured_order[c];
            out[k] = dy[k];
        }
    }
    out
}

#[inline]
fn rhs(c: &[f64; MAX_ORDER], n: usize, x: &[f64; MAX_ORDER], r: f64) -> [f64; MAX_ORDER] {
    let mut out = [0.0; MAX_ORDER];
    out[..n - 1].copy_from_slice(&x[1..n]);
    let mut last = r;
    for i in 0..n {
        last -= c[i] * x[i];
    }
    out[n - 1] = last;
    out
}

/// RK4 over h with r linear from r0 to r1 (as reference::advance_foh, generic in n).
#[inline]
fn advance_foh(
    c: &[f64; MAX_ORDER],
    n: usize,
    x: &[f64; MAX_ORDER],
    r0: f64,
    r1: f64,
    h: f64,
) -> [f64; MAX_ORDER] {
    let at = |s: f64, k: &[f64; MAX_ORDER]| {
        let mut o = *x;
        for i in 0..n {
            o[i] = x[i] + s * k[i];
        }
        o
    };
    let r_mid = 0.5 * (r0 + r1);
    let k1 = rhs(c, n, x, r0);
    let k2 = rhs(c, n, &at(0.5 * h, &k1), r_mid);
    let k3 = rhs(c, n, &at(0.5 * h, &k2), r_mid);
    let k4 = rhs(c, n, &at(h, &k3), r1);
    let mut out = *x;
    for i in 0..n {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ts_model::parse;
    use crate::control::{Controller, ControllerConfig, Estimator, FuzzyModel, Trajectory};
    use crate::plant::{advance, FlexibleJointParams};

    const LFM: &str = include_str!("../../examples/ts/flexible_joint_lfm.toml");

    /// The arm's controller in the configuration the LFM file describes.
    fn arm_controller() -> Controller {
        Controller::new(ControllerConfig {
            fuzzy_model: FuzzyModel::Lfm,
            estimator: Estimator::Eso,
            startup_time: 0.0,
            ..ControllerConfig::default()
        })
        .unwrap()
    }

    #[test]
    fn the_lfm_file_reproduces_the_arm_controller_bit_for_bit() {
        let model = parse(LFM, true).unwrap();
        let design = std::sync::Arc::new(TsDesign::new(&model, model.period).unwrap());
        let mut gen = TsMrac::new(design, TsTuning::from_model(&model)).unwrap();
        let mut arm = arm_controller();
        let (k0, l0) = arm.initial_gains();
        for j in 0..3 {
            assert_eq!(gen.state.k[j][..4], k0[j], "K{j}(0)");
            assert_eq!(gen.state.l[j], l0[j]);
        }
        assert_eq!(gen.design().c[..4], arm.reference_coefficients());
        assert_eq!(gen.design().pb[..4], arm.error_weight());
        let plant = FlexibleJointParams::default();
        let qd = Trajectory::Sine {
            amp: 0.5,
            freq: 1.0,
        };
        let h = 1e-3;
        let mut x = [0.0; 4];
        for k in 0..3000 {
            let t = k as f64 * h;
            let q = qd.sample(t);
            let mut yd = [0.0; MAX_ORDER + 1];
            yd[..5].copy_from_slice(&q);
            let a = arm.step(&[x[0], 0.0, 0.0, 0.0], &q, h);
            let g = gen.step(x[0], &yd, h);
            assert_eq!(
                a.u.to_bits(),
                g.u.to_bits(),
                "u at sample {k}: {} vs {}",
                a.u,
                g.u
            );
            assert_eq!(a.v.to_bits(), g.v.to_bits(), "V at sample {k}");
            assert_eq!(a.f_hat.to_bits(), g.f_hat.to_bits(), "fHat at sample {k}");
            for i in 0..4 {
                assert_eq!(a.z[i].to_bits(), g.z[i].to_bits(), "z{i} at sample {k}");
                assert_eq!(arm.state().xm[i].to_bits(), gen.state.xm[i].to_bits());
                for j in 0..3 {
                    assert_eq!(arm.state().k[j][i].to_bits(), gen.state.k[j][i].to_bits());
                }
            }
            x = advance(&plant, t, &x, a.u, h, h);
        }
        assert!((x[0] - qd.sample(3.0)[0]).abs() < 0.05, "tracks: {}", x[0]);
    }
}

#[cfg(test)]
mod measured_tests {
    use super::*;
    use crate::control::ts_model::parse;

    const MOTOR: &str = include_str!("../../examples/ts/motor_pendulum.toml");

    /// The motor pendulum's controller without its identification of the input gain, plus `extra`.
    fn controller(extra: &str) -> TsMrac {
        let motor: String = MOTOR
            .lines()
            .filter(|l| !l.starts_with("input_gain_"))
            .map(|l| format!("{l}\n"))
            .collect();
        let model = parse(&format!("{motor}\n{extra}"), true).unwrap();
        assert!(model.input_gain_id.is_none());
        let design = std::sync::Arc::new(TsDesign::new(&model, model.period).unwrap());
        TsMrac::new(design, TsTuning::from_model(&model)).unwrap()
    }

    /// The closed loop of a linear third-order plant (the first rule's row, forward Euler at
    /// h/10) from q = 0.1: (y, y', y'') at each sample and the controller's outputs.
    fn run(c: &mut TsMrac, samples: usize, exact_velocity: bool) -> Vec<([f64; 3], TsOutput)> {
        let (a, b) = (
            [-49050.0, -5590.716666666666, -1000.3333333333334],
            20833.333333333332,
        );
        let h = c.design().period;
        let mut x = [0.1, 0.0, 0.0];
        let mut out = Vec::new();
        for _ in 0..samples {
            let mut dy = [0.0; MAX_ORDER];
            dy[1] = if exact_velocity { x[1] } else { 0.0 };
            let o = c.step_measured(x[0], &dy, &[0.0; MAX_ORDER + 1], h);
            out.push((x, o));
            let u = o.u;
            for _ in 0..10 {
                let d = [x[1], x[2], a[0] * x[0] + a[1] * x[1] + a[2] * x[2] + b * u];
                for i in 0..3 {
                    x[i] += h / 10.0 * d[i];
                }
            }
        }
        out
    }

    #[test]
    fn an_exact_derivative_is_its_own_estimate() {
        let mut c = controller(
            "[measurements]\ny_noise = 1e-5\nderivatives = [{ order = 1, noise = 0 }]\n",
        );
        assert_eq!(c.design().measured, 1);
        for (k, (x, o)) in run(&mut c, 500, true).into_iter().enumerate() {
            assert_eq!(o.z[1].to_bits(), x[1].to_bits(), "sample {k}");
            assert!(o.is_finite());
        }
    }

    #[test]
    fn a_noise_of_y_alone_changes_nothing() {
        let plain = controller("");
        let with = controller("[measurements]\ny_noise = 1e-5\n");
        assert_eq!(with.design().measured, 0);
        assert_eq!(plain.design(), with.design());
    }

    #[test]
    fn the_velocity_measured_makes_the_velocity_estimate_better() {
        // the same loop, velocity measured with a small noise (declared) or not at all: the
        // estimate of the velocity is closer to the plant's over the transient
        let mut plain = controller("");
        let mut tacho = controller(
            "[measurements]\ny_noise = 1e-5\nderivatives = [{ order = 1, noise = 1e-4 }]\n",
        );
        let err = |runs: Vec<([f64; 3], TsOutput)>| {
            runs.iter()
                .skip(1)
                .map(|(x, o)| (o.z[1] - x[1]).abs())
                .fold(0.0, f64::max)
        };
        let e_plain = err(run(&mut plain, 2000, false));
        let e_tacho = err(run(&mut tacho, 2000, true));
        assert!(e_tacho < 0.05 * e_plain, "{e_tacho} vs {e_plain}");
    }
}

#[cfg(test)]
mod pattern_tests {
    use super::*;

    /// The characteristic polynomial at each pole of the pattern (independent formulas).
    #[test]
    fn reference_patterns_place_their_poles() {
        let w = 3.0;
        for n in 1..=MAX_ORDER {
            for (pattern, poles) in [
                (Pattern::Binomial, vec![(-w, 0.0); n]),
                (
                    Pattern::Butterworth,
                    (0..n)
                        .map(|k| {
                            let t = std::f64::consts::PI * (2 * k + n + 1) as f64 / (2 * n) as f64;
                            (w * t.cos(), w * t.sin())
                        })
                        .collect(),
                ),
            ] {
                let c = reference_coefficients(pattern, n, w);
                for (re, im) in poles {
                    // p(s) = s^n + c[n-1] s^(n-1) + ... + c[0], complex Horner
                    let (mut pr, mut pi) = (1.0, 0.0);
                    for i in (0..n).rev() {
                        let (a, b) = (pr * re - pi * im + c[i], pr * im + pi * re);
                        pr = a;
                        pi = b;
                    }
                    let size = w.powi(n as i32);
                    assert!(
                        pr.hypot(pi) < 1e-9 * size,
                        "{pattern:?} n = {n}: |p| = {}",
                        pr.hypot(pi)
                    );
                }
            }
        }
    }

    #[test]
    fn fastest_mode_of_known_polynomials() {
        // s^2 + 0.1 s + 100: |s| = 10
        assert!((fastest_mode(&[-100.0, -0.1], 2) - 10.0).abs() < 1e-9);
        // s^3 - 8 = 0 (a = [8, 0, 0]): |s| = 2
        assert!((fastest_mode(&[8.0, 0.0, 0.0], 3) - 2.0).abs() < 1e-9);
        assert!(fastest_mode(&[f64::INFINITY], 1).is_nan());
    }
}
