//! Fixed-step integrator of Eq. (27) with the torque held over the step (zero-order hold, as a
//! sampled controller applies it).
//!
//! The spring is the stiff part (twist frequency ω = √(k(1/I + 1/J)) ≈ 94 rad/s), gravity and the
//! mass variation are slow (≈ 9 rad/s). So the state is split into modal coordinates — the
//! centre of inertia c = (I q1 + J q2)/(I + J) and the twist w = q1 − q2 — whose linear part
//! (free c, harmonic w, constant torque) has an exact flow, and the gravity torque is integrated
//! by the integrating-factor ("Lawson") RK4 on top of that flow. The stiff mode then costs no
//! accuracy and the step can be 5× longer than classical RK4's for a smaller error
//! (docs/plant-integrator.md has the measurements). Classical RK4 remains for a spring of
//! k ≈ 0 (ω·dt < 1e-6), where the exact flow would divide by ω² ≈ 0.

use super::FlexibleJointParams;
use std::cell::Cell;

/// Below this ω·dt (a spring of k ≈ 0) the exact flow's 1/ω² would lose precision and
/// classical RK4 is used.
const STIFF_THRESHOLD: f64 = 1e-6;

/// Largest (sub-step)·(friction rate) of the RK4 path with friction.
const FRICTION_STEP_RATE: f64 = 0.05;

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

/// M(t) at the start, middle and end of each sub-step [t + i·dt, t + (i+1)·dt], from (sin, cos)
/// of Mfreq·t rotated by Mfreq·dt/2 per half sub-step: one `sin_cos` per call instead of three
/// `sin` per sub-step (the plant's cost is mostly trig). Every `REANCHOR` sub-steps the phase is
/// evaluated exactly again, so rotation rounding never accumulates over long steps.
struct MassClock {
    t: f64,
    dt: f64,
    w: f64,
    mean: f64,
    amp: f64,
    s_half: f64,
    c_half: f64,
    /// sin, cos of Mfreq at the start of the next sub-step.
    s: f64,
    c: f64,
}

const REANCHOR: u64 = 16;

impl MassClock {
    #[inline]
    fn new(p: &FlexibleJointParams, t: f64, dt: f64, (s_half, c_half): (f64, f64)) -> Self {
        Self {
            t,
            dt,
            w: p.mass_frequency,
            mean: p.mass_mean,
            amp: p.mass_amplitude,
            s_half,
            c_half,
            s: 0.0,
            c: 1.0,
        }
    }

    /// Masses of sub-step i; call with i = 0, 1, 2, … in order.
    #[inline]
    fn masses(&mut self, i: u64) -> [f64; 3] {
        if self.amp == 0.0 {
            return [self.mean; 3];
        }
        if i.is_multiple_of(REANCHOR) {
            (self.s, self.c) = (self.w * (self.t + i as f64 * self.dt)).sin_cos();
        }
        let (s0, c0) = (self.s, self.c);
        let (s_mid, c_mid) = (
            s0 * self.c_half + c0 * self.s_half,
            c0 * self.c_half - s0 * self.s_half,
        );
        (self.s, self.c) = (
            s_mid * self.c_half + c_mid * self.s_half,
            c_mid * self.c_half - s_mid * self.s_half,
        );
        [
            self.mean + self.amp * s0,
            self.mean + self.amp * s_mid,
            self.mean + self.amp * self.s,
        ]
    }
}

/// The longest sub-step for these parameters: `max_step`, or shorter with friction, whose smooth
/// Coulomb term is stiff near zero speed (rate τc/(vc·J)): RK4 then stays well inside its accuracy
/// region, dt·rate ≤ 0.05, whatever maxInternalStep allows.
#[inline]
pub fn effective_max_step(p: &FlexibleJointParams, max_step: f64) -> f64 {
    if p.has_friction() {
        max_step.min(FRICTION_STEP_RATE / p.friction_rate())
    } else {
        max_step
    }
}

