//! Step-time benchmarks of the FMI 2.0 Co-Simulation functions, called through their C ABI
//! (`pub unsafe extern "C" fn fmi2…` of the rlib: the very functions the cdylib exports).
//!
//! Run with `cargo bench --bench fmi_step` (optionally `-- <filter>`). After criterion's own
//! report a summary table gives each median also as a real-time factor (simulated seconds per
//! wall second) against the performance targets, and cross-checks the closed-loop FMU against
//! the coupled controller + plant FMUs.
//!
//! Benchmarks (h = 1 ms everywhere):
//! (a) `controller_{EFM,LFM}/…`: one TsFuzzyMrac fmi2DoStep with adaptation on, inputs held
//!     (`doStep`) and the master's pattern with inputs varying every call (`set9_doStep_get1`),
//!     plus the set/get calls alone (`set9_get1`) so doStep with varying inputs is the difference;
//! (b) `plant/…`: one FlexibleJoint fmi2DoStep (10 internal RK4 steps of 0.1 ms);
//! (c) `closed_loop_30s/FlexibleJointMrac`: 30 000 fmi2DoStep + one fmi2GetReal (x, u) each;
//! (d) `closed_loop_30s/coupled_ctrl_plant`: the same 30 s with TsFuzzyMrac and FlexibleJoint
//!     coupled by a Rust master (set controller inputs, step, get u, set plant u, step, get x);
//!     and `tracking_set9_doStep` / `tracking_set9`: the inputs of a recorded closed-loop run
//!     (tests/common/tracking_inputs.rs) replayed, so doStep along a running controller is the
//!     difference;
//! plus `rust_core/…` (the plain-Rust controller step and plant advance, no FMI layer) and
//! `instantiate_init/…` (fmi2Instantiate … fmi2ExitInitializationMode + fmi2FreeInstance).

use criterion::{black_box, BatchSize, Criterion};
use std::ffi::c_int;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tsfuzzy_fmu::control::{Controller, ControllerConfig, Estimator, FuzzyModel, Trajectory};
use tsfuzzy_fmu::fmi2::exports::*;
use tsfuzzy_fmu::fmi2::types::{Fmi2Component, Status, FMI2_FALSE};
use tsfuzzy_fmu::models::registry;

#[path = "../tests/common/held_inputs.rs"]
mod held_inputs;
#[path = "../tests/common/linked.rs"]
mod linked;
#[path = "../tests/common/tracking_inputs.rs"]
mod tracking_inputs;
use tsfuzzy_fmu::plant::FlexibleJointParams;

const H: f64 = 1e-3;
/// Length of the periodic input tables (the signals are exactly N-periodic, so cycling them
/// never makes the backward differences jump).
const N_TABLE: usize = held_inputs::N;
const CLOSED_LOOP_STEPS: usize = 30_000;

// ------------------------------------------------------------------ a thin master-side handle

/// One FMU instance driven through the C ABI with a null logger (callbacks struct all null).
struct Fmu {
    c: Fmi2Component,
    id: &'static str,
}

impl Fmu {
    /// fmi2Instantiate + fmi2SetupExperiment(start 0, no stop time) + fmi2EnterInitializationMode.
    fn instantiate(id: &'static str) -> Fmu {
        Fmu {
            c: linked::instantiate(id, &format!("bench_{id}")),
            id,
        }
    }

    fn exit_init(&self) {
        // SAFETY: live component.
        self.ok(unsafe { fmi2ExitInitializationMode(self.c) }, "exit init");
    }

    fn ok(&self, s: Status, what: &str) {
        assert_eq!(s, Status::Ok, "{}: {what} returned {s:?}", self.id);
    }

    fn vr(&self, name: &str) -> u32 {
        linked::vr(self.id, name)
    }

    fn vrs(&self, names: &[&str]) -> Vec<u32> {
        names.iter().map(|n| self.vr(n)).collect()
    }

