//! Byte-driven call sequences over all 34 FMI 2.0 Co-Simulation functions and the 10 Model
//! Exchange ones, on up to three instances of any models at once (Co-Simulation, or Model
//! Exchange for the plant), sharing four FMU-state slots and two serialized-state buffers.
//!
//! Each input byte group is one call: `[op, slot, ...arguments]`. Arguments come from the input
//! too: value references (valid ones of the instance's model, or unknown), counts, null arrays,
//! interesting doubles (NaN, ±inf, huge, tiny, typical step sizes), state slots that may hold
//! another instance's or another model's state, a copied (aliased) pointer, or junk, and
//! serialized buffers that may be mutated and resealed (length and checksum rewritten). The
//! logger of an instance can be armed to call fmi2FreeInstance on its own instance from inside
//! the callback (a master's re-entrancy the standard does not forbid in words).
//!
//! Oracles: no crash, ASan report, leak or timeout (≤ 1 s per input); no fmi2Fatal or
//! out-of-range status (a caught panic answers fmi2Fatal, and libfuzzer-sys aborts on any panic,
//! caught or not); every string the library hands out is readable; a Model Exchange call with a
//! certainly invalid argument (wrong nx or ni, null array with n > 0, NaN/inf state or time) is
//! never answered fmi2OK, and the state vector just set is the one read back.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::ptr::{null, null_mut};
use tsfuzzy_fmu_fuzz::*;

/// Per-instance logger environment: can free its own instance from inside the callback.
struct Env {
    c: Component,
    free_on_error: bool,
    freed: bool,
}

unsafe extern "C" fn env_logger(
    env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    logger(env, instance, status, category, format, message);
    if env.is_null() {
        return;
    }
    let e = &mut *(env as *mut Env);
    if e.free_on_error && status == ERROR && !e.freed && !e.c.is_null() {
        e.freed = true;
        fmi2FreeInstance(e.c);
    }
}

struct Inst {
    c: Component,
    model: usize,
    env: Box<Env>,
    /// The communication point the harness believes the instance is at.
    time: f64,
    /// A Model Exchange instance (the plant).
    me: bool,
    /// The state vector last set with fmi2SetContinuousStates (cleared by anything that may
    /// change the states otherwise).
    x_set: Option<Vec<f64>>,
}

const SLOTS: usize = 4;
const INSTANCES: usize = 3;

struct World {
    insts: [Option<Inst>; INSTANCES],
    states: [FmuState; SLOTS],
    blobs: [Vec<u8>; 2],
    junk: Box<[u64; 64]>,
}

impl World {
    unsafe fn free_instance(&mut self, i: usize) {
        if let Some(inst) = self.insts[i].take() {
            if !inst.env.freed {
                fmi2FreeInstance(inst.c);
            }
        }
    }

    /// After a call that may have logged an error: an armed logger may have freed the instance.
    fn settle(&mut self, i: usize) {
        if self.insts[i].as_ref().is_some_and(|x| x.env.freed) {
            self.insts[i] = None;
        }
    }
}

/// The step limits (1e7 internal steps of maxInternalStep, 1e7 samples of controlPeriod) bound
/// a step's work but allow seconds of it; tiny positive values of those two parameters are
/// raised to 1e-5 s so that an accepted step stays far below the 1 s timeout (values so tiny
/// that every step is refused, like 5e-324, are kept).
fn bounded_work(m: &ModelInfo, vr: Vr, v: f64) -> f64 {
    let limited = m.vars.iter().any(|x| {
        x.base == Base::Real
            && x.vr == vr
            && (x.name == "maxInternalStep" || x.name == "controlPeriod")
    });
    if limited && v > 1e-300 && v < 1e-5 {
        1e-5
    } else {
        v
    }
}

unsafe fn strings(p: *const c_char) {
    if !p.is_null() {
        let _ = CStr::from_ptr(p).to_bytes().len();
    }
}

fn vrs(input: &mut Bytes, m: &ModelInfo, base: Base) -> Vec<Vr> {
    let valid = m.vrs(base);
    let n = input.below(5);
    (0..n)
        .map(|_| {
            let b = input.u8();
            if b < 224 && !valid.is_empty() {
                valid[b as usize % valid.len()]
            } else {
                match b % 4 {
                    0 => valid.len() as Vr,
                    1 => Vr::MAX,
                    2 => 1000,
                    _ => input.u32(),
                }
            }
        })
        .collect()
}