/// Advance the state from t over h with torque u held, in `substep_count(h, max_step)` equal
/// sub-steps. No allocation; the flow constants are computed once per call.
pub fn advance(
    p: &FlexibleJointParams,
    t: f64,
    x: &[f64; 4],
    u: f64,
    h: f64,
    max_step: f64,
) -> [f64; 4] {
    let n = substep_count(h, effective_max_step(p, max_step));
    let dt = h / n as f64;
    let pre = precomputed(p, dt);
    let mut clock = MassClock::new(p, t, dt, pre.mass_half);
    match &pre.flow {
        // Friction is not part of the exact spring flow: classical RK4 on the full right-hand side.
        Some(flow) if !p.has_friction() => flow.advance(&mut clock, x, u, n),
        _ => advance_rk4(p, &mut clock, x, u, n),
    }
}

/// What depends only on the parameters and the sub-step: the spring flow (None for a soft
/// spring) and (sin, cos) of Mfreq·dt/2.
#[derive(Clone, Copy)]
struct Precomputed {
    flow: Option<SpringFlow>,
    mass_half: (f64, f64),
}

type Key = [u64; 7];

thread_local! {
    /// The constants of the last call on this thread: a master steps with one step size and
    /// fixed parameters, so they are computed once, not per fmi2DoStep (no allocation: const
    /// initialised). Keyed by every input they depend on, so a tuned parameter takes effect.
    static LAST: Cell<Option<(Key, Precomputed)>> = const { Cell::new(None) };
}

#[inline]
fn precomputed(p: &FlexibleJointParams, dt: f64) -> Precomputed {
    let key = [
        p.link_inertia,
        p.rotor_inertia,
        p.stiffness,
        p.gravity,
        p.length,
        p.mass_frequency,
        dt,
    ]
    .map(f64::to_bits);
    if let Some((k, pre)) = LAST.get() {
        if k == key {
            return pre;
        }
    }
    let (inv_i, inv_j) = (1.0 / p.link_inertia, 1.0 / p.rotor_inertia);
    let omega = (p.stiffness * (inv_i + inv_j)).sqrt();
    let flow = if omega * dt < STIFF_THRESHOLD || !omega.is_finite() {
        None
    } else {
        Some(SpringFlow::new(p, omega, inv_i, inv_j, dt))
    };
    let pre = Precomputed {
        flow,
        mass_half: (0.5 * p.mass_frequency * dt).sin_cos(),
    };
    LAST.set(Some((key, pre)));
    pre
}

/// Constants of the exact spring flow over dt and dt/2 and of the modal transformation.
#[derive(Clone, Copy)]
struct SpringFlow {
    dt: f64,
    omega: f64,
    inv_omega2: f64,
    /// q1 = c + β w, q2 = c − (1 − β) w with β = J/(I + J).
    beta: f64,
    inv_i: f64,
    inv_j: f64,
    inv_total: f64,
    gl: f64,
    /// cos, sin and sin/ω of ω·dt/2 and ω·dt.
    c_half: f64,
    so_half: f64,
    c_full: f64,
    s_full: f64,
    so_full: f64,
}

impl SpringFlow {
    #[inline]
    fn new(p: &FlexibleJointParams, omega: f64, inv_i: f64, inv_j: f64, dt: f64) -> Self {
        let inv_omega = 1.0 / omega;
        let (s_half, c_half) = (0.5 * omega * dt).sin_cos();
        let (s_full, c_full) = (2.0 * s_half * c_half, c_half * c_half - s_half * s_half);
        let inv_total = 1.0 / (p.link_inertia + p.rotor_inertia);
        Self {
            dt,
            omega,
            inv_omega2: inv_omega * inv_omega,
            beta: p.rotor_inertia * inv_total,
            inv_i,
            inv_j,
            inv_total,
            gl: p.gravity * p.length,
            c_half,
            so_half: s_half * inv_omega,
            c_full,
            s_full,
            so_full: s_full * inv_omega,
        }
    }