    #[inline(always)]
    fn set(&self, vr: &[u32], v: &[f64]) {
        debug_assert_eq!(vr.len(), v.len());
        // SAFETY: arrays of length vr.len().
        let s = unsafe { fmi2SetReal(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) };
        if s != Status::Ok {
            self.ok(s, "fmi2SetReal");
        }
    }

    #[inline(always)]
    fn get(&self, vr: &[u32], out: &mut [f64]) {
        debug_assert_eq!(vr.len(), out.len());
        // SAFETY: arrays of length vr.len().
        let s = unsafe { fmi2GetReal(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        if s != Status::Ok {
            self.ok(s, "fmi2GetReal");
        }
    }

    #[inline(always)]
    fn step(&self, t: f64, h: f64) {
        // SAFETY: live component.
        let s = unsafe { fmi2DoStep(self.c, t, h, FMI2_FALSE) };
        if s != Status::Ok {
            self.ok(s, "fmi2DoStep");
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: c came from fmi2Instantiate and is freed once.
        unsafe { fmi2FreeInstance(self.c) };
    }
}

const CTRL_INPUTS: [&str; 9] = [
    "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
];
const X_NAMES: [&str; 4] = ["x[1]", "x[2]", "x[3]", "x[4]"];

// ------------------------------------------------------------------ input tables

/// Controller inputs [x1..x4, qd, qd', qd'', qd''', qd''''] along an N-periodic tracking run
/// (tests/common/held_inputs.rs).
fn controller_table() -> Vec<[f64; 9]> {
    (0..N_TABLE).map(|i| held_inputs::row(i, H)).collect()
}

/// Motor-angle set points for the plant benchmarks: the arm at rest at π/6 plus a slow
/// N-periodic ±0.3 rad swing. A collocated PD on the motor angle (`pd_torque`) keeps the
/// undamped arm bounded; open-loop periodic torque pumps energy until the link spins (|x1| of
/// hundreds of rad after 10⁵ steps), which would benchmark sin() at unrealistic arguments.
fn motor_setpoints() -> Vec<f64> {
    let w = 2.0 * std::f64::consts::PI / (N_TABLE as f64 * H);
    let rest = FlexibleJointParams::default().rest_motor_angle(std::f64::consts::FRAC_PI_6);
    (0..N_TABLE)
        .map(|i| rest + 0.3 * (w * i as f64 * H).sin())
        .collect()
}

#[inline(always)]
fn pd_torque(x: &[f64; 4], setpoint: f64) -> f64 {
    -2.0 * (x[2] - setpoint) - 0.2 * x[3]
}

/// A TsFuzzyMrac instance (adaptive, defaults) initialized at the first table row.
fn controller_instance(model: FuzzyModel, first: &[f64; 9]) -> (Fmu, Vec<u32>, u32) {
    controller_instance_with(model, first, None)
}

/// As `controller_instance`, with the `estimator` item set when given (None: the default).
fn controller_instance_with(
    model: FuzzyModel,
    first: &[f64; 9],
    estimator: Option<i32>,
) -> (Fmu, Vec<u32>, u32) {
    let f = Fmu::instantiate("TsFuzzyMrac");
    if let Some(item) = estimator {
        let vr = f.vr("estimator");
        // SAFETY: one-element arrays.
        f.ok(
            unsafe { fmi2SetInteger(f.c, &vr, 1, &item) },
            "set estimator",
        );
    }
    let fm: i32 = match model {
        FuzzyModel::Efm => 1,
        FuzzyModel::Lfm => 2,
    };
    let vr_fm = f.vr("fuzzyModel");
    // SAFETY: one-element arrays.
    f.ok(
        unsafe { fmi2SetInteger(f.c, &vr_fm, 1, &fm) },
        "set fuzzyModel",
    );
    let vr_ad = f.vr("adaptive");
    let on: c_int = 1;
    f.ok(
        unsafe { fmi2SetBoolean(f.c, &vr_ad, 1, &on) },
        "set adaptive",
    );
    let inputs = f.vrs(&CTRL_INPUTS);
    f.set(&inputs, first);
    f.exit_init();
    let u = f.vr("u");
    (f, inputs, u)
}

/// After a benchmark: the controller's torque and a few gains, to show they stayed finite and bounded.
fn report_controller_state(f: &Fmu, what: &str) {
    let names = ["u", "K[1,1]", "K[1,4]", "Lg[1]", "xm[1]"];
    let mut v = [0.0; 5];
    f.get(&f.vrs(&names), &mut v);
    eprintln!(
        "  ({what} ended at {})",
        names
            .iter()
            .zip(v)
            .map(|(n, x)| format!("{n} = {x:.4e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

// ------------------------------------------------------------------ closed-loop runs

/// (c) 30 s of FlexibleJointMrac (defaults: rest at π/6, qd = 0.5 sin t): 30 000 doStep + GetReal.
fn closed_loop_fmu_setup() -> (Fmu, Vec<u32>) {
    let f = Fmu::instantiate("FlexibleJointMrac");
    f.exit_init();
    let vrs = f.vrs(&["x[1]", "x[2]", "x[3]", "x[4]", "u"]);
    (f, vrs)
}

fn closed_loop_fmu_run(f: &Fmu, vrs: &[u32], mut record: Option<&mut Vec<f64>>) -> f64 {
    let mut out = [0.0; 5];
    for n in 0..CLOSED_LOOP_STEPS {
        f.step(n as f64 * H, H);
        f.get(vrs, &mut out);
        if let Some(r) = record.as_deref_mut() {
            r.push(out[0]);
        }
    }
    out[0]
}

/// (d) The same experiment with the controller and plant FMUs coupled by this master.
struct Coupled {
    ctrl: Fmu,
    plant: Fmu,
    ctrl_in: Vec<u32>,
    ctrl_u: u32,
    plant_u: u32,
    plant_x: Vec<u32>,
    tr: Trajectory,
}

fn coupled_setup() -> Coupled {
    let tr = Trajectory::Sine {
        amp: 0.5,
        freq: 1.0,
    };
    let plant = Fmu::instantiate("FlexibleJoint");
    plant.exit_init();
    let plant_x = plant.vrs(&X_NAMES);
    let mut x = [0.0; 4];
    plant.get(&plant_x, &mut x);
    let ctrl = Fmu::instantiate("TsFuzzyMrac");
    let ctrl_in = ctrl.vrs(&CTRL_INPUTS);
    let qd = tr.sample(0.0);
    ctrl.set(
        &ctrl_in,
        &[x[0], x[1], x[2], x[3], qd[0], qd[1], qd[2], qd[3], qd[4]],
    );
    ctrl.exit_init();
    Coupled {
        ctrl_u: ctrl.vr("u"),
        plant_u: plant.vr("u"),
        ctrl,
        plant,
        ctrl_in,
        plant_x,
        tr,
    }
}

fn coupled_run(c: &Coupled, mut record: Option<&mut Vec<f64>>) -> f64 {
    let mut x = [0.0; 4];
    c.plant.get(&c.plant_x, &mut x);
    let mut inp = [0.0; 9];
    let mut u = [0.0];
    for n in 0..CLOSED_LOOP_STEPS {
        let t = n as f64 * H;
        let qd = c.tr.sample(t);
        inp[..4].copy_from_slice(&x);
        inp[4..].copy_from_slice(&qd);
        c.ctrl.set(&c.ctrl_in, &inp);
        c.ctrl.step(t, H);
        c.ctrl.get(std::slice::from_ref(&c.ctrl_u), &mut u);
        c.plant.set(std::slice::from_ref(&c.plant_u), &u);
        c.plant.step(t, H);
        c.plant.get(&c.plant_x, &mut x);
        if let Some(r) = record.as_deref_mut() {
            r.push(x[0]);
        }
    }
    x[0]
}

// ------------------------------------------------------------------ benchmarks

fn bench_controller(c: &mut Criterion, ids: &mut Vec<BenchId>) {
    let table = controller_table();
    for (model, name) in [(FuzzyModel::Efm, "EFM"), (FuzzyModel::Lfm, "LFM")] {
        let group_name = format!("controller_{name}");
        let mut g = c.benchmark_group(&group_name);
        g.measurement_time(Duration::from_secs(4));

        // Inputs held at one table row: the state (gains, x_m, differentiator) still evolves.
        {
            let (f, inputs, _) = controller_instance(model, &table[0]);
            f.set(&inputs, &table[N_TABLE / 3]);
            let mut n = 0u64;
            g.bench_function("doStep", |b| {
                b.iter(|| {
                    f.step(black_box(n as f64 * H), black_box(H));
                    n += 1;
                })
            });
            report_controller_state(&f, &format!("{group_name}/doStep"));
            ids.push(BenchId::per_step(&group_name, "doStep", Target::Controller));
        }
        // The previous default (ESO on the link encoder), in the same run for the comparison.
        {
            let (f, inputs, _) = controller_instance_with(model, &table[0], Some(1));
            f.set(&inputs, &table[N_TABLE / 3]);
            let mut n = 0u64;
            g.bench_function("doStep_ESO", |b| {
                b.iter(|| {
                    f.step(black_box(n as f64 * H), black_box(H));
                    n += 1;
                })
            });
            ids.push(BenchId::per_step(
                &group_name,
                "doStep_ESO",
                Target::Controller,
            ));
        }
        // The master's pattern with inputs changing every call.
        {
            let (f, inputs, u_vr) = controller_instance(model, &table[0]);
            let mut n = 0usize;
            let mut u = [0.0];
            g.bench_function("set9_doStep_get1", |b| {
                b.iter(|| {
                    f.set(&inputs, &table[(n + 1) % N_TABLE]);
                    f.step(n as f64 * H, H);
                    f.get(std::slice::from_ref(&u_vr), &mut u);
                    black_box(u[0]);
                    n += 1;
                })
            });
            report_controller_state(&f, &format!("{group_name}/set9_doStep_get1"));
            ids.push(BenchId::per_step(
                &group_name,
                "set9_doStep_get1",
                Target::None,
            ));
        }
        // The set/get calls alone (no step), for the difference.
        {
            let (f, inputs, u_vr) = controller_instance(model, &table[0]);
            let mut n = 0usize;
            let mut u = [0.0];
            g.bench_function("set9_get1", |b| {
                b.iter(|| {
                    f.set(&inputs, &table[n % N_TABLE]);
                    f.get(std::slice::from_ref(&u_vr), &mut u);
                    black_box(u[0]);
                    n += 1;
                })
            });
            ids.push(BenchId::per_step(&group_name, "set9_get1", Target::None));
        }
        // A running controller: the inputs of a recorded closed-loop run (the nominal arm
        // tracking 0.5 sin t under 16-bit encoders, tests/common/tracking_inputs.rs) replayed
        // from its first sample, set and stepped every call; the instance starts over (outside
        // the timing) at the end of the recording. Its torque is the recording's, bit for bit.
        {
            let rec = tracking_inputs::record(model, tracking_inputs::STEPS);
            let mut f = Some(controller_instance(model, &rec.inputs[0]));
            let mut n = 0usize;
            let mut mismatches = 0usize;
            g.bench_function("tracking_set9_doStep", |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    let mut left = iters as usize;
                    while left > 0 {
                        let (fmu, inputs, _) = f.as_ref().expect("instance");
                        let chunk = left.min(rec.inputs.len() - n);
                        let t0 = std::time::Instant::now();
                        for _ in 0..chunk {
                            fmu.set(inputs, &rec.inputs[n]);
                            fmu.step(n as f64 * H, H);
                            n += 1;
                        }
                        total += t0.elapsed();
                        left -= chunk;
                        let (fmu, _, u_vr) = f.as_ref().expect("instance");
                        let mut u = [0.0];
                        fmu.get(std::slice::from_ref(u_vr), &mut u);
                        if u[0].to_bits() != rec.u[n - 1].to_bits() {
                            mismatches += 1;
                        }
                        if n == rec.inputs.len() {
                            f = None; // freed before the next instance
                            f = Some(controller_instance(model, &rec.inputs[0]));
                            n = 0;
                        }
                    }
                    total
                })
            });
            if mismatches > 0 {
                eprintln!("  ({group_name}/tracking_set9_doStep: the FMU's torque differed from the recording's {mismatches} times)");
            }
            ids.push(BenchId::per_step(
                &group_name,
                "tracking_set9_doStep",
                Target::None,
            ));
            // The set calls alone over the same inputs, for the difference.
            let (fmu, inputs, _) = controller_instance(model, &rec.inputs[0]);
            let mut n = 0usize;
            g.bench_function("tracking_set9", |b| {
                b.iter(|| {
                    fmu.set(&inputs, &rec.inputs[n]);
                    n = if n + 1 == rec.inputs.len() { 0 } else { n + 1 };
                })
            });
            ids.push(BenchId::per_step(
                &group_name,
                "tracking_set9",
                Target::None,
            ));
        }
        g.finish();
    }

    // The same controller without the FMI layer.
    let mut g = c.benchmark_group("rust_core");
    g.measurement_time(Duration::from_secs(3));
    // The default design (ESO) and the original backward-difference estimator.
    for (model, estimator, name) in [
        (FuzzyModel::Efm, Estimator::Eso, "EFM"),
        (FuzzyModel::Lfm, Estimator::Eso, "LFM"),
        (FuzzyModel::Efm, Estimator::Differences, "EFM_differences"),
    ] {
        let mut ctl = Controller::new(ControllerConfig {
            fuzzy_model: model,
            estimator,
            ..Default::default()
        })
        .expect("valid");
        ctl.reset();
        let mut n = 0usize;
        let id = format!("controller_step_{name}");
        g.bench_function(&id, |b| {
            b.iter(|| {
                let r = &table[n % N_TABLE];
                let out = ctl.step(
                    &[r[0], r[1], r[2], r[3]],
                    &[r[4], r[5], r[6], r[7], r[8]],
                    H,
                );
                black_box(out.u);
                n += 1;
            })
        });
        ids.push(BenchId::per_step("rust_core", &id, Target::None));
    }
    {
        let p = FlexibleJointParams::default();
        let sp = motor_setpoints();
        let q0 = std::f64::consts::FRAC_PI_6;
        let mut x = [q0, 0.0, p.rest_motor_angle(q0), 0.0];
        let mut n = 0usize;
        g.bench_function("plant_advance_1ms", |b| {
            b.iter(|| {
                let u = pd_torque(&x, sp[n % N_TABLE]);
                x = tsfuzzy_fmu::plant::advance(&p, n as f64 * H, &x, u, H, 1e-4);
                black_box(&x);
                n += 1;
            })
        });
        eprintln!("  (rust_core/plant_advance_1ms ended after {n} steps at x = {x:.3?})");
        ids.push(BenchId::per_step(
            "rust_core",
            "plant_advance_1ms",
            Target::None,
        ));
    }
    // Cost of one f64::sin (glibc), the unit of the plant's FLOP budget (benches/flops.md):
    // link angles (|x| < 1) and the M(t) argument Mfreq·t up to 30 s (≈ 283 rad).
    for (name, scale) in [("sin_small_arg", 1.0), ("sin_large_arg", 283.0)] {
        let args: Vec<f64> = (0..N_TABLE)
            .map(|i| scale * (i as f64 / N_TABLE as f64 - if scale > 1.0 { 0.0 } else { 0.5 }))
            .collect();
        let mut n = 0usize;
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(black_box(args[n % N_TABLE]).sin());
                n += 1;
            })
        });
        ids.push(BenchId::other("rust_core", name));
    }
    g.finish();
}

