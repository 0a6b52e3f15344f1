//! The generic TS MRAC (`control::ts_mrac`) of examples/ts/pendulum.toml or motor_pendulum.toml on
//! the plant it was extracted from (`plant::pendulum`, the code of the `Pendulum` and
//! `MotorPendulum` FMUs), in one process, with the plant's 16-bit encoder: the tracking error of
//! qd = 0.5 sin(w t) for the nominal plant and for the parameter sets of
//! examples/ts/parameters_30_percent_off.toml, adaptive and with the fixed initial gains. A probe
//! of the proposed design keys, not the FMU test of issue 21 item 4 (that needs the generated
//! controller FMU).
//!
//! `cargo run --release --example ts_pendulum_probe -- [pendulum|motor_pendulum] [T] [w]`
//! (defaults: pendulum, T = 6 s, w = 1 rad/s, the run of tests/python/test_ts_pendulum_tracking.py;
//! the environment variables GAMMA_BAR, SIGMA, OMEGA0 and BW override those design keys; TACHO = s
//! also feeds the velocity with noise s rad/s, declared as a measured derivative).

use std::f64::consts::PI;
use std::sync::Arc;
use tsfuzzy_fmu::control::ts_model::MeasuredDerivative;
use tsfuzzy_fmu::control::ts_model::{parse, MAX_ORDER};
use tsfuzzy_fmu::control::ts_mrac::{TsDesign, TsMrac, TsTuning};
use tsfuzzy_fmu::plant::sensor::NoiseGenerator;
use tsfuzzy_fmu::plant::{HeldInputPlant, MotorPendulumParams, PendulumParams};

const COUNTS: f64 = 65536.0;

fn quantise(q: f64) -> f64 {
    let step = 2.0 * PI / COUNTS;
    (q / step).round() * step
}

/// qd = 0.5 sin(w t) and its derivatives 1..=n.
fn reference(t: f64, w: f64, n: usize) -> [f64; MAX_ORDER + 1] {
    let mut yd = [0.0; MAX_ORDER + 1];
    for (k, v) in yd.iter_mut().enumerate().take(n + 1) {
        *v = 0.5 * w.powi(k as i32) * (w * t + k as f64 * PI / 2.0).sin();
    }
    yd
}

enum Plant {
    Pendulum(PendulumParams),
    Motor(MotorPendulumParams),
}

impl Plant {
    fn set(&mut self, name: &str, v: f64) {
        let p = match self {
            Plant::Pendulum(p) => p,
            Plant::Motor(m) => {
                match name {
                    "Ra" => m.resistance = v,
                    "La" => m.inductance = v,
                    "Kt" => m.torque_constant = v,
                    _ => {}
                }
                &mut m.pendulum
            }
        };
        match name {
            "J" => p.inertia = v,
            "b" => p.damping = v,
            "m" => p.mass = v,
            "g" => p.gravity = v,
            "l" => p.length = v,
            _ => {}
        }
    }
}

