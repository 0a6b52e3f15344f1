//! A fixed step workload per model through the C ABI (the linked exports), for instruction
//! counts that do not depend on machine load: run it under
//! `valgrind --tool=cachegrind --cache-sim=no` with N and 2N steps; the difference of the two
//! instruction totals over N is the cost of one step (set inputs + fmi2DoStep + get outputs,
//! the benchmark's pattern, h = 1 ms).
//!
//! `cargo run --release --example step_cost -- <steps> [model]`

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
