//! Cross-module checks of the controller against independent facts: the x-coordinate plant
//! model of the paper (Eq. 35 corrected as docs/formulation.md D2) and the Lyapunov argument on a matched linear plant.

// Index loops mirror the matrix formulas being checked.
#![allow(clippy::needless_range_loop)]

use super::controller::{pdc_torque, rule_row};
use super::reference::{companion_coefficients, reference_input};
use super::*;
use nalgebra::{Matrix4, Vector4};

/// Eq. 35 (corrected, docs/formulation.md D2) in x = [q1, q̇1, q2, q̇2] and the map T to z = [q1, q̇1, q̈1, q⃛1].
fn x_model(gamma: f64, k: f64, i: f64, j: f64) -> (Matrix4<f64>, Vector4<f64>, Matrix4<f64>) {
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -gamma - k / i, 0.0, k / i, 0.0,
        0.0, 0.0, 0.0, 1.0,
        k / j, 0.0, -k / j, 0.0,
    );
    let b = Vector4::new(0.0, 0.0, 0.0, 1.0 / j);
    let mut t = Matrix4::zeros();
    t.set_row(0, &Vector4::new(1.0, 0.0, 0.0, 0.0).transpose());
    t.set_row(1, &Vector4::new(0.0, 1.0, 0.0, 0.0).transpose());
    t.set_row(2, &a.row(1).into_owned());
    t.set_row(3, &(a.row(1) * a));
    (a, b, t)
}

#[test]
fn rule_row_is_the_brunovsky_form_of_eq35() {
    let (gamma, k, i, j) = (0.7 * 87.8, 28.0, 0.03, 0.004);
    let (a, b, t) = x_model(gamma, k, i, j);
    let tinv = t.try_inverse().expect("T invertible for k > 0");
    let az = t * a * tinv;
    let bz = t * b;
    let row = rule_row(gamma, k / i, k / j);
    for c in 0..4 {
        assert!(
            (az[(3, c)] - row[c]).abs() <= 1e-9 * az.row(3).amax(),
            "col {c}"
        );
        for r in 0..3 {
            let want = if c == r + 1 { 1.0 } else { 0.0 };
            assert!((az[(r, c)] - want).abs() < 1e-9);
        }
    }
    assert!((bz[3] - k / (i * j)).abs() < 1e-9 * bz[3]);
    assert!(bz.rows(0, 3).amax() < 1e-12);
}

