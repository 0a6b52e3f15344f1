//! P from the Lyapunov equation. It is solved once for the ω0 = 1 reference model and rescaled,
//! because at ω0 = 20 the components of z differ by ~10⁴ and a direct solve loses accuracy
//! (docs/formulation.md §5). With D = diag(1, ω0⁻¹, ω0⁻², ω0⁻³), A_m(ω0) = ω0·D⁻¹A_1D, so
//! P = ω0³·D P1 D solves A_mᵀP + PA_m = −ω0⁴·D Q1 D.

use super::reference::companion_coefficients;
use nalgebra::{SMatrix, SVector};

/// 4×4 matrix of the reference model dimension.
pub type Mat4 = SMatrix<f64, 4, 4>;

/// Largest accepted residual of the solved equation, relative to max(1, max|Q1|).
pub const RESIDUAL_TOL: f64 = 1e-10;

/// Companion matrix with last row −c.
pub fn companion_matrix(c: &[f64; 4]) -> Mat4 {
    let mut a = Mat4::zeros();
    for i in 0..3 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..4 {
        a[(3, j)] = -c[j];
    }
    a
}

/// Solve AᵀP + PA = −Q through the 16×16 Kronecker system, symmetrise, and reject the result if
/// the residual exceeds [`RESIDUAL_TOL`] (A not Hurwitz or ill-conditioned).
pub fn solve_lyapunov(a: &Mat4, q: &Mat4) -> Result<Mat4, String> {
    let at = a.transpose();
    let mut big = SMatrix::<f64, 16, 16>::zeros();
    // Column-major vec: vec(AᵀP) = (I ⊗ Aᵀ) vec P and vec(PA) = (Aᵀ ⊗ I) vec P.
    for col in 0..4 {
        for row in 0..4 {
            let eq = col * 4 + row;
            for k in 0..4 {
                big[(eq, col * 4 + k)] += at[(row, k)];
                big[(eq, k * 4 + row)] += a[(k, col)];
            }
        }
    }
    let rhs = SVector::<f64, 16>::from_iterator(q.iter().map(|v| -v));
    let sol = big
        .lu()
        .solve(&rhs)
        .ok_or_else(|| "Lyapunov equation is singular (reference model not Hurwitz)".to_string())?;
    let p = Mat4::from_iterator(sol.iter().copied());
    let p = 0.5 * (p + p.transpose());
    let residual = (at * p + p * a + q).amax();
    let scale = q.amax().max(1.0);
    if residual.is_nan() || residual > RESIDUAL_TOL * scale {
        return Err(format!(
            "Lyapunov residual {residual:e} exceeds {RESIDUAL_TOL:e}"
        ));
    }
    if p.cholesky().is_none() {
        return Err("Lyapunov solution P is not positive definite".to_string());
    }
    Ok(p)
}

/// P1 for the ω0 = 1 reference model (Eq. 39) with Q1 = diag(q1_diag).
pub fn unit_solution(q1_diag: &[f64; 4]) -> Result<Mat4, String> {
    let a1 = companion_matrix(&companion_coefficients(1.0));
    let q1 = Mat4::from_diagonal(&SVector::<f64, 4>::from_column_slice(q1_diag));
    solve_lyapunov(&a1, &q1)
}

/// P = ω0³·D P1 D for the scaled reference model.
pub fn scaled_solution(p1: &Mat4, omega0: f64) -> Mat4 {
    let d = Mat4::from_diagonal(&SVector::<f64, 4>::from_fn(|i, _| omega0.powi(-(i as i32))));
    omega0.powi(3) * d * p1 * d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_solution_is_symmetric_positive_definite_with_small_residual() {
        let q1d = [1.0, 2.0, 0.5, 3.0];
        let p1 = unit_solution(&q1d).expect("solvable");
        let a1 = companion_matrix(&companion_coefficients(1.0));
        let q1 = Mat4::from_diagonal(&SVector::<f64, 4>::from_column_slice(&q1d));
        assert!((a1.transpose() * p1 + p1 * a1 + q1).amax() < 1e-10);
        assert_eq!(p1, p1.transpose());
        let eig = p1.symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "eigenvalues {eig}");
    }

    #[test]
    fn scaled_solution_solves_the_scaled_equation() {
        let w = 20.0;
        let p1 = unit_solution(&[1.0; 4]).expect("solvable");
        let p = scaled_solution(&p1, w);
        let am = companion_matrix(&companion_coefficients(w));
        let d = Mat4::from_diagonal(&SVector::<f64, 4>::from_fn(|i, _| w.powi(-(i as i32))));
        let q = w.powi(4) * d * d;
        let res = am.transpose() * p + p * am + q;
        // Entry (i, j) of each term scales like ω0^(4−i−j): compare relative to that.
        for i in 0..4 {
            for j in 0..4 {
                let size = w.powi(4 - i as i32 - j as i32);
                assert!(
                    res[(i, j)].abs() <= 1e-10 * size,
                    "({i},{j}): {}",
                    res[(i, j)]
                );
            }
        }
    }

    #[test]
    fn non_hurwitz_matrix_is_rejected() {
        let a = companion_matrix(&[-1.0, 0.0, 0.0, 0.0]);
        assert!(solve_lyapunov(&a, &Mat4::identity()).is_err());
    }
}