fn bench_plant(c: &mut Criterion, ids: &mut Vec<BenchId>) {
    let sp = motor_setpoints();
    let mut g = c.benchmark_group("plant");
    g.measurement_time(Duration::from_secs(4));
    // Torque held (0.1 N·m): the state still evolves every step.
    {
        let f = Fmu::instantiate("FlexibleJoint");
        f.exit_init();
        let u_vr = f.vr("u");
        let x_vr = f.vrs(&X_NAMES);
        f.set(&[u_vr], &[0.1]);
        let mut n = 0u64;
        g.bench_function("doStep", |b| {
            b.iter(|| {
                f.step(black_box(n as f64 * H), black_box(H));
                n += 1;
            })
        });
        let mut x = [0.0; 4];
        f.get(&x_vr, &mut x);
        eprintln!("  (plant/doStep ended after {n} steps at x = {x:.3?})");
        ids.push(BenchId::per_step("plant", "doStep", Target::Plant));
    }
    // The master's pattern: u from a PD law on the x just read, so u varies every step.
    {
        let f = Fmu::instantiate("FlexibleJoint");
        f.exit_init();
        let u_vr = [f.vr("u")];
        let x_vr = f.vrs(&X_NAMES);
        let mut x = [0.0; 4];
        f.get(&x_vr, &mut x);
        let mut n = 0usize;
        g.bench_function("set1_doStep_get4", |b| {
            b.iter(|| {
                f.set(&u_vr, &[pd_torque(&x, sp[n % N_TABLE])]);
                f.step(n as f64 * H, H);
                f.get(&x_vr, &mut x);
                black_box(&x);
                n += 1;
            })
        });
        eprintln!("  (plant/set1_doStep_get4 ended after {n} steps at x = {x:.3?})");
        ids.push(BenchId::per_step("plant", "set1_doStep_get4", Target::None));
    }
    // The set/get calls alone.
    {
        let f = Fmu::instantiate("FlexibleJoint");
        f.exit_init();
        let u_vr = [f.vr("u")];
        let x_vr = f.vrs(&X_NAMES);
        let mut x = [0.0; 4];
        f.get(&x_vr, &mut x);
        let mut n = 0usize;
        g.bench_function("set1_get4", |b| {
            b.iter(|| {
                f.set(&u_vr, &[pd_torque(&x, sp[n % N_TABLE])]);
                f.get(&x_vr, &mut x);
                black_box(&x);
                n += 1;
            })
        });
        ids.push(BenchId::per_step("plant", "set1_get4", Target::None));
    }
    g.finish();
}

