//! Classical RK4 with the torque held over the step (zero-order hold, as a sampled controller
//! applies it). Explicit Euler is unstable on this undamped plant at any step (ERRATA, Numerics).

use super::FlexibleJointParams;

/// Number of equal internal steps, each no longer than `max_step`, that tile `h` exactly.
/// The small tolerance keeps h = n·max_step (up to rounding) at n steps instead of n + 1.
#[inline]
pub fn substep_count(h: f64, max_step: f64) -> u64 {
    let n = (h / max_step * (1.0 - 1e-12)).ceil();
    if n < 1.0 {
        1
    } else {
        n as u64
    }
}

/// One RK4 step; `masses` is M(t), M(t + h/2), M(t + h).
#[inline]
fn rk4_step(p: &FlexibleJointParams, masses: [f64; 3], x: &[f64; 4], u: f64, h: f64) -> [f64; 4] {
    let axpy = |a: &[f64; 4], s: f64, b: &[f64; 4]| -> [f64; 4] {
        [
            a[0] + s * b[0],
            a[1] + s * b[1],
            a[2] + s * b[2],
            a[3] + s * b[3],
        ]
    };
    let [m0, m_mid, m1] = masses;
    let k1 = p.derivatives_with_mass(m0, x, u);
    let k2 = p.derivatives_with_mass(m_mid, &axpy(x, 0.5 * h, &k1), u);
    let k3 = p.derivatives_with_mass(m_mid, &axpy(x, 0.5 * h, &k2), u);
    let k4 = p.derivatives_with_mass(m1, &axpy(x, h, &k3), u);
    let mut out = *x;
    for i in 0..4 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Advance the state from t over h with torque u held, in `substep_count(h, max_step)` RK4 steps.
/// Sub-step times are computed as t + i·dt (not accumulated) so long runs do not drift.
/// M(t) at the mid-point and end of each sub-step comes from rotating (sin, cos) of Mfreq·t_i by
/// Mfreq·dt/2: one `sin_cos` per sub-step instead of three `sin` (the plant's cost is mostly trig),
/// exact at each sub-step start so no rounding accumulates.
pub fn advance(
    p: &FlexibleJointParams,
    t: f64,
    x: &[f64; 4],
    u: f64,
    h: f64,
    max_step: f64,
) -> [f64; 4] {
    let n = substep_count(h, max_step);
    let dt = h / n as f64;
    let w = p.mass_frequency;
    let (s_half, c_half) = (0.5 * w * dt).sin_cos();
    let (m_mean, m_amp) = (p.mass_mean, p.mass_amplitude);
    let mut state = *x;
    for i in 0..n {
        let masses = if m_amp == 0.0 {
            [m_mean; 3]
        } else {
            let (s0, c0) = (w * (t + i as f64 * dt)).sin_cos();
            let (s_mid, c_mid) = (s0 * c_half + c0 * s_half, c0 * c_half - s0 * s_half);
            let s_end = s_mid * c_half + c_mid * s_half;
            [
                m_mean + m_amp * s0,
                m_mean + m_amp * s_mid,
                m_mean + m_amp * s_end,
            ]
        };
        state = rk4_step(p, masses, &state, u, dt);
    }
    state
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Textbook RK4 evaluating M(t) with its own `sin` at every stage.
    fn naive_rk4(p: &FlexibleJointParams, t: f64, x: &[f64; 4], u: f64, h: f64) -> [f64; 4] {
        let axpy = |a: &[f64; 4], s: f64, b: &[f64; 4]| {
            [
                a[0] + s * b[0],
                a[1] + s * b[1],
                a[2] + s * b[2],
                a[3] + s * b[3],
            ]
        };
        let k1 = p.derivatives(t, x, u);
        let k2 = p.derivatives(t + 0.5 * h, &axpy(x, 0.5 * h, &k1), u);
        let k3 = p.derivatives(t + 0.5 * h, &axpy(x, 0.5 * h, &k2), u);
        let k4 = p.derivatives(t + h, &axpy(x, h, &k3), u);
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    #[test]
    fn rotated_mass_matches_textbook_rk4() {
        let p = FlexibleJointParams::default();
        let (mut a, mut b) = ([0.5, 0.0, 0.6, 0.0], [0.5, 0.0, 0.6, 0.0]);
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            a = advance(&p, t, &a, 0.3, 1e-3, 1e-4);
            for i in 0..10 {
                b = naive_rk4(&p, t + i as f64 * 1e-4, &b, 0.3, 1e-4);
            }
        }
        for i in 0..4 {
            assert!(
                (a[i] - b[i]).abs() < 1e-10 * (1.0 + b[i].abs()),
                "{i}: {} vs {}",
                a[i],
                b[i]
            );
        }
    }

    #[test]
    fn substeps_tile_the_step() {
        assert_eq!(substep_count(1e-3, 1e-4), 10);
        assert_eq!(substep_count(1.05e-3, 1e-4), 11);
        assert_eq!(substep_count(1e-5, 1e-4), 1);
    }

    #[test]
    fn small_oscillation_matches_linear_analytic_solution() {
        // Rigid-free linear check: with g = 0 the arm is two inertias on a spring; the twist
        // oscillates at sqrt(k (1/I + 1/J)).
        let p = FlexibleJointParams {
            gravity: 0.0,
            mass_amplitude: 0.0,
            ..Default::default()
        };
        let omega = (p.stiffness * (1.0 / p.link_inertia + 1.0 / p.rotor_inertia)).sqrt();
        let twist0 = 1e-3;
        let mut x = [twist0, 0.0, 0.0, 0.0];
        let h = 1e-3;
        let mut t = 0.0;
        for _ in 0..1000 {
            x = advance(&p, t, &x, 0.0, h, 1e-4);
            t += h;
        }
        let expected = twist0 * (omega * t).cos();
        assert!(
            ((x[0] - x[2]) - expected).abs() < 1e-9,
            "{} vs {}",
            x[0] - x[2],
            expected
        );
    }
}
