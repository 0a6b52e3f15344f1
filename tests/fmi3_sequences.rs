//! Random FMI 3.0 call sequences (Co-Simulation for every model, Model Exchange for the plants)
//! against a shadow of the FMI 3.0 state machine written here from the standard's tables: a
//! legal call with valid arguments answers fmi3OK and moves the shadow; an illegal one, or one
//! with a certainly invalid argument (one call in ten: unknown value reference, nValues other
//! than the element count, null array or output pointer, NaN time, a non-positive step, wrong
//! nx, a junk FMU state) answers fmi3Error with a log message and leaves the instance in the
//! error state; no call ever answers fmi3Fatal. Values: `time` read back is the shadow's time
//! (start, t + h after each step, fmi3SetTime's argument), the input just set is the one read
//! back (else its start value), and the state vector just set is the one read back.
//! Seeded (FMI3_SEED, FMI3_SEQUENCES); the failing sequence is printed.

use std::ffi::{c_char, c_void, CString};
use std::ptr::null_mut;
use tsfuzzy_fmu::fmi::vocabulary::{Causality, VarType, Variability};
use tsfuzzy_fmu::fmi2::types::Status;
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::scheduled_execution::{fmi3GetIntervalDecimal, fmi3GetShiftDecimal};
use tsfuzzy_fmu::models::registry::MODELS;
use tsfuzzy_fmu::{fmi3InstantiateCoSimulation, fmi3InstantiateModelExchange};

#[derive(Clone, Copy, Debug, PartialEq)]
enum S {
    Instantiated,
    Init,
    Step,
    Event,
    Continuous,
    Terminated,
    Error,
}

#[derive(Clone, Copy, Debug)]
enum Op {
    EnterInit,
    ExitInit,
    DoStep,
    Terminate,
    Reset,
    GetX,
    SetU,
    SaveRestore,
    EnterEvent,
    UpdateDiscrete,
    EnterContinuous,
    SetTime,
    SetStates,
    Derivatives,
    Completed,
    GetU,
    GetStates,
}

const OPS: [Op; 17] = [
    Op::EnterInit,
    Op::ExitInit,
    Op::DoStep,
    Op::Terminate,
    Op::Reset,
    Op::GetX,
    Op::SetU,
    Op::SaveRestore,
    Op::EnterEvent,
    Op::UpdateDiscrete,
    Op::EnterContinuous,
    Op::SetTime,
    Op::SetStates,
    Op::Derivatives,
    Op::Completed,
    Op::GetU,
    Op::GetStates,
];