#[test]
fn initial_gains_match_every_nominal_rule_to_the_reference_model() {
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let cfg = ControllerConfig {
            fuzzy_model: model,
            ..Default::default()
        };
        let ctl = Controller::new(cfg).expect("valid");
        let n = cfg.nominal;
        let c = companion_coefficients(cfg.omega0);
        let slopes = match model {
            FuzzyModel::Efm => vec![1.0, 2.85f64.sin() / 2.85],
            FuzzyModel::Lfm => vec![-1.0, 1.0, -1.0],
        };
        assert_eq!(ctl.n_rules(), slopes.len());
        let (k0, l0) = ctl.initial_gains();
        for (jr, g) in slopes.iter().enumerate() {
            let gamma = g * n.mass * n.gravity * n.length / n.link_inertia;
            let (a, bx, t) = x_model(gamma, n.stiffness, n.link_inertia, n.rotor_inertia);
            let az = t * a * t.try_inverse().expect("invertible");
            let bz = (t * bx)[3];
            for i in 0..4 {
                let closed = az[(3, i)] - bz * k0[jr][i];
                assert!(
                    (closed + c[i]).abs() <= 1e-9 * c[i],
                    "{model:?} rule {jr} col {i}"
                );
            }
            assert!((bz * l0[jr] - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn fixed_gains_stay_fixed_and_reference_model_follows_the_trajectory() {
    // Without the start-up blend (startup_time = 0) the reference model starts on qd.
    let cfg = ControllerConfig {
        adaptive: false,
        startup_time: 0.0,
        ..Default::default()
    };
    let mut ctl = Controller::new(cfg).expect("valid");
    let tr = Trajectory::Sine {
        amp: 0.5,
        freq: 1.0,
    };
    let x = [0.2, 0.1, 0.2, 0.0];
    ctl.reset();
    let (k0, l0) = ctl.initial_gains();
    let h = 1e-3;
    for n in 0..2000 {
        let out = ctl.step(&x, &tr.sample(n as f64 * h), h);
        if n == 0 {
            // Primed estimator: unaccelerated arm at the first sample.
            assert_eq!(out.z, [0.2, 0.1, 0.0, 0.0]);
            assert_eq!(ctl.state().xm, [0.0, 0.5, 0.0, -0.5], "x_m starts on qd");
        }
    }
    assert_eq!(ctl.state().k, k0);
    assert_eq!(ctl.state().l, l0);
    // r is interpolated linearly between samples, so x_m stays on the trajectory at the last
    // sample instant up to the RK4 error of the reference model.
    let qd = tr.sample(1999.0 * h);
    let tol = [1e-6, 1e-6, 1e-6, 1e-5];
    for i in 0..4 {
        let err = (ctl.state().xm[i] - qd[i]).abs();
        println!("x_m[{i}] - qd^({i})(t) = {err:.3e}");
        assert!(err < tol[i], "x_m[{i}] off by {err:e}");
    }
}

#[test]
fn torque_is_saturated() {
    let cfg = ControllerConfig {
        u_max: 0.5,
        ..Default::default()
    };
    let mut ctl = Controller::new(cfg).expect("valid");
    ctl.reset();
    let out = ctl.step(&[2.0, 0.0, 0.0, 0.0], &[0.0; 5], 1e-3);
    assert_eq!(out.u, -0.5);
}

/// Continuous-time closed loop of a matched linear plant ż = A z + B b u with the controller's
/// own law: the state is (z, x_m, K, L).
struct MatchedLoop<'a> {
    ctl: &'a Controller,
    a_true: [f64; 4],
    b_true: f64,
    traj: Trajectory,
}

#[derive(Clone, Copy)]
struct LoopState {
    z: [f64; 4],
    xm: [f64; 4],
    k: [[f64; 4]; MAX_RULES],
    l: [f64; MAX_RULES],
}

impl LoopState {
    fn axpy(&self, s: f64, d: &LoopState) -> LoopState {
        let mut o = *self;
        for i in 0..4 {
            o.z[i] += s * d.z[i];
            o.xm[i] += s * d.xm[i];
        }
        for j in 0..MAX_RULES {
            for i in 0..4 {
                o.k[j][i] += s * d.k[j][i];
            }
            o.l[j] += s * d.l[j];
        }
        o
    }
}

impl MatchedLoop<'_> {
    fn rhs(&self, t: f64, x: &LoopState) -> LoopState {
        let c = self.ctl.reference_coefficients();
        let r = reference_input(&c, &self.traj.sample(t));
        let m = self.ctl.weights(x.z[0]);
        let u = pdc_torque(&m, &x.k, &x.l, &x.z, r, MAX_RULES);
        let e: [f64; 4] = std::array::from_fn(|i| x.z[i] - x.xm[i]);
        let pb = self.ctl.error_weight();
        let s: f64 = (0..4).map(|i| pb[i] * e[i]).sum();
        let (k0, l0) = self.ctl.initial_gains();
        let d = self
            .ctl
            .adaptive_law()
            .rates(&m, s, &x.z, r, &x.k, &x.l, &k0, &l0);
        let dot = |a: &[f64; 4], v: &[f64; 4]| -> f64 { (0..4).map(|i| a[i] * v[i]).sum() };
        LoopState {
            z: [
                x.z[1],
                x.z[2],
                x.z[3],
                dot(&self.a_true, &x.z) + self.b_true * u,
            ],
            xm: [x.xm[1], x.xm[2], x.xm[3], r - dot(&c, &x.xm)],
            k: d.k,
            l: d.l,
        }
    }

    fn rk4(&self, t: f64, x: &LoopState, h: f64) -> LoopState {
        let k1 = self.rhs(t, x);
        let k2 = self.rhs(t + 0.5 * h, &x.axpy(0.5 * h, &k1));
        let k3 = self.rhs(t + 0.5 * h, &x.axpy(0.5 * h, &k2));
        let k4 = self.rhs(t + h, &x.axpy(h, &k3));
        x.axpy(h / 6.0, &k1)
            .axpy(h / 3.0, &k2)
            .axpy(h / 3.0, &k3)
            .axpy(h / 6.0, &k4)
    }

    /// (eᵀPe, V_total) with the ideal gains K* = (a + c)/b, L* = 1/b.
    fn lyapunov(&self, x: &LoopState) -> (f64, f64) {
        let c = self.ctl.reference_coefficients();
        let e: [f64; 4] = std::array::from_fn(|i| x.z[i] - x.xm[i]);
        let ve = self.ctl.tracking_energy(&e);
        let law = self.ctl.adaptive_law();
        let mut vp = 0.0;
        for j in 0..self.ctl.n_rules() {
            for i in 0..4 {
                let dk = x.k[j][i] - (self.a_true[i] + c[i]) / self.b_true;
                vp += dk * dk / law.gamma_phi[i];
            }
            let dl = x.l[j] - 1.0 / self.b_true;
            vp += dl * dl / law.gamma_r;
        }
        (ve, ve + self.b_true / law.gamma * vp)
    }
}

#[test]
fn matched_linear_plant_lyapunov_function_never_increases_and_error_vanishes() {
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let cfg = ControllerConfig {
            fuzzy_model: model,
            sigma: 0.0,
            normalized: false,
            ..Default::default()
        };
        let ctl = Controller::new(cfg).expect("valid");
        // True linear plant: stiffer spring, heavier link, slope 0.8 — not any nominal rule.
        let (k, i, j) = (31.0, 0.03, 0.004);
        let a_true = rule_row(0.8 * 0.35 * 9.8 / i, k / i, k / j);
        let traj = Trajectory::Sine {
            amp: 0.5,
            freq: 1.0,
        };
        let lp = MatchedLoop {
            ctl: &ctl,
            a_true,
            b_true: k / (i * j),
            traj,
        };
        let (k0, l0) = ctl.initial_gains();
        let mut x = LoopState {
            z: [0.3, 0.0, 0.0, 0.0],
            xm: [0.0, 0.5, 0.0, -0.5],
            k: k0,
            l: l0,
        };
        // V̇ = −eᵀQe with Q = ω0⁴·D Q1 D; integrate it alongside (trapezoid) to check the identity.
        let w = cfg.omega0;
        let q: [f64; 4] = std::array::from_fn(|i| w.powi(4 - 2 * i as i32) * cfg.q1_diag[i]);
        let dissipation =
            |x: &LoopState| -> f64 { (0..4).map(|i| q[i] * (x.z[i] - x.xm[i]).powi(2)).sum() };
        let (h, steps) = (2e-5, 1_500_000);
        let window = steps / 3;
        let (e0, v0) = lp.lyapunov(&x);
        let mut v_prev = v0;
        let mut dissipated = 0.0;
        let mut window_mean = [0.0; 3];
        for n in 0..steps {
            let d_before = dissipation(&x);
            x = lp.rk4(n as f64 * h, &x, h);
            dissipated += 0.5 * h * (d_before + dissipation(&x));
            let (ve, v) = lp.lyapunov(&x);
            let t = (n + 1) as f64 * h;
            assert!(
                v <= v_prev * (1.0 + 1e-9),
                "{model:?} t = {t}: V rose {v_prev} -> {v}"
            );
            v_prev = v;
            window_mean[n / window] += ve / window as f64;
        }
        let identity = (v0 - v_prev - dissipated).abs() / v0;
        println!(
            "{model:?}: V_total {v0:.5e} -> {v_prev:.5e}, |V0 - V(T) - ∫eᵀQe| / V0 = {identity:.1e}; \
             eᵀPe(0) = {e0:.3e}, window means over 0-10, 10-20, 20-30 s: {window_mean:?}"
        );
        assert!(
            identity < 1e-6,
            "{model:?}: V̇ = −eᵀQe violated ({identity:e})"
        );
        assert!(
            window_mean[1] < 1e-4 * e0 && window_mean[2] < 1e-4 * e0,
            "{model:?}: e did not decay"
        );
        assert!(
            window_mean[2] < window_mean[0],
            "{model:?}: e did not decay"
        );
    }
}

#[test]
fn retune_keeps_the_state_and_refuses_design_changes() {
    let mut c = Controller::new(ControllerConfig::default()).expect("default config");
    c.reset();
    c.step(&[0.1, 0.0, 0.1, 0.0], &[0.0; 5], 1e-3);
    let state = *c.state();
    let tuned = ControllerConfig {
        adaptive: false,
        gamma_bar: 10.0,
        u_max: 3.0,
        ..ControllerConfig::default()
    };
    c.retune(tuned).expect("tuning knobs may change");
    assert_eq!(*c.state(), state);
    assert_eq!(c.config().u_max, 3.0);
    let redesigned = ControllerConfig {
        omega0: 10.0,
        ..tuned
    };
    assert!(c.retune(redesigned).is_err());
    assert!(c
        .retune(ControllerConfig {
            u_max: -1.0,
            ..tuned
        })
        .is_err());
    assert_eq!(c.config().u_max, 3.0, "a refused retune changes nothing");
}

#[test]
fn a_nominal_mode_the_period_cannot_sample_is_refused() {
    // Default arm: spring mode ≈ 89 rad/s, accepted at 1 ms and at the declared 2 ms.
    for h in [1e-3, 2e-3] {
        let cfg = ControllerConfig {
            sample_period: h,
            omega0: 20.0,
            ..Default::default()
        };
        assert!(Controller::new(cfg).is_ok(), "h = {h}");
    }
    let tiny = ControllerConfig {
        nominal: NominalPlant {
            link_inertia: 1e-12,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = Controller::new(tiny).expect_err("mode ≈ 5e6 rad/s at 1 ms");
    assert!(err.contains("nominal spring mode"), "{err}");
}

/// The double-buffered step computes every word of its new state that it does not carry over
/// from the current one: a controller whose spare buffer is filled with NaN before every sample
/// gives the same outputs and states, bit for bit, as one whose spare buffer holds the state of
/// two samples before (the buffers' ordinary content). A word read from the spare buffer before
/// being written would make the poisoned run's state non-finite, so its samples refused. Over
/// every estimator, each identification off, fixed gains, the LFM, tachometers, a start-up blend,
/// the standstill fade, the tuning switching adaptation (and so the identifiers) off and on in
/// mid-run, refused samples and a restored state.
#[test]
fn double_buffer_reads_no_stale_word() {
    let base = ControllerConfig::default();
    let configs = [
        base,
        ControllerConfig {
            estimator: Estimator::Eso,
            ..base
        },
        ControllerConfig {
            estimator: Estimator::Differences,
            ..base
        },
        ControllerConfig {
            estimator: Estimator::Eso,
            disturbance_compensation: true,
            fuzzy_model: FuzzyModel::Lfm,
            ..base
        },
        ControllerConfig {
            identify_stiffness: false,
            ..base
        },
        ControllerConfig {
            identify_inertias: false,
            ..base
        },
        ControllerConfig {
            identify_friction: false,
            use_tachometers: true,
            ..base
        },
        ControllerConfig {
            adaptive: false,
            ..base
        },
        ControllerConfig {
            fuzzy_model: FuzzyModel::Lfm,
            startup_time: 0.5,
            ..base
        },
        ControllerConfig {
            standstill_band: 0.05,
            ..base
        },
    ];
    let words = |c: &Controller| {
        let mut b = [0.0; ControllerState::LEN];
        c.state().write_to(&mut b);
        b.map(f64::to_bits)
    };
    let bits = |o: &ControllerOutput| {
        [
            o.u,
            o.e1,
            o.v,
            o.z[0],
            o.z[1],
            o.z[2],
            o.z[3],
            o.f_hat,
            o.k_estimate,
            o.inertia_estimates.0,
            o.inertia_estimates.1,
            o.coulomb_estimate,
            o.lumped_weight,
        ]
        .map(f64::to_bits)
    };
    for (n, cfg) in configs.iter().enumerate() {
        let mut plain = Controller::new(*cfg).expect("config");
        let mut poisoned = Controller::new(*cfg).expect("config");
        let mut saved = None;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            // A measured arm near a reference that moves, then rests at 0 (the fade's regime).
            let q = if t < 2.0 { 0.4 * (1.3 * t).sin() } else { 0.0 };
            let x = [
                q + 1e-4 * (37.0 * t).sin(),
                0.52 * (1.3 * t).cos(),
                q + 0.01 + 2e-4 * (91.0 * t).sin(),
                0.5 * (1.3 * t).cos(),
            ];
            let qd = if t < 2.0 {
                [
                    0.5 * t.sin(),
                    0.5 * t.cos(),
                    -0.5 * t.sin(),
                    -0.5 * t.cos(),
                    0.5 * t.sin(),
                ]
            } else {
                [0.0; 5]
            };
            if k == 900 || k == 1400 {
                // adaptation (and with it the identifiers) off, then on again
                let c = ControllerConfig {
                    adaptive: k == 1400 && cfg.adaptive,
                    ..*cfg
                };
                plain.retune(c).expect("tuning");
                poisoned.retune(c).expect("tuning");
            }
            if k == 1200 {
                saved = Some(*plain.state());
            }
            if k == 1700 {
                // a restored state, as fmi2SetFMUstate gives
                let s = saved.expect("saved at 1200");
                *plain.state_mut() = s;
                *poisoned.state_mut() = s;
            }
            poisoned.poison_spare();
            // Every seventh sample is refused (the state stays), as a diverged sample would be.
            let accept = |_: &ControllerOutput, _: &ControllerState| k % 7 != 3;
            let (a, ok_a) = plain.step_if(&x, &qd, 1e-3, accept);
            let (b, ok_b) = poisoned.step_if(&x, &qd, 1e-3, accept);
            assert_eq!(ok_a, ok_b, "config {n}, sample {k}");
            assert_eq!(bits(&a), bits(&b), "config {n}, sample {k}: outputs");
            assert_eq!(
                words(&plain),
                words(&poisoned),
                "config {n}, sample {k}: state"
            );
            assert!(
                words(&plain).iter().all(|w| f64::from_bits(*w).is_finite()),
                "config {n}, sample {k}: the run itself must stay finite"
            );
        }
    }
}
