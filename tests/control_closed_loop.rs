//! Closed loop of the sampled controller (1 ms) with the true nonlinear arm (k = 31, M(t)), against
//! the product targets. Run with `cargo test --release --test control_closed_loop -- --nocapture`
//! to see the measured figures.

use std::f64::consts::PI;
use tsfuzzy_fmu::control::{
    Controller, ControllerConfig, Estimator, FuzzyModel, Trajectory, MAX_RULES,
};
use tsfuzzy_fmu::plant::{advance, FlexibleJointParams};

const H: f64 = 1e-3;

struct Run {
    /// RMS of x1 − qd over the whole run.
    rms: f64,
    /// RMS of x1 − qd over t ≥ 5 s (after the start-up transient).
    rms_late: f64,
    /// max |x1 − qd| over t ≥ 5 s.
    late_max_err: f64,
    /// Peak |u|.
    peak_u: f64,
    /// Largest |x| seen (divergence detector).
    max_state: f64,
    /// Gain drift: max over t ∈ [T/2, T] and components of |θ(t) − θ(T/2)| / |θ(T/2)|.
    drift: f64,
    /// Envelope growth: max over components of max_[T/2,T] |θ_i| / max_[0,T/2] |θ_i|; ≈ 1 when the
    /// gains stay in the band they reached in the first half, > 1 when they keep wandering off.
    envelope_growth: f64,
}

fn flat_gains(ctl: &Controller) -> [f64; 5 * MAX_RULES] {
    let mut th = [0.0; 5 * MAX_RULES];
    for j in 0..MAX_RULES {
        th[5 * j..5 * j + 4].copy_from_slice(&ctl.state().k[j]);
        th[5 * j + 4] = ctl.state().l[j];
    }
    th
}

/// Run from rest at link angle q0 (motor angle holding gravity) for `duration` seconds.
fn run(cfg: ControllerConfig, traj: Trajectory, q0: f64, duration: f64) -> Run {
    let p = FlexibleJointParams::default();
    let mut ctl = Controller::new(cfg).expect("valid config");
    let mut x = [q0, 0.0, p.rest_motor_angle(q0), 0.0];
    ctl.reset();
    let steps = (duration / H).round() as usize;
    let (mut sum_sq, mut late_max_err, mut peak_u, mut max_state) = (0.0, 0.0f64, 0.0f64, 0.0f64);
    let (mut sum_sq_late, mut n_late) = (0.0, 0usize);
    let mut theta_mid = None;
    let mut drift = 0.0f64;
    let mut env_first = [0.0f64; 5 * MAX_RULES];
    let mut env_second = [0.0f64; 5 * MAX_RULES];
    for n in 0..steps {
        let t = n as f64 * H;
        let qd = traj.sample(t);
        let out = ctl.step(&x, &qd, H);
        let err = x[0] - qd[0];
        sum_sq += err * err;
        if t >= 5.0 {
            late_max_err = late_max_err.max(err.abs());
            sum_sq_late += err * err;
            n_late += 1;
        }
        peak_u = peak_u.max(out.u.abs());
        x = advance(&p, t, &x, out.u, H, 1e-4);
        max_state = x.iter().fold(max_state, |a, v| a.max(v.abs()));
        if !max_state.is_finite() || max_state > 1e6 {
            max_state = f64::INFINITY;
            break;
        }
        let now = flat_gains(&ctl);
        let env = if theta_mid.is_some() {
            &mut env_second
        } else {
            &mut env_first
        };
        for (e, v) in env.iter_mut().zip(now) {
            *e = e.max(v.abs());
        }
        if n + 1 == steps / 2 {
            theta_mid = Some(now);
        } else if let Some(mid) = theta_mid {
            for (i, &m) in mid.iter().enumerate() {
                if m != 0.0 {
                    drift = drift.max((now[i] - m).abs() / m.abs());
                }
            }
        }
    }
    let envelope_growth = env_first
        .iter()
        .zip(env_second)
        .filter(|(a, _)| **a > 0.0)
        .fold(0.0f64, |g, (a, b)| g.max(b / a));
    Run {
        rms: (sum_sq / steps as f64).sqrt(),
        rms_late: (sum_sq_late / n_late.max(1) as f64).sqrt(),
        envelope_growth,
        late_max_err,
        peak_u,
        max_state,
        drift,
    }
}

/// The original working formulation (backward differences, ω0 = 20, γ̄ = 100, unnormalised) on
/// exact states: what this file's targets were set for. The default ESO design is tested through
/// the FMUs with sensors (tests/python/test_sensors.py).
fn original() -> ControllerConfig {
    ControllerConfig {
        estimator: Estimator::Differences,
        omega0: 20.0,
        gamma_bar: 100.0,
        normalized: false,
        ..Default::default()
    }
}

fn cfg(model: FuzzyModel, adaptive: bool) -> ControllerConfig {
    ControllerConfig {
        fuzzy_model: model,
        adaptive,
        ..original()
    }
}

const SINE: Trajectory = Trajectory::Sine {
    amp: 0.5,
    freq: 1.0,
};