fn bench_closed_loop(c: &mut Criterion, ids: &mut Vec<BenchId>) {
    let mut g = c.benchmark_group("closed_loop_30s");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(8));
    g.bench_function("FlexibleJointMrac", |b| {
        b.iter_batched(
            closed_loop_fmu_setup,
            |(f, vrs)| {
                black_box(closed_loop_fmu_run(&f, &vrs, None));
                (f, vrs) // freed outside the timed region
            },
            BatchSize::PerIteration,
        )
    });
    ids.push(BenchId::run(
        "closed_loop_30s",
        "FlexibleJointMrac",
        Target::ClosedLoop,
    ));
    g.bench_function("coupled_ctrl_plant", |b| {
        b.iter_batched(
            coupled_setup,
            |cp| {
                black_box(coupled_run(&cp, None));
                cp
            },
            BatchSize::PerIteration,
        )
    });
    ids.push(BenchId::run(
        "closed_loop_30s",
        "coupled_ctrl_plant",
        Target::ClosedLoop,
    ));
    g.finish();
}

fn bench_instantiate(c: &mut Criterion, ids: &mut Vec<BenchId>) {
    let mut g = c.benchmark_group("instantiate_init");
    g.measurement_time(Duration::from_secs(2));
    for spec in registry::MODELS {
        let id = spec.model_identifier;
        g.bench_function(id, |b| {
            b.iter(|| {
                let f = Fmu::instantiate(id);
                f.exit_init();
                f
            })
        });
        ids.push(BenchId::other("instantiate_init", id));
    }
    g.finish();
}