/// FMI 3.0 (sections 4.2 and 3.2): the state after a legal call, or None if it is illegal.
fn next(s: S, op: Op, me: bool) -> Option<S> {
    use Op::*;
    use S::*;
    let legal_same = |ok: bool| ok.then_some(s);
    match op {
        Reset => Some(Instantiated),
        EnterInit => (s == Instantiated).then_some(Init),
        ExitInit => (s == Init).then_some(if me { Event } else { Step }),
        DoStep => legal_same(!me && s == Step),
        Terminate => matches!(s, Step | Event | Continuous).then_some(Terminated),
        GetX | GetU => legal_same(matches!(
            s,
            Init | Step | Event | Continuous | Terminated | Error
        )),
        SetU => legal_same(matches!(s, Instantiated | Init | Step | Event | Continuous)),
        SaveRestore => Some(s),
        EnterEvent => (me && matches!(s, Event | Continuous)).then_some(Event),
        UpdateDiscrete => legal_same(me && s == Event),
        EnterContinuous => (me && s == Event).then_some(Continuous),
        SetTime => legal_same(me && matches!(s, Event | Continuous)),
        SetStates | Completed => legal_same(me && s == Continuous),
        Derivatives | GetStates => {
            legal_same(me && matches!(s, Init | Event | Continuous | Terminated | Error))
        }
    }
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Counts the fmi3Error messages (the environment is a `Cell<usize>`).
unsafe extern "C" fn count_errors(
    env: *mut c_void,
    status: Status,
    _: *const c_char,
    _: *const c_char,
) {
    if status == Status::Error {
        // SAFETY: the environment is the test's counter, alive for the instance's life.
        let n = unsafe { &*(env as *const std::cell::Cell<usize>) };
        n.set(n.get() + 1);
    }
}

/// What the shadow knows of the values: `time`, the input's value, the state vector set (its
/// first `nx` entries: the model's number of continuous states).
struct Values {
    time: f64,
    u: f64,
    x: Option<[f64; 4]>,
    nx: usize,
}

/// One call; `bad` makes an argument certainly invalid. Returns the status and what was read.
unsafe fn call(
    c: *mut c_void,
    op: Op,
    bad: bool,
    v: &mut Values,
    settable: (u32, f64),
) -> (Status, f64, [f64; 4]) {
    let (mut a, mut b, mut d, mut e, mut f) = (false, false, false, false, false);
    let mut t = 0.0;
    let x = [0.5, 0.1, 0.45, -0.2];
    let mut out = [f64::NAN; 4];
    let junk = [0x5a5a_5a5a_u64; 8];
    let none = [0.0; 4];
    let s = unsafe {
        match op {
            Op::EnterInit => fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Op::ExitInit => fmi3ExitInitializationMode(c),
            Op::DoStep => {
                let (t0, h) = if bad { (v.time, -1e-3) } else { (v.time, 1e-3) };
                let s = fmi3DoStep(c, t0, h, true, &mut a, &mut b, &mut d, &mut t);
                if s == Status::Ok {
                    v.time = t;
                }
                s
            }
            Op::Terminate => fmi3Terminate(c),
            Op::Reset => fmi3Reset(c),
            // `time` (every model has it, always a scalar); bad: an unknown value reference.
            Op::GetX => {
                let vr = if bad { 999_999u32 } else { 3000 };
                let s = fmi3GetFloat64(c, &vr, 1, out.as_mut_ptr(), 1);
                return (s, out[0], none);
            }
            Op::GetU => {
                // bad: nValues 2 for one scalar.
                let n = if bad { 2 } else { 1 };
                let s = fmi3GetFloat64(c, &settable.0, 1, out.as_mut_ptr(), n);
                return (s, out[0], none);
            }
            Op::SetU => {
                let value = settable.1 + 0.01;
                let p = if bad {
                    std::ptr::null()
                } else {
                    &value as *const f64
                };
                let s = fmi3SetFloat64(c, &settable.0, 1, p, 1);
                if s == Status::Ok {
                    v.u = value;
                }
                s
            }
            Op::SaveRestore => {
                let mut s = null_mut();
                let r = fmi3GetFMUState(c, &mut s);
                if r != Status::Ok {
                    return (r, 0.0, none);
                }
                let arg = if bad { junk.as_ptr() as *mut c_void } else { s };
                let r = fmi3SetFMUState(c, arg);
                let f = fmi3FreeFMUState(c, &mut s);
                r.max(f)
            }
            Op::EnterEvent => fmi3EnterEventMode(c),
            Op::UpdateDiscrete => {
                let p = if bad { null_mut() } else { &mut e as *mut bool };
                fmi3UpdateDiscreteStates(c, &mut a, &mut b, &mut d, p, &mut f, &mut t)
            }
            Op::EnterContinuous => fmi3EnterContinuousTimeMode(c),
            Op::SetTime => {
                let t = if bad { f64::NAN } else { v.time + 0.125 };
                let s = fmi3SetTime(c, t);
                if s == Status::Ok {
                    v.time = t;
                }
                s
            }
            Op::SetStates => {
                let bad_x = [0.5, f64::INFINITY, 0.45, -0.2];
                let s = if bad {
                    fmi3SetContinuousStates(c, bad_x.as_ptr(), v.nx)
                } else {
                    fmi3SetContinuousStates(c, x.as_ptr(), v.nx)
                };
                if s == Status::Ok {
                    v.x = Some(x);
                }
                s
            }
            Op::Derivatives => {
                let n = if bad { v.nx + 1 } else { v.nx };
                fmi3GetContinuousStateDerivatives(c, out.as_mut_ptr(), n)
            }
            Op::GetStates => {
                let p = if bad { null_mut() } else { out.as_mut_ptr() };
                let s = fmi3GetContinuousStates(c, p, v.nx);
                return (s, 0.0, out);
            }
            Op::Completed => {
                let p = if bad { null_mut() } else { &mut a as *mut bool };
                fmi3CompletedIntegratorStep(c, true, p, &mut b)
            }
        }
    };
    (s, 0.0, none)
}

/// The ops that take an argument `call` can make invalid.
fn has_bad_variant(op: Op) -> bool {
    !matches!(
        op,
        Op::EnterInit
            | Op::ExitInit
            | Op::Terminate
            | Op::Reset
            | Op::EnterEvent
            | Op::EnterContinuous
    )
}

#[test]
fn random_fmi3_sequences_follow_the_state_machine() {
    let seed = std::env::var("FMI3_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x005e_edf3);
    let count: usize = std::env::var("FMI3_SEQUENCES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let mut rng = Rng(seed);
    let name = CString::new("seq").unwrap();
    let errors = Box::new(std::cell::Cell::new(0usize));
    let env = &*errors as *const std::cell::Cell<usize> as *mut c_void;
    for k in 0..count {
        let spec = &MODELS[rng.below(MODELS.len())];
        let iface = (spec.interface)();
        let nx = iface.states().len();
        let me = nx > 0 && rng.below(2) == 0;
        let token = CString::new(spec.guid).unwrap();
        // An input, or (the closed loop has none) a tunable parameter, at its start value.
        let var = iface
            .variables
            .iter()
            // A scalar (an array element is not an FMI 3.0 variable of its own).
            .filter(|v| v.var_type == VarType::Real && !v.name.contains('['))
            .find(|v| v.causality == Causality::Input)
            .or_else(|| {
                iface
                    .variables
                    .iter()
                    .find(|v| v.var_type == VarType::Real && v.variability == Variability::Tunable)
            })
            .expect("a settable Real");
        let settable = (var.value_reference, var.real_start());
        let c = unsafe {
            if me {
                fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    false,
                    false,
                    env,
                    Some(count_errors),
                )
            } else {
                fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    Some(count_errors),
                    null_mut(),
                )
            }
        };
        assert!(
            !c.is_null(),
            "{}: instantiation refused",
            spec.model_identifier
        );
        let mut shadow = S::Instantiated;
        let mut values = Values {
            time: 0.0,
            u: settable.1,
            x: None,
            nx,
        };
        let mut trace = Vec::new();
        for _ in 0..(5 + rng.below(25)) {
            let op = OPS[rng.below(OPS.len())];
            let bad = has_bad_variant(op) && rng.below(10) == 0;
            let before = errors.get();
            let (got, read, states) = unsafe { call(c, op, bad, &mut values, settable) };
            trace.push(format!(
                "{op:?}{} -> {got:?}",
                if bad { " (invalid argument)" } else { "" }
            ));
            let want = if bad { None } else { next(shadow, op, me) };
            let ctx = || {
                format!(
                    "sequence {k} (FMI3_SEED={seed}) of {} ({}): {trace:?}",
                    spec.model_identifier,
                    if me { "ME" } else { "CS" }
                )
            };
            assert_ne!(got, Status::Fatal, "fmi3Fatal: {}", ctx());
            match want {
                Some(s) => {
                    assert_eq!(got, Status::Ok, "legal call refused: {}", ctx());
                    shadow = s;
                    match op {
                        Op::GetX => assert_eq!(read, values.time, "time: {}", ctx()),
                        Op::GetU => assert_eq!(read, values.u, "input: {}", ctx()),
                        Op::GetStates if values.x.is_some() => {
                            let set = values.x.map(|x| x[..nx].to_vec());
                            assert_eq!(Some(states[..nx].to_vec()), set, "states: {}", ctx())
                        }
                        Op::Reset => {
                            values = Values {
                                time: 0.0,
                                u: settable.1,
                                x: None,
                                nx,
                            }
                        }
                        _ => {}
                    }
                }
                None => {
                    assert_eq!(
                        got,
                        Status::Error,
                        "illegal call or invalid argument accepted: {}",
                        ctx()
                    );
                    assert!(
                        errors.get() > before,
                        "fmi3Error without a message: {}",
                        ctx()
                    );
                    shadow = S::Error;
                }
            }
        }
        unsafe { fmi3FreeInstance(c) };
    }
}

/// A Co-Simulation instance has no clock (only the Scheduled Execution controller declares
/// `sampleClock`, value reference 4000): fmi3GetShiftDecimal and fmi3GetIntervalDecimal of that
/// value reference must be refused as unknown, with a message. Found by fuzz/fmi3_call_sequences
/// (fmi3GetShiftDecimal answered fmi3OK with shift 0 on every Co-Simulation instance); fixed in
/// src/fmi3/scheduled_execution.rs, which now checks the interface type.
#[test]
fn clock_queries_on_a_co_simulation_instance_are_refused() {
    let name = CString::new("noclock").unwrap();
    let mut wrong = Vec::new();
    for spec in MODELS.iter() {
        let token = CString::new(spec.guid).unwrap();
        let errors = Box::new(std::cell::Cell::new(0usize));
        let env = &*errors as *const std::cell::Cell<usize> as *mut c_void;
        // SAFETY: valid strings, callback and buffers; the instance is freed once.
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
                env,
                Some(count_errors),
                null_mut(),
            );
            assert!(!c.is_null());
            let init = |c| fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0);
            let (vr, mut shift, mut interval, mut q) = (4000u32, [7.0], [7.0], [7i32]);
            assert_eq!(init(c), Status::Ok);
            let s = fmi3GetShiftDecimal(c, &vr, 1, shift.as_mut_ptr());
            if s != Status::Error {
                wrong.push(format!(
                    "{}: fmi3GetShiftDecimal answered {s:?}, shift {shift:?}",
                    spec.model_identifier
                ));
            }
            assert_eq!(fmi3Reset(c), Status::Ok);
            assert_eq!(init(c), Status::Ok);
            let s = fmi3GetIntervalDecimal(c, &vr, 1, interval.as_mut_ptr(), q.as_mut_ptr());
            if s != Status::Error {
                wrong.push(format!(
                    "{}: fmi3GetIntervalDecimal answered {s:?}, interval {interval:?}",
                    spec.model_identifier
                ));
            }
            fmi3FreeInstance(c);
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