/// A pointer for an array argument: the real one, or null (the library must refuse nvr > 0).
fn arr<T>(input: &mut Bytes, v: *const T) -> *const T {
    if input.u8() < 240 {
        v
    } else {
        null()
    }
}

fn arr_mut<T>(input: &mut Bytes, v: *mut T) -> *mut T {
    if input.u8() < 240 {
        v
    } else {
        null_mut()
    }
}

fuzz_target!(|data: &[u8]| {
    let _budget = CpuBudget::start();
    let mut input = Bytes::new(data);
    let mut w = World {
        insts: [None, None, None],
        states: [null_mut(); SLOTS],
        blobs: [Vec::new(), Vec::new()],
        junk: Box::new([0x5a5a_5a5a_5a5a_5a5a; 64]),
    };
    let mut calls = 0;
    while !input.done() && calls < 200 {
        calls += 1;
        unsafe { one_call(&mut w, &mut input) };
    }
    unsafe {
        // Free the instances only: fmi2FreeInstance must release every state they still own
        // (LeakSanitizer reports any that stays allocated).
        for i in 0..INSTANCES {
            w.free_instance(i);
        }
    }
    assert_eq!(
        *w.junk, [0x5a5a_5a5a_5a5a_5a5a; 64],
        "junk memory was written"
    );
});

