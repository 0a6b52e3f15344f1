//! What the FMI 3.0 layer costs over the FMI 2.0 one, on the master's per-sample pattern for the
//! controller (set the 9 inputs, one sample, get u), h = 1 ms, adaptation on, EFM:
//!   `fmi2/set9_doStep_get1`       fmi2SetReal(9) + fmi2DoStep + fmi2GetReal(1);
//!   `fmi3/set6_doStep_get1`       fmi3SetFloat64(x as one array + 5 scalars = 9 values) +
//!                                 fmi3DoStep + fmi3GetFloat64(1);
//!   `fmi3_scheduled/set6_activate_get1`  the same with fmi3ActivateModelPartition (Scheduled
//!                                 Execution) in place of fmi3DoStep.
//! Inputs vary every call (a tracking run, N-periodic). Run with `cargo bench --bench fmi3_step`.

use criterion::{black_box, Criterion};
use std::ffi::CString;
use std::ptr::null_mut;
use std::time::Duration;
use tsfuzzy_fmu::control::Trajectory;
use tsfuzzy_fmu::fmi2::exports::*;
use tsfuzzy_fmu::fmi2::types::{CallbackFunctions, Status, FMI2_CO_SIMULATION, FMI2_FALSE};
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::scheduled_execution::fmi3ActivateModelPartition;
use tsfuzzy_fmu::models::registry;
use tsfuzzy_fmu::{
    fmi2Instantiate, fmi3InstantiateCoSimulation, fmi3InstantiateScheduledExecution,
};

const H: f64 = 1e-3;
const N: usize = 4096;

/// [x1..x4, qd, qd', qd'', qd''', qd''''] of a tracking run with a small ripple on the link.
fn inputs() -> Vec<[f64; 9]> {
    let w = 2.0 * std::f64::consts::PI / (N as f64 * H);
    let tr = Trajectory::Sine { amp: 0.5, freq: w };
    (0..N)
        .map(|i| {
            let t = i as f64 * H;
            let q = tr.sample(t);
            let ph = 3.0 * w * t + 0.3;
            let (x1, x2) = (q[0] + 0.01 * ph.sin(), q[1] + 0.03 * w * ph.cos());
            [x1, x2, 1.02 * x1, 1.02 * x2, q[0], q[1], q[2], q[3], q[4]]
        })
        .collect()
}

fn guid() -> CString {
    CString::new(registry::guid_of("TsFuzzyMrac")).unwrap()
}

fn ok(s: Status, what: &str) {
    assert_eq!(s, Status::Ok, "{what}");
}

fn bench_fmi2(c: &mut Criterion, table: &[[f64; 9]]) {
    let iface = (registry::by_identifier("TsFuzzyMrac").unwrap().interface)();
    let names = [
        "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
    ];
    let vr: Vec<u32> = names
        .iter()
        .map(|n| iface.by_name(n).unwrap().value_reference)
        .collect();
    let u = [iface.by_name("u").unwrap().value_reference];
    let callbacks = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    };
    let (name, guid) = (CString::new("b2").unwrap(), guid());
    // SAFETY: valid strings and callbacks; the instance is freed once at the end.
    unsafe {
        let f = fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!f.is_null());
        ok(fmi2SetupExperiment(f, 0, 0.0, 0.0, 0, 0.0), "setup");
        ok(fmi2EnterInitializationMode(f), "enter");
        ok(fmi2ExitInitializationMode(f), "exit");
        let (mut k, mut out) = (0usize, [0.0]);
        c.bench_function("fmi2/set9_doStep_get1", |b| {
            b.iter(|| {
                let x = &table[k % N];
                ok(fmi2SetReal(f, vr.as_ptr(), 9, x.as_ptr()), "set");
                ok(fmi2DoStep(f, k as f64 * H, H, FMI2_FALSE), "step");
                ok(fmi2GetReal(f, u.as_ptr(), 1, out.as_mut_ptr()), "get");
                k += 1;
                black_box(out[0])
            })
        });
        fmi2FreeInstance(f);
    }
}

/// FMI 3.0 value references of x (one array), qd..qd_d4 and u.
fn fmi3_vrs() -> (Vec<u32>, u32) {
    let iface = (registry::by_identifier("TsFuzzyMrac").unwrap().interface)();
    let vars = tsfuzzy_fmu::fmi3::variables::Fmi3Variables::new(iface);
    let vr = |n: &str| vars.iter().find(|v| v.name == n).unwrap().value_reference;
    let inputs = ["x", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4"];
    (inputs.iter().map(|n| vr(n)).collect(), vr("u"))
}

fn bench_fmi3(c: &mut Criterion, table: &[[f64; 9]], scheduled: bool) {
    let (vr, u) = fmi3_vrs();
    let (name, guid) = (CString::new("b3").unwrap(), guid());
    // SAFETY: valid strings, no logger; the instance is freed once at the end.
    unsafe {
        let f = if scheduled {
            fmi3InstantiateScheduledExecution(
                name.as_ptr(),
                guid.as_ptr(),
                std::ptr::null(),
                false,
                false,
                null_mut(),
                None,
                null_mut(),
                null_mut(),
                null_mut(),
            )
        } else {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                guid.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                null_mut(),
                None,
                null_mut(),
            )
        };
        assert!(!f.is_null());
        ok(
            fmi3EnterInitializationMode(f, false, 0.0, 0.0, false, 0.0),
            "enter",
        );
        ok(fmi3ExitInitializationMode(f), "exit");
        let (mut k, mut out) = (0usize, [0.0]);
        let (mut a, mut b2, mut d, mut last) = (false, false, false, 0.0);
        let id = if scheduled {
            "fmi3_scheduled/set6_activate_get1"
        } else {
            "fmi3/set6_doStep_get1"
        };
        c.bench_function(id, |b| {
            b.iter(|| {
                let x = &table[k % N];
                let t = k as f64 * H;
                ok(fmi3SetFloat64(f, vr.as_ptr(), 6, x.as_ptr(), 9), "set");
                let s = if scheduled {
                    fmi3ActivateModelPartition(f, 4000, t)
                } else {
                    fmi3DoStep(f, t, H, true, &mut a, &mut b2, &mut d, &mut last)
                };
                ok(s, "step");
                ok(fmi3GetFloat64(f, &u, 1, out.as_mut_ptr(), 1), "get");
                k += 1;
                black_box(out[0])
            })
        });
        fmi3FreeInstance(f);
    }
}

fn main() {
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    let table = inputs();
    bench_fmi2(&mut c, &table);
    bench_fmi3(&mut c, &table, false);
    bench_fmi3(&mut c, &table, true);
    c.final_summary();
}
