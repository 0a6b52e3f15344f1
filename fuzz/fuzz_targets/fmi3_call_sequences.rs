//! Byte-driven FMI 3.0 call sequences over every exported `fmi3*` function: Co-Simulation
//! instances of all three models, Model Exchange instances of the plant and Scheduled Execution
//! instances of the controller (the other models refuse those interfaces; up to three at once), four FMU-state slots shared by them, two serialized buffers that can be mutated and
//! resealed, and a logger that can call back into its own instance (re-entrancy).
//!
//! Each call is checked against a shadow written here from the FMI 3.0 state machine (the
//! standard's tables as the Reference-FMUs implement them) and the arguments the harness chose:
//! - never a crash, ASan or LeakSanitizer report, fmi3Fatal or a status outside OK..Error;
//! - an illegal call, or one with arguments that are certainly invalid (null instance or array
//!   with n > 0, unknown value reference, nValues other than the element count, NaN/inf time or
//!   states, a non-positive step, a wrong nx/ni, a state of another instance, stale or junk) is
//!   refused with fmi3Error (and the shadow enters the error state);
//! - a legal call with valid arguments on an instance whose values the harness knows to be
//!   sane answers fmi3OK (values from the input that the FMU accepted make it "tainted": then
//!   any status but Fatal is allowed, and the shadow follows what the FMU answered);
//! - every fmi3Error of a live instance with error logging on comes with a log message;
//! - values read back: finite Float64s on an untainted instance, the value just set, the state
//!   vector just set, the number of states, lastSuccessfulTime = t + h, the clock's interval
//!   (1 ms) and shift (0); an activation is valid at the next tick only;
//! - a call re-entered from the logger is refused with fmi3Error (the busy guard); a re-entered
//!   fmi3FreeInstance is deferred to the end of the call in progress (LeakSanitizer checks it).
//!   FMI3_FUZZ_REENTRY=0 disables the re-entrant logger.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::collections::HashMap;
use std::ffi::{c_char, c_void, CStr};
use std::ptr::{null, null_mut};
use tsfuzzy_fmu_fuzz::fmi3::*;
use tsfuzzy_fmu_fuzz::{models, reseal, Bytes, CpuBudget, Status, ERROR, FATAL, OK};

/// The FMI 3.0 states the shadow distinguishes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    Init,
    Step,
    Discarded,
    Terminated,
    Error,
    Event,
    Continuous,
    /// Scheduled Execution's clock-activation mode.
    Clock,
}

/// Families of calls with the same allowed states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum K {
    SetDebugLogging,
    Reset,
    FmuState,
    GetNumbers,
    EnterInit,
    ExitInit,
    Terminate,
    Get,
    Set,
    DoStep,
    SetTime,
    EnterEvent,
    SetStates,
    Completed,
    /// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators.
    GetStates,
    Nominals,
    Update,
    EnterCont,
    /// fmi3ActivateModelPartition.
    Activate,
    /// fmi3GetIntervalDecimal, fmi3GetShiftDecimal.
    ClockTiming,
    /// The optional functions the FMU does not provide: refused in every state.
    Unsupported,
}

/// FMI 3.0 (sections 3.2, 4.2 and 5.2, eventModeUsed = false): may `k` be called in `s` on
/// an instance of this interface?
fn legal(k: K, s: S, kind: Kind) -> bool {
    use S::*;
    let me = kind == Kind::Me;
    let running_me = me && matches!(s, Event | Continuous);
    match k {
        K::SetDebugLogging | K::Reset | K::FmuState | K::GetNumbers => true,
        K::Unsupported => false,
        K::EnterInit => s == Instantiated,
        K::ExitInit => s == Init,
        K::Terminate => matches!(s, Step | Discarded | Event | Continuous | Clock),
        K::Get => !matches!(s, Instantiated),
        K::Set => matches!(s, Instantiated | Init | Step | Event | Continuous | Clock),
        K::Activate => kind == Kind::Se && s == Clock,
        K::ClockTiming => matches!(s, Init | Clock),
        K::DoStep => !me && s == Step,
        K::SetTime | K::EnterEvent => running_me,
        K::SetStates | K::Completed => me && s == Continuous,
        K::GetStates => me && matches!(s, Init | Event | Continuous | Terminated | Error),
        K::Nominals => me && matches!(s, Instantiated | Event | Continuous | Terminated | Error),
        K::Update | K::EnterCont => me && s == Event,
    }
}

/// The interface an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Cs,
    Me,
    /// Scheduled Execution (the controller).
    Se,
}

/// The state after an fmi3OK of `k` (None: unchanged).
fn after_ok(k: K, kind: Kind) -> Option<S> {
    match k {
        K::Reset => Some(S::Instantiated),
        K::EnterInit => Some(S::Init),
        K::ExitInit => Some(match kind {
            Kind::Cs => S::Step,
            Kind::Me => S::Event,
            Kind::Se => S::Clock,
        }),
        K::DoStep => Some(S::Step),
        K::Terminate => Some(S::Terminated),
        K::EnterEvent => Some(S::Event),
        K::EnterCont => Some(S::Continuous),
        _ => None,
    }
}

/// What the harness knows of the arguments of one call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Args {
    /// Legal values an FMU must accept.
    Valid,
    /// Certainly wrong: the FMU must answer fmi3Error.
    Invalid,
    /// Values the FMU may accept or refuse (out of range, huge, ...).
    Unsure,
}

/// The logger's environment: counts messages and can call back into its instance.
struct Env {
    c: Instance,
    /// 0: no re-entry; 1: fmi3FreeInstance; 2: fmi3GetFloat64; 3: fmi3Reset;
    /// 4: fmi3SetDebugLogging; 5: fmi3DoStep; 6: fmi3GetFMUState.
    reentry: u8,
    depth: u32,
    errors: usize,
    freed: bool,
    /// The last message (for the failing sequence's trace).
    last: String,
}

fn reentry_enabled() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var("FMI3_FUZZ_REENTRY").map_or(true, |v| v != "0"))
}

unsafe extern "C" fn log3(
    env: *mut c_void,
    status: Status,
    category: *const c_char,
    msg: *const c_char,
) {
    assert!(
        !category.is_null() && !msg.is_null(),
        "null category or message"
    );
    let _ = CStr::from_ptr(category).to_bytes().len() + CStr::from_ptr(msg).to_bytes().len();
    assert!((OK..=FATAL).contains(&status), "log status {status}");
    if env.is_null() {
        return;
    }
    let e = &mut *(env as *mut Env);
    if status == ERROR && e.depth == 0 {
        e.errors += 1;
        e.last = CStr::from_ptr(msg).to_string_lossy().into_owned();
    }
    if e.depth > 0 || e.reentry == 0 || e.c.is_null() || e.freed || !reentry_enabled() {
        return;
    }
    e.depth += 1;
    let c = e.c;
    let (mut a, mut b, mut d, mut t) = (false, false, false, 0.0);
    let nested = match e.reentry {
        1 => {
            e.freed = true;
            fmi3FreeInstance(c);
            None
        }
        2 => Some(fmi3GetFloat64(c, &3000, 1, &mut t, 1)),
        3 => Some(fmi3Reset(c)),
        4 => Some(fmi3SetDebugLogging(c, false, 0, null())),
        5 => Some(fmi3DoStep(
            c, 0.0, 1e-3, false, &mut a, &mut b, &mut d, &mut t,
        )),
        _ => {
            let mut s: FmuState = null_mut();
            Some(fmi3GetFMUState(c, &mut s))
        }
    };
    e.depth -= 1;
    if let Some(s) = nested {
        assert_eq!(
            s, ERROR,
            "a call re-entered from the logger (mode {}) answered {s}, not fmi3Error (busy guard)",
            e.reentry
        );
    }
}

