//! Arbitrary bytes into fmi2DeSerializeFMUstate, then fmi2SetFMUstate, fmi2DoStep at the
//! restored communication point and every fmi2GetReal/Integer/Boolean.
//!
//! Input: `[model, flags, ...]`.
//! - flags & 1 (reseal): rewrite the declared length and the FNV-1a checksum after mutating, so
//!   mutations get past the framing checks and reach the body.
//! - flags & 2 (template): build a valid state of the model in the library (the following byte
//!   picks how far the instance ran: instantiated, initialization mode, n steps, terminated,
//!   error), then apply edits from the rest of the input (xor a byte, write an interesting f64,
//!   u32 or byte at an offset, truncate). Otherwise the rest of the input is the buffer itself
//!   (the corpus is seeded with valid states of every model: `fuzz/seeds/deserialize_state`).
//! - flags & 4: deserialize on an instance that is still instantiated (else initialized).
//! - flags >> 3: the step size of the fmi2DoStep after restoring.
//!
//! Oracles: no crash, no ASan report, no leak, every call ≤ 1 s (libFuzzer -timeout=1), no
//! fmi2Fatal; an accepted buffer has a finite time, is accepted by fmi2SetFMUstate, and its
//! re-serialization is accepted again and is a fixed point.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::ffi::c_char;
use std::ptr::null_mut;
use tsfuzzy_fmu_fuzz::*;

const STEPS: [f64; 8] = [1e-3, 1e-2, 0.1, 1.0, 2.5e-4, 1e-6, 0.5, 0.3];

unsafe fn initialize(c: Component) -> bool {
    check("setup", fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)) == OK
        && check("enter", fmi2EnterInitializationMode(c)) == OK
        && check("exit", fmi2ExitInitializationMode(c)) == OK
}

/// A valid serialized state of model `m` after running as far as `how` says (built once per
/// model and `how`: the library is deterministic).
fn template(mi: usize, how: u8) -> Vec<u8> {
    use std::sync::Mutex;
    static CACHE: Mutex<Vec<((usize, u8), Vec<u8>)>> = Mutex::new(Vec::new());
    let key = (mi, how % 8);
    let mut cache = CACHE.lock().unwrap();
    if let Some((_, b)) = cache.iter().find(|(k, _)| *k == key) {
        return b.clone();
    }
    let b = unsafe { build_template(&models()[mi], key.1) };
    cache.push((key, b.clone()));
    b
}

unsafe fn build_template(m: &ModelInfo, how: u8) -> Vec<u8> {
    let cb = callbacks(null_mut());
    let c = instantiate(m, c"template", &cb, false);
    assert!(!c.is_null());
    let inputs = m.vrs_where(Base::Real, "input");
    match how {
        0 => {}
        1 => {
            check("enter", fmi2EnterInitializationMode(c));
        }
        2 => {
            initialize(c);
            check("terminate", fmi2Terminate(c));
        }
        3 => {
            initialize(c);
            // An illegal call puts the instance into the error state.
            check("enter", fmi2EnterInitializationMode(c));
        }
        n => {
            initialize(c);
            let mut t = 0.0;
            for k in 0..(n as usize - 3) * 7 {
                let v: Vec<f64> = inputs
                    .iter()
                    .map(|&vr| 0.1 * ((k + vr as usize) as f64).sin())
                    .collect();
                check(
                    "set",
                    fmi2SetReal(c, inputs.as_ptr(), inputs.len(), v.as_ptr()),
                );
                check("step", fmi2DoStep(c, t, 1e-3, 1));
                t += 1e-3;
            }
        }
    }
    let mut s: FmuState = null_mut();
    assert_eq!(check("get state", fmi2GetFMUstate(c, &mut s)), OK);
    let b = serialize(c, s).expect("serialize a fresh state");
    fmi2FreeFMUstate(c, &mut s);
    fmi2FreeInstance(c);
    b
}