unsafe fn one_call(w: &mut World, input: &mut Bytes) {
    let op = input.below(46);
    let i = input.below(INSTANCES);
    if op == 0 {
        return instantiate_op(w, i, input);
    }
    if op == 1 {
        let _ = (fmi2GetTypesPlatform(), fmi2GetVersion());
        strings(fmi2GetTypesPlatform());
        strings(fmi2GetVersion());
        return;
    }
    if op == 2 {
        return w.free_instance(i);
    }
    let Some(inst) = w.insts[i].as_mut() else {
        // Calls on a null component must be refused.
        check("null component", fmi2DoStep(null_mut(), 0.0, 1e-3, 0));
        check("null component", fmi2SetFMUstate(null_mut(), null_mut()));
        return;
    };
    let c = inst.c;
    let m = &models()[inst.model];
    let slot = input.below(SLOTS);
    // Only fmi2SetContinuousStates and the ME getters keep the record of the state vector.
    if !(36..=45).contains(&op) {
        inst.x_set = None;
    }
    let junk = w.junk.as_mut_ptr() as FmuState;
    let pick_state = |input: &mut Bytes, states: &[FmuState; SLOTS]| -> FmuState {
        match input.u8() {
            0..=239 => states[slot],
            240..=247 => null_mut(),
            _ => junk,
        }
    };
    match op {
        3 => {
            let on = input.u8() & 1;
            let names: [&CStr; 8] = [
                c"logStatusWarning",
                c"logStatusDiscard",
                c"logStatusError",
                c"logStatusFatal",
                c"logCalls",
                c"logAll",
                c"nonsense",
                c"",
            ];
            let n = input.below(4);
            let mut cats: Vec<*const c_char> = (0..n)
                .map(|_| names[input.below(names.len())].as_ptr())
                .collect();
            if input.u8() > 250 && !cats.is_empty() {
                cats[0] = null();
            }
            let p = arr(input, cats.as_ptr());
            check(
                "fmi2SetDebugLogging",
                fmi2SetDebugLogging(c, on as c_int, n, p),
            );
        }
        4 => {
            let start = if input.u8() < 200 { 0.0 } else { input.f64() };
            let tol = input.f64();
            let stop = input.f64();
            let flags = input.u8();
            if check(
                "fmi2SetupExperiment",
                fmi2SetupExperiment(
                    c,
                    (flags & 1) as c_int,
                    tol,
                    start,
                    (flags & 2) as c_int >> 1,
                    stop,
                ),
            ) == OK
            {
                inst.time = start;
            }
        }
        5 => {
            check(
                "fmi2EnterInitializationMode",
                fmi2EnterInitializationMode(c),
            );
        }
        6 => {
            check("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c));
        }
        7 => {
            check("fmi2Terminate", fmi2Terminate(c));
        }
        8 => {
            if check("fmi2Reset", fmi2Reset(c)) == OK {
                inst.time = 0.0;
            }
        }
        9 => {
            let v = vrs(input, m, Base::Real);
            let mut out = vec![0.0; v.len()];
            let (a, b) = (arr(input, v.as_ptr()), arr_mut(input, out.as_mut_ptr()));
            check("fmi2GetReal", fmi2GetReal(c, a, v.len(), b));
        }
        10 => {
            let v = vrs(input, m, Base::Integer);
            let mut out = vec![0; v.len()];
            let (a, b) = (arr(input, v.as_ptr()), arr_mut(input, out.as_mut_ptr()));
            check("fmi2GetInteger", fmi2GetInteger(c, a, v.len(), b));
        }
        11 => {
            let v = vrs(input, m, Base::Boolean);
            let mut out = vec![0; v.len()];
            let (a, b) = (arr(input, v.as_ptr()), arr_mut(input, out.as_mut_ptr()));
            check("fmi2GetBoolean", fmi2GetBoolean(c, a, v.len(), b));
        }
        12 => {
            let v = vrs(input, m, Base::Real);
            let mut out = vec![null(); v.len()];
            let (a, b) = (arr(input, v.as_ptr()), arr_mut(input, out.as_mut_ptr()));
            check("fmi2GetString", fmi2GetString(c, a, v.len(), b));
        }
        13 => {
            let v = vrs(input, m, Base::Real);
            let vals: Vec<f64> = v
                .iter()
                .map(|&vr| bounded_work(m, vr, input.f64()))
                .collect();
            let (a, b) = (arr(input, v.as_ptr()), arr(input, vals.as_ptr()));
            check("fmi2SetReal", fmi2SetReal(c, a, v.len(), b));
        }
        14 => {
            let v = vrs(input, m, Base::Integer);
            let vals: Vec<c_int> = v.iter().map(|_| (input.u8() as i8 as c_int) % 5).collect();
            let (a, b) = (arr(input, v.as_ptr()), arr(input, vals.as_ptr()));
            check("fmi2SetInteger", fmi2SetInteger(c, a, v.len(), b));
        }
        15 => {
            let v = vrs(input, m, Base::Boolean);
            let vals: Vec<c_int> = v.iter().map(|_| input.u8() as c_int - 1).collect();
            let (a, b) = (arr(input, v.as_ptr()), arr(input, vals.as_ptr()));
            check("fmi2SetBoolean", fmi2SetBoolean(c, a, v.len(), b));
        }
        16 => {
            let v = vrs(input, m, Base::Real);
            let vals: Vec<*const c_char> = v.iter().map(|_| c"x".as_ptr()).collect();
            let (a, b) = (arr(input, v.as_ptr()), arr(input, vals.as_ptr()));
            check("fmi2SetString", fmi2SetString(c, a, v.len(), b));
        }
        17 => {
            let p = if input.u8() < 250 {
                &mut w.states[slot] as *mut FmuState
            } else {
                null_mut()
            };
            check("fmi2GetFMUstate", fmi2GetFMUstate(c, p));
        }
        18 => {
            let s = pick_state(input, &w.states);
            check("fmi2SetFMUstate", fmi2SetFMUstate(c, s));
        }
        19 => {
            let p = if input.u8() < 250 {
                &mut w.states[slot] as *mut FmuState
            } else {
                null_mut()
            };
            check("fmi2FreeFMUstate", fmi2FreeFMUstate(c, p));
        }
        20 => {
            let s = pick_state(input, &w.states);
            let mut size = 0usize;
            let p = if input.u8() < 250 {
                &mut size as *mut usize
            } else {
                null_mut()
            };
            check(
                "fmi2SerializedFMUstateSize",
                fmi2SerializedFMUstateSize(c, s, p),
            );
        }
        21 => {
            let s = pick_state(input, &w.states);
            let b = input.below(2);
            let mut size = 0usize;
            if check("size", fmi2SerializedFMUstateSize(c, s, &mut size)) == OK {
                let size = size.min(1 << 16);
                let cut = input.below(4) == 0;
                let n = if cut {
                    size.saturating_sub(1 + input.below(8))
                } else {
                    size
                };
                let mut buf = vec![0u8; n];
                let st = fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut c_char, n);
                if check("fmi2SerializeFMUstate", st) == OK {
                    w.blobs[b] = buf;
                }
            }
        }
        22 => {
            let b = input.below(2);
            let buf = w.blobs[b].clone();
            let p = if input.u8() < 250 {
                &mut w.states[slot] as *mut FmuState
            } else {
                null_mut()
            };
            let bytes = if input.u8() < 250 {
                buf.as_ptr() as *const c_char
            } else {
                null()
            };
            check(
                "fmi2DeSerializeFMUstate",
                fmi2DeSerializeFMUstate(c, bytes, buf.len(), p),
            );
        }
        23 => {
            // Mutate a buffer, usually resealed so the body is what gets tested.
            let b = input.below(2);
            let buf = &mut w.blobs[b];
            if !buf.is_empty() {
                let at = (input.u8() as usize | (input.u8() as usize) << 8) % buf.len();
                if input.u8() & 1 == 0 {
                    let v = input.f64().to_le_bytes();
                    let n = v.len().min(buf.len() - at);
                    buf[at..at + n].copy_from_slice(&v[..n]);
                } else {
                    buf[at] ^= input.u8().max(1);
                }
                if input.u8() < 200 {
                    reseal(buf);
                }
            }
        }
        24 => {
            // Copy a state pointer into another slot: the copy goes stale when either is freed.
            let to = input.below(SLOTS);
            w.states[to] = w.states[slot];
        }
        25 => {
            let u = vrs(input, m, Base::Real);
            let k = vrs(input, m, Base::Real);
            let dv = vec![1.0; k.len()];
            let mut out = vec![0.0; u.len()];
            check(
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivative(
                    c,
                    u.as_ptr(),
                    u.len(),
                    k.as_ptr(),
                    k.len(),
                    dv.as_ptr(),
                    out.as_mut_ptr(),
                ),
            );
        }
        26 => {
            let v = vrs(input, m, Base::Real);
            let order = vec![1; v.len()];
            let vals = vec![0.0; v.len()];
            check(
                "fmi2SetRealInputDerivatives",
                fmi2SetRealInputDerivatives(c, v.as_ptr(), v.len(), order.as_ptr(), vals.as_ptr()),
            );
        }
        27 => {
            let v = vrs(input, m, Base::Real);
            let order = vec![1; v.len()];
            let mut vals = vec![0.0; v.len()];
            check(
                "fmi2GetRealOutputDerivatives",
                fmi2GetRealOutputDerivatives(
                    c,
                    v.as_ptr(),
                    v.len(),
                    order.as_ptr(),
                    vals.as_mut_ptr(),
                ),
            );
        }
        28 | 29 => {
            // Mostly a proper step at the believed time, sometimes an arbitrary one.
            let k = input.u8();
            let h = if k < 160 {
                [1e-3, 1e-2, 0.1, 2.5e-4][k as usize % 4]
            } else {
                // A step the models accept costs up to 1e7 internal steps (seconds, by design);
                // legal steps are kept to <= 1 s of model time so a timeout means a hang.
                let h = input.f64();
                if h > 1.0 && h <= 2e3 {
                    h / 2e3
                } else {
                    h
                }
            };
            let t = if input.u8() < 230 {
                inst.time
            } else {
                input.f64()
            };
            let h = bounded_step(c, m, h);
            if inst.env.freed {
                return w.settle(i);
            }
            let st = check("fmi2DoStep", fmi2DoStep(c, t, h, input.u8() as c_int & 1));
            if st == OK {
                inst.time = t + h;
            } else if st == ERROR && !inst.env.freed {
                // The time may have been restored from a state: ask instead of guessing.
                let mut last = 0.0;
                if fmi2GetRealStatus(c, 2, &mut last) == OK && last.is_finite() {
                    inst.time = last;
                }
            }
        }
        30 => {
            check("fmi2CancelStep", fmi2CancelStep(c));
        }
        31 => {
            let kind = input.below(6) as c_int - 1;
            let mut v: Status = 0;
            let p = if input.u8() < 250 {
                &mut v as *mut Status
            } else {
                null_mut()
            };
            check("fmi2GetStatus", fmi2GetStatus(c, kind, p));
        }
        32 => {
            let kind = input.below(6) as c_int - 1;
            let mut v = 0.0;
            if check("fmi2GetRealStatus", fmi2GetRealStatus(c, kind, &mut v)) == OK
                && kind == 2
                && v.is_finite()
            {
                inst.time = v;
            }
        }
        33 => {
            let kind = input.below(6) as c_int - 1;
            let mut v = 0;
            check(
                "fmi2GetIntegerStatus",
                fmi2GetIntegerStatus(c, kind, &mut v),
            );
            // The first query may have logged an error to an armed logger that freed us.
            if !inst.env.freed {
                check(
                    "fmi2GetBooleanStatus",
                    fmi2GetBooleanStatus(c, kind, &mut v),
                );
            }
        }
        34 => {
            let kind = input.below(6) as c_int - 1;
            let mut v: *const c_char = null();
            if check("fmi2GetStringStatus", fmi2GetStringStatus(c, kind, &mut v)) == OK {
                strings(v);
            }
        }
        35 => {
            // Arm (or disarm) the logger to free this instance on its next error message.
            inst.env.free_on_error = input.u8() & 1 == 1;
        }
        _ => model_exchange(inst, op, input),
    }
    w.settle(i);
}

