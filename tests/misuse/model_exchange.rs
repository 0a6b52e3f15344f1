//! The misuse fuzzer's Model Exchange part: random FMI 2.0 ME call sequences on the plants (the
//! models with continuous states: FlexibleJoint, Pendulum, MotorPendulum, in turn) against a
//! shadow of the FMI 2.0 ME state machine written here from the standard (section 3.2.3), with
//! valid and invalid arguments:
//!   * an illegal call, or a legal one with a certainly invalid argument (wrong nx or ni, null
//!     array or event-info pointer, NaN/inf state or time, a state pointer that is not one),
//!     returns fmi2Error with a log line and moves the shadow to the error state;
//!   * a legal call with valid arguments returns fmi2OK; fmi2Fatal never happens;
//!   * values: the state vector just set is the one read back, the nominals are 1, and the
//!     derivatives at a time, state vector and input the shadow knows equal the plant's equations
//!     written out here (Eq. (27), docs/formulation.md D1; docs/plants.md), not the crate's plant
//!     code.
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
    /// A tunable parameter at its start value (the arm's k = 31, the pendulums' m = 0.2): not in
    /// continuous-time mode.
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
fn flexible_joint(t: f64, x: &[f64], u: f64) -> Vec<f64> {
    let (i, j, l, g, k) = (0.03, 0.004, 1.0, 9.8, 31.0);
    let m = 0.2687 + 0.15 * (3.0 * std::f64::consts::PI * t).sin();
    let spring = k * (x[0] - x[2]);
    vec![
        x[1],
        (-m * g * l * x[0].sin() - spring) / i,
        x[3],
        (spring + u) / j,
    ]
}

/// J q'' = u - b q' - m g l sin q with the defaults of docs/plants.md, u the torque.
fn pendulum(_t: f64, x: &[f64], u: f64) -> Vec<f64> {
    let (j, b, m, g, l) = (0.006, 0.002, 0.2, 9.81, 0.15);
    vec![x[1], (u - b * x[1] - m * g * l * x[0].sin()) / j]
}

/// La i' = v - Ra i - Kt q', J q'' = Kt i - b q' - m g l sin q (docs/plants.md), v the voltage.
fn motor_pendulum(_t: f64, x: &[f64], v: f64) -> Vec<f64> {
    let (j, b, m, g, l) = (0.006, 0.002, 0.2, 9.81, 0.15);
    let (ra, la, kt) = (2.0, 0.002, 0.25);
    vec![
        x[1],
        (kt * x[2] - b * x[1] - m * g * l * x[0].sin()) / j,
        (v - ra * x[2] - kt * x[1]) / la,
    ]
}

/// A model with Model Exchange: its states, input, a tunable parameter at its start value, and
/// its derivatives written out above.
struct Plant {
    name: &'static str,
    nx: usize,
    input: &'static str,
    tunable: (&'static str, f64),
    derivatives: fn(f64, &[f64], f64) -> Vec<f64>,
}

const PLANTS: [Plant; 3] = [
    Plant {
        name: "FlexibleJoint",
        nx: 4,
        input: "u",
        tunable: ("k", 31.0),
        derivatives: flexible_joint,
    },
    Plant {
        name: "Pendulum",
        nx: 2,
        input: "u",
        tunable: ("m", 0.2),
        derivatives: pendulum,
    },
    Plant {
        name: "MotorPendulum",
        nx: 3,
        input: "v",
        tunable: ("m", 0.2),
        derivatives: motor_pendulum,
    },
];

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
    /// The first nx words.
    x: Option<[f64; 8]>,
    u: f64,
}

