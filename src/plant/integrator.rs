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

#[inline]
fn rk4_step(p: &FlexibleJointParams, t: f64, x: &[f64; 4], u: f64, h: f64) -> [f64; 4] {
    let axpy = |a: &[f64; 4], s: f64, b: &[f64; 4]| -> [f64; 4] {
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
    let mut out = *x;
    for i in 0..4 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Advance the state from t over h with torque u held, in `substep_count(h, max_step)` RK4 steps.
/// Sub-step times are computed as t + i·dt (not accumulated) so long runs do not drift.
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
    let mut state = *x;
    for i in 0..n {
        state = rk4_step(p, t + i as f64 * dt, &state, u, dt);
    }
    state
}

#[cfg(test)]
mod tests {
    use super::*;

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