/// The ten Model Exchange functions, on any instance (a Co-Simulation one must refuse them
/// all), with wrong nx/ni, null arrays, NaN/inf/huge states and times. Oracles beyond the
/// status range: a certainly invalid argument is never answered fmi2OK, and a state vector
/// set is the one read back.
unsafe fn model_exchange(inst: &mut Inst, op: usize, input: &mut Bytes) {
    let c = inst.c;
    let nx = if inst.me {
        models()[inst.model].states()
    } else {
        0
    };
    // nx usually right for the plant, sometimes wrong (0, 1, 3, 5, 1000).
    let count = |input: &mut Bytes| {
        let k = input.u8();
        if k < 220 {
            if nx > 0 {
                nx
            } else {
                4
            }
        } else {
            [0, 1, 3, 5, 1000][k as usize % 5]
        }
    };
    let refuse = |name: &str, invalid: bool, st: Status| {
        if invalid {
            assert_ne!(st, OK, "{name} accepted an invalid argument");
        }
    };
    match op {
        36 => {
            let k = input.u8();
            let t = if k < 160 {
                inst.time + [0.0, 1e-3, 1e-2, 0.1][k as usize % 4]
            } else {
                input.f64()
            };
            let st = check("fmi2SetTime", fmi2SetTime(c, t));
            refuse("fmi2SetTime", !t.is_finite(), st);
            if st == OK {
                inst.time = t;
            }
        }
        37 => {
            let n = count(input);
            let x: Vec<f64> = (0..n.max(4))
                .map(|_| {
                    let b = input.u8();
                    if b < 200 {
                        [0.5, -0.25, 0.0, 0.1, 1.0][b as usize % 5]
                    } else {
                        input.f64()
                    }
                })
                .collect();
            let p = arr(input, x.as_ptr());
            let st = check("fmi2SetContinuousStates", fmi2SetContinuousStates(c, p, n));
            let invalid =
                n != nx || (p.is_null() && n > 0) || x[..n].iter().any(|v| !v.is_finite());
            refuse("fmi2SetContinuousStates", invalid, st);
            if st == OK && !inst.env.freed {
                inst.x_set = Some(x[..n].to_vec());
            }
        }
        38..=40 => {
            let n = count(input);
            let mut out = vec![f64::NAN; n.max(4)];
            let p = arr_mut(input, out.as_mut_ptr());
            let (st, name) = match op {
                38 => (fmi2GetContinuousStates(c, p, n), "fmi2GetContinuousStates"),
                39 => (fmi2GetDerivatives(c, p, n), "fmi2GetDerivatives"),
                _ => (
                    fmi2GetNominalsOfContinuousStates(c, p, n),
                    "fmi2GetNominalsOfContinuousStates",
                ),
            };
            check(name, st);
            refuse(name, n != nx || (p.is_null() && n > 0), st);
            if st == OK {
                assert!(out[..n].iter().all(|v| v.is_finite()), "{name}: {out:?}");
            }
            if op == 38 && st == OK {
                if let Some(x) = &inst.x_set {
                    assert_eq!(
                        &out[..n],
                        &x[..],
                        "fmi2GetContinuousStates: not the states just set"
                    );
                }
            }
        }
        41 => {
            let n = if input.u8() < 200 {
                0
            } else {
                1 + input.below(8)
            };
            let mut z = vec![0.0; n];
            let p = arr_mut(input, z.as_mut_ptr());
            let st = check("fmi2GetEventIndicators", fmi2GetEventIndicators(c, p, n));
            refuse("fmi2GetEventIndicators", n > 0, st);
        }
        42 => {
            check("fmi2EnterEventMode", fmi2EnterEventMode(c));
        }
        43 => {
            check(
                "fmi2EnterContinuousTimeMode",
                fmi2EnterContinuousTimeMode(c),
            );
        }
        44 => {
            let mut info = EventInfo::default();
            let p = arr_mut(input, &mut info as *mut EventInfo);
            let st = check("fmi2NewDiscreteStates", fmi2NewDiscreteStates(c, p));
            refuse("fmi2NewDiscreteStates", p.is_null(), st);
        }
        _ => {
            let (mut a, mut b) = (1, 1);
            let pa = arr_mut(input, &mut a as *mut c_int);
            let pb = arr_mut(input, &mut b as *mut c_int);
            let st = check(
                "fmi2CompletedIntegratorStep",
                fmi2CompletedIntegratorStep(c, input.u8() as c_int & 1, pa, pb),
            );
            refuse(
                "fmi2CompletedIntegratorStep",
                pa.is_null() || pb.is_null(),
                st,
            );
            if st == OK {
                assert!(
                    a == 0 && b == 0,
                    "fmi2CompletedIntegratorStep asks for an event or to stop"
                );
            }
        }
    }
}

