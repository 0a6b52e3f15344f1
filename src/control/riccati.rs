//! The design steps both observers share (the ESO of §7 and the joint-side observers of §7b):
//! zero-order-hold and Van Loan discretisation of a chain driven by noise on its last state, and
//! the steady-state Kalman gain, the filter Riccati equation solved by the structure-preserving
//! doubling algorithm, which converges quadratically where the plain recursion can need 10⁵ steps.

use nalgebra::{Const, DimMin, SMatrix};

/// Zero-order hold of ẋ = Ax + Bu over h, exp([[A, B], [0, 0]] h), and the Van Loan process
/// covariance Qd = Φ·E12 of exp([[−A, GqGᵀ], [0, Aᵀ]] h) for white noise of density q on the last
/// state. `N1` = N + 1 and `N2` = 2N (the augmented sizes; stable Rust cannot compute them).
pub fn discretize<const N: usize, const N1: usize, const N2: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, 1>,
    q: f64,
    h: f64,
) -> (SMatrix<f64, N, N>, SMatrix<f64, N, 1>, SMatrix<f64, N, N>)
where
    Const<N1>: DimMin<Const<N1>, Output = Const<N1>>,
    Const<N2>: DimMin<Const<N2>, Output = Const<N2>>,
{
    let mut aug = SMatrix::<f64, N1, N1>::zeros();
    aug.fixed_view_mut::<N, N>(0, 0).copy_from(&(a * h));
    aug.fixed_view_mut::<N, 1>(0, N).copy_from(&(b * h));
    let e = aug.exp();
    let phi: SMatrix<f64, N, N> = e.fixed_view::<N, N>(0, 0).into_owned();
    let gam: SMatrix<f64, N, 1> = e.fixed_view::<N, 1>(0, N).into_owned();

    let mut vl = SMatrix::<f64, N2, N2>::zeros();
    vl.fixed_view_mut::<N, N>(0, 0).copy_from(&(-a * h));
    vl[(N - 1, 2 * N - 1)] = q * h;
    vl.fixed_view_mut::<N, N>(N, N)
        .copy_from(&(a.transpose() * h));
    let ev = vl.exp();
    let qd_raw: SMatrix<f64, N, N> = phi * ev.fixed_view::<N, N>(0, N).into_owned();
    (phi, gam, (qd_raw + qd_raw.transpose()) * 0.5)
}

/// Doubling steps allowed: hitting this means the design has no stabilising solution (a dozen
/// suffice for sane designs).
const MAX_DOUBLING_STEPS: usize = 100;

/// Current-estimator Kalman gain M = PCᵀ(CPCᵀ + R)⁻¹ for ξ' = Φξ + w (cov Qd), y = Cξ + v
/// (cov R), P the predictor covariance: the dual of the control Riccati equation with A = Φᵀ,
/// B = Cᵀ. `what` names the design in the errors.
pub fn kalman_gain<const N: usize, const P: usize>(
    phi: &SMatrix<f64, N, N>,
    qd: &SMatrix<f64, N, N>,
    c: &SMatrix<f64, P, N>,
    r: &SMatrix<f64, P, P>,
    what: &str,
) -> Result<SMatrix<f64, N, P>, String> {
    let identity = SMatrix::<f64, N, N>::identity();
    let r_inv = r
        .try_inverse()
        .ok_or_else(|| format!("{what}: singular measurement covariance"))?;
    let mut a = phi.transpose();
    let mut g = c.transpose() * r_inv * c;
    let mut h = *qd;
    for _ in 0..MAX_DOUBLING_STEPS {
        let w = (identity + g * h)
            .try_inverse()
            .ok_or_else(|| format!("{what} Riccati equation: singular doubling step"))?;
        let a_next = a * w * a;
        let g_next = g + a * w * g * a.transpose();
        let h_next = h + a.transpose() * h * w * a;
        let change = (h_next - h).norm();
        a = a_next;
        g = (g_next + g_next.transpose()) * 0.5;
        h = (h_next + h_next.transpose()) * 0.5;
        if !h.iter().all(|x| x.is_finite()) {
            break;
        }
        if change <= 1e-13 * h.norm() {
            let s = c * h * c.transpose() + r;
            let s_inv = s
                .try_inverse()
                .ok_or_else(|| format!("{what}: singular innovation covariance"))?;
            return Ok(h * c.transpose() * s_inv);
        }
    }
    Err(format!(
        "{what} Riccati equation did not converge: check the observer bandwidth against controlPeriod and the nominal plant"
    ))
}
