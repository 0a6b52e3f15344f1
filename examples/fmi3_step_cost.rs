//! The FMI 3.0 counterpart of `step_cost`: a fixed Co-Simulation step workload per model through
//! the linked FMI 3.0 exports (set the Float64 inputs, fmi3DoStep, get the Float64 outputs,
//! h = 1 ms), for instruction counts that do not depend on machine load: run it under
//! `valgrind --tool=cachegrind --cache-sim=no` with N and 2N steps; the difference of the two
//! instruction totals over N is the cost of one step.
//!
//! `cargo run --release --example fmi3_step_cost -- <steps> [model]`

use std::ffi::CString;
use tsfuzzy_fmu::fmi::vocabulary::{BaseType, Causality};
use tsfuzzy_fmu::fmi2::types::Status;
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::variables::Fmi3Variables;
use tsfuzzy_fmu::fmi3InstantiateCoSimulation;
use tsfuzzy_fmu::models::registry::MODELS;

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let only = std::env::args().nth(2);
    for spec in MODELS {
        let id = spec.model_identifier;
        if only.as_deref().is_some_and(|m| m != id) {
            continue;
        }
        let vars = Fmi3Variables::new((spec.interface)());
        // (value references of the Float64 variables of causality c, their element count)
        let select = |c: Causality| -> (Vec<u32>, usize) {
            let v: Vec<_> = vars
                .iter()
                .filter(|v| v.base == BaseType::Real && v.causality == c)
                .collect();
            let n = v.iter().map(|v| v.elements.len()).sum();
            (v.iter().map(|v| v.value_reference).collect(), n)
        };
        let ((inp, n_in), (out, n_out)) = (select(Causality::Input), select(Causality::Output));
        let (mut x, mut y) = (vec![0.0; n_in], vec![0.0; n_out]);
        let (name, token) = (
            CString::new("step_cost").unwrap(),
            CString::new(spec.guid).unwrap(),
        );
        let t0 = std::time::Instant::now();
        // SAFETY: valid strings, no logger; the arrays hold as many elements as passed; the
        // instance is freed once.
        unsafe {
            let c = fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                std::ptr::null_mut(),
            );
            assert!(!c.is_null(), "fmi3InstantiateCoSimulation({id}) failed");
            let init = fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0);
            assert_eq!(init, Status::Ok);
            assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            for k in 0..steps {
                let t = k as f64 * 1e-3;
                x.iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v = 0.1 * (t + i as f64).sin());
                if n_in > 0 {
                    let s = fmi3SetFloat64(c, inp.as_ptr(), inp.len(), x.as_ptr(), n_in);
                    assert_eq!(s, Status::Ok);
                }
                let s = fmi3DoStep(
                    c,
                    t,
                    1e-3,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                );
                assert_eq!(s, Status::Ok);
                let s = fmi3GetFloat64(c, out.as_ptr(), out.len(), y.as_mut_ptr(), n_out);
                assert_eq!(s, Status::Ok);
            }
            fmi3FreeInstance(c);
        }
        println!("{id}: {steps} steps in {:?}, y[0] = {}", t0.elapsed(), y[0]);
    }
}