// ------------------------------------------------------------------ summary

#[derive(Clone, Copy, PartialEq)]
enum Target {
    None,
    /// controller doStep median ≤ 1 µs
    Controller,
    /// plant doStep median ≤ 2 µs
    Plant,
    /// 30 s closed loop ≤ 50 ms
    ClosedLoop,
}

struct BenchId {
    full_id: String,
    /// Simulated seconds per iteration (None: not a simulation).
    simulated: Option<f64>,
    target: Target,
}

impl BenchId {
    fn per_step(group: &str, f: &str, target: Target) -> Self {
        Self {
            full_id: format!("{group}/{f}"),
            simulated: Some(H),
            target,
        }
    }
    fn run(group: &str, f: &str, target: Target) -> Self {
        Self {
            full_id: format!("{group}/{f}"),
            simulated: Some(CLOSED_LOOP_STEPS as f64 * H),
            target,
        }
    }
    fn other(group: &str, f: &str) -> Self {
        Self {
            full_id: format!("{group}/{f}"),
            simulated: None,
            target: Target::None,
        }
    }
}

fn criterion_dir() -> PathBuf {
    if let Some(h) = std::env::var_os("CRITERION_HOME") {
        return h.into();
    }
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR") {
        return Path::new(&t).join("criterion");
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion")
}

