//! The controller generated from examples/ts/motor_pendulum.toml on the motor pendulum with every
//! parameter 30 % off (J, m, Ra, La + 30 %, Kt − 30 %: the input gain 59 % below the model's),
//! 16-bit encoder, qd = 0.5 sin t, 6 s, in one process (`plant::MotorPendulumParams`, the code of
//! the MotorPendulum FMU): the figures of docs/ts-model.md, "Identification of the input gain".
//!
//! `cargo run --release --example ts_motor_all_off` prints the RMS error over 1..6 s, the
//! samples at the voltage limit after 1 s, the range of rule 1's K[1] and L over the run, the
//! largest |f̂| and the identified factor β. Environment: NOID=1 drops the file's identification of
//! the input gain, B0=value sets estimator_input_gain, COMP=1 the disturbance compensation,
//! FIXED=1 the fixed gains, NOMINAL=1 the nominal plant.

use std::f64::consts::PI;
use std::sync::Arc;
use tsfuzzy_fmu::control::ts_model::{parse, MAX_ORDER};
use tsfuzzy_fmu::control::ts_mrac::{TsDesign, TsMrac, TsTuning};
use tsfuzzy_fmu::plant::{HeldInputPlant, MotorPendulumParams};

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/examples/ts/motor_pendulum.toml"))
        .expect("examples/ts/motor_pendulum.toml");
    let mut model = parse(&text, true).expect("model file");
    let flag = |k: &str| std::env::var_os(k).is_some();
    if flag("NOID") {
        model.input_gain_id = None;
    }
    if let Some(b0) = std::env::var("B0").ok().and_then(|v| v.parse().ok()) {
        model.estimator_input_gain = Some(b0);
    }
    let design = Arc::new(TsDesign::new(&model, model.period).expect("design"));
    let mut tuning = TsTuning::from_model(&model);
    tuning.adaptive = !flag("FIXED");
    tuning.disturbance_compensation = flag("COMP");
    let mut c = TsMrac::new(design.clone(), tuning).expect("tuning");
    let mut p = MotorPendulumParams::default();
    if !flag("NOMINAL") {
        p.pendulum.inertia = 0.0078;
        p.pendulum.mass = 0.26;
        p.resistance = 2.6;
        p.inductance = 0.0026;
        p.torque_constant = 0.175;
    }
    let h = model.period;
    let step = 2.0 * PI / 65536.0;
    let mut x = [0.0f64; 3];
    let (mut sq, mut count, mut saturated) = (0.0, 0usize, 0usize);
    let (mut k_lo, mut k_hi, mut l_lo, mut l_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let mut f_max = 0.0f64;
    for k in 0..(6.0 / h).round() as usize {
        let t = k as f64 * h;
        let mut yd = [0.0; MAX_ORDER + 1];
        for (i, v) in yd.iter_mut().enumerate().take(4) {
            *v = 0.5 * (t + i as f64 * PI / 2.0).sin();
        }
        let o = c.step((x[0] / step).round() * step, &yd, h);
        if t >= 1.0 {
            sq += (x[0] - yd[0]).powi(2);
            count += 1;
            if o.u.abs() >= tuning.u_max {
                saturated += 1;
            }
        }
        k_lo = k_lo.min(c.state.k[0][0]);
        k_hi = k_hi.max(c.state.k[0][0]);
        l_lo = l_lo.min(c.state.l[0]);
        l_hi = l_hi.max(c.state.l[0]);
        f_max = f_max.max(o.f_hat.abs());
        x = p.advance(&x, o.u, h, 1e-3);
    }
    let beta_true = p.torque_constant / (p.pendulum.inertia * p.inductance) / design.b0;
    println!(
        "RMS {:.3e} rad over 1..6 s; {saturated} of {count} samples at the limit after 1 s",
        (sq / count as f64).sqrt()
    );
    println!(
        "rule 1: K[1] {k_lo:.1}..{k_hi:.1} V/rad (start {:.1}), L {l_lo:.3e}..{l_hi:.3e} (start {:.3e}); max |fHat| {f_max:.3e}",
        design.k0[0][0], design.l0[0]
    );
    println!("beta {:.4} (true {beta_true:.4})", c.state.gid[0]);
}
