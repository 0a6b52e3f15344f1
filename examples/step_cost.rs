//! A fixed step workload per model through the C ABI (the linked exports), for instruction
//! counts that do not depend on machine load: run it under
//! `valgrind --tool=cachegrind --cache-sim=no` with N and 2N steps; the difference of the two
//! instruction totals over N is the cost of one step (set inputs + fmi2DoStep + get outputs,
//! the benchmark's pattern, h = 1 ms).
//!
//! `cargo run --release --example step_cost -- <steps> [model]`
//!
//! `-- <steps> TsFuzzyMrac held [estimator]` is the benchmark `controller_EFM/doStep` instead
//! (benches/fmi_step.rs): EFM, adaptive, the inputs set once to the bench's row and held, only
//! fmi2DoStep in the loop; `estimator` is the item (1 = ESO, 3 = encoders, the default), and
//! `held 3 lfm` the LFM's benchmark.

#[path = "../tests/common/linked.rs"]
mod linked;

use tsfuzzy_fmu::fmi::Causality;
use tsfuzzy_fmu::fmi2::exports::*;
use tsfuzzy_fmu::fmi2::types::{Status, FMI2_FALSE};
use tsfuzzy_fmu::models::registry;

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let only = std::env::args().nth(2);
    if std::env::args().nth(3).as_deref() == Some("held") {
        let estimator = std::env::args().nth(4).and_then(|a| a.parse().ok());
        let lfm = std::env::args().nth(5).as_deref() == Some("lfm");
        held(steps, estimator, lfm);
        return;
    }
    for spec in registry::MODELS {
        let id = spec.model_identifier;
        if only.as_deref().is_some_and(|m| m != id) {
            continue;
        }
        let (inp, _) = linked::real_vars(id, Causality::Input);
        let (out, _) = linked::real_vars(id, Causality::Output);
        let c = linked::instantiate(id, "step_cost");
        let (mut x, mut y) = (vec![0.0; inp.len()], vec![0.0; out.len()]);
        let t0 = std::time::Instant::now();
        // SAFETY: c is a live component; the arrays hold as many elements as passed.
        unsafe {
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            for k in 0..steps {
                let t = k as f64 * 1e-3;
                x.iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v = 0.1 * (t + i as f64).sin());
                assert_eq!(
                    fmi2SetReal(c, inp.as_ptr(), inp.len(), x.as_ptr()),
                    Status::Ok
                );
                assert_eq!(fmi2DoStep(c, t, 1e-3, FMI2_FALSE), Status::Ok);
                assert_eq!(
                    fmi2GetReal(c, out.as_ptr(), out.len(), y.as_mut_ptr()),
                    Status::Ok
                );
            }
            fmi2FreeInstance(c);
        }
        println!("{id}: {steps} steps in {:?}, y[0] = {}", t0.elapsed(), y[0]);
    }
}

/// The bench's `controller_EFM/doStep`: inputs held at row N/3 of its 4096-sample table.
fn held(steps: usize, estimator: Option<i32>, lfm: bool) {
    let id = "TsFuzzyMrac";
    let row = |i: usize| {
        let w = 2.0 * std::f64::consts::PI / (4096.0 * 1e-3);
        let t = i as f64 * 1e-3;
        let qd = tsfuzzy_fmu::control::Trajectory::Sine { amp: 0.5, freq: w }.sample(t);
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
    };
    let c = linked::instantiate(id, "step_cost");
    let inputs: Vec<u32> = [
        "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
    ]
    .iter()
    .map(|n| linked::vr(id, n))
    .collect();
    let set_int = |name: &str, v: i32| {
        let vr = linked::vr(id, name);
        // SAFETY: c is a live component; one-element arrays.
        assert_eq!(unsafe { fmi2SetInteger(c, &vr, 1, &v) }, Status::Ok);
    };
    if let Some(e) = estimator {
        set_int("estimator", e);
    }
    set_int("fuzzyModel", if lfm { 2 } else { 1 });
    let t0 = std::time::Instant::now();
    // SAFETY: c is a live component; the arrays hold as many elements as passed.
    unsafe {
        let r0 = row(0);
        assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 9, r0.as_ptr()), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let r = row(4096 / 3);
        assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 9, r.as_ptr()), Status::Ok);
        for k in 0..steps {
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, FMI2_FALSE), Status::Ok);
        }
        let u = linked::vr(id, "u");
        let mut y = 0.0;
        assert_eq!(fmi2GetReal(c, &u, 1, &mut y), Status::Ok);
        fmi2FreeInstance(c);
        println!("{id} held: {steps} steps in {:?}, u = {y}", t0.elapsed());
    }
}