/// Tracking from rest at qd(0) = 0: the set-up the original formulation's figures (0.012 / 0.116 rad EFM,
/// 0.013 / 0.096 rad LFM) were measured in.
#[test]
fn tracking_sine_meets_the_rms_target_and_beats_fixed_gains() {
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let ad = run(cfg(model, true), SINE, 0.0, 30.0);
        let fixed = run(cfg(model, false), SINE, 0.0, 30.0);
        println!(
            "{model:?} tracking 0.5 sin t from rest at 0, RMS(x1-qd) over 0-30 s: adaptive {:.4} rad, \
             fixed {:.4} rad, ratio {:.1}; peak |u| adaptive {:.3} N·m, fixed {:.3} N·m",
            ad.rms,
            fixed.rms,
            fixed.rms / ad.rms,
            ad.peak_u,
            fixed.peak_u
        );
        assert!(ad.rms <= 0.02, "{model:?}: adaptive RMS {} > 0.02", ad.rms);
        assert!(
            fixed.rms >= 5.0 * ad.rms,
            "{model:?}: fixed {} not 5x adaptive {}",
            fixed.rms,
            ad.rms
        );
        assert!(ad.peak_u <= 5.0, "{model:?}: peak |u| {}", ad.peak_u);
    }
}

/// Tracking from rest at π/6 while qd(0) = 0: the 0.52 rad start-up error dominates the 0–30 s
/// RMS, so the target is checked after the transient (t ≥ 5 s) and the full figure is printed.
#[test]
fn tracking_sine_from_30_degrees_after_the_transient() {
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let ad = run(cfg(model, true), SINE, PI / 6.0, 30.0);
        let fixed = run(cfg(model, false), SINE, PI / 6.0, 30.0);
        println!(
            "{model:?} tracking 0.5 sin t from rest at pi/6: RMS over 0-30 s adaptive {:.4} (fixed {:.4}), \
             over 5-30 s adaptive {:.4} (fixed {:.4}, ratio {:.1}); peak |u| {:.3} N·m (fixed {:.3})",
            ad.rms,
            fixed.rms,
            ad.rms_late,
            fixed.rms_late,
            fixed.rms_late / ad.rms_late,
            ad.peak_u,
            fixed.peak_u
        );
        assert!(
            ad.rms_late <= 0.02,
            "{model:?}: adaptive RMS after 5 s {}",
            ad.rms_late
        );
        assert!(
            fixed.rms_late >= 5.0 * ad.rms_late,
            "{model:?}: fixed not 5x worse"
        );
        assert!(ad.peak_u <= 5.0, "{model:?}: peak |u| {}", ad.peak_u);
    }
}

#[test]
fn regulation_from_rest_at_30_degrees() {
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let ad = run(cfg(model, true), Trajectory::Regulation, PI / 6.0, 10.0);
        let fixed = run(cfg(model, false), Trajectory::Regulation, PI / 6.0, 10.0);
        println!(
            "{model:?} regulation pi/6 -> 0: max |x1| over 5-10 s adaptive {:.2e} rad (fixed {:.2e}); \
             RMS over 0-10 s adaptive {:.4} (fixed {:.4}); peak |u| {:.3} N·m (fixed {:.3})",
            ad.late_max_err, fixed.late_max_err, ad.rms, fixed.rms, ad.peak_u, fixed.peak_u
        );
        assert!(
            ad.late_max_err <= 1e-3,
            "{model:?}: |x1| = {} after 5 s",
            ad.late_max_err
        );
        assert!(ad.peak_u <= 5.0, "{model:?}: peak |u| {}", ad.peak_u);
    }
}

#[test]
fn long_tracking_run_keeps_gains_bounded() {
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let ad = run(cfg(model, true), SINE, 0.0, 300.0);
        println!(
            "{model:?} 300 s tracking: RMS {:.4} rad, peak |u| {:.3} N·m; gains θ = (K_j, L_j): \
             max_(t in [150,300]), i |θ_i(t)-θ_i(150)|/|θ_i(150)| = {:.3}; \
             envelope growth max_i max_[150,300]|θ_i| / max_[0,150]|θ_i| = {:.4}",
            ad.rms, ad.peak_u, ad.drift, ad.envelope_growth
        );
        assert!(ad.max_state.is_finite());
        assert!(ad.rms <= 0.02, "{model:?}: RMS {}", ad.rms);
        // Bounded, not frozen: the small entries (K_j[0] of the rule at 0, L_j) oscillate by tens
        // of percent around their band, so the relative drift is large while the envelope is flat.
        assert!(
            ad.envelope_growth < 1.2,
            "{model:?}: gains keep growing ({})",
            ad.envelope_growth
        );
    }
}

#[test]
fn faithful_design_omega0_1_is_reported_not_asserted() {
    for adaptive in [false, true] {
        let c = ControllerConfig {
            omega0: 1.0,
            adaptive,
            ..original()
        };
        let r = run(c, SINE, PI / 6.0, 30.0);
        println!(
            "EFM omega0 = 1 (paper's Eq. 39), adaptive = {adaptive}: RMS {:.3e} rad, max |x| {:.3e}, \
             peak |u| {:.3} N·m (saturation uMax = {})",
            r.rms, r.max_state, r.peak_u, c.u_max
        );
    }
}
