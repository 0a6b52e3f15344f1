//! The misuse fuzzer's Model Exchange part: random FMI 2.0 ME call sequences on the plant
//! (the one model with continuous states) against a shadow of the FMI 2.0 ME state machine
//! written here from the standard (section 3.2.3), with valid and invalid arguments:
//!   * an illegal call, or a legal one with a certainly invalid argument (wrong nx or ni, null
//!     array or event-info pointer, NaN/inf state or time, a state pointer that is not one),
//!     returns fmi2Error with a log line and moves the shadow to the error state;
//!   * a legal call with valid arguments returns fmi2OK; fmi2Fatal never happens;
//!   * values: the state vector just set is the one read back, the nominals are 1, and the
//!     derivatives at a time, state vector and torque the shadow knows equal Eq. (27) written out
//!     here (docs/formulation.md D1), not the crate's plant code.
//!
//! Seeded like the CS part (MISUSE_SEED); count MISUSE_ME_SEQUENCES (default 100,000 in release,
//! 5,000 in debug builds).

use super::common::model_exchange::*;
use super::common::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    Init,
    Event,
    Continuous,
    Terminated,
    Error,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Op {
    Setup,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal,
    SetU,
    /// The tunable parameter k, at its start value (31): not in continuous-time mode.
    SetK,
    SaveRestore,
    DoStep,
    SetTime,
    SetStates,
    GetStates,
    GetDerivatives,
    GetNominals,
    GetEventIndicators,
    EnterEvent,
    EnterContinuous,
    NewDiscreteStates,
    Completed,
}

const OPS: [Op; 20] = [
    Op::Setup,
    Op::EnterInit,
    Op::ExitInit,
    Op::Terminate,
    Op::Reset,
    Op::GetReal,
    Op::SetU,
    Op::SetK,
    Op::SaveRestore,
    Op::DoStep,
    Op::SetTime,
    Op::SetStates,
    Op::GetStates,
    Op::GetDerivatives,
    Op::GetNominals,
    Op::GetEventIndicators,
    Op::EnterEvent,
    Op::EnterContinuous,
    Op::NewDiscreteStates,
    Op::Completed,
];

/// FMI 2.0 ME (section 3.2.3, the state machine of the calling sequence): may `op` be called
/// in `s`, and the state after it returns fmi2OK. Some(None) = legal, state unchanged.
fn legal(op: Op, s: S) -> Option<Option<S>> {
    use S::*;
    let same = |ok: bool| ok.then_some(None);
    let readable = matches!(s, Init | Event | Continuous | Terminated | Error);
    match op {
        Op::Setup => same(s == Instantiated),
        Op::EnterInit => (s == Instantiated).then_some(Some(Init)),
        Op::ExitInit => (s == Init).then_some(Some(Event)),
        Op::Terminate => matches!(s, Event | Continuous).then_some(Some(Terminated)),
        Op::Reset => Some(Some(Instantiated)),
        Op::GetReal | Op::GetStates | Op::GetDerivatives | Op::GetEventIndicators => same(readable),
        Op::SetU => same(matches!(s, Instantiated | Init | Event | Continuous)),
        Op::SetK => same(matches!(s, Instantiated | Init | Event)),
        Op::SaveRestore => Some(None),
        Op::DoStep => None,
        Op::SetTime => same(matches!(s, Event | Continuous)),
        Op::SetStates | Op::Completed => same(s == Continuous),
        Op::GetNominals => same(matches!(
            s,
            Instantiated | Event | Continuous | Terminated | Error
        )),
        Op::EnterEvent => matches!(s, Event | Continuous).then_some(Some(Event)),
        Op::EnterContinuous => (s == Event).then_some(Some(Continuous)),
        Op::NewDiscreteStates => same(s == Event),
    }
}

/// A call an integrator would make next in state `s` (four calls in five, so sequences reach
/// continuous-time mode with states set and derivatives asked for).
fn happy_path(s: S, rng: &mut Rng) -> Op {
    let pick = |ops: &[Op], rng: &mut Rng| ops[rng.below(ops.len())];
    match s {
        S::Instantiated => pick(&[Op::Setup, Op::EnterInit, Op::SetU, Op::SetK], rng),
        S::Init => pick(&[Op::ExitInit, Op::GetStates, Op::SetU], rng),
        S::Event => pick(
            &[
                Op::EnterContinuous,
                Op::NewDiscreteStates,
                Op::SetTime,
                Op::SetK,
            ],
            rng,
        ),
        S::Continuous => pick(
            &[
                Op::SetStates,
                Op::GetDerivatives,
                Op::GetDerivatives,
                Op::SetTime,
                Op::SetU,
                Op::Completed,
                Op::GetStates,
                Op::EnterEvent,
            ],
            rng,
        ),
        S::Terminated | S::Error => pick(&[Op::Reset, Op::GetStates, Op::GetNominals], rng),
    }
}