unsafe fn instantiate_op(w: &mut World, i: usize, input: &mut Bytes) {
    w.free_instance(i);
    let model = input.below(models().len());
    let m = &models()[model];
    let variant = input.u8();
    let mut env = Box::new(Env {
        c: null_mut(),
        free_on_error: false,
        freed: false,
    });
    let cb = CallbackFunctions {
        logger: Some(env_logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: &mut *env as *mut Env as *mut c_void,
    };
    // Model Exchange is valid for a model with state derivatives (the plant).
    let has_states = m.vars.iter().any(|v| v.causality == "local");
    let me = has_states && (200..240).contains(&variant);
    let (name, kind, guid, fns) = match variant {
        200..=239 if me => (
            c"fuzz".as_ptr(),
            MODEL_EXCHANGE,
            m.guid.as_ptr(),
            &cb as *const CallbackFunctions,
        ),
        0..=239 => (
            c"fuzz".as_ptr(),
            CO_SIMULATION,
            m.guid.as_ptr(),
            &cb as *const CallbackFunctions,
        ),
        240..=243 => (
            c"".as_ptr(),
            CO_SIMULATION,
            m.guid.as_ptr(),
            &cb as *const _,
        ),
        244..=246 => (null(), CO_SIMULATION, m.guid.as_ptr(), &cb as *const _),
        // Model Exchange is valid for a model with state derivatives (the plant): there an
        // unknown fmuType stands in for it.
        247..=249 => (
            c"fuzz".as_ptr(),
            if has_states { 2 } else { MODEL_EXCHANGE },
            m.guid.as_ptr(),
            &cb as *const _,
        ),
        250..=252 => (
            c"fuzz".as_ptr(),
            CO_SIMULATION,
            c"{nope}".as_ptr(),
            &cb as *const _,
        ),
        253 => (c"fuzz".as_ptr(), CO_SIMULATION, null(), &cb as *const _),
        _ => (c"fuzz".as_ptr(), CO_SIMULATION, m.guid.as_ptr(), null()),
    };
    let logging_on = input.u8() & 1;
    let c = fmi2Instantiate(
        name,
        kind,
        guid,
        c"file:///x".as_ptr(),
        fns,
        0,
        logging_on as c_int,
    );
    if variant < 240 {
        assert!(!c.is_null(), "fmi2Instantiate refused valid arguments");
    } else {
        assert!(
            c.is_null(),
            "fmi2Instantiate accepted invalid arguments (variant {variant})"
        );
        return;
    }
    env.c = c;
    w.insts[i] = Some(Inst {
        c,
        model,
        env,
        time: 0.0,
        me,
        x_set: None,
    });
}
