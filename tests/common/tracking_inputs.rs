//! The controller's inputs along a real closed-loop run, for the step benchmarks that replay
//! them: the nominal arm (FlexibleJointParams::default, at rest at π/6) tracking qd = 0.5 sin t
//! under the default controller (EFM or LFM, estimator 3, adaptive), 16-bit encoders on both
//! angles and 1e-2 rad/s tachometer noise, h = 1 ms, the plant advanced by one exponential-RK4
//! sub-step per sample. Shared by benches/fmi_step.rs and examples/step_cost.rs (via `#[path]`).

#![allow(dead_code)]

use tsfuzzy_fmu::control::{Controller, ControllerConfig, FuzzyModel, Trajectory};
use tsfuzzy_fmu::plant::sensor::{SensorConfig, Sensors, VelocitySensor};
use tsfuzzy_fmu::plant::{advance, FlexibleJointParams};

/// Samples of a recording: 40 s of tracking.
pub const STEPS: usize = 40_000;

/// One recording: the inputs [y1..y4, qd, qd', qd'', qd''', qd''''] of every sample and the
/// torque the controller returned for it.
pub struct Recording {
    pub inputs: Vec<[f64; 9]>,
    pub u: Vec<f64>,
}

/// `steps` samples of the closed loop described above (the controller in plain Rust).
pub fn record(model: FuzzyModel, steps: usize) -> Recording {
    let h = 1e-3;
    let p = FlexibleJointParams::default();
    let mut ctl = Controller::new(ControllerConfig {
        fuzzy_model: model,
        ..Default::default()
    })
    .expect("default design");
    let mut sens = Sensors::new(SensorConfig {
        link_counts: 65_536,
        motor_counts: 65_536,
        velocity: VelocitySensor::Tachometer,
        velocity_noise: 1e-2,
        seed: 1,
    });
    let tr = Trajectory::Sine {
        amp: 0.5,
        freq: 1.0,
    };
    let q0 = std::f64::consts::FRAC_PI_6;
    let mut x = [q0, 0.0, p.rest_motor_angle(q0), 0.0];
    let mut rec = Recording {
        inputs: Vec::with_capacity(steps),
        u: Vec::with_capacity(steps),
    };
    for i in 0..steps {
        let t = i as f64 * h;
        let qd = tr.sample(t);
        let y = if i == 0 {
            sens.start(&x)
        } else {
            sens.measure(&x, h)
        };
        let out = ctl.step(&y, &qd, h);
        rec.inputs
            .push([y[0], y[1], y[2], y[3], qd[0], qd[1], qd[2], qd[3], qd[4]]);
        rec.u.push(out.u);
        x = advance(&p, t, &x, out.u, h, h);
    }
    rec
}