/// Every `<dir>/new/benchmark.json` under criterion's output directory, by its "full_id".
fn find_new_dirs(root: &Path, out: &mut Vec<(String, PathBuf)>) {
    let Ok(rd) = std::fs::read_dir(root) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if !p.is_dir() {
            continue;
        }
        if p.file_name().is_some_and(|n| n == "new") {
            if let Ok(s) = std::fs::read_to_string(p.join("benchmark.json")) {
                if let Some(id) = json_string_field(&s, "full_id") {
                    out.push((id, p.clone()));
                }
            }
        } else {
            find_new_dirs(&p, out);
        }
    }
}

fn json_string_field(s: &str, key: &str) -> Option<String> {
    let k = format!("\"{key}\":\"");
    let start = s.find(&k)? + k.len();
    let end = s[start..].find('"')? + start;
    Some(s[start..end].to_string())
}

/// (median, lower, upper) point estimate of the median in ns from estimates.json.
fn median_ns(dir: &Path) -> Option<(f64, f64, f64)> {
    let s = std::fs::read_to_string(dir.join("estimates.json")).ok()?;
    let m = &s[s.find("\"median\":")?..];
    let num = |key: &str| -> Option<f64> {
        let k = format!("\"{key}\":");
        let start = m.find(&k)? + k.len();
        let rest = &m[start..];
        let end = rest.find([',', '}'])?;
        rest[..end].trim().parse().ok()
    };
    Some((
        num("point_estimate")?,
        num("lower_bound")?,
        num("upper_bound")?,
    ))
}