    /// Lawson RK4 in modal coordinates. Per sub-step the gravity torque G0 at its start is put
    /// into the exact affine flow (it shifts the twist's equilibrium), so only the change of
    /// gravity over the sub-step is left to RK4 and a state at rest stays at rest exactly.
    #[inline]
    fn advance(&self, clock: &mut MassClock, x: &[f64; 4], u: f64, n: u64) -> [f64; 4] {
        let (dt, beta) = (self.dt, self.beta);
        let one_minus_beta = 1.0 - beta;
        let mut c = one_minus_beta * x[0] + beta * x[2];
        let mut cv = one_minus_beta * x[1] + beta * x[3];
        let mut w = x[0] - x[2];
        let mut wv = x[1] - x[3];
        let h6 = dt / 6.0;
        for i in 0..n {
            let [m0, m_mid, m1] = clock.masses(i);
            let g0 = -m0 * self.gl * (c + beta * w).sin();
            // twist equilibrium of w'' = −ω²w + G0/I − u/J, and the offset from it
            let w_eq = (g0 * self.inv_i - u * self.inv_j) * self.inv_omega2;
            let wt = w - w_eq;
            let a1 = (g0 + u) * self.inv_total;
            // positions of the exact flow of y over dt/2 and dt
            let (c_h, w_h) = (c + 0.5 * dt * cv, self.c_half * wt + self.so_half * wv);
            let (c_f, w_f) = (c + dt * cv, self.c_full * wt + self.so_full * wv);
            // stage 3 at E(dt/2)y + dt/2·k2 (k2 changes velocities only); stage 2 at
            // E(dt/2)(y + dt/2·k1), whose angle differs from stage 3's by δ = dt²·a1/4 (k1 acts
            // on c only, its twist part is in the flow): one sin_cos serves both
            let (s3, c3) = (c_h + beta * (w_h + w_eq)).sin_cos();
            let g3 = -m_mid * self.gl * s3;
            let delta = 0.25 * dt * dt * a1;
            let g2 = -m_mid * self.gl * sin_shifted(s3, c3, delta, c_h + beta * (w_h + w_eq));
            let (a2, b2) = ((g2 + u) * self.inv_total, (g2 - g0) * self.inv_i);
            let (a3, b3) = ((g3 + u) * self.inv_total, (g3 - g0) * self.inv_i);
            // stage 4 at E(dt)y + dt·E(dt/2)k3
            let q4 = c_f + 0.5 * dt * dt * a3 + beta * (w_f + dt * self.so_half * b3 + w_eq);
            let g4 = -m1 * self.gl * q4.sin();
            let (a4, b4) = ((g4 + u) * self.inv_total, (g4 - g0) * self.inv_i);
            // y + = E(dt)y + dt/6·(E(dt)k1 + 2E(dt/2)(k2 + k3) + k4)
            let (a23, b23) = (a2 + a3, b2 + b3);
            c = c_f + h6 * dt * (a1 + a23);
            cv += h6 * (a1 + 2.0 * a23 + a4);
            w = w_f + h6 * 2.0 * self.so_half * b23 + w_eq;
            wv = -self.omega * self.s_full * wt
                + self.c_full * wv
                + h6 * (2.0 * self.c_half * b23 + b4);
        }
        [
            c + beta * w,
            cv + beta * wv,
            c - one_minus_beta * w,
            cv - one_minus_beta * wv,
        ]
    }
}

/// sin(q + δ) from s = sin q, c = cos q: a Taylor series when δ is small enough for its
/// truncation (δ⁴/24 < 5e-18) to sit below rounding, else `sin` itself.
#[inline]
fn sin_shifted(s: f64, c: f64, delta: f64, q: f64) -> f64 {
    if delta.abs() < 1e-4 {
        let d2 = delta * delta;
        s * (1.0 - 0.5 * d2) + c * delta * (1.0 - d2 / 6.0)
    } else {
        (q + delta).sin()
    }
}

