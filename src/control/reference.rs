//! Reference model ẋ_m = A_m x_m + B_m r in companion form with the paper's coefficient pattern
//! scaled by ω0 (docs/formulation.md §5, D4): poles at ω0·{−1, −2, −1 ± j}.

/// Companion coefficients c = [4ω0⁴, 10ω0³, 10ω0², 5ω0]: A_m's last row is −c.
pub fn companion_coefficients(omega0: f64) -> [f64; 4] {
    let w2 = omega0 * omega0;
    [4.0 * w2 * w2, 10.0 * w2 * omega0, 10.0 * w2, 5.0 * omega0]
}

/// r = qd⁗ + c·[qd, qd', qd'', qd''']: with this input a model started on the trajectory stays
/// on it, since then ẋ_m4 = −c·x_m + r = qd⁗ exactly.
#[inline]
pub fn reference_input(c: &[f64; 4], qd: &[f64; 5]) -> f64 {
    qd[4] + c[0] * qd[0] + c[1] * qd[1] + c[2] * qd[2] + c[3] * qd[3]
}

#[inline]
fn rhs(c: &[f64; 4], x: &[f64; 4], r: f64) -> [f64; 4] {
    [
        x[1],
        x[2],
        x[3],
        r - c[0] * x[0] - c[1] * x[1] - c[2] * x[2] - c[3] * x[3],
    ]
}

/// One RK4 step of length h with r interpolated linearly from r0 to r1 (first-order hold): the
/// sampled r is a smooth signal, and holding it would make x_m lag the trajectory by h/2.
#[inline]
pub fn advance_foh(c: &[f64; 4], x: &[f64; 4], r0: f64, r1: f64, h: f64) -> [f64; 4] {
    let at = |s: f64, k: &[f64; 4]| {
        [
            x[0] + s * k[0],
            x[1] + s * k[1],
            x[2] + s * k[2],
            x[3] + s * k[3],
        ]
    };
    let r_mid = 0.5 * (r0 + r1);
    let k1 = rhs(c, x, r0);
    let k2 = rhs(c, &at(0.5 * h, &k1), r_mid);
    let k3 = rhs(c, &at(0.5 * h, &k2), r_mid);
    let k4 = rhs(c, &at(h, &k3), r1);
    let mut out = *x;
    for i in 0..4 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r held over the step (zero-order hold), the comparison for the hold in use.
    fn advance(c: &[f64; 4], x: &[f64; 4], r: f64, h: f64) -> [f64; 4] {
        advance_foh(c, x, r, r, h)
    }

    #[test]
    fn coefficients_match_the_pole_pattern() {
        // (s + w)(s + 2w)(s² + 2ws + 2w²) = s⁴ + 5w s³ + 10w² s² + 10w³ s + 4w⁴.
        let w = 3.0;
        let c = companion_coefficients(w);
        for s in [-w, -2.0 * w] {
            let poly = s.powi(4) + c[3] * s.powi(3) + c[2] * s * s + c[1] * s + c[0];
            assert!(poly.abs() < 1e-9 * c[0], "s = {s}: {poly}");
        }
    }

    /// Driven by the r of a sine trajectory and started on it, the first-order-hold model stays
    /// on the sine to RK4 accuracy; the zero-order hold lags it by about h/2.
    #[test]
    fn first_order_hold_removes_the_half_sample_lag() {
        let w = 20.0;
        let c = companion_coefficients(w);
        let h = 1e-3;
        let qd = |t: f64| [t.sin(), t.cos(), -t.sin(), -t.cos(), t.sin()];
        let mut foh = [0.0, 1.0, 0.0, -1.0];
        let mut zoh = foh;
        let (mut e_foh, mut e_zoh) = (0.0f64, 0.0f64);
        for k in 0..3000 {
            let t = k as f64 * h;
            let (r0, r1) = (reference_input(&c, &qd(t)), reference_input(&c, &qd(t + h)));
            foh = advance_foh(&c, &foh, r0, r1, h);
            zoh = advance(&c, &zoh, r0, h);
            e_foh = e_foh.max((foh[0] - (t + h).sin()).abs());
            e_zoh = e_zoh.max((zoh[0] - (t + h).sin()).abs());
        }
        assert!(e_foh < 1e-6, "first-order hold error {e_foh}");
        assert!(e_zoh > 1e-4, "zero-order hold error {e_zoh}");
    }

    #[test]
    fn set_point_response_settles_at_r_over_c0() {
        let c = companion_coefficients(20.0);
        let mut x = [0.0; 4];
        for _ in 0..2000 {
            x = advance(&c, &x, 1.0, 1e-3);
        }
        assert!((x[0] - 1.0 / c[0]).abs() < 1e-12 / c[0] * 1e3);
    }
}