/// Eq. (27) with the paper's parameters (the FMU's defaults), u the torque.
fn reference_derivatives(t: f64, x: [f64; 4], u: f64) -> [f64; 4] {
    let (i, j, l, g, k) = (0.03, 0.004, 1.0, 9.8, 31.0);
    let m = 0.2687 + 0.15 * (3.0 * std::f64::consts::PI * t).sin();
    let spring = k * (x[0] - x[2]);
    [
        x[1],
        (-m * g * l * x[0].sin() - spring) / i,
        x[3],
        (spring + u) / j,
    ]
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
    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
}

/// What the shadow knows beyond the state: time, states and torque (None: not known).
#[derive(Clone, Copy, Debug)]
struct Known {
    time: f64,
    x: Option<[f64; 4]>,
    u: f64,
}

/// One call with (sometimes) invalid arguments; returns the status and whether an argument
/// was certainly invalid.
unsafe fn call(
    f: &Me,
    c: Component,
    op: Op,
    rng: &mut Rng,
    k: &mut Known,
    vrs: (Vr, Vr, Vr),
    out: &mut [f64; 8],
) -> (Status, bool, Option<[f64; 4]>) {
    let a = api();
    let bad = rng.chance(10);
    let (vr_u, vr_k, vr_x1) = vrs;
    unsafe {
        match op {
            Op::Setup => ((a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), false, None),
            Op::EnterInit => ((a.enter_initialization_mode)(c), false, None),
            Op::ExitInit => ((a.exit_initialization_mode)(c), false, None),
            Op::Terminate => ((a.terminate)(c), false, None),
            Op::Reset => ((a.reset)(c), false, None),
            Op::GetReal => {
                let vr = if bad { 100_000 } else { vr_x1 };
                ((a.get_real)(c, &vr, 1, out.as_mut_ptr()), bad, None)
            }
            Op::SetU => {
                let u = if bad {
                    f64::NAN
                } else {
                    [0.0, 0.05, -0.1][rng.below(3)]
                };
                let s = (a.set_real)(c, &vr_u, 1, &u);
                if s == OK {
                    k.u = u;
                }
                (s, bad, None)
            }
            Op::SetK => ((a.set_real)(c, &vr_k, 1, &31.0), false, None),
            Op::SaveRestore => {
                let mut s: FmuState = null_mut();
                let r = (a.get_fmu_state)(c, &mut s);
                if r != OK {
                    return (r, false, None);
                }
                let junk = [0u64; 4];
                let arg = if bad { junk.as_ptr() as FmuState } else { s };
                let r = (a.set_fmu_state)(c, arg);
                let fr = (a.free_fmu_state)(c, &mut s);
                (r.max(fr), bad, None)
            }
            Op::DoStep => ((a.do_step)(c, k.time, 1e-3, 1), false, None),
            Op::SetTime => {
                let t = if bad {
                    [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.below(3)]
                } else {
                    k.time + [0.0, 1e-3, 0.25][rng.below(3)]
                };
                let s = (f.set_time)(c, t);
                if s == OK {
                    k.time = t;
                }
                (s, bad, None)
            }
            Op::SetStates => {
                let mut x = [0.0; 8];
                for v in x.iter_mut() {
                    *v = [0.4, -1.2, 0.3, 2.5, 0.0, 0.1][rng.below(6)];
                }
                let (p, n) = match (bad, rng.below(3)) {
                    (false, _) => (x.as_ptr(), 4),
                    (true, 0) => (x.as_ptr(), [0, 3, 5][rng.below(3)]),
                    (true, 1) => (null(), 4),
                    _ => {
                        x[rng.below(4)] = [f64::NAN, f64::INFINITY][rng.below(2)];
                        (x.as_ptr(), 4)
                    }
                };
                let s = (f.set_states)(c, p, n);
                if s == OK {
                    k.x = Some([x[0], x[1], x[2], x[3]]);
                }
                (s, bad, None)
            }
            Op::GetStates | Op::GetDerivatives | Op::GetNominals => {
                let fun = match op {
                    Op::GetStates => f.get_states,
                    Op::GetDerivatives => f.get_derivatives,
                    _ => f.get_nominals,
                };
                out.fill(f64::NAN);
                let (p, n) = match (bad, rng.below(2)) {
                    (false, _) => (out.as_mut_ptr(), 4),
                    (true, 0) => (out.as_mut_ptr(), [0, 1, 3, 5, 8][rng.below(5)]),
                    _ => (null_mut(), 4),
                };
                let s = fun(c, p, n);
                (s, bad, Some([out[0], out[1], out[2], out[3]]))
            }
            Op::GetEventIndicators => {
                let n = if bad { 1 + rng.below(4) } else { 0 };
                ((f.get_event_indicators)(c, out.as_mut_ptr(), n), bad, None)
            }
            Op::EnterEvent => ((f.enter_event_mode)(c), false, None),
            Op::EnterContinuous => ((f.enter_continuous)(c), false, None),
            Op::NewDiscreteStates => {
                let mut info = EventInfo {
                    new_discrete_states_needed: 7,
                    ..EventInfo::default()
                };
                let p = if bad {
                    null_mut()
                } else {
                    &mut info as *mut EventInfo
                };
                let s = (f.new_discrete_states)(c, p);
                if s == OK {
                    assert_eq!(
                        (info.new_discrete_states_needed, info.terminate_simulation),
                        (0, 0),
                        "fmi2NewDiscreteStates asks for another iteration or to stop"
                    );
                }
                (s, bad, None)
            }
            Op::Completed => {
                let (mut e, mut t) = (7, 7);
                let pe = if bad {
                    null_mut()
                } else {
                    &mut e as *mut Boolean
                };
                let s = (f.completed_step)(c, 1, pe, &mut t);
                if s == OK {
                    assert_eq!(
                        (e, t),
                        (0, 0),
                        "fmi2CompletedIntegratorStep asks for an event"
                    );
                }
                (s, bad, None)
            }
        }
    }
}