fn edit(buf: &mut Vec<u8>, input: &mut Bytes) {
    while !input.done() && !buf.is_empty() {
        let kind = input.u8() % 6;
        let at = (input.u8() as usize | (input.u8() as usize) << 8) % buf.len();
        match kind {
            0 => buf[at] ^= input.u8().max(1),
            1 => {
                let v = input.f64().to_le_bytes();
                let n = v.len().min(buf.len() - at);
                buf[at..at + n].copy_from_slice(&v[..n]);
            }
            2 => {
                let v = input.u32().to_le_bytes();
                let n = v.len().min(buf.len() - at);
                buf[at..at + n].copy_from_slice(&v[..n]);
            }
            3 => buf[at] = input.u8(),
            4 => buf.truncate(at),
            _ => {
                let b = input.u8();
                buf.insert(at, b);
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let _budget = CpuBudget::start();
    let mut input = Bytes::new(data);
    let mi = input.below(models().len());
    let m = &models()[mi];
    let flags = input.u8();
    let mut buf = if flags & 2 != 0 {
        let how = input.u8();
        let mut b = template(mi, how);
        edit(&mut b, &mut input);
        b
    } else {
        input.take(usize::MAX).to_vec()
    };
    if flags & 1 != 0 {
        reseal(&mut buf);
    }
    let h = STEPS[(flags >> 3) as usize % STEPS.len()];
    unsafe { run(m, &buf, flags & 4 == 0, h) };
});

unsafe fn run(m: &ModelInfo, buf: &[u8], initialized: bool, h: f64) {
    let cb = callbacks(null_mut());
    let c = instantiate(m, c"fuzz", &cb, false);
    assert!(!c.is_null(), "fmi2Instantiate refused a valid GUID");
    if initialized {
        assert!(initialize(c), "default parameters refused");
    }
    let mut s: FmuState = null_mut();
    let st = check(
        "fmi2DeSerializeFMUstate",
        fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const c_char, buf.len(), &mut s),
    );
    if st != OK {
        assert!(s.is_null(), "a refused buffer left a state behind");
        fmi2FreeInstance(c);
        return;
    }
    assert!(!s.is_null());
    let t = stored_time(buf).expect("an accepted buffer has a time field");
    assert!(t.is_finite(), "a buffer with time {t} was accepted");

    // Re-serialization of an accepted state is accepted again and is a fixed point.
    let again = serialize(c, s).expect("serialize an accepted state");
    let mut s2: FmuState = null_mut();
    assert_eq!(
        check(
            "fmi2DeSerializeFMUstate (round trip)",
            fmi2DeSerializeFMUstate(c, again.as_ptr() as *const c_char, again.len(), &mut s2)
        ),
        OK,
        "the re-serialization of an accepted state was refused"
    );
    assert_eq!(
        serialize(c, s2).as_deref(),
        Some(&again[..]),
        "re-serialization is not a fixed point"
    );
    // Deserialize into the existing state (the overwrite path).
    check(
        "fmi2DeSerializeFMUstate (overwrite)",
        fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const c_char, buf.len(), &mut s2),
    );

    assert_eq!(
        check("fmi2SetFMUstate", fmi2SetFMUstate(c, s)),
        OK,
        "an accepted state was not settable"
    );
    let reals = m.vrs(Base::Real);
    let ints = m.vrs(Base::Integer);
    let bools = m.vrs(Base::Boolean);
    let mut rv = vec![0.0; reals.len()];
    let mut iv = vec![0; ints.len()];
    let mut bv = vec![0; bools.len()];
    let read = |rv: &mut [f64], iv: &mut [i32], bv: &mut [i32]| {
        check(
            "fmi2GetReal",
            fmi2GetReal(c, reals.as_ptr(), reals.len(), rv.as_mut_ptr()),
        );
        check(
            "fmi2GetInteger",
            fmi2GetInteger(c, ints.as_ptr(), ints.len(), iv.as_mut_ptr()),
        );
        check(
            "fmi2GetBoolean",
            fmi2GetBoolean(c, bools.as_ptr(), bools.len(), bv.as_mut_ptr()),
        );
        for &vr in &reals {
            let mut one = 0.0;
            check("fmi2GetReal (one)", fmi2GetReal(c, &vr, 1, &mut one));
        }
    };
    read(&mut rv, &mut iv, &mut bv);
    let h = bounded_step(c, m, h);
    check("fmi2DoStep", fmi2DoStep(c, t, h, 1));
    read(&mut rv, &mut iv, &mut bv);
    let mut last = 0.0;
    check("fmi2GetRealStatus", fmi2GetRealStatus(c, 2, &mut last));
    check("fmi2DoStep (second)", fmi2DoStep(c, t + h, h, 1));
    // Back to the restored state once more, then step from it again.
    check("fmi2SetFMUstate (second)", fmi2SetFMUstate(c, s2));
    check("fmi2DoStep (after second restore)", fmi2DoStep(c, t, h, 1));
    check("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &mut s));
    check("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &mut s2));
    fmi2FreeInstance(c);
}