/// What the shadow knows about one instance.
struct Inst {
    c: Instance,
    model: usize,
    me: bool,
    kind: Kind,
    uid: u64,
    env: Box<Env>,
    /// None: unknown (after a restored mutated state, or an unexpected status).
    st: Option<S>,
    time: f64,
    /// Values from the input were accepted: no claim that valid calls succeed.
    tainted: bool,
    /// Instantiated with a logger callback.
    has_logger: bool,
    /// The master gets fmi3Error messages (a logger, and logStatusError not switched off).
    err_log: bool,
    /// Values set with valid arguments since the last reset or restore: (vr, element) -> value.
    known: HashMap<(Vr, usize), f64>,
    /// The state vector last set with fmi3SetContinuousStates.
    x_set: Option<Vec<f64>>,
}

/// A snapshot of the shadow, kept with each live FMU state and each serialized buffer.
#[derive(Clone, Debug)]
struct Rec {
    owner: u64,
    model: usize,
    st: Option<S>,
    time: f64,
    tainted: bool,
    /// The buffer was changed after serialization.
    mutated: bool,
}

const SLOTS: usize = 4;
/// The sample clock of the Scheduled Execution controller (src/fmi3/value_references.rs).
const CLOCK_VR: Vr = 4000;
/// Its interval: the default controlPeriod (only start values count as valid sets).
const SAMPLE_PERIOD: f64 = 1e-3;
const INSTANCES: usize = 3;

struct World {
    insts: [Option<Inst>; INSTANCES],
    slots: [FmuState; SLOTS],
    live: HashMap<usize, Rec>,
    blobs: [(Vec<u8>, Option<Rec>); 2],
    junk: Box<[u64; 64]>,
    next_uid: u64,
    trace: Vec<String>,
}

impl World {
    unsafe fn free_instance(&mut self, i: usize) {
        if let Some(inst) = self.insts[i].take() {
            if !inst.env.freed {
                fmi3FreeInstance(inst.c);
            }
            self.live.retain(|_, r| r.owner != inst.uid);
        }
    }