/// One call with (sometimes) invalid arguments; returns the status and whether an argument
/// was certainly invalid.
#[allow(clippy::too_many_arguments)]
unsafe fn call(
    f: &Me,
    c: Component,
    op: Op,
    rng: &mut Rng,
    k: &mut Known,
    plant: &Plant,
    vrs: (Vr, Vr, Vr),
    out: &mut [f64; 8],
) -> (Status, bool, Option<[f64; 8]>) {
    let a = api();
    let bad = rng.chance(10);
    let (vr_u, vr_k, vr_x1) = vrs;
    let nx = plant.nx;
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
            Op::SetK => ((a.set_real)(c, &vr_k, 1, &plant.tunable.1), false, None),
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
                    (false, _) => (x.as_ptr(), nx),
                    (true, 0) => (x.as_ptr(), [0, nx - 1, nx + 1][rng.below(3)]),
                    (true, 1) => (null(), nx),
                    _ => {
                        x[rng.below(nx)] = [f64::NAN, f64::INFINITY][rng.below(2)];
                        (x.as_ptr(), nx)
                    }
                };
                let s = (f.set_states)(c, p, n);
                if s == OK {
                    k.x = Some(x);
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
                    (false, _) => (out.as_mut_ptr(), nx),
                    (true, 0) => (
                        out.as_mut_ptr(),
                        [0, nx - 1, nx + 1, nx + 3, 8][rng.below(5)],
                    ),
                    _ => (null_mut(), nx),
                };
                let s = fun(c, p, n);
                (s, bad, Some(*out))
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

/// `count` sequences, on the plants in turn.
pub fn random_model_exchange_sequences(seed: u64, count: usize) {
    let f = me();
    let a = api();
    let all = models();
    let infos: Vec<_> = PLANTS
        .iter()
        .map(|p| {
            let info = all.iter().find(|m| m.name() == p.name).expect(p.name);
            assert!(info.iface.has_model_exchange(), "{}", p.name);
            // The shadow's state count is the model's.
            assert_eq!(info.iface.states().len(), p.nx, "{}", p.name);
            let vr = |n: &str| info.iface.by_name(n).expect(n).value_reference;
            (info, (vr(p.input), vr(p.tunable.0), vr("x[1]")))
        })
        .collect();
    let mut rng = Rng(seed ^ 0x4d45_5f53_4551);
    let log = Collector::new();
    let cb = callbacks(&log);
    let name = CString::new("me-misuse").unwrap();
    let mut out = [0.0; 8];
    let mut checked_derivatives = [0usize; PLANTS.len()];
    for n in 0..count {
        let which = n % PLANTS.len();
        let (plant, (info, vrs)) = (&PLANTS[which], infos[which]);
        let nx = plant.nx;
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
            "fmi2Instantiate refused Model Exchange for {}",
            plant.name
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
                unsafe { call(&f, c, op, &mut rng, &mut k, plant, vrs, &mut out) };
            trace.push(format!(
                "{op:?}{} in {s:?} -> {}",
                if invalid { " (invalid)" } else { "" },
                status_name(got)
            ));
            let ctx = || {
                format!(
                    "ME sequence {n} on {} (MISUSE_SEED={seed}):\n  {}",
                    plant.name,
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
            let v = &values.unwrap_or([0.0; 8])[..nx];
            match op {
                Op::GetStates => {
                    if let Some(x) = before.x {
                        assert_eq!(v, &x[..nx], "not the state vector just set: {}", ctx());
                    }
                }
                Op::GetNominals => assert_eq!(v, &[1.0; 8][..nx], "nominals: {}", ctx()),
                Op::GetDerivatives if matches!(s, S::Event | S::Continuous) => {
                    if let Some(x) = before.x {
                        let want = (plant.derivatives)(before.time, &x[..nx], before.u);
                        for (d, w) in v.iter().zip(&want) {
                            assert!(
                                (d - w).abs() <= 1e-12 * w.abs().max(1.0),
                                "derivatives {v:?}, the equations give {want:?}: {}",
                                ctx()
                            );
                        }
                        checked_derivatives[which] += 1;
                    }
                }
                _ => {}
            }
        }
        // SAFETY: the instance from above, freed once.
        unsafe { (a.free_instance)(c) };
        log.clear();
    }
    for (p, checked) in PLANTS.iter().zip(checked_derivatives) {
        assert!(
            count < 100 || checked > 0,
            "{}: no derivative was ever compared with its equations",
            p.name
        );
    }
    println!(
        "model exchange: {count} sequences, derivative vectors checked against the equations: {}",
        PLANTS
            .iter()
            .zip(checked_derivatives)
            .map(|(p, n)| format!("{} {n}", p.name))
            .collect::<Vec<_>>()
            .join(", ")
    );
}