fn fmt_time(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.3} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.3} ms", ns / 1e6)
    } else {
        format!("{:.3} s", ns / 1e9)
    }
}

fn summary(ids: &[BenchId]) {
    let mut dirs = Vec::new();
    find_new_dirs(&criterion_dir(), &mut dirs);
    println!("\n==== fmi_step summary (criterion median, 95% CI of the median) ====");
    println!(
        "{:<42} {:>12} {:>25} {:>12}  target",
        "benchmark", "median", "CI", "RT factor"
    );
    let mut lookup = std::collections::HashMap::new();
    for id in ids {
        let Some((_, dir)) = dirs.iter().find(|(f, _)| *f == id.full_id) else {
            continue; // filtered out of this run
        };
        let Some((med, lo, hi)) = median_ns(dir) else {
            continue;
        };
        lookup.insert(id.full_id.clone(), med);
        let rtf = id
            .simulated
            .map_or("-".to_string(), |s| format!("{:.0}×", s / (med * 1e-9)));
        let target = match id.target {
            Target::None => String::new(),
            Target::Controller => verdict(med <= 1e3, "≤ 1 µs"),
            Target::Plant => verdict(med <= 2e3, "≤ 2 µs"),
            Target::ClosedLoop => verdict(med <= 50e6, "≤ 50 ms"),
        };
        println!(
            "{:<42} {:>12} {:>25} {:>12}  {}",
            id.full_id,
            fmt_time(med),
            format!("[{} … {}]", fmt_time(lo), fmt_time(hi)),
            rtf,
            target
        );
    }
    for m in ["EFM", "LFM"] {
        let g = format!("controller_{m}");
        if let (Some(a), Some(b)) = (
            lookup.get(&format!("{g}/set9_doStep_get1")),
            lookup.get(&format!("{g}/set9_get1")),
        ) {
            println!(
                "{g}: doStep with varying inputs ≈ set9_doStep_get1 − set9_get1 = {} (RT factor {:.0}×)",
                fmt_time(a - b),
                H / ((a - b) * 1e-9)
            );
        }
        if let (Some(a), Some(b)) = (
            lookup.get(&format!("{g}/tracking_set9_doStep")),
            lookup.get(&format!("{g}/tracking_set9")),
        ) {
            println!(
                "{g}: doStep along the recorded tracking run ≈ tracking_set9_doStep − tracking_set9 = {} (RT factor {:.0}×)",
                fmt_time(a - b),
                H / ((a - b) * 1e-9)
            );
        }
    }
    plant_difference(&lookup);
}