/// (RMS of q - qd over t >= 1 s, max |q - qd| there, peak |u|, the identified input-gain factor
/// β at the end: 1 without identification). `tacho`: the velocity with this
/// noise (standard deviation, rad/s) is measured too (TACHO, with the model file's
/// `[measurements]` declaring it).
fn run(
    plant: &Plant,
    design: &Arc<TsDesign>,
    tuning: TsTuning,
    t_end: f64,
    w: f64,
    tacho: Option<f64>,
) -> [f64; 4] {
    let mut ctrl = TsMrac::new(design.clone(), tuning).expect("tuning");
    let mut rng = NoiseGenerator::new(1);
    let n = design.n;
    let h = design.period;
    let steps = (t_end / h).round() as usize;
    let mut x = [0.0f64; 3];
    let (mut sq, mut count, mut worst, mut peak) = (0.0, 0usize, 0.0f64, 0.0f64);
    for k in 0..steps {
        let t = k as f64 * h;
        let yd = reference(t, w, n);
        let e = x[0] - yd[0];
        if t >= 1.0 {
            sq += e * e;
            count += 1;
            worst = worst.max(e.abs());
        }
        let u = match tacho {
            None => ctrl.step(quantise(x[0]), &yd, h).u,
            Some(s) => {
                let mut dy = [0.0; MAX_ORDER];
                dy[1] = x[1] + s * rng.normal_pair().0;
                ctrl.step_measured(quantise(x[0]), &dy, &yd, h).u
            }
        };
        peak = peak.max(u.abs());
        match plant {
            Plant::Pendulum(p) => {
                let next = p.advance(&[x[0], x[1]], u, h, 1e-3);
                x = [next[0], next[1], 0.0];
            }
            Plant::Motor(m) => x = m.advance(&x, u, h, 1e-3),
        }
        if !x[0].is_finite() {
            return [f64::INFINITY; 4];
        }
    }
    [
        (sq / count.max(1) as f64).sqrt(),
        worst,
        peak,
        ctrl.state.gid[0],
    ]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let stem = args.first().map_or("pendulum", |s| s.as_str());
    let t_end: f64 = args.get(1).map_or(6.0, |s| s.parse().expect("T"));
    let w: f64 = args.get(2).map_or(1.0, |s| s.parse().expect("w"));
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/examples/ts/{stem}.toml")).expect("file");
    let mut model = parse(&text, true).unwrap_or_else(|e| panic!("{stem}.toml: {e}"));
    // Exploration: override design keys from the environment (GAMMA_BAR, SIGMA, OMEGA0, BW).
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(v) = env("GAMMA_BAR") {
        model.gamma_bar = v;
    }
    if let Some(v) = env("SIGMA") {
        model.sigma = v;
    }
    if let Some(v) = env("OMEGA0") {
        model.omega0 = v;
    }
    if let Some(v) = env("BW") {
        model.estimator_bandwidth = v;
    }
    // TACHO = noise (rad/s): the velocity measured as well, declared with that noise against the
    // encoder's quantisation noise (step / sqrt 12).
    let tacho = env("TACHO");
    if let Some(s) = tacho {
        model.y_noise = Some(2.0 * PI / COUNTS / 12f64.sqrt());
        model.measured = vec![MeasuredDerivative { order: 1, noise: s }];
    }
    let design = Arc::new(TsDesign::new(&model, model.period).expect("design"));
    let adaptive = TsTuning::from_model(&model);
    let fixed = TsTuning {
        adaptive: false,
        ..adaptive
    };
    let cases =
        std::fs::read_to_string(format!("{root}/examples/ts/parameters_30_percent_off.toml"))
            .expect("cases");
    let cases: toml::Table = cases.parse().expect("TOML");
    let nominal = if stem == "pendulum" {
        Plant::Pendulum(PendulumParams::default())
    } else {
        Plant::Motor(MotorPendulumParams::default())
    };
    let mut runs = vec![("nominal".to_string(), nominal)];
    for c in cases["case"].as_array().expect("[[case]]") {
        if c["model"].as_str() != Some(&format!("{stem}.toml")) {
            continue;
        }
        let mut p = if stem == "pendulum" {
            Plant::Pendulum(PendulumParams::default())
        } else {
            Plant::Motor(MotorPendulumParams::default())
        };
        for (k, v) in c["set"].as_table().expect("set") {
            p.set(k, v.as_float().expect("number"));
        }
        runs.push((c["name"].as_str().unwrap_or("?").to_string(), p));
    }
    println!(
        "{stem}.toml, qd = 0.5 sin({w} t), {t_end} s, 16-bit encoder, period {} s; error over t >= 1 s",
        model.period
    );
    println!("case | adaptive RMS | max | peak u | beta | fixed RMS | max | peak u");
    println!("---|---|---|---|---|---|---|---");
    for (name, plant) in &runs {
        let a = run(plant, &design, adaptive, t_end, w, tacho);
        let f = run(plant, &design, fixed, t_end, w, tacho);
        println!(
            "{name} | {:.3e} | {:.3e} | {:.3} | {:.3} | {:.3e} | {:.3e} | {:.3}",
            a[0], a[1], a[2], a[3], f[0], f[1], f[2]
        );
    }
}
