//! The steady-state Kalman gain both observers need (the ESO of §7 and the joint-side observers
//! of §7b): the filter Riccati equation solved by the structure-preserving doubling algorithm,
//! which converges quadratically where the plain recursion can need 10⁵ steps.

use nalgebra::SMatrix;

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