    fn settle(&mut self, i: usize) {
        if let Some(inst) = &self.insts[i] {
            if inst.env.freed {
                let uid = inst.uid;
                self.insts[i] = None;
                self.live.retain(|_, r| r.owner != uid);
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let _budget = CpuBudget::start();
    let mut input = Bytes::new(data);
    let mut w = World {
        insts: [None, None, None],
        slots: [null_mut(); SLOTS],
        live: HashMap::new(),
        blobs: [(Vec::new(), None), (Vec::new(), None)],
        junk: Box::new([0x5a5a_5a5a_5a5a_5a5a; 64]),
        next_uid: 1,
        trace: Vec::new(),
    };
    let mut calls = 0;
    while !input.done() && calls < 200 {
        calls += 1;
        unsafe { one_call(&mut w, &mut input) };
    }
    unsafe {
        for i in 0..INSTANCES {
            w.free_instance(i);
        }
    }
    if std::env::var_os("FMI3_FUZZ_TRACE").is_some() {
        eprintln!("trace:\n  {}", w.trace.join("\n  "));
    }
    assert_eq!(
        *w.junk, [0x5a5a_5a5a_5a5a_5a5a; 64],
        "junk memory was written"
    );
});

/// Checks one status against the shadow and moves the shadow.
fn judge(w: &mut World, i: usize, k: K, args: Args, got: Status, what: &str) {
    let inst = w.insts[i].as_mut().expect("instance");
    let msg = if got == ERROR && inst.env.errors > 0 {
        inst.env.last.as_str()
    } else {
        ""
    };
    w.trace
        .push(format!("{what} [{:?} {:?}] -> {got} {msg}", inst.st, args));
    let ctx = |w: &World| w.trace.join("\n  ");
    assert!(
        (OK..=ERROR).contains(&got),
        "{what} answered {got} (fmi3Fatal/out of range) in sequence:\n  {}",
        ctx(w)
    );
    let inst = w.insts[i].as_mut().expect("instance");
    if got == ERROR && inst.err_log && !inst.env.freed {
        assert!(
            inst.env.errors > 0,
            "{what} answered fmi3Error without a log message:\n  {}",
            {
                let w: &World = w;
                ctx(w)
            }
        );
    }
    let inst = w.insts[i].as_mut().expect("instance");
    let want = match inst.st {
        None => None,
        Some(s) if !legal(k, s, inst.kind) => Some(ERROR),
        Some(_) => match args {
            Args::Invalid => Some(ERROR),
            Args::Valid if !inst.tainted => Some(OK),
            _ => None,
        },
    };
    if let Some(want) = want {
        if got != want {
            let st = inst.st;
            let kind = inst.kind;
            panic!(
                "{what} in state {st:?} ({}, args {args:?}) answered {got}, expected {want}:\n  {}",
                format!("{kind:?}"),
                ctx(w)
            );
        }
    }
    match got {
        OK => {
            if let Some(s) = after_ok(k, inst.kind) {
                inst.st = Some(s);
            }
            if k == K::Reset {
                inst.tainted = false;
                inst.time = 0.0;
                inst.known.clear();
                inst.x_set = None;
            }
        }
        ERROR => inst.st = Some(S::Error),
        2 if k == K::DoStep => inst.st = Some(S::Discarded),
        _ => inst.st = None,
    }
}

unsafe fn strings(p: *const c_char) {
    if !p.is_null() {
        let _ = CStr::from_ptr(p).to_bytes().len();
    }
}

/// Values of one Get/Set call: the chosen variables, their value references, the element
/// count the harness passes as nValues, and what it knows of them.
struct Pick {
    vars: Vec<Option<&'static Var3>>,
    vrs: Vec<Vr>,
    n_values: usize,
    args: Args,
}

/// Up to four variables of type `ty` (sometimes of another type, or unknown references), and
/// nValues (usually the sum of their element counts).
fn pick(input: &mut Bytes, m: usize, ty: Type3) -> Pick {
    let all = variables(m);
    let of_type: Vec<&Var3> = all.iter().filter(|v| v.ty == ty).collect();
    let n = input.below(5);
    let mut p = Pick {
        vars: Vec::new(),
        vrs: Vec::new(),
        n_values: 0,
        args: Args::Valid,
    };
    for _ in 0..n {
        let b = input.u8();
        if b < 216 && !of_type.is_empty() {
            let v = of_type[b as usize % of_type.len()];
            p.vars.push(Some(v));
            p.vrs.push(v.vr);
            p.n_values += v.count;
        } else {
            let vr = match b % 4 {
                0 => all[input.below(all.len())].vr,
                1 => Vr::MAX,
                2 => 5000 + input.u8() as Vr,
                _ => input.u32(),
            };
            match all.iter().find(|v| v.vr == vr && v.ty == ty) {
                Some(v) => {
                    p.vars.push(Some(v));
                    p.n_values += v.count;
                }
                None => {
                    p.vars.push(None);
                    p.n_values += 1;
                    p.args = Args::Invalid;
                }
            }
            p.vrs.push(vr);
        }
    }
    if input.u8() >= 236 {
        let k = input.below(3);
        let wrong = match k {
            0 => p.n_values + 1,
            1 => p.n_values.saturating_sub(1),
            _ => 0,
        };
        if wrong != p.n_values {
            p.args = Args::Invalid;
            p.n_values = wrong;
        }
    }
    p
}

/// A pointer for an array argument: the real one, or null (refused when the count is > 0).
fn arr<T>(input: &mut Bytes, v: *const T, n: usize, args: &mut Args) -> *const T {
    if input.u8() < 244 {
        v
    } else {
        if n > 0 {
            *args = Args::Invalid;
        }
        null()
    }
}

fn arr_mut<T>(input: &mut Bytes, v: *mut T, n: usize, args: &mut Args) -> *mut T {
    arr(input, v as *const T, n, args) as *mut T
}

/// May `v` be set in state `s`? Some(true): yes; Some(false): certainly not; None: unsure.
fn settable(v: &Var3, s: Option<S>, me: bool) -> Option<bool> {
    let s = s?;
    let before_init = matches!(s, S::Instantiated | S::Init);
    match (v.causality.as_str(), v.variability.as_str()) {
        ("independent", _) => Some(false),
        ("input", _) => Some(true),
        ("parameter", "tunable")
            if before_init || (s == S::Step && !me) || (s == S::Event && me) =>
        {
            Some(true)
        }
        ("parameter", "tunable") => None,
        ("parameter", _) => Some(before_init),
        _ if before_init => None,
        _ => Some(false),
    }
}

fn combine(a: Args, b: Args) -> Args {
    match (a, b) {
        (Args::Invalid, _) | (_, Args::Invalid) => Args::Invalid,
        (Args::Unsure, _) | (_, Args::Unsure) => Args::Unsure,
        _ => Args::Valid,
    }
}

/// The step-length parameters bound a step's work: tiny positive values would make an
/// accepted step take seconds, so they are raised to 1e-5 s (as in call_sequences).
fn bounded_work(v: &Var3, x: f64) -> f64 {
    let limited = v.name == "maxInternalStep" || v.name == "controlPeriod";
    if limited && x > 1e-300 && x < 1e-5 {
        1e-5
    } else {
        x
    }
}

unsafe fn one_call(w: &mut World, input: &mut Bytes) {
    let op = input.below(48);
    let i = input.below(INSTANCES);
    match op {
        0 => return instantiate_op(w, i, input),
        1 => return w.free_instance(i),
        2 => {
            strings(fmi3GetVersion());
            return;
        }
        3 => return null_and_junk_instance(w, input),
        _ => {}
    }
    if w.insts[i].is_none() {
        return null_and_junk_instance(w, input);
    }
    let slot = input.below(SLOTS);
    let inst = w.insts[i].as_mut().unwrap();
    inst.env.errors = 0;
    let c = inst.c;
    let m = inst.model;
    let me = inst.me;
    let st = inst.st;
    let nx = models()[m].states();
    match op {
        4 => {
            let on = input.u8() & 1 == 1;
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
            let picks: Vec<usize> = (0..n).map(|_| input.below(names.len())).collect();
            let mut cats: Vec<*const c_char> = picks.iter().map(|&k| names[k].as_ptr()).collect();
            let mut args = if picks.iter().any(|&k| k >= 6) {
                Args::Invalid
            } else {
                Args::Valid
            };
            if input.u8() > 250 && !cats.is_empty() {
                cats[0] = null();
                args = Args::Invalid;
            }
            let p = arr(input, cats.as_ptr(), n, &mut args);
            let got = fmi3SetDebugLogging(c, on, n, p);
            if got == OK && inst.has_logger && (n == 0 || picks.iter().any(|&k| k == 2 || k == 5)) {
                inst.err_log = on;
            }
            judge(w, i, K::SetDebugLogging, args, got, "fmi3SetDebugLogging");
        }
        5 => {
            // Usually the valid experiment (start 0 or 1.5, stop undefined or 10 s later).
            let k = input.u8();
            let (tol_def, tol, start, stop_def, stop, args) = if k < 200 {
                let start = [0.0, 1.5][k as usize % 2];
                (
                    k & 2 != 0,
                    1e-6,
                    start,
                    k & 4 != 0,
                    start + 10.0,
                    Args::Valid,
                )
            } else {
                let start = input.f64();
                let args = if start.is_finite() {
                    Args::Unsure
                } else {
                    Args::Invalid
                };
                (
                    k & 1 != 0,
                    input.f64(),
                    start,
                    k & 2 != 0,
                    input.f64(),
                    args,
                )
            };
            let got = fmi3EnterInitializationMode(c, tol_def, tol, start, stop_def, stop);
            if got == OK {
                inst.time = start;
                inst.x_set = None;
                if args != Args::Valid {
                    inst.tainted = true;
                }
            }
            judge(w, i, K::EnterInit, args, got, "fmi3EnterInitializationMode");
        }
        6 => {
            let got = fmi3ExitInitializationMode(c);
            judge(
                w,
                i,
                K::ExitInit,
                Args::Valid,
                got,
                "fmi3ExitInitializationMode",
            );
        }
        7 => {
            let got = fmi3Terminate(c);
            judge(w, i, K::Terminate, Args::Valid, got, "fmi3Terminate");
        }
        8 => {
            let got = fmi3Reset(c);
            judge(w, i, K::Reset, Args::Valid, got, "fmi3Reset");
        }
        9 => get_op(w, i, input, Type3::Float64),
        10 => get_op(w, i, input, Type3::Int32),
        11 => get_op(w, i, input, Type3::Int64),
        12 => get_op(w, i, input, Type3::Boolean),
        13 => set_op(w, i, input, Type3::Float64),
        14 => set_op(w, i, input, Type3::Int32),
        15 => set_op(w, i, input, Type3::Int64),
        16 => set_op(w, i, input, Type3::Boolean),
        17 => no_variable_types(w, i, input),
        18..=23 => fmu_state_op(w, i, slot, op, input),
        24 => {
            // Copy a state pointer into another slot (it goes stale when either is freed), or
            // put a junk pointer there.
            let to = input.below(SLOTS);
            w.slots[to] = if input.u8() < 200 {
                w.slots[slot]
            } else {
                w.junk.as_mut_ptr().add(8) as FmuState
            };
        }
        25 => mutate_blob(w, input),
        26 | 27 => do_step(w, i, input),
        28 => unsupported(w, i, input),
        29 => {
            let k = input.u8();
            let mut args = Args::Valid;
            let t = if k < 180 {
                inst.time + [0.0, 1e-3, 1e-2, 0.1][k as usize % 4]
            } else {
                let t = input.f64();
                args = if t.is_finite() {
                    Args::Unsure
                } else {
                    Args::Invalid
                };
                t
            };
            let got = fmi3SetTime(c, t);
            if got == OK {
                inst.time = t;
            }
            judge(w, i, K::SetTime, args, got, "fmi3SetTime");
        }
        30 => {
            let k = input.u8();
            let n = if k < 220 {
                nx
            } else {
                [0, 1, 3, 5, 1000][k as usize % 5]
            };
            let mut args = if n == nx { Args::Valid } else { Args::Invalid };
            let x: Vec<f64> = (0..n.max(nx))
                .map(|_| {
                    let b = input.u8();
                    if b < 200 {
                        [0.5, -0.25, 0.0, 0.1, 1.0][b as usize % 5]
                    } else {
                        let v = input.f64();
                        args = combine(
                            args,
                            if v.is_finite() {
                                Args::Unsure
                            } else {
                                Args::Invalid
                            },
                        );
                        v
                    }
                })
                .collect();
            let p = arr(input, x.as_ptr(), n, &mut args);
            let got = fmi3SetContinuousStates(c, p, n);
            if got == OK {
                inst.x_set = Some(x[..n].to_vec());
                if args != Args::Valid {
                    inst.tainted = true;
                }
            }
            judge(w, i, K::SetStates, args, got, "fmi3SetContinuousStates");
        }
        31..=33 => {
            let k = input.u8();
            let n = if k < 220 {
                nx
            } else {
                [0, 1, 3, 5, 1000][k as usize % 5]
            };
            let mut args = if n == nx { Args::Valid } else { Args::Invalid };
            let mut out = vec![f64::NAN; n.max(nx)];
            let p = arr_mut(input, out.as_mut_ptr(), n, &mut args);
            let (got, what, kind) = match op {
                31 => (
                    fmi3GetContinuousStates(c, p, n),
                    "fmi3GetContinuousStates",
                    K::GetStates,
                ),
                32 => (
                    fmi3GetContinuousStateDerivatives(c, p, n),
                    "fmi3GetContinuousStateDerivatives",
                    K::GetStates,
                ),
                _ => (
                    fmi3GetNominalsOfContinuousStates(c, p, n),
                    "fmi3GetNominalsOfContinuousStates",
                    K::Nominals,
                ),
            };
            if got == OK && args == Args::Valid && !inst.tainted {
                let out = &out[..n];
                assert!(out.iter().all(|v| v.is_finite()), "{what} gave {out:?}");
                if op == 31 && st == Some(S::Continuous) {
                    if let Some(x) = &inst.x_set {
                        assert_eq!(out, &x[..], "{what} is not the state vector just set");
                    }
                }
                if op == 33 {
                    assert!(out.iter().all(|&v| v > 0.0), "nominals {out:?}");
                }
            }
            judge(w, i, kind, args, got, what);
        }
        34 => {
            let k = input.u8();
            let n = if k < 200 { 0 } else { 1 + input.below(8) };
            let mut args = if n == 0 { Args::Valid } else { Args::Invalid };
            let mut z = vec![0.0; n];
            let p = arr_mut(input, z.as_mut_ptr(), n, &mut args);
            let got = fmi3GetEventIndicators(c, p, n);
            judge(w, i, K::GetStates, args, got, "fmi3GetEventIndicators");
        }
        35 | 36 => {
            let mut n = usize::MAX;
            let mut args = Args::Valid;
            let p = arr_mut(input, &mut n, 1, &mut args);
            let (got, what) = if op == 35 {
                (
                    fmi3GetNumberOfContinuousStates(c, p),
                    "fmi3GetNumberOfContinuousStates",
                )
            } else {
                (
                    fmi3GetNumberOfEventIndicators(c, p),
                    "fmi3GetNumberOfEventIndicators",
                )
            };
            if got == OK && me {
                assert_eq!(n, if op == 35 { nx } else { 0 }, "{what}");
            }
            judge(w, i, K::GetNumbers, args, got, what);
        }
        37 => {
            let got = fmi3EnterEventMode(c);
            judge(w, i, K::EnterEvent, Args::Valid, got, "fmi3EnterEventMode");
        }
        38 => {
            let got = fmi3EnterContinuousTimeMode(c);
            judge(
                w,
                i,
                K::EnterCont,
                Args::Valid,
                got,
                "fmi3EnterContinuousTimeMode",
            );
        }
        39 => {
            let mut f = [true; 5];
            let mut t = f64::NAN;
            let which = if input.u8() < 230 { 9 } else { input.below(6) };
            let args = if which < 6 {
                Args::Invalid
            } else {
                Args::Valid
            };
            let fp = f.as_mut_ptr();
            let ptr = |k: usize| if k == which { null_mut() } else { fp.add(k) };
            let (a, b, d, e, g) = (ptr(0), ptr(1), ptr(2), ptr(3), ptr(4));
            let tp = if which == 5 {
                null_mut()
            } else {
                &mut t as *mut f64
            };
            let got = fmi3UpdateDiscreteStates(c, a, b, d, e, g, tp);
            if got == OK && args == Args::Valid {
                assert!(
                    !f[0] && !f[1],
                    "discreteStatesNeedUpdate/terminateSimulation set: {f:?}"
                );
            }
            judge(w, i, K::Update, args, got, "fmi3UpdateDiscreteStates");
        }
        40 => {
            let (mut a, mut b) = (true, true);
            let mut args = Args::Valid;
            let which = if input.u8() < 230 { 9 } else { input.below(2) };
            let pa = if which == 0 {
                args = Args::Invalid;
                null_mut()
            } else {
                &mut a as *mut bool
            };
            let pb = if which == 1 {
                args = Args::Invalid;
                null_mut()
            } else {
                &mut b as *mut bool
            };
            let got = fmi3CompletedIntegratorStep(c, input.u8() & 1 == 1, pa, pb);
            if got == OK && args == Args::Valid {
                assert!(
                    !a && !b,
                    "fmi3CompletedIntegratorStep asks for an event or to stop"
                );
            }
            judge(w, i, K::Completed, args, got, "fmi3CompletedIntegratorStep");
        }
        43 => activate(w, i, input),
        44 => clock_timing(w, i, input),
        41 => {
            // Re-entrancy: arm (or disarm) the logger to call back into this instance.
            inst.env.reentry = input.below(7) as u8;
        }
        _ => {
            // A second Get of the state vector's Float64 values on any instance (the most
            // common master call, so the value checks see many states).
            get_op(w, i, input, Type3::Float64);
        }
    }
    w.settle(i);
}

/// Calls on a null instance and on a pointer to junk memory: fmi3Error (or nothing, for
/// fmi3FreeInstance), and the junk is never written.
unsafe fn null_and_junk_instance(w: &mut World, input: &mut Bytes) {
    let c = if input.u8() & 1 == 0 {
        null_mut()
    } else {
        w.junk.as_mut_ptr() as Instance
    };
    let (mut a, mut b, mut d, mut t) = (false, false, false, 0.0);
    let mut s: FmuState = null_mut();
    let statuses = [
        fmi3DoStep(c, 0.0, 1e-3, false, &mut a, &mut b, &mut d, &mut t),
        fmi3SetFMUState(c, null_mut()),
        fmi3GetFMUState(c, &mut s),
        fmi3Reset(c),
        fmi3GetFloat64(c, &3000, 1, &mut t, 1),
        fmi3SetTime(c, 1.0),
        fmi3EnterEventMode(c),
        fmi3EnterStepMode(c),
        fmi3SetDebugLogging(c, true, 0, null()),
    ];
    fmi3FreeInstance(c);
    for (k, &st) in statuses.iter().enumerate() {
        assert_eq!(
            st, ERROR,
            "call {k} on a null or junk instance answered {st}"
        );
    }
    assert!(
        s.is_null(),
        "fmi3GetFMUState on a junk instance wrote a state"
    );
}

unsafe fn get_op(w: &mut World, i: usize, input: &mut Bytes, ty: Type3) {
    let inst = w.insts[i].as_mut().unwrap();
    let c = inst.c;
    let p = pick(input, inst.model, ty);
    let mut args = p.args;
    let n = p.n_values;
    let len = n.max(p.vars.iter().map(|v| v.map_or(1, |v| v.count)).sum());
    let vp = arr(input, p.vrs.as_ptr(), p.vrs.len(), &mut args);
    let (got, what, values): (Status, &str, Vec<f64>) = match ty {
        Type3::Float64 => {
            let mut out = vec![f64::NAN; len];
            let o = arr_mut(input, out.as_mut_ptr(), n, &mut args);
            (
                fmi3GetFloat64(c, vp, p.vrs.len(), o, n),
                "fmi3GetFloat64",
                out,
            )
        }
        Type3::Int32 => {
            let mut out = vec![i32::MIN; len];
            let o = arr_mut(input, out.as_mut_ptr(), n, &mut args);
            let s = fmi3GetInt32(c, vp, p.vrs.len(), o, n);
            (s, "fmi3GetInt32", out.iter().map(|&v| v as f64).collect())
        }
        Type3::Int64 => {
            let mut out = vec![i64::MIN; len];
            let o = arr_mut(input, out.as_mut_ptr(), n, &mut args);
            let s = fmi3GetInt64(c, vp, p.vrs.len(), o, n);
            (s, "fmi3GetInt64", out.iter().map(|&v| v as f64).collect())
        }
        Type3::Boolean => {
            let mut out = vec![false; len];
            let o = arr_mut(input, out.as_mut_ptr(), n, &mut args);
            let s = fmi3GetBoolean(c, vp, p.vrs.len(), o, n);
            (
                s,
                "fmi3GetBoolean",
                out.iter().map(|&v| v as u8 as f64).collect(),
            )
        }
    };
    if got == OK && args == Args::Valid && !inst.tainted {
        let mut at = 0;
        for v in p.vars.iter().flatten() {
            for e in 0..v.count {
                let x = values[at + e];
                assert!(x.is_finite(), "{what} of {} gave {x}", v.name);
                if let Some(&k) = inst.known.get(&(v.vr, e)) {
                    assert_eq!(x, k, "{what} of {} is not the value just set", v.name);
                }
            }
            at += v.count;
        }
    }
    judge(w, i, K::Get, args, got, what);
}

unsafe fn set_op(w: &mut World, i: usize, input: &mut Bytes, ty: Type3) {
    let inst = w.insts[i].as_mut().unwrap();
    let c = inst.c;
    let p = pick(input, inst.model, ty);
    let mut args = p.args;
    let mut values: Vec<f64> = Vec::new();
    // Per element: (vr, element) when the value is one an FMU must accept.
    let mut valid_elements: Vec<Option<(Vr, usize)>> = Vec::new();
    for v in &p.vars {
        let Some(v) = v else {
            values.push(0.0);
            valid_elements.push(None);
            continue;
        };
        match settable(v, inst.st, inst.me) {
            Some(true) => {}
            Some(false) => args = Args::Invalid,
            None => args = combine(args, Args::Unsure),
        }
        for e in 0..v.count {
            let b = input.u8();
            let start = v.starts.get(e).copied().unwrap_or(0.0);
            let pool_ok = b < 180;
            let x = if pool_ok {
                if v.causality == "input" && ty == Type3::Float64 {
                    [start, 0.0, 0.05, -0.05][b as usize % 4]
                } else {
                    start
                }
            } else {
                match ty {
                    Type3::Float64 => bounded_work(v, input.f64()),
                    Type3::Int64 if b > 250 => [i64::MAX as f64, -3e9][b as usize % 2],
                    Type3::Boolean => (b & 1) as f64,
                    _ => (input.u8() as i8 % 5) as f64,
                }
            };
            if !pool_ok {
                args = combine(
                    args,
                    if ty == Type3::Int64 && x.abs() > i32::MAX as f64 {
                        Args::Invalid
                    } else {
                        Args::Unsure
                    },
                );
            }
            values.push(x);
            valid_elements.push(pool_ok.then_some((v.vr, e)));
        }
    }
    let n = p.n_values;
    while values.len() < n {
        values.push(0.0);
    }
    let len = values.len();
    let vp = arr(input, p.vrs.as_ptr(), p.vrs.len(), &mut args);
    let (got, what) = match ty {
        Type3::Float64 => {
            let q = arr(input, values.as_ptr(), n, &mut args);
            (fmi3SetFloat64(c, vp, p.vrs.len(), q, n), "fmi3SetFloat64")
        }
        Type3::Int32 => {
            let b: Vec<i32> = values.iter().map(|&x| x as i32).collect();
            let q = arr(input, b.as_ptr(), n, &mut args);
            (fmi3SetInt32(c, vp, p.vrs.len(), q, n), "fmi3SetInt32")
        }
        Type3::Int64 => {
            let b: Vec<i64> = values.iter().map(|&x| x as i64).collect();
            let q = arr(input, b.as_ptr(), n, &mut args);
            (fmi3SetInt64(c, vp, p.vrs.len(), q, n), "fmi3SetInt64")
        }
        Type3::Boolean => {
            let b: Vec<bool> = values.iter().map(|&x| x != 0.0).collect();
            let q = arr(input, b.as_ptr(), n, &mut args);
            (fmi3SetBoolean(c, vp, p.vrs.len(), q, n), "fmi3SetBoolean")
        }
    };
    let _ = len;
    if got == OK {
        if args == Args::Valid {
            for (e, x) in valid_elements.iter().zip(&values) {
                if let Some(key) = e {
                    inst.known.insert(*key, *x);
                }
            }
        } else {
            // Whatever was accepted may make later valid calls fail (or run long).
            inst.tainted = true;
            inst.known.clear();
        }
    }
    judge(w, i, K::Set, args, got, what);
}

/// The Get/Set functions of types no model declares: an empty call is legal, any value
/// reference is unknown.
unsafe fn no_variable_types(w: &mut World, i: usize, input: &mut Bytes) {
    let c = w.insts[i].as_ref().unwrap().c;
    let f = input.below(20);
    let n = if input.u8() < 128 {
        0
    } else {
        1 + input.below(3)
    };
    let vrs: Vec<Vr> = (0..n).map(|_| input.u8() as Vr).collect();
    let mut args = if n == 0 { Args::Valid } else { Args::Invalid };
    let vp = arr(input, vrs.as_ptr(), n, &mut args);
    let mut buf = [0u64; 8];
    let b = buf.as_mut_ptr() as *mut c_void;
    let mut sizes = [0usize; 8];
    let mut ptrs: [*const u8; 8] = [null(); 8];
    let (got, what, k) = match f {
        0 => (
            fmi3GetFloat32(c, vp, n, b as _, n),
            "fmi3GetFloat32",
            K::Get,
        ),
        1 => (fmi3GetInt8(c, vp, n, b as _, n), "fmi3GetInt8", K::Get),
        2 => (fmi3GetUInt8(c, vp, n, b as _, n), "fmi3GetUInt8", K::Get),
        3 => (fmi3GetInt16(c, vp, n, b as _, n), "fmi3GetInt16", K::Get),
        4 => (fmi3GetUInt16(c, vp, n, b as _, n), "fmi3GetUInt16", K::Get),
        5 => (fmi3GetUInt32(c, vp, n, b as _, n), "fmi3GetUInt32", K::Get),
        6 => (fmi3GetUInt64(c, vp, n, b as _, n), "fmi3GetUInt64", K::Get),
        7 => (fmi3GetString(c, vp, n, b as _, n), "fmi3GetString", K::Get),
        8 => (
            fmi3GetBinary(c, vp, n, sizes.as_mut_ptr(), ptrs.as_mut_ptr(), n),
            "fmi3GetBinary",
            K::Get,
        ),
        9 => (fmi3GetClock(c, vp, n, b as _), "fmi3GetClock", K::Get),
        10 => (
            fmi3SetFloat32(c, vp, n, b as _, n),
            "fmi3SetFloat32",
            K::Set,
        ),
        11 => (fmi3SetInt8(c, vp, n, b as _, n), "fmi3SetInt8", K::Set),
        12 => (fmi3SetUInt8(c, vp, n, b as _, n), "fmi3SetUInt8", K::Set),
        13 => (fmi3SetInt16(c, vp, n, b as _, n), "fmi3SetInt16", K::Set),
        14 => (fmi3SetUInt16(c, vp, n, b as _, n), "fmi3SetUInt16", K::Set),
        15 => (fmi3SetUInt32(c, vp, n, b as _, n), "fmi3SetUInt32", K::Set),
        16 => (fmi3SetUInt64(c, vp, n, b as _, n), "fmi3SetUInt64", K::Set),
        17 => {
            let strs = [c"x".as_ptr(); 8];
            (
                fmi3SetString(c, vp, n, strs.as_ptr(), n),
                "fmi3SetString",
                K::Set,
            )
        }
        18 => (
            fmi3SetBinary(c, vp, n, sizes.as_ptr(), ptrs.as_ptr(), n),
            "fmi3SetBinary",
            K::Set,
        ),
        _ => (fmi3SetClock(c, vp, n, b as _), "fmi3SetClock", K::Set),
    };
    assert!(
        buf.iter().all(|&x| x == 0),
        "{what} wrote values it has none of"
    );
    judge(w, i, k, args, got, what);
}

/// The optional functions this FMU does not provide: fmi3Error (with a message) in every state.
unsafe fn unsupported(w: &mut World, i: usize, input: &mut Bytes) {
    let c = w.insts[i].as_ref().unwrap().c;
    let f = input.below(16);
    let vr: Vr = input.u8() as Vr;
    let mut n = 0usize;
    let mut d = [0f64; 4];
    let mut u = [0u64; 4];
    let mut q = [0i32; 4];
    let mut s = [0usize; 4];
    let mut r = [0u32; 4];
    let vrs = [vr, 1, 2, 3];
    let k = input.below(3);
    let (got, what) = match f {
        0 => (fmi3EnterStepMode(c), "fmi3EnterStepMode"),
        1 => (fmi3EnterConfigurationMode(c), "fmi3EnterConfigurationMode"),
        2 => (fmi3ExitConfigurationMode(c), "fmi3ExitConfigurationMode"),
        3 => (fmi3EvaluateDiscreteStates(c), "fmi3EvaluateDiscreteStates"),
        4 => (
            fmi3GetNumberOfVariableDependencies(c, vr, &mut n),
            "fmi3GetNumberOfVariableDependencies",
        ),
        5 => (
            fmi3GetVariableDependencies(
                c,
                vr,
                s.as_mut_ptr(),
                r.as_mut_ptr(),
                s.as_mut_ptr(),
                q.as_mut_ptr(),
                k,
            ),
            "fmi3GetVariableDependencies",
        ),
        6 => (
            fmi3GetDirectionalDerivative(
                c,
                vrs.as_ptr(),
                k,
                vrs.as_ptr(),
                k,
                d.as_ptr(),
                k,
                d.as_mut_ptr(),
                k,
            ),
            "fmi3GetDirectionalDerivative",
        ),
        7 => (
            fmi3GetAdjointDerivative(
                c,
                vrs.as_ptr(),
                k,
                vrs.as_ptr(),
                k,
                d.as_ptr(),
                k,
                d.as_mut_ptr(),
                k,
            ),
            "fmi3GetAdjointDerivative",
        ),
        8 => (
            fmi3GetOutputDerivatives(c, vrs.as_ptr(), k, q.as_ptr(), d.as_mut_ptr(), k),
            "fmi3GetOutputDerivatives",
        ),
        9 => (
            fmi3SetShiftDecimal(c, vrs.as_ptr(), k, d.as_ptr()),
            "fmi3SetShiftDecimal",
        ),
        10 => (
            fmi3GetIntervalFraction(
                c,
                vrs.as_ptr(),
                k,
                u.as_mut_ptr(),
                u.as_mut_ptr(),
                q.as_mut_ptr(),
            ),
            "fmi3GetIntervalFraction",
        ),
        11 => (
            fmi3SetIntervalDecimal(c, vrs.as_ptr(), k, d.as_ptr()),
            "fmi3SetIntervalDecimal",
        ),
        12 => (
            fmi3GetShiftFraction(c, vrs.as_ptr(), k, u.as_mut_ptr(), u.as_mut_ptr()),
            "fmi3GetShiftFraction",
        ),
        13 => match input.below(3) {
            0 => (
                fmi3SetIntervalDecimal(c, vrs.as_ptr(), k, d.as_ptr()),
                "fmi3SetIntervalDecimal",
            ),
            1 => (
                fmi3SetIntervalFraction(c, vrs.as_ptr(), k, u.as_ptr(), u.as_ptr()),
                "fmi3SetIntervalFraction",
            ),
            _ => (
                fmi3SetShiftDecimal(c, vrs.as_ptr(), k, d.as_ptr()),
                "fmi3SetShiftDecimal",
            ),
        },
        14 => (
            fmi3SetShiftFraction(c, vrs.as_ptr(), k, u.as_ptr(), u.as_ptr()),
            "fmi3SetShiftFraction",
        ),
        _ => (fmi3EnterStepMode(c), "fmi3EnterStepMode"),
    };
    assert!(
        d == [0.0; 4] && u == [0; 4] && q == [0; 4] && s == [0; 4] && r == [0; 4] && n == 0,
        "{what} wrote an output"
    );
    judge(w, i, K::Unsupported, Args::Valid, got, what);
}

/// The FMI 3.0 step, with the step-length bound of call_sequences (`bounded_step`).
unsafe fn do_step(w: &mut World, i: usize, input: &mut Bytes) {
    let k = input.u8();
    let mut args = Args::Valid;
    let mut h = if k < 170 {
        [1e-3, 5e-4, 2.5e-4, 1e-3][k as usize % 4]
    } else {
        let h = input.f64();
        args = if h.is_finite() && h > 0.0 {
            Args::Unsure
        } else {
            Args::Invalid
        };
        if h > 1.0 && h <= 2e3 {
            h / 2e3
        } else {
            h
        }
    };
    let time = w.insts[i].as_ref().unwrap().time;
    let t = match input.u8() {
        0..=229 => time,
        230..=239 => {
            args = Args::Invalid;
            [
                time + 1.0,
                time - 1.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ][input.below(5)]
        }
        _ => {
            let t = input.f64();
            args = combine(
                args,
                if t.is_finite() {
                    Args::Unsure
                } else {
                    Args::Invalid
                },
            );
            t
        }
    };
    // Read the step-length parameters first (a Get, checked like any other) when a long step
    // could be accepted.
    let st = w.insts[i].as_ref().unwrap().st;
    if h > 1e-3 && h.is_finite() && st != Some(S::Instantiated) {
        h = bounded_step(w, i, h);
        if w.insts[i].as_ref().is_none_or(|x| x.env.freed) {
            return;
        }
    }
    let inst = w.insts[i].as_mut().unwrap();
    inst.env.errors = 0;
    let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
    let which = if input.u8() < 240 { 9 } else { input.below(4) };
    if which < 4 {
        args = Args::Invalid;
    }
    let got = fmi3DoStep(
        inst.c,
        t,
        h,
        input.u8() & 1 == 1,
        if which == 0 { null_mut() } else { &mut ev },
        if which == 1 { null_mut() } else { &mut term },
        if which == 2 { null_mut() } else { &mut early },
        if which == 3 { null_mut() } else { &mut last },
    );
    if got == OK {
        assert!(
            !ev && !early,
            "fmi3DoStep: eventHandlingNeeded or earlyReturn set"
        );
        if args == Args::Valid {
            assert!(!term, "fmi3DoStep: terminateSimulation after an OK step");
            let want = t + h;
            assert!(
                (last - want).abs() <= 1e-9 * want.abs().max(1.0),
                "fmi3DoStep: lastSuccessfulTime {last}, expected {want}"
            );
        }
        inst.time = last;
    } else if got == 2 && last.is_finite() {
        inst.time = last;
    }
    judge(w, i, K::DoStep, args, got, "fmi3DoStep");
}

/// A long step is shortened to at most 1e5 internal steps (maxInternalStep) or controller
/// samples (controlPeriod), read back through fmi3GetFloat64.
unsafe fn bounded_step(w: &mut World, i: usize, h: f64) -> f64 {
    let inst = w.insts[i].as_mut().unwrap();
    let vars: Vec<&Var3> = variables(inst.model)
        .iter()
        .filter(|v| {
            v.ty == Type3::Float64 && (v.name == "maxInternalStep" || v.name == "controlPeriod")
        })
        .collect();
    if vars.is_empty() {
        return h;
    }
    inst.env.errors = 0;
    let vrs: Vec<Vr> = vars.iter().map(|v| v.vr).collect();
    let n: usize = vars.iter().map(|v| v.count).sum();
    let mut p = vec![0.0; n];
    let got = fmi3GetFloat64(inst.c, vrs.as_ptr(), vrs.len(), p.as_mut_ptr(), n);
    judge(
        w,
        i,
        K::Get,
        Args::Valid,
        got,
        "fmi3GetFloat64 (step bound)",
    );
    w.settle(i);
    if got != OK {
        return h;
    }
    let mut h = h;
    for &p in &p {
        if p > 0.0 && h <= 1e6 * p && h > 1e5 * p {
            h = 1e5 * p;
        }
    }
    h
}

unsafe fn fmu_state_op(w: &mut World, i: usize, slot: usize, op: usize, input: &mut Bytes) {
    let inst = w.insts[i].as_ref().unwrap();
    let (c, uid, me, model) = (inst.c, inst.uid, inst.me, inst.model);
    let here = Rec {
        owner: uid,
        model,
        st: inst.st,
        time: inst.time,
        tainted: inst.tainted,
        mutated: false,
    };
    let junk = w.junk.as_mut_ptr() as FmuState;
    // The state argument: the slot's pointer, null, or junk.
    let state_arg = |input: &mut Bytes, slots: &[FmuState; SLOTS]| match input.u8() {
        0..=239 => slots[slot],
        240..=247 => null_mut(),
        _ => junk,
    };
    let own = |w: &World, s: FmuState| {
        w.live
            .get(&(s as usize))
            .filter(|r| r.owner == uid)
            .cloned()
    };
    let ptr_arg = input.u8() < 248;
    match op {
        18 => {
            // fmi3GetFMUState into the slot (new state if it is null).
            let before = w.slots[slot];
            let args = if !ptr_arg || !(before.is_null() || own(w, before).is_some()) {
                Args::Invalid
            } else {
                Args::Valid
            };
            let p = if ptr_arg {
                &mut w.slots[slot] as *mut FmuState
            } else {
                null_mut()
            };
            let got = fmi3GetFMUState(c, p);
            if got == OK {
                let s = w.slots[slot];
                assert!(!s.is_null(), "fmi3GetFMUState: OK but no state");
                w.live.insert(s as usize, here);
            } else {
                assert_eq!(
                    w.slots[slot], before,
                    "fmi3GetFMUState changed the slot on failure"
                );
            }
            judge(w, i, K::FmuState, args, got, "fmi3GetFMUState");
        }
        19 => {
            let s = state_arg(input, &w.slots);
            let rec = own(w, s);
            let args = match &rec {
                None => Args::Invalid,
                Some(r) => match r.st {
                    None => Args::Unsure,
                    Some(S::Step | S::Discarded) if me => Args::Invalid,
                    Some(S::Event | S::Continuous) if !me => Args::Invalid,
                    Some(_) => Args::Valid,
                },
            };
            let got = fmi3SetFMUState(c, s);
            judge(w, i, K::FmuState, args, got, "fmi3SetFMUState");
            if got == OK {
                let r = rec.expect("fmi3SetFMUState accepted a state the shadow does not know");
                let inst = w.insts[i].as_mut().unwrap();
                inst.st = r.st;
                inst.time = r.time;
                inst.tainted = r.tainted || r.mutated;
                inst.known.clear();
                inst.x_set = None;
            }
        }
        20 => {
            let before = w.slots[slot];
            let args = if !ptr_arg || !(before.is_null() || own(w, before).is_some()) {
                Args::Invalid
            } else {
                Args::Valid
            };
            let p = if ptr_arg {
                &mut w.slots[slot] as *mut FmuState
            } else {
                null_mut()
            };
            let got = fmi3FreeFMUState(c, p);
            if got == OK {
                assert!(
                    w.slots[slot].is_null(),
                    "fmi3FreeFMUState: OK but the pointer is not null"
                );
                w.live.remove(&(before as usize));
            }
            judge(w, i, K::FmuState, args, got, "fmi3FreeFMUState");
        }
        21 => {
            let s = state_arg(input, &w.slots);
            let mut size = 0usize;
            let mut args = if own(w, s).is_some() {
                Args::Valid
            } else {
                Args::Invalid
            };
            let p = arr_mut(input, &mut size, 1, &mut args);
            let got = fmi3SerializedFMUStateSize(c, s, p);
            if got == OK {
                assert!(size > 0 && size < 1 << 20, "serialized size {size}");
            }
            judge(w, i, K::FmuState, args, got, "fmi3SerializedFMUStateSize");
        }
        22 => {
            let s = state_arg(input, &w.slots);
            let b = input.below(2);
            let rec = own(w, s);
            let mut size = 0usize;
            let n = if rec.is_some() {
                let got = fmi3SerializedFMUStateSize(c, s, &mut size);
                judge(
                    w,
                    i,
                    K::FmuState,
                    Args::Valid,
                    got,
                    "fmi3SerializedFMUStateSize",
                );
                size
            } else {
                1 + input.below(256)
            };
            let cut = input.below(5) == 0;
            let n = if cut {
                n.saturating_sub(1 + input.below(8))
            } else {
                n
            };
            let mut buf = vec![0u8; n];
            let mut args = if rec.is_some() && !cut {
                Args::Valid
            } else {
                Args::Invalid
            };
            let bp = arr_mut(input, buf.as_mut_ptr(), n, &mut args);
            if w.insts[i].as_ref().is_some_and(|x| !x.env.freed) {
                w.insts[i].as_mut().unwrap().env.errors = 0;
                let got = fmi3SerializeFMUState(c, s, bp, n);
                if got == OK {
                    w.blobs[b] = (buf, rec);
                }
                judge(w, i, K::FmuState, args, got, "fmi3SerializeFMUState");
            }
        }
        _ => {
            // fmi3DeserializeFMUState of a buffer into the slot.
            let b = input.below(2);
            let (buf, brec) = w.blobs[b].clone();
            let before = w.slots[slot];
            let target_ok = ptr_arg && (before.is_null() || own(w, before).is_some());
            let mut args = match &brec {
                _ if !target_ok || buf.is_empty() => Args::Invalid,
                Some(r) if r.model != model && !r.mutated => Args::Invalid,
                Some(r) if !r.mutated => Args::Valid,
                _ => Args::Unsure,
            };
            let bytes = arr(input, buf.as_ptr(), buf.len(), &mut args);
            let p = if ptr_arg {
                &mut w.slots[slot] as *mut FmuState
            } else {
                null_mut()
            };
            let got = fmi3DeserializeFMUState(c, bytes, buf.len(), p);
            if got == OK {
                let s = w.slots[slot];
                assert!(!s.is_null(), "fmi3DeserializeFMUState: OK but no state");
                let mut r = brec.unwrap_or(Rec {
                    owner: uid,
                    model,
                    st: None,
                    time: f64::NAN,
                    tainted: true,
                    mutated: true,
                });
                r.owner = uid;
                if r.mutated {
                    r.st = None;
                }
                w.live.insert(s as usize, r);
            }
            judge(w, i, K::FmuState, args, got, "fmi3DeserializeFMUState");
        }
    }
}

fn mutate_blob(w: &mut World, input: &mut Bytes) {
    let b = input.below(2);
    let (buf, rec) = &mut w.blobs[b];
    if buf.is_empty() {
        return;
    }
    let at = (input.u8() as usize | (input.u8() as usize) << 8) % buf.len();
    match input.below(3) {
        0 => {
            let v = input.f64().to_le_bytes();
            let n = v.len().min(buf.len() - at);
            buf[at..at + n].copy_from_slice(&v[..n]);
        }
        1 => buf[at] ^= input.u8().max(1),
        _ => buf.truncate(at),
    }
    if input.u8() < 200 {
        reseal(buf);
    }
    match rec {
        Some(r) => r.mutated = true,
        None => {
            *rec = Some(Rec {
                owner: 0,
                model: usize::MAX,
                st: None,
                time: f64::NAN,
                tainted: true,
                mutated: true,
            })
        }
    }
}

unsafe fn instantiate_op(w: &mut World, i: usize, input: &mut Bytes) {
    w.free_instance(i);
    let model = input.below(models().len());
    let m = &models()[model];
    let is_plant = models()[model].states() > 0;
    let variant = input.u8();
    let logging_on = input.u8() & 1 == 1;
    let mut env = Box::new(Env {
        c: null_mut(),
        reentry: 0,
        depth: 0,
        errors: 0,
        freed: false,
        last: String::new(),
    });
    let envp = &mut *env as *mut Env as *mut c_void;
    let token = m.guid.as_ptr();
    let cs =
        |name: *const c_char, token: *const c_char, ev: bool, er: bool, log: Option<LogMessage>| {
            let req: [Vr; 2] = [0, 1];
            fmi3InstantiateCoSimulation(
                name,
                token,
                c"file:///x".as_ptr(),
                false,
                logging_on,
                ev,
                er,
                req.as_ptr(),
                (variant & 1) as usize,
                envp,
                log,
                null_mut(),
            )
        };
    let mex = |name: *const c_char, token: *const c_char, log: Option<LogMessage>| {
        fmi3InstantiateModelExchange(
            name,
            token,
            c"file:///x".as_ptr(),
            false,
            logging_on,
            envp,
            log,
        )
    };
    let name = c"fuzz3".as_ptr();
    // (instance, Model Exchange, should succeed, has a logger)
    let is_sampled = m.identifier == "TsFuzzyMrac";
    let mut kind = Kind::Cs;
    let (c, me, valid, logged) = match variant {
        0..=179 => (cs(name, token, false, false, Some(log3)), false, true, true),
        180..=219 => (mex(name, token, Some(log3)), true, is_plant, true),
        220..=223 => (cs(name, token, true, false, Some(log3)), false, false, true),
        224..=227 => (cs(name, token, false, true, Some(log3)), false, false, true),
        228..=231 => (
            cs(null(), token, false, false, Some(log3)),
            false,
            false,
            true,
        ),
        232..=235 => (mex(c"".as_ptr(), token, Some(log3)), true, false, true),
        236..=239 => (
            cs(name, c"{nope}".as_ptr(), false, false, Some(log3)),
            false,
            false,
            true,
        ),
        240..=243 => (mex(name, null(), Some(log3)), true, false, true),
        // Scheduled Execution: the sampled-data controller only.
        244..=251 => {
            kind = Kind::Se;
            let c = fmi3InstantiateScheduledExecution(
                name,
                token,
                null(),
                false,
                logging_on,
                envp,
                Some(log3),
                null_mut(),
                null_mut(),
                null_mut(),
            );
            (c, false, is_sampled, true)
        }
        252 => (cs(name, token, false, false, None), false, true, false),
        _ => (mex(name, token, None), true, is_plant, false),
    };
    if !valid {
        assert!(
            c.is_null(),
            "instantiation variant {variant} of {} accepted invalid arguments",
            m.identifier
        );
        if logged {
            assert!(
                env.errors > 0,
                "instantiation variant {variant} refused without a log message"
            );
        }
        return;
    }
    assert!(
        !c.is_null(),
        "instantiation variant {variant} of {} refused valid arguments",
        m.identifier
    );
    if me {
        kind = Kind::Me;
    }
    env.c = c;
    let uid = w.next_uid;
    w.next_uid += 1;
    w.trace.push(format!(
        "instance {i} := {} {:?} (variant {variant})",
        m.identifier, kind
    ));
    w.insts[i] = Some(Inst {
        c,
        model,
        me,
        kind,
        uid,
        env,
        st: Some(S::Instantiated),
        time: 0.0,
        tainted: false,
        has_logger: logged,
        err_log: logged,
        known: HashMap::new(),
        x_set: None,
    });
}

/// fmi3ActivateModelPartition of the sample clock: valid at the next tick (the shadow's time,
/// which each activation moves one sample period on).
unsafe fn activate(w: &mut World, i: usize, input: &mut Bytes) {
    let inst = w.insts[i].as_mut().unwrap();
    let mut args = Args::Valid;
    let clock = if input.u8() < 230 {
        CLOCK_VR
    } else {
        args = Args::Invalid;
        [0, 3000, CLOCK_VR + 1, Vr::MAX][input.below(4)]
    };
    let t = match input.u8() {
        0..=219 => inst.time,
        220..=239 => {
            args = Args::Invalid;
            [f64::NAN, f64::INFINITY, inst.time + 1.0, inst.time - 1e-3][input.below(4)]
        }
        _ => {
            args = combine(args, Args::Unsure);
            input.f64()
        }
    };
    let got = fmi3ActivateModelPartition(inst.c, clock, t);
    if got == OK {
        inst.time = t + SAMPLE_PERIOD;
    }
    judge(w, i, K::Activate, args, got, "fmi3ActivateModelPartition");
}

/// fmi3GetIntervalDecimal / fmi3GetShiftDecimal of the sample clock: the period (1 ms, the
/// default controlPeriod) and shift 0.
unsafe fn clock_timing(w: &mut World, i: usize, input: &mut Bytes) {
    let inst = w.insts[i].as_mut().unwrap();
    let n = input.below(3);
    let mut args = Args::Valid;
    let vrs: Vec<Vr> = (0..n)
        .map(|_| {
            if input.u8() < 230 {
                CLOCK_VR
            } else {
                args = Args::Invalid;
                [0, 3000, CLOCK_VR + 1][input.below(3)]
            }
        })
        .collect();
    if inst.kind != Kind::Se && args == Args::Valid {
        // A Co-Simulation or Model Exchange instance has no clock: its value reference is
        // unknown there (the defect this target found, fixed in a57c6ae); an empty query may
        // go either way.
        args = if n > 0 { Args::Invalid } else { Args::Unsure };
    }
    let mut v = [f64::NAN; 3];
    let mut q = [-1i32; 3];
    let vp = arr(input, vrs.as_ptr(), n, &mut args);
    let shift = input.u8() & 1 == 1;
    let (got, what) = if shift {
        let o = arr_mut(input, v.as_mut_ptr(), n, &mut args);
        (fmi3GetShiftDecimal(inst.c, vp, n, o), "fmi3GetShiftDecimal")
    } else {
        let o = arr_mut(input, v.as_mut_ptr(), n, &mut args);
        let qp = arr_mut(input, q.as_mut_ptr(), n, &mut args);
        (
            fmi3GetIntervalDecimal(inst.c, vp, n, o, qp),
            "fmi3GetIntervalDecimal",
        )
    };
    if got == OK && args == Args::Valid && !inst.tainted {
        let want = if shift { 0.0 } else { SAMPLE_PERIOD };
        assert!(v[..n].iter().all(|&x| x == want), "{what} gave {v:?}");
        if !shift {
            assert!(
                q[..n].iter().all(|&x| (0..=2).contains(&x)),
                "qualifiers {q:?}"
            );
        }
    }
    judge(w, i, K::ClockTiming, args, got, what);
}
