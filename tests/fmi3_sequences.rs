//! Random FMI 3.0 call sequences (Co-Simulation for every model, Model Exchange for the plant)
//! against a shadow of the FMI 3.0 state machine written here from the standard's tables: a
//! legal call with valid arguments answers fmi3OK and moves the shadow, an illegal one answers
//! fmi3Error and leaves the instance in the error state, and no call ever answers fmi3Fatal.
//! Seeded (FMI3_SEED, FMI3_SEQUENCES); the failing sequence is printed.

use std::ffi::{c_char, c_void, CString};
use std::ptr::null_mut;
use tsfuzzy_fmu::fmi::vocabulary::{Causality, VarType, Variability};
use tsfuzzy_fmu::fmi2::types::Status;
use tsfuzzy_fmu::fmi3::exports::*;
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
}

const OPS: [Op; 15] = [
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
        GetX => legal_same(matches!(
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
        Derivatives => {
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

unsafe extern "C" fn quiet(_: *mut c_void, _: Status, _: *const c_char, _: *const c_char) {}

unsafe fn call(c: *mut c_void, op: Op, time: &mut f64, settable: (u32, f64)) -> Status {
    let (mut a, mut b, mut d, mut e, mut f) = (false, false, false, false, false);
    let mut t = 0.0;
    let x = [0.5, 0.1, 0.45, -0.2];
    let mut out = [0.0; 4];
    unsafe {
        match op {
            Op::EnterInit => fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Op::ExitInit => fmi3ExitInitializationMode(c),
            Op::DoStep => {
                let s = fmi3DoStep(c, *time, 1e-3, true, &mut a, &mut b, &mut d, &mut t);
                if s == Status::Ok {
                    *time = t;
                }
                s
            }
            Op::Terminate => fmi3Terminate(c),
            Op::Reset => {
                *time = 0.0;
                fmi3Reset(c)
            }
            // `time` (every model has it, always a scalar).
            Op::GetX => fmi3GetFloat64(c, [3000u32].as_ptr(), 1, out.as_mut_ptr(), 1),
            Op::SetU => fmi3SetFloat64(c, &settable.0, 1, &settable.1, 1),
            Op::SaveRestore => {
                let mut s = null_mut();
                let r = fmi3GetFMUState(c, &mut s);
                if r != Status::Ok {
                    return r;
                }
                let r = fmi3SetFMUState(c, s);
                let f = fmi3FreeFMUState(c, &mut s);
                r.max(f)
            }
            Op::EnterEvent => fmi3EnterEventMode(c),
            Op::UpdateDiscrete => {
                fmi3UpdateDiscreteStates(c, &mut a, &mut b, &mut d, &mut e, &mut f, &mut t)
            }
            Op::EnterContinuous => fmi3EnterContinuousTimeMode(c),
            Op::SetTime => fmi3SetTime(c, 0.125),
            Op::SetStates => fmi3SetContinuousStates(c, x.as_ptr(), 4),
            Op::Derivatives => fmi3GetContinuousStateDerivatives(c, out.as_mut_ptr(), 4),
            Op::Completed => fmi3CompletedIntegratorStep(c, true, &mut a, &mut b),
        }
    }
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
    for k in 0..count {
        let spec = &MODELS[rng.below(MODELS.len())];
        let me = spec.model_identifier == "FlexibleJoint" && rng.below(2) == 0;
        let token = CString::new(spec.guid).unwrap();
        // An input, or (the closed loop has none) a tunable parameter, at its start value.
        let iface = (spec.interface)();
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
                    null_mut(),
                    Some(quiet),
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
                    null_mut(),
                    Some(quiet),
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
        let mut time = 0.0;
        let mut trace = Vec::new();
        for _ in 0..(5 + rng.below(25)) {
            let op = OPS[rng.below(OPS.len())];
            let got = unsafe { call(c, op, &mut time, settable) };
            trace.push(format!("{op:?} -> {got:?}"));
            let want = next(shadow, op, me);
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
                }
                None => {
                    assert_eq!(got, Status::Error, "illegal call accepted: {}", ctx());
                    shadow = S::Error;
                }
            }
        }
        unsafe { fmi3FreeInstance(c) };
    }
}
