//! The standstill fade of the encoder estimator (docs/formulation.md §7h): the fast link-side
//! lumped terms leave the torque only when the reference rests at the hanging position.
//!
//! - While the reference moves, the fade must not touch the controller at all: the torque of a
//!   tracking run is the same, bit for bit, as with the fade switched off (`standstill_band = 0`),
//!   and the weight is 1 at every sample.
//! - At rest the slow part of d̂1 stays in the torque, so a constant load on the link is still
//!   rejected: regulation under a load the controller was not told about settles on the target
//!   (with the fast terms faded and no slow part the arm rests 9.2e-4 rad off it).
//! - The weight is the documented function of the reference.
//!
//! The regulation bar under 16-bit encoders is checked through the FMU
//! (tests/python/test_robust.py).

use tsfuzzy_fmu::control::{Controller, ControllerConfig, FuzzyModel, Trajectory};
use tsfuzzy_fmu::plant::sensor::{SensorConfig, Sensors, VelocitySensor};
use tsfuzzy_fmu::plant::{advance, FlexibleJointParams};

const H: f64 = 1e-3;

fn sixteen_bit() -> SensorConfig {
    SensorConfig {
        link_counts: 65536,
        motor_counts: 65536,
        velocity: VelocitySensor::Tachometer,
        velocity_noise: 1e-2,
        seed: 7,
    }
}

/// Torques and weights of a run of `cfg` on the paper's arm under 16-bit encoders.
fn torques(cfg: ControllerConfig, traj: Trajectory, q0: f64, seconds: f64) -> Vec<(f64, f64)> {
    let p = FlexibleJointParams::default();
    let mut ctl = Controller::new(cfg).expect("valid config");
    ctl.reset();
    let mut sensors = Sensors::new(sixteen_bit());
    let mut x = [q0, 0.0, p.rest_motor_angle(q0), 0.0];
    let n = (seconds / H).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * H;
        let y = if i == 0 {
            sensors.start(&x)
        } else {
            sensors.measure(&x, H)
        };
        let o = ctl.step(&y, &traj.sample(t), H);
        out.push((o.u, o.lumped_weight));
        x = advance(&p, t, &x, o.u, H, 1e-4);
    }
    out
}

#[test]
fn tracking_is_untouched_by_the_fade() {
    let sine = Trajectory::Sine {
        amp: 0.5,
        freq: 1.0,
    };
    for model in [FuzzyModel::Efm, FuzzyModel::Lfm] {
        let cfg = ControllerConfig {
            fuzzy_model: model,
            ..Default::default()
        };
        assert!(cfg.standstill_band > 0.0, "the fade is on by default");
        let with = torques(cfg, sine, 0.0, 8.0);
        let without = torques(
            ControllerConfig {
                standstill_band: 0.0,
                ..cfg
            },
            sine,
            0.0,
            8.0,
        );
        for (i, ((u, w), (u0, w0))) in with.iter().zip(&without).enumerate() {
            assert_eq!(
                *w, 1.0,
                "{model:?}: weight {w} at sample {i} of a tracking run"
            );
            assert_eq!(*w0, 1.0);
            assert_eq!(
                u.to_bits(),
                u0.to_bits(),
                "{model:?}: torque differs at sample {i}"
            );
        }
    }
}

#[test]
fn the_weight_falls_to_zero_at_rest_at_the_hanging_position() {
    let run = torques(
        ControllerConfig::default(),
        Trajectory::Regulation,
        0.5,
        3.0,
    );
    // The start-up blend carries the reference from 0.5 rad to 0 over startupTime = 1 s.
    assert_eq!(run[0].1, 1.0);
    assert!(
        run[1500..].iter().all(|&(_, w)| w < 1e-3),
        "weight after 1.5 s"
    );
    assert!(
        run[2500..].iter().all(|&(_, w)| w < 1e-9),
        "weight after 2.5 s"
    );
}

#[test]
fn the_weight_is_the_documented_function_of_the_reference() {
    let ctl = Controller::new(ControllerConfig::default()).expect("valid");
    let band = ControllerConfig::default().standstill_band;
    let zero = [0.0; 4];
    let w = |qd: [f64; 5], xm: [f64; 4]| ctl.lumped_weight(&qd, &xm);
    assert_eq!(w([0.0; 5], zero), 0.0);
    // |qd| + |q̇d|·1 s + |q̈d|·1 s², the derivatives of order 3 and 4 left out
    let half = 0.5;
    assert!((w([0.25 * band, -0.125 * band, 0.125 * band, 9.0, 9.0], zero) - half).abs() < 1e-15);
    // the reference model's state counts the same way, the larger of the two wins
    assert!((w([0.0; 5], [0.0, -half * band, 0.0, 7.0]) - half).abs() < 1e-15);
    assert_eq!(w([0.0; 5], [0.0, 0.0, -2.0 * band, 0.0]), 1.0);
    assert_eq!(w([-band, 0.0, 0.0, 0.0, 0.0], zero), 1.0);
    let off = Controller::new(ControllerConfig {
        standstill_band: 0.0,
        ..Default::default()
    })
    .expect("valid");
    assert_eq!(off.lumped_weight(&[0.0; 5], &zero), 1.0);
}

/// One RK4 step of the arm with a constant torque `load` on the link, which the plant model
/// (and the controller's) do not have.
fn advance_with_load(p: &FlexibleJointParams, t: f64, x: &[f64; 4], u: f64, load: f64) -> [f64; 4] {
    let f = |t: f64, x: &[f64; 4]| {
        let mut d = p.derivatives(t, x, u);
        d[1] += load / p.link_inertia;
        d
    };
    let n = 10;
    let dt = H / n as f64;
    let mut x = *x;
    for s in 0..n {
        let t = t + s as f64 * dt;
        let add = |x: &[f64; 4], k: &[f64; 4], c: f64| {
            let mut y = *x;
            for i in 0..4 {
                y[i] += c * k[i];
            }
            y
        };
        let k1 = f(t, &x);
        let k2 = f(t + 0.5 * dt, &add(&x, &k1, 0.5 * dt));
        let k3 = f(t + 0.5 * dt, &add(&x, &k2, 0.5 * dt));
        let k4 = f(t + dt, &add(&x, &k3, dt));
        for i in 0..4 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

#[test]
fn a_constant_load_on_the_link_is_still_rejected_at_rest() {
    // 0.02 N·m on the link, 0.8 % of the gravity torque per radian (M0 g L = 2.63 N·m).
    let load = 0.02;
    let p = FlexibleJointParams {
        mass_amplitude: 0.0,
        ..Default::default()
    };
    let mut ctl = Controller::new(ControllerConfig::default()).expect("valid config");
    ctl.reset();
    let q0 = 0.3;
    let mut x = [q0, 0.0, p.rest_motor_angle(q0), 0.0];
    let (mut worst, mut weight) = (0.0f64, 1.0);
    for i in 0..(8.0 / H) as usize {
        let t = i as f64 * H;
        let o = ctl.step(&x, &Trajectory::Regulation.sample(t), H);
        x = advance_with_load(&p, t, &x, o.u, load);
        if t >= 5.0 {
            worst = worst.max(x[0].abs());
            weight = o.lumped_weight;
        }
    }
    assert!(
        weight < 1e-9,
        "the reference rests at 0: the fade is complete ({weight:e})"
    );
    assert!(
        worst < 1e-6,
        "max |x1| after 5 s under a 0.02 N·m load: {worst:e} rad"
    );
}
