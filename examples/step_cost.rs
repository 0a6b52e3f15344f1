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
//! `held 3 lfm` the LFM's benchmark; further arguments name Boolean parameters to switch off
//! (`held 3 efm identifyInertias`). It prints the loop's thread CPU time per step, which leaves
//! out the time the loop waits for a core on a loaded machine (wall time alongside).
//!
//! `-- <steps> TsFuzzyMrac tracking [estimator] [efm|lfm] [set]` replays the inputs of a recorded
//! closed-loop run instead (the nominal arm tracking 0.5 sin t under 16-bit encoders,
//! tests/common/tracking_inputs.rs, 40 s recorded whatever `steps`; more steps replay it again on
//! a fresh instance, outside the timing, e.g. for `perf record`): fmi2SetReal
//! of the 9 inputs and fmi2DoStep per step, or (`set`) the fmi2SetReal alone, so the doStep of a
//! running controller is the difference of the two counts; further arguments (after `set`, or
//! `-` in its place) name Boolean parameters to switch off, as in `held`. The recording is the same work in
//! every run, so it drops out of the N/2N difference.

#[path = "../tests/common/held_inputs.rs"]
mod held_inputs;
#[path = "../tests/common/linked.rs"]
mod linked;
#[path = "../tests/common/tracking_inputs.rs"]
mod tracking_inputs;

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
    if std::env::args().nth(3).as_deref() == Some("tracking") {
        let estimator = std::env::args().nth(4).and_then(|a| a.parse().ok());
        let lfm = std::env::args().nth(5).as_deref() == Some("lfm");
        let set_only = std::env::args().nth(6).as_deref() == Some("set");
        tracking(steps, estimator, lfm, set_only);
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
    let row = |i: usize| held_inputs::row(i, 1e-3);
    let c = linked::instantiate(id, "step_cost");
    let inputs: Vec<u32> = [
        "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
    ]
    .iter()
    .map(|n| linked::vr(id, n))
    .collect();
    // Further arguments name Boolean parameters to switch off (e.g. identifyInertias).
    configure(c, id, estimator, lfm, std::env::args().skip(6));
    // SAFETY: c is a live component; the arrays hold as many elements as passed.
    unsafe {
        let r0 = row(0);
        assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 9, r0.as_ptr()), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let r = row(4096 / 3);
        assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 9, r.as_ptr()), Status::Ok);
        let (t0, c0) = (std::time::Instant::now(), thread_cpu_s());
        for k in 0..steps {
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, FMI2_FALSE), Status::Ok);
        }
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), thread_cpu_s() - c0);
        let u = linked::vr(id, "u");
        let mut y = 0.0;
        assert_eq!(fmi2GetReal(c, &u, 1, &mut y), Status::Ok);
        fmi2FreeInstance(c);
        println!(
            "{id} held: {steps} steps, {:.1} ns per step thread CPU time ({:.1} ns wall), u = {y}",
            cpu / steps as f64 * 1e9,
            wall / steps as f64 * 1e9
        );
    }
}

/// The recorded tracking run's inputs replayed: set + doStep (or set alone) per step.
fn tracking(steps: usize, estimator: Option<i32>, lfm: bool, set_only: bool) {
    use tsfuzzy_fmu::control::FuzzyModel;
    let id = "TsFuzzyMrac";
    let model = if lfm {
        FuzzyModel::Lfm
    } else {
        FuzzyModel::Efm
    };
    let rec = tracking_inputs::record(model, tracking_inputs::STEPS);
    let inputs: Vec<u32> = [
        "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
    ]
    .iter()
    .map(|n| linked::vr(id, n))
    .collect();
    // A fresh instance at the recording's first sample.
    let start = || {
        let c = linked::instantiate(id, "step_cost");
        // Further arguments (after `set` or in its place) name Boolean parameters to switch off.
        let switches = std::env::args().skip(6).filter(|a| a != "set" && a != "-");
        configure(c, id, estimator, lfm, switches);
        let r0 = rec.inputs[0];
        // SAFETY: c is a live component; nine inputs.
        unsafe {
            assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 9, r0.as_ptr()), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        }
        c
    };
    let u = linked::vr(id, "u");
    let (mut y, mut last) = (0.0, 0);
    let (mut wall, mut cpu) = (0.0, 0.0);
    let mut left = steps;
    // More steps than the recording holds replay it again on a fresh instance (outside the
    // timing), e.g. for a sampling profiler.
    while left > 0 {
        let n = left.min(rec.inputs.len());
        let c = start();
        // SAFETY: c is a live component; the arrays hold as many elements as passed.
        unsafe {
            let (t0, c0) = (std::time::Instant::now(), thread_cpu_s());
            for (k, r) in rec.inputs[..n].iter().enumerate() {
                assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 9, r.as_ptr()), Status::Ok);
                if !set_only {
                    assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, FMI2_FALSE), Status::Ok);
                }
            }
            wall += t0.elapsed().as_secs_f64();
            cpu += thread_cpu_s() - c0;
            assert_eq!(fmi2GetReal(c, &u, 1, &mut y), Status::Ok);
            fmi2FreeInstance(c);
        }
        (last, left) = (n, left - n);
    }
    let same = set_only
        || estimator.is_some_and(|e| e != 3)
        || std::env::args().len() > 7
        || y.to_bits() == rec.u[last - 1].to_bits();
    println!(
        "{id} tracking{}: {steps} steps, {:.1} ns per step thread CPU time ({:.1} ns wall), u = {y}{}",
        if set_only { " (set only)" } else { "" },
        cpu / steps as f64 * 1e9,
        wall / steps as f64 * 1e9,
        if same { "" } else { " (differs from the recording's torque)" }
    );
}

/// The controller's set-up before initialization ends: the estimator (when given), EFM or LFM,
/// and the named Boolean parameters switched off.
fn configure(
    c: *mut std::ffi::c_void,
    id: &str,
    estimator: Option<i32>,
    lfm: bool,
    switched_off: impl Iterator<Item = String>,
) {
    let set_int = |name: &str, v: i32| {
        let vr = linked::vr(id, name);
        // SAFETY: c is a live component; one-element arrays.
        assert_eq!(unsafe { fmi2SetInteger(c, &vr, 1, &v) }, Status::Ok);
    };
    if let Some(e) = estimator {
        set_int("estimator", e);
    }
    set_int("fuzzyModel", if lfm { 2 } else { 1 });
    for a in switched_off {
        let vr = linked::vr(id, &a);
        // SAFETY: c is a live component; one-element arrays.
        assert_eq!(unsafe { fmi2SetBoolean(c, &vr, 1, &0) }, Status::Ok);
    }
}

/// This thread's CPU time (CLOCK_THREAD_CPUTIME_ID), s: leaves out the time the
/// loop waits for a core on a loaded machine.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime failed");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
