//! Bit-identity check of the controller's step (development tool): runs the closed-loop FMU and
//! the controller FMU (coupled to the plant FMU by this master, and on the benchmark's held
//! inputs) through the C ABI in many configurations, reads every Real variable after every
//! fmi2DoStep and hashes their bits (FNV-1a); writes one hash per configuration and simulated
//! second. Two builds give byte-identical files exactly when no Real of any run changed a bit
//! (up to hash collisions):
//!
//! `cargo run --release --example bit_dump -- FILE` (then `cmp` the files of the two builds).

#[path = "../tests/common/held_inputs.rs"]
mod held_inputs;
#[path = "../tests/common/linked.rs"]
mod linked;

use std::io::Write;
use tsfuzzy_fmu::fmi::VarType;
use tsfuzzy_fmu::fmi2::exports::*;
use tsfuzzy_fmu::fmi2::types::{Fmi2Component, Fmi2FmuState, Status, FMI2_FALSE};
use tsfuzzy_fmu::models::registry;

/// A parameter setting by name: Real, Integer or Boolean.
#[derive(Clone, Copy)]
enum Set {
    R(&'static str, f64),
    I(&'static str, i32),
    B(&'static str, bool),
}
use Set::{B, I, R};

const ENC16: [Set; 3] = [
    I("linkEncoderCounts", 65536),
    I("motorEncoderCounts", 65536),
    R("velocityNoise", 1e-2),
];

struct Fmu {
    c: Fmi2Component,
    id: &'static str,
    reals: Vec<u32>,
}

impl Fmu {
    fn new(id: &'static str, settings: &[Set]) -> Fmu {
        let c = linked::instantiate(id, "bit_dump");
        let spec = registry::by_identifier(id).expect("registered");
        let reals = (spec.interface)()
            .variables
            .iter()
            .filter(|v| v.var_type == VarType::Real)
            .map(|v| v.value_reference)
            .collect();
        let f = Fmu { c, id, reals };
        for s in settings {
            // SAFETY: live component, one-element arrays.
            let st = unsafe {
                match *s {
                    R(n, v) => fmi2SetReal(c, &linked::vr(id, n), 1, &v),
                    I(n, v) => fmi2SetInteger(c, &linked::vr(id, n), 1, &v),
                    B(n, v) => fmi2SetBoolean(c, &linked::vr(id, n), 1, &(v as i32)),
                }
            };
            assert_eq!(st, Status::Ok, "{id}: setting a parameter");
        }
        f
    }

    fn exit_init(&self) {
        // SAFETY: live component.
        assert_eq!(unsafe { fmi2ExitInitializationMode(self.c) }, Status::Ok);
    }

    fn set(&self, names: &[&str], v: &[f64]) {
        let vr: Vec<u32> = names.iter().map(|n| linked::vr(self.id, n)).collect();
        // SAFETY: arrays of equal length.
        let st = unsafe { fmi2SetReal(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) };
        assert_eq!(st, Status::Ok);
    }

    fn get(&self, names: &[&str]) -> Vec<f64> {
        let vr: Vec<u32> = names.iter().map(|n| linked::vr(self.id, n)).collect();
        let mut v = vec![0.0; vr.len()];
        // SAFETY: arrays of equal length.
        let st = unsafe { fmi2GetReal(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        assert_eq!(st, Status::Ok);
        v
    }

    fn step(&self, t: f64, h: f64) -> Status {
        // SAFETY: live component.
        unsafe { fmi2DoStep(self.c, t, h, FMI2_FALSE) }
    }

    /// Every Real's bits into the hash.
    fn hash_into(&self, hash: &mut u64) {
        let mut v = vec![0.0; self.reals.len()];
        // SAFETY: arrays of equal length.
        let st = unsafe { fmi2GetReal(self.c, self.reals.as_ptr(), v.len(), v.as_mut_ptr()) };
        assert!(matches!(st, Status::Ok | Status::Warning), "{st:?}");
        for x in v {
            for b in x.to_bits().to_le_bytes() {
                *hash = (*hash ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe { fmi2FreeInstance(self.c) };
    }
}

const FNV0: u64 = 0xcbf2_9ce4_8422_2325;

/// The closed-loop FMU for `seconds` at communication step `h`; with `restore`, the state saved
/// at 3 s is restored at 4 s once (the run then repeats 3–4 s).
fn closed_loop(
    out: &mut impl Write,
    name: &str,
    settings: &[Set],
    seconds: f64,
    h: f64,
    restore: bool,
) {
    let f = Fmu::new("FlexibleJointMrac", settings);
    f.exit_init();
    let n = (seconds / h).round() as usize;
    let per_s = (1.0 / h).round() as usize;
    let mut hash = FNV0;
    let mut saved: Fmi2FmuState = std::ptr::null_mut();
    let (mut k, mut restored) = (0usize, false);
    let mut status = Status::Ok;
    let mut line = 0usize;
    while k < n {
        let t = k as f64 * h;
        status = f.step(t, h);
        if status != Status::Ok {
            break;
        }
        k += 1;
        f.hash_into(&mut hash);
        if restore && k == 3 * per_s && saved.is_null() {
            // SAFETY: live component; the state pointer is written by the call.
            assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut saved) }, Status::Ok);
        }
        if restore && k == 4 * per_s && !restored {
            // SAFETY: a state of this component.
            assert_eq!(unsafe { fmi2SetFMUstate(f.c, saved) }, Status::Ok);
            k = 3 * per_s;
            restored = true;
        }
        line += 1;
        if line.is_multiple_of(per_s) {
            writeln!(out, "{name} {} {hash:016x}", line / per_s).expect("write");
        }
    }
    if !saved.is_null() {
        // SAFETY: a state of this component, freed once.
        unsafe { fmi2FreeFMUstate(f.c, &mut saved) };
    }
    writeln!(out, "{name} end {k} {status:?} {hash:016x}").expect("write");
}

const CTRL_INPUTS: [&str; 9] = [
    "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
];

/// The controller FMU coupled to the plant FMU (16-bit encoders, tachometer noise) by this
/// master, tracking 0.5 sin t, 30 s; the controller's Reals are hashed.
fn coupled(out: &mut impl Write, name: &str, ctrl: &[Set], plant: &[Set]) {
    let p = Fmu::new("FlexibleJoint", plant);
    p.exit_init();
    let c = Fmu::new("TsFuzzyMrac", ctrl);
    let tr = tsfuzzy_fmu::control::Trajectory::Sine {
        amp: 0.5,
        freq: 1.0,
    };
    let y = ["y[1]", "y[2]", "y[3]", "y[4]"];
    let mut inp = [0.0; 9];
    let mut hash = FNV0;
    let h = 1e-3;
    let mut status = Status::Ok;
    let mut k = 0usize;
    while k < 30_000 {
        let t = k as f64 * h;
        inp[..4].copy_from_slice(&p.get(&y));
        inp[4..].copy_from_slice(&tr.sample(t));
        c.set(&CTRL_INPUTS, &inp);
        if k == 0 {
            c.exit_init();
        }
        status = c.step(t, h);
        if status != Status::Ok {
            break;
        }
        c.hash_into(&mut hash);
        let u = c.get(&["u"]);
        p.set(&["u"], &u);
        assert_eq!(p.step(t, h), Status::Ok);
        k += 1;
        if k.is_multiple_of(1000) {
            writeln!(out, "{name} {} {hash:016x}", k / 1000).expect("write");
        }
    }
    writeln!(out, "{name} end {k} {status:?} {hash:016x}").expect("write");
}

/// The benchmark's held inputs (benches/fmi_step.rs, row N/3 of its table), 20 s: the
/// identifier's filters decay to subnormal numbers here.
fn held(out: &mut impl Write, name: &str, ctrl: &[Set]) {
    let row = |i: usize| held_inputs::row(i, 1e-3);
    let c = Fmu::new("TsFuzzyMrac", ctrl);
    c.set(&CTRL_INPUTS, &row(0));
    c.exit_init();
    c.set(&CTRL_INPUTS, &row(4096 / 3));
    let mut hash = FNV0;
    for k in 0..20_000usize {
        assert_eq!(c.step(k as f64 * 1e-3, 1e-3), Status::Ok);
        c.hash_into(&mut hash);
        if (k + 1).is_multiple_of(1000) {
            writeln!(out, "{name} {} {hash:016x}", (k + 1) / 1000).expect("write");
        }
    }
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: bit_dump FILE");
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).expect("create FILE"));
    let o = &mut out;
    let with = |extra: &[Set]| -> Vec<Set> { ENC16.iter().chain(extra).copied().collect() };
    let friction = [R("bLink", 0.02), R("bMotor", 0.01), R("tauCoulomb", 0.05)];
    let cl: Vec<(&str, Vec<Set>)> = vec![
        ("cl_exact", vec![]),
        ("cl_exact_lfm", vec![I("fuzzyModel", 2)]),
        ("cl_enc16", with(&[])),
        ("cl_enc16_lfm", with(&[I("fuzzyModel", 2)])),
        ("cl_friction", with(&friction)),
        (
            "cl_friction_lfm",
            with(&[friction[0], friction[1], friction[2], I("fuzzyModel", 2)]),
        ),
        ("cl_regulation", with(&[I("trajectory", 1)])),
        (
            "cl_regulation_lfm",
            with(&[I("trajectory", 1), I("fuzzyModel", 2)]),
        ),
        ("cl_regulation_exact", vec![I("trajectory", 1)]),
        ("cl_smoothstep", with(&[I("trajectory", 3)])),
        ("cl_khat16", with(&[R("khat", 16.0)])),
        ("cl_khat60", with(&[R("khat", 60.0)])),
        (
            "cl_khat60_lfm",
            with(&[R("khat", 60.0), I("fuzzyModel", 2)]),
        ),
        ("cl_k14", with(&[R("k", 14.0)])),
        ("cl_k56", with(&[R("k", 56.0)])),
        ("cl_k10", with(&[R("k", 10.0)])),
        ("cl_k80", with(&[R("k", 80.0)])),
        ("cl_eso", with(&[I("estimator", 1)])),
        ("cl_eso_lfm", with(&[I("estimator", 1), I("fuzzyModel", 2)])),
        (
            "cl_eso_comp",
            with(&[I("estimator", 1), B("disturbanceCompensation", true)]),
        ),
        ("cl_differences", with(&[I("estimator", 2)])),
        ("cl_tach", with(&[B("useTachometers", true)])),
        (
            "cl_tach_exact",
            vec![B("useTachometers", true), R("tachometerNoise", 0.0)],
        ),
        (
            "cl_tach_lfm",
            with(&[B("useTachometers", true), I("fuzzyModel", 2)]),
        ),
        ("cl_no_startup", with(&[R("startupTime", 0.0)])),
        ("cl_fixed", with(&[B("adaptive", false)])),
        ("cl_no_inertias", with(&[B("identifyInertias", false)])),
        ("cl_no_friction_id", with(&[B("identifyFriction", false)])),
        ("cl_no_stiffness_id", with(&[B("identifyStiffness", false)])),
        ("cl_unnormalized", with(&[B("normalized", false)])),
        (
            "cl_mass",
            with(&[
                R("Mamp", 0.1),
                R("Mfreq", 5.0),
                R("I", 0.039),
                R("J", 0.0028),
            ]),
        ),
        ("cl_period2ms", with(&[R("controlPeriod", 2e-3)])),
        ("cl_from_plant", with(&[B("referenceFromPlant", true)])),
    ];
    for (name, s) in &cl {
        closed_loop(o, name, s, 30.0, 1e-3, false);
    }
    closed_loop(o, "cl_h250us", &with(&[]), 10.0, 2.5e-4, false);
    closed_loop(
        o,
        "cl_h250us_period2ms",
        &with(&[R("controlPeriod", 2e-3)]),
        10.0,
        2.5e-4,
        false,
    );
    closed_loop(o, "cl_restore", &with(&[]), 10.0, 1e-3, true);
    closed_loop(
        o,
        "cl_restore_lfm",
        &with(&[I("fuzzyModel", 2)]),
        10.0,
        1e-3,
        true,
    );
    let plant16: Vec<Set> = ENC16.to_vec();
    let plant_friction: Vec<Set> = ENC16.iter().chain(&friction).copied().collect();
    coupled(o, "ctrl_efm", &[], &plant16);
    coupled(o, "ctrl_lfm", &[I("fuzzyModel", 2)], &plant16);
    coupled(o, "ctrl_eso", &[I("estimator", 1)], &plant16);
    coupled(o, "ctrl_friction", &[], &plant_friction);
    coupled(
        o,
        "ctrl_khat16_lfm",
        &[R("khat", 16.0), I("fuzzyModel", 2)],
        &plant16,
    );
    coupled(o, "ctrl_tach", &[B("useTachometers", true)], &plant16);
    coupled(o, "ctrl_exact", &[], &[]);
    held(o, "held_efm", &[]);
    held(o, "held_lfm", &[I("fuzzyModel", 2)]);
    held(o, "held_eso", &[I("estimator", 1)]);
    held(o, "held_eso_lfm", &[I("estimator", 1), I("fuzzyModel", 2)]);
    held(o, "held_no_inertias", &[B("identifyInertias", false)]);
}
