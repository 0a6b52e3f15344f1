//! The controller step benchmark's input table (benches/fmi_step.rs `controller_*`): inputs
//! [x1..x4, qd, qd', qd'', qd''', qd''''] along an N-periodic tracking run, qd = 0.5 sin ωt with
//! ω = 2π/(N h), the link lagging it by a small 3ω ripple, x2 the exact derivative of x1, the motor
//! 2 % ahead of the link. Shared, via `#[path]`, by that bench and by examples/step_cost.rs and
//! examples/bit_dump.rs, whose `held` modes hold row N/3 of it.

#![allow(dead_code)]

use tsfuzzy_fmu::control::Trajectory;

/// Period of the table in samples (the bench's `N_TABLE`).
pub const N: usize = 4096;

/// Row i of the table for sample period h.
pub fn row(i: usize, h: f64) -> [f64; 9] {
    let w = 2.0 * std::f64::consts::PI / (N as f64 * h);
    let t = i as f64 * h;
    let qd = Trajectory::Sine { amp: 0.5, freq: w }.sample(t);
    let ph = 3.0 * w * t + 0.3;
    let x1 = qd[0] + 0.01 * ph.sin();
    let x2 = qd[1] + 0.01 * 3.0 * w * ph.cos();
    [
        x1,
        x2,
        1.02 * x1,
        1.02 * x2,
        qd[0],
        qd[1],
        qd[2],
        qd[3],
        qd[4],
    ]
}