pub fn random_model_exchange_sequences(seed: u64, count: usize) {
    let f = me();
    let a = api();
    let info = models()
        .into_iter()
        .find(|m| m.name() == "FlexibleJoint")
        .expect("plant");
    let vr = |n: &str| info.iface.by_name(n).expect(n).value_reference;
    let vrs = (vr("u"), vr("k"), vr("x[1]"));
    let mut rng = Rng(seed ^ 0x4d45_5f53_4551);
    let log = Collector::new();
    let cb = callbacks(&log);
    let name = CString::new("me-misuse").unwrap();
    let mut out = [0.0; 8];
    let mut checked_derivatives = 0usize;
    for n in 0..count {
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (a.instantiate)(
                name.as_ptr(),
                MODEL_EXCHANGE,
                info.guid.as_ptr(),
                null(),
                &cb,
                0,
                0,
            )
        };
        assert!(
            !c.is_null(),
            "fmi2Instantiate refused Model Exchange for the plant"
        );
        let mut s = S::Instantiated;
        let mut k = Known {
            time: 0.0,
            x: None,
            u: 0.0,
        };
        let mut trace: Vec<String> = Vec::new();
        for _ in 0..(5 + rng.below(30)) {
            let op = if rng.chance(80) {
                happy_path(s, &mut rng)
            } else {
                OPS[rng.below(OPS.len())]
            };
            let errors = log.errors();
            let before = k;
            // SAFETY: a live ME instance and buffers of the sizes passed.
            let (got, invalid, values) =
                unsafe { call(&f, c, op, &mut rng, &mut k, vrs, &mut out) };
            trace.push(format!(
                "{op:?}{} in {s:?} -> {}",
                if invalid { " (invalid)" } else { "" },
                status_name(got)
            ));
            let ctx = || {
                format!(
                    "ME sequence {n} (MISUSE_SEED={seed}):\n  {}",
                    trace.join("\n  ")
                )
            };
            assert_ne!(got, FATAL, "fmi2Fatal: {}", ctx());
            let want = legal(op, s);
            match (want, invalid) {
                (Some(next), false) => {
                    assert_eq!(
                        got,
                        OK,
                        "legal call with valid arguments refused: {}",
                        ctx()
                    );
                    if let Some(next) = next {
                        s = next;
                    }
                }
                _ => {
                    assert_eq!(
                        got,
                        ERROR,
                        "illegal call or invalid argument accepted: {}",
                        ctx()
                    );
                    assert!(
                        log.errors() > errors,
                        "fmi2Error without a log line: {}",
                        ctx()
                    );
                    s = S::Error;
                }
            }
            if op == Op::Reset {
                k = Known {
                    time: 0.0,
                    x: None,
                    u: 0.0,
                };
            }
            if got != OK {
                continue;
            }
            let v = values.unwrap_or([0.0; 4]);
            match op {
                Op::GetStates => {
                    if let Some(x) = before.x {
                        assert_eq!(v, x, "not the state vector just set: {}", ctx());
                    }
                }
                Op::GetNominals => assert_eq!(v, [1.0; 4], "nominals: {}", ctx()),
                Op::GetDerivatives if matches!(s, S::Event | S::Continuous) => {
                    if let Some(x) = before.x {
                        let want = reference_derivatives(before.time, x, before.u);
                        for (d, w) in v.iter().zip(want) {
                            assert!(
                                (d - w).abs() <= 1e-12 * w.abs().max(1.0),
                                "derivatives {v:?}, Eq. (27) gives {want:?}: {}",
                                ctx()
                            );
                        }
                        checked_derivatives += 1;
                    }
                }
                _ => {}
            }
        }
        // SAFETY: the instance from above, freed once.
        unsafe { (a.free_instance)(c) };
        log.clear();
    }
    assert!(
        count < 100 || checked_derivatives > 0,
        "no derivative was ever compared with Eq. (27)"
    );
    println!("model exchange: {count} sequences, {checked_derivatives} derivative vectors checked against Eq. (27)");
}