fn plant_difference(lookup: &std::collections::HashMap<String, f64>) {
    if let (Some(a), Some(b)) = (
        lookup.get("plant/set1_doStep_get4"),
        lookup.get("plant/set1_get4"),
    ) {
        println!(
            "plant: doStep with varying u ≈ set1_doStep_get4 − set1_get4 = {} (RT factor {:.0}×)",
            fmt_time(a - b),
            H / ((a - b) * 1e-9)
        );
    }
}

fn verdict(ok: bool, what: &str) -> String {
    format!("{} {what}", if ok { "met" } else { "MISSED" })
}

/// (c) and (d) must simulate the same experiment: compare their x1 trajectories.
fn cross_check() {
    let (f, vrs) = closed_loop_fmu_setup();
    let mut a = Vec::with_capacity(CLOSED_LOOP_STEPS);
    closed_loop_fmu_run(&f, &vrs, Some(&mut a));
    let cp = coupled_setup();
    let mut b = Vec::with_capacity(CLOSED_LOOP_STEPS);
    coupled_run(&cp, Some(&mut b));
    let tr = Trajectory::Sine {
        amp: 0.5,
        freq: 1.0,
    };
    let max_diff = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0f64, f64::max);
    let rms = |x: &[f64]| {
        let s: f64 = x
            .iter()
            .enumerate()
            .map(|(n, v)| (v - tr.sample((n + 1) as f64 * H)[0]).powi(2))
            .sum();
        (s / x.len() as f64).sqrt()
    };
    println!(
        "cross-check, 30 s from rest at π/6, qd = 0.5 sin t: max |x1(FlexibleJointMrac) − x1(coupled)| = {max_diff:.3e} rad; \
         RMS(x1 − qd) = {:.4} rad (closed-loop FMU), {:.4} rad (coupled)",
        rms(&a),
        rms(&b)
    );
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let mut ids = Vec::new();
    bench_controller(&mut c, &mut ids);
    bench_plant(&mut c, &mut ids);
    bench_closed_loop(&mut c, &mut ids);
    bench_instantiate(&mut c, &mut ids);
    c.final_summary();
    // `cargo test --benches` runs this binary with --bench absent: skip the extras there.
    if std::env::args().any(|a| a == "--bench") {
        summary(&ids);
        cross_check();
    }
}