/// Classical RK4 over n sub-steps (the soft-spring fallback).
fn advance_rk4(
    p: &FlexibleJointParams,
    clock: &mut MassClock,
    x: &[f64; 4],
    u: f64,
    n: u64,
) -> [f64; 4] {
    let mut state = *x;
    for i in 0..n {
        state = rk4_step(p, clock.masses(i), &state, u, clock.dt);
    }
    state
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Textbook RK4 evaluating M(t) with its own `sin` at every stage: an independent reference
    /// at a step 50× shorter than the one under test.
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

    fn run_both(
        p: &FlexibleJointParams,
        max_step: f64,
        fine: f64,
        steps: usize,
    ) -> ([f64; 4], [f64; 4]) {
        let (mut a, mut b) = ([0.5, 0.0, 0.6, 0.0], [0.5, 0.0, 0.6, 0.0]);
        let n_fine = (1e-3 / fine).round() as usize;
        for k in 0..steps {
            let t = k as f64 * 1e-3;
            let u = 0.3 + 0.2 * (3.0 * t).sin();
            a = advance(p, t, &a, u, 1e-3, max_step);
            for i in 0..n_fine {
                b = naive_rk4(p, t + i as f64 * fine, &b, u, fine);
            }
        }
        (a, b)
    }

    #[test]
    fn exponential_rk4_matches_fine_textbook_rk4() {
        let (a, b) = run_both(&FlexibleJointParams::default(), 5e-4, 2e-5, 3000);
        for i in 0..4 {
            assert!(
                (a[i] - b[i]).abs() < 1e-9 * (1.0 + b[i].abs()),
                "{i}: {} vs {}",
                a[i],
                b[i]
            );
        }
    }

    #[test]
    fn soft_spring_falls_back_to_rk4() {
        // k = 0: no spring flow, the RK4 path; it must agree with the textbook RK4 at its own step
        let p = FlexibleJointParams {
            stiffness: 0.0,
            ..Default::default()
        };
        let (a, b) = run_both(&p, 1e-4, 1e-4, 2000);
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
        assert_eq!(substep_count(1e-3, 5e-4), 2);
        assert_eq!(substep_count(1.05e-3, 1e-4), 11);
        assert_eq!(substep_count(1e-5, 1e-4), 1);
    }

    #[test]
    fn linear_spring_with_constant_torque_is_exact() {
        // g = 0: two inertias on a spring under a constant torque u. Analytic: the centre of
        // inertia accelerates at u/(I+J); the twist oscillates at omega about -u/(J omega^2).
        let p = FlexibleJointParams {
            gravity: 0.0,
            mass_amplitude: 0.0,
            ..Default::default()
        };
        let (i, j, k) = (p.link_inertia, p.rotor_inertia, p.stiffness);
        let omega = (k * (1.0 / i + 1.0 / j)).sqrt();
        let u = 0.2;
        let w_eq = -u / (j * omega * omega);
        let twist0 = 1e-3;
        let mut x = [twist0, 0.0, 0.0, 0.0];
        let mut t = 0.0;
        for _ in 0..1000 {
            x = advance(&p, t, &x, u, 1e-3, 5e-4);
            t += 1e-3;
        }
        let c = (i * x[0] + j * x[2]) / (i + j);
        let c0 = i * twist0 / (i + j);
        let c_exact = c0 + 0.5 * u / (i + j) * t * t;
        let w_exact = w_eq + (twist0 - w_eq) * (omega * t).cos();
        assert!((c - c_exact).abs() < 1e-12, "{c} vs {c_exact}");
        assert!(
            ((x[0] - x[2]) - w_exact).abs() < 1e-12,
            "{} vs {w_exact}",
            x[0] - x[2]
        );
    }

    #[test]
    fn changed_parameters_are_not_served_from_the_cache() {
        let p1 = FlexibleJointParams::default();
        let p2 = FlexibleJointParams {
            stiffness: 40.0,
            ..p1
        };
        let x = [0.5, 0.1, 0.6, -0.2];
        let _ = advance(&p1, 0.0, &x, 0.3, 1e-3, 5e-4);
        let after_p1 = advance(&p2, 0.0, &x, 0.3, 1e-3, 5e-4);
        let fresh = std::thread::spawn(move || advance(&p2, 0.0, &x, 0.3, 1e-3, 5e-4))
            .join()
            .unwrap();
        assert_eq!(after_p1, fresh);
    }

    #[test]
    fn rest_is_preserved() {
        // constant mass, spring holding gravity at pi/6, holding torque: nothing moves
        let p = FlexibleJointParams {
            mass_amplitude: 0.0,
            ..Default::default()
        };
        let q = std::f64::consts::FRAC_PI_6;
        let x0 = [q, 0.0, p.rest_motor_angle(q), 0.0];
        let u = p.mass_mean * p.gravity * p.length * q.sin();
        let mut x = x0;
        for s in 0..1000 {
            x = advance(&p, s as f64 * 1e-3, &x, u, 1e-3, 5e-4);
        }
        for i in 0..4 {
            assert!((x[i] - x0[i]).abs() < 1e-12, "{i}: {} vs {}", x[i], x0[i]);
        }
    }
}
