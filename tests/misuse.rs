//! Random call-sequence fuzzer over the C ABI, checked against a shadow model of the FMI 2.0
//! Co-Simulation state machine.
//!
//! Each sequence instantiates a random registered model (sometimes with a wrong GUID, empty name,
//! Model Exchange type, ...), makes 5..=30 random calls among all 34 functions with random
//! (valid, unknown, null, NaN/inf/huge, garbage) arguments, then frees everything. The shadow
//! keeps its own copy of the state masks (written from the FMI 2.0 standard / Reference FMUs,
//! mirroring src/engine/state_machine.rs) and asserts every return code:
//!   * an illegal call (state mask) always returns fmi2Error and moves to the error state;
//!   * a legal call with invalid arguments returns fmi2Error (-> error state);
//!   * a legal call with valid arguments returns fmi2OK (fmi2Discard allowed only where the
//!     standard allows it: fmi2DoStep after unusual inputs/parameters -> stepFailed, and the
//!     status queries for kinds that are not available);
//!   * fmi2Fatal never happens (it means a panic was caught inside the library);
//!   * every fmi2Error is explained by a log line while logStatusError is enabled;
//!   * after every fmi2DoStep that returned fmi2OK, every Real output is finite (divergence
//!     must be fmi2Discard, issue 11).
//!
//! Seed: env MISUSE_SEED (printed at start; replay a failure with MISUSE_SEED=<seed>, and
//! MISUSE_FIRST=<index> MISUSE_SEQUENCES=1 to run only the failing sequence).
//! Count: env MISUSE_SEQUENCES (default 100_000 in release, 5_000 in debug builds).
//! CI: `cargo test --release --test misuse -- --nocapture`.
//!
//! Also checked: fmi2GetBoolean/fmi2SetBoolean with nvr = 0 obey the state machine like every
//! other call; a refused fmi2SetDebugLogging (unknown or null category name) changes no category;
//! every log line of a call belongs to a category the shadow has enabled, and a call on a live
//! instance with logCalls on leaves its trace line; a step that would need more than the models'
//! limits of internal plant steps (maxInternalStep) or controller samples (controlPeriod) is
//! refused with fmi2Error (tiny positive parameter values such as f64::MIN_POSITIVE included).
//!
//! Model Exchange (tests/misuse/model_exchange.rs): random ME sequences on the plant against a
//! shadow of the FMI 2.0 ME state machine, invalid arguments included, the derivatives checked
//! against Eq. (27) (MISUSE_ME_SEQUENCES, default 100,000 in release, 5,000 in debug builds).
//!
//! A watchdog aborts the process (printing seed and sequence) if one sequence takes > 20 s.

mod common;
#[path = "misuse/model_exchange.rs"]
mod model_exchange;

use common::*;
use std::ffi::{c_char, c_int, CStr, CString};
use std::ptr::{null, null_mut};
use tsfuzzy_fmu::fmi::{BaseType, Causality, Interface};
use tsfuzzy_fmu::fmi2::handle::HANDLE_MAGIC;

// ------------------------------------------------------------------ PRNG (splitmix64)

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
        (self.next() % n.max(1) as u64) as usize
    }
    fn range(&mut self, lo: usize, hi_incl: usize) -> usize {
        lo + self.below(hi_incl - lo + 1)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
}

// ------------------------------------------------------------------ shadow state machine

const INSTANTIATED: u32 = 1 << 0;
const INIT: u32 = 1 << 1;
const STEP_COMPLETE: u32 = 1 << 2;
const STEP_FAILED: u32 = 1 << 3;
const STEP_CANCELED: u32 = 1 << 4;
const TERMINATED_ST: u32 = 1 << 5;
const ERROR_ST: u32 = 1 << 6;
const FATAL_ST: u32 = 1 << 7;
const IN_PROGRESS: u32 = 1 << 8;
const ALIVE: u32 =
    INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED_ST | ERROR_ST;
const READABLE: u32 = INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED_ST | ERROR_ST;

fn state_name(s: u32) -> &'static str {
    match s {
        INSTANTIATED => "instantiated",
        INIT => "initializationMode",
        STEP_COMPLETE => "stepComplete",
        STEP_FAILED => "stepFailed",
        STEP_CANCELED => "stepCanceled",
        TERMINATED_ST => "terminated",
        ERROR_ST => "error",
        FATAL_ST => "fatal",
        _ => "?",
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Op {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedSize,
    Serialize,
    DeSerialize,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const ALL_OPS: [Op; 34] = [
    Op::GetTypesPlatform,
    Op::GetVersion,
    Op::SetDebugLogging,
    Op::Instantiate,
    Op::FreeInstance,
    Op::SetupExperiment,
    Op::EnterInit,
    Op::ExitInit,
    Op::Terminate,
    Op::Reset,
    Op::GetReal,
    Op::GetInteger,
    Op::GetBoolean,
    Op::GetString,
    Op::SetReal,
    Op::SetInteger,
    Op::SetBoolean,
    Op::SetString,
    Op::GetFmuState,
    Op::SetFmuState,
    Op::FreeFmuState,
    Op::SerializedSize,
    Op::Serialize,
    Op::DeSerialize,
    Op::GetDirectionalDerivative,
    Op::SetRealInputDerivatives,
    Op::GetRealOutputDerivatives,
    Op::DoStep,
    Op::CancelStep,
    Op::GetStatus,
    Op::GetRealStatus,
    Op::GetIntegerStatus,
    Op::GetBooleanStatus,
    Op::GetStringStatus,
];

/// The states in which each instance function may be called (FMI 2.0 CS state machine).
fn allowed(op: Op) -> u32 {
    use Op::*;
    match op {
        SetDebugLogging | Reset => ALIVE,
        SetupExperiment | EnterInit => INSTANTIATED,
        ExitInit => INIT,
        Terminate => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED,
        GetReal | GetInteger | GetBoolean | GetString => READABLE,
        SetReal | SetInteger | SetBoolean | SetString => INSTANTIATED | INIT | STEP_COMPLETE,
        GetFmuState | SetFmuState | FreeFmuState | SerializedSize | Serialize | DeSerialize => {
            ALIVE
        }
        GetDirectionalDerivative => READABLE,
        SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
        GetRealOutputDerivatives => {
            STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED_ST | ERROR_ST
        }
        DoStep => STEP_COMPLETE,
        CancelStep => IN_PROGRESS,
        GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
            STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED_ST
        }
        GetTypesPlatform | GetVersion | Instantiate | FreeInstance => u32::MAX,
    }
}

/// What the shadow knows about one instance (or one saved FMU state of it).
#[derive(Clone, Debug)]
struct Shadow {
    model: usize,
    state: u32,
    time: f64,
    start: f64,
    stop: Option<f64>,
    /// Last successful time if known (after fmi2Discard it is the model's business).
    last_ok: Option<f64>,
    /// A Real parameter was set to something other than its start value: initialization may
    /// legitimately refuse it and steps may diverge (fmi2Discard).
    tainted: bool,
    /// An input was set to a huge value: the step may diverge (fmi2Discard).
    wild: bool,
    /// Values set for the parameters `maxInternalStep` and `controlPeriod` (None: start value).
    max_internal_step: Option<f64>,
    control_period: Option<f64>,
    /// Every Real value written by an accepted fmi2SetReal (the others hold their start value).
    /// Exact: models only write outputs, and a refused set writes nothing.
    reals: std::collections::BTreeMap<Vr, f64>,
}

impl Shadow {
    fn new(model: usize) -> Shadow {
        Shadow {
            model,
            state: INSTANTIATED,
            time: 0.0,
            start: 0.0,
            stop: None,
            last_ok: Some(0.0),
            tainted: false,
            wild: false,
            max_internal_step: None,
            control_period: None,
            reals: std::collections::BTreeMap::new(),
        }
    }

    /// The instance's current value of Real `vr` as far as the shadow knows.
    fn real(&self, info: &ModelInfo, vr: Vr) -> f64 {
        self.reals.get(&vr).copied().unwrap_or_else(|| {
            info.variable(BaseType::Real, vr)
                .and_then(|v| v.start)
                .unwrap_or(0.0)
        })
    }
}

/// Would the model refuse its tunable parameters with these Real values (`value` by name)?
/// Mirrors FlexibleJointParams::validate (plant), PendulumParams::validate and
/// MotorPendulumParams::validate (the pendulums) and ControllerConfig::validate (controller) for
/// the tunable ones; the fixed parameters were validated at fmi2ExitInitializationMode and
/// cannot change afterwards. (Non-finite values never get this far.)
fn tuning_refused(iface: &Interface, value: impl Fn(&str) -> f64) -> bool {
    let plant = iface.by_name("I").is_some() && {
        let (i, j, l, k, m0, mamp) = (
            value("I"),
            value("J"),
            value("L"),
            value("k"),
            value("M0"),
            value("Mamp"),
        );
        let (b1, b2, tc, vc) = (
            value("bLink"),
            value("bMotor"),
            value("tauCoulomb"),
            value("coulombVelocity"),
        );
        // FlexibleJointParams::validate: signs, then the friction rate the integrator accepts
        let rate = (b1 / i).max((b2 + tc / vc) / j);
        let friction = b1 < 0.0 || b2 < 0.0 || tc < 0.0 || vc <= 0.0 || rate > 1e5 || rate.is_nan();
        i <= 0.0 || j <= 0.0 || k < 0.0 || l < 0.0 || m0 < 0.0 || mamp.abs() > m0 || friction
    };
    // PendulumParams::validate (and MotorPendulumParams::validate): signs, then the fastest rate
    // of the linear part the integrator accepts
    let pendulum = iface.by_name("l").is_some() && {
        let (j, b, m, g, l) = (value("J"), value("b"), value("m"), value("g"), value("l"));
        let motor = iface.by_name("Kt").is_some();
        let (ra, la, kt) = if motor {
            (value("Ra"), value("La"), value("Kt"))
        } else {
            (0.0, 1.0, 0.0)
        };
        // A NaN term (m g = inf with l = 0) makes the rate NaN: f64::max would drop it.
        let max = |x: f64, y: f64| {
            if x.is_nan() || y.is_nan() {
                f64::NAN
            } else {
                x.max(y)
            }
        };
        let mut rate = max(b / j, (m * g * l / j).abs().sqrt());
        if motor {
            // Kt/√J/√La: J La may underflow to 0, the coupling is then 0 for Kt = 0, not 0/0.
            rate = max(max(rate, ra / la), kt / j.sqrt() / la.sqrt());
        }
        let signs = j <= 0.0 || b < 0.0 || m < 0.0 || l < 0.0;
        signs || ra < 0.0 || la <= 0.0 || kt < 0.0 || rate > 1e5 || rate.is_nan()
    };
    let controller = iface.by_name("uMax").is_some()
        && (value("uMax") <= 0.0 || value("gammaBar") < 0.0 || value("sigma") < 0.0);
    plant || pendulum || controller
}

const LOG_CATEGORIES: [&str; 6] = [
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logCalls",
    "logAll",
];

const N_SLOTS: usize = 3;
const MAX_BLOBS: usize = 4;

struct Blob {
    bytes: Vec<u8>,
    shadow: Shadow,
}

/// One sequence's world: the current instance, its shadow, FMU-state slots and saved blobs.
struct World<'a> {
    rng: Rng,
    models: &'a [ModelInfo],
    /// A valid serialized state of every model (for cross-model deserialization).
    foreign: &'a [Vec<u8>],
    /// Serialized size of every model's state (constant per model).
    ser_size: &'a [usize],
    junk: &'a mut [u64],
    log: Box<Collector>,
    c: Component,
    sh: Option<Shadow>,
    /// Enabled log categories (index as LOG_CATEGORIES without logAll).
    log_enabled: [bool; 5],
    slots: [FmuState; N_SLOTS],
    slot_shadow: [Option<Shadow>; N_SLOTS],
    blobs: Vec<Blob>,
    trace: Vec<String>,
    coverage: &'a mut [[usize; 6]; 34],
    /// Sets of tunable parameters in stepComplete with valid arguments: [accepted, refused].
    tuning: &'a mut [usize; 2],
    /// Model of the instantiated component (even if instantiated with a wrong GUID: None).
    model: usize,
}

fn fail(w: &World, msg: String) -> ! {
    let log: Vec<String> = w
        .log
        .lines()
        .iter()
        .rev()
        .take(12)
        .map(|l| format!("[{}] {}", status_name(l.status), l.message))
        .collect();
    panic!(
        "{msg}\n--- calls of this sequence:\n  {}\n--- last log lines (newest first):\n  {}",
        w.trace.join("\n  "),
        log.join("\n  ")
    );
}

impl<'a> World<'a> {
    fn info(&self) -> &'a ModelInfo {
        &self.models[self.model]
    }

    fn junk_ptr(&mut self) -> *mut std::ffi::c_void {
        let i = self.rng.below(8) * 8;
        unsafe { self.junk.as_mut_ptr().add(i) as *mut std::ffi::c_void }
    }

    /// A component argument: mostly the current instance, sometimes null or junk.
    fn component(&mut self) -> (Component, bool) {
        let r = self.rng.below(100);
        if r < 3 {
            (null_mut(), false)
        } else if r < 5 {
            (self.junk_ptr(), false)
        } else {
            (self.c, !self.c.is_null())
        }
    }

    fn choose_op(&mut self) -> Op {
        use Op::*;
        if !self.rng.chance(0.75) || self.sh.is_none() {
            return self.rng.pick(&ALL_OPS);
        }
        let sensible: &[Op] = match self.sh.as_ref().unwrap().state {
            INSTANTIATED => &[
                SetupExperiment,
                SetReal,
                SetInteger,
                SetBoolean,
                EnterInit,
                EnterInit,
                GetFmuState,
                DeSerialize,
            ],
            INIT => &[
                SetReal, SetInteger, SetBoolean, GetReal, GetInteger, ExitInit, ExitInit, ExitInit,
            ],
            STEP_COMPLETE => &[
                DoStep,
                DoStep,
                DoStep,
                DoStep,
                SetReal,
                SetBoolean,
                GetReal,
                GetBoolean,
                GetFmuState,
                SetFmuState,
                Serialize,
                SerializedSize,
                DeSerialize,
                FreeFmuState,
                GetStatus,
                GetRealStatus,
                Terminate,
            ],
            STEP_FAILED => &[
                GetReal,
                GetStatus,
                GetBooleanStatus,
                GetRealStatus,
                Terminate,
                Reset,
                SetFmuState,
            ],
            TERMINATED_ST => &[GetReal, Reset, GetFmuState, FreeInstance],
            ERROR_ST => &[
                Reset,
                Reset,
                SetFmuState,
                SetFmuState,
                GetReal,
                DeSerialize,
                FreeInstance,
            ],
            _ => &ALL_OPS,
        };
        self.rng.pick(sensible)
    }

    // ---------------------------------------------------------- argument generators

    /// Value references for `base`: mostly known ones, sometimes unknown.
    fn vrs(&mut self, base: BaseType, prefer: &[Vr]) -> (Vec<Vr>, bool) {
        let info = self.info();
        let count = match base {
            BaseType::Real => info.n_real,
            BaseType::Integer => info.n_integer,
            BaseType::Boolean => info.n_boolean,
        };
        let n = if self.rng.chance(0.1) {
            0
        } else if self.rng.chance(0.05) {
            self.rng.range(15, 20)
        } else {
            self.rng.range(1, 5)
        };
        let mut all_known = true;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let r = self.rng.below(100);
            let vr = if r < 3 || count == 0 {
                all_known = false;
                self.rng
                    .pick(&[count, count + 1, count + 1000, u32::MAX, u32::MAX / 2])
            } else if r < 60 && !prefer.is_empty() {
                self.rng.pick(prefer)
            } else {
                self.rng.below(count as usize) as Vr
            };
            v.push(vr);
        }
        (v, all_known)
    }

    fn real_value(&mut self, vr: Vr) -> f64 {
        let info = self.info();
        let start = info
            .variable(BaseType::Real, vr)
            .and_then(|v| v.start)
            .unwrap_or(0.0);
        // A tiny positive step limit / sample period: the next step must be refused (fmi2Error),
        // not run for hours. Boosted for these two parameters so the case is actually reached.
        let limit = info
            .variable(BaseType::Real, vr)
            .is_some_and(|v| v.name == "maxInternalStep" || v.name == "controlPeriod");
        if limit && self.rng.chance(0.1) {
            return f64::MIN_POSITIVE;
        }
        match self.rng.below(100) {
            0..=44 => self.rng.unit() * 2.0 - 1.0,
            45..=64 => start * (0.5 + 1.5 * self.rng.unit()),
            65..=74 => start,
            75..=78 => self
                .rng
                .pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN]),
            79..=90 => self
                .rng
                .pick(&[1e300, -1e300, 1e10, -1e10, f64::MAX, f64::MIN_POSITIVE]),
            91..=95 => 0.0,
            _ => -start,
        }
    }

    /// The first fmi2Error of a sequence must come with an error log line (if enabled).
    fn check(&mut self, op: Op, got: Status, expect: &[Status], live: bool, errors_before: usize) {
        if got == FATAL {
            fail(
                self,
                format!("{op:?} returned fmi2Fatal (a panic was caught in the library)"),
            );
        }
        if !expect.contains(&got) {
            let st = self
                .sh
                .as_ref()
                .map_or("<no instance>", |s| state_name(s.state));
            fail(
                self,
                format!(
                    "{op:?} in shadow state {st} returned {}, expected one of {:?}",
                    status_name(got),
                    expect.iter().map(|&s| status_name(s)).collect::<Vec<_>>()
                ),
            );
        }
        if got == ERROR && live && self.log_enabled[2] && self.log.errors() == errors_before {
            fail(
                self,
                format!("{op:?} returned fmi2Error without an error log line"),
            );
        }
    }

    /// Every log line of a call is in a category the shadow has enabled (as it was before the
    /// call: the trace line is written first, and a refused fmi2SetDebugLogging changes nothing),
    /// under the category of its status; a call on a live instance with logCalls on is traced.
    fn check_log_filter(&self, live: bool, lines_before: usize, enabled: [bool; 5]) {
        let bad = {
            let lines = self.log.lines.lock().unwrap();
            let new = &lines[lines_before.min(lines.len())..];
            let mut traced = false;
            let mut bad = None;
            for l in new {
                let k = match l.status {
                    OK => 4,
                    WARNING => 0,
                    DISCARD => 1,
                    ERROR => 2,
                    _ => 3,
                };
                if l.category == LOG_CATEGORIES[4] {
                    traced = true;
                }
                if !live || l.category != LOG_CATEGORIES[k] || !enabled[k] {
                    bad = Some(format!(
                        "log line [{}] {:?} in category {:?}, shadow categories on {:?} (live {live})",
                        status_name(l.status),
                        l.message,
                        l.category,
                        enabled
                    ));
                    break;
                }
            }
            if bad.is_none() && live && enabled[4] && !traced {
                bad = Some("logCalls is on but the call left no trace line".into());
            }
            bad
        };
        if let Some(msg) = bad {
            fail(self, msg);
        }
    }

    fn enter_error(&mut self) {
        if let Some(s) = self.sh.as_mut() {
            s.state = ERROR_ST;
        }
    }

    /// Frees every live FMU state with the current instance (which must be alive).
    fn free_slots(&mut self) {
        for i in 0..N_SLOTS {
            if !self.slots[i].is_null() {
                let s = unsafe { (api().free_fmu_state)(self.c, &mut self.slots[i]) };
                if s != OK || !self.slots[i].is_null() {
                    fail(
                        self,
                        format!("cleanup fmi2FreeFMUstate returned {}", status_name(s)),
                    );
                }
                self.slot_shadow[i] = None;
            }
        }
    }

    fn instantiate(&mut self) -> (Component, Option<usize>) {
        let m = self.rng.below(self.models.len());
        let mut valid = true;
        let name: Option<CString> = match self.rng.below(100) {
            0..=1 => {
                valid = false;
                None
            }
            2..=3 => {
                valid = false;
                Some(CString::new("").unwrap())
            }
            4..=6 => Some(CString::new("%s%d%n %% name").unwrap()),
            _ => Some(CString::new(format!("fuzz{}", self.rng.below(1000))).unwrap()),
        };
        let guid: Option<CString> = match self.rng.below(100) {
            0..=4 => {
                valid = false;
                Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap())
            }
            5 => {
                valid = false;
                None
            }
            6 => {
                valid = false;
                Some(CString::new("").unwrap())
            }
            _ => Some(self.models[m].guid.clone()),
        };
        // Model Exchange is refused only by models without it (the shadow models Co-Simulation;
        // the ME calls are tested in tests/model_exchange.rs).
        let has_me = self.models[m].iface.has_model_exchange();
        let kind = if self.rng.chance(0.03) {
            valid = false;
            let invalid: &[i32] = if has_me {
                &[2, -1]
            } else {
                &[MODEL_EXCHANGE, 2, -1]
            };
            self.rng.pick(invalid)
        } else {
            CO_SIMULATION
        };
        let with_cb = if self.rng.chance(0.02) {
            valid = false;
            false
        } else {
            true
        };
        let logging_on = self.rng.chance(0.08);
        let cb = callbacks(&self.log);
        let c = unsafe {
            (api().instantiate)(
                name.as_ref().map_or(null(), |n| n.as_ptr()),
                kind,
                guid.as_ref().map_or(null(), |g| g.as_ptr()),
                if self.rng.chance(0.5) {
                    null()
                } else {
                    c"file:///tmp".as_ptr()
                },
                if with_cb { &cb } else { null() },
                self.rng.below(2) as Boolean,
                logging_on as Boolean,
            )
        };
        self.trace.push(format!(
            "fmi2Instantiate(model {}, name {:?}, guid ok {:?}, type {kind}, callbacks {with_cb}, loggingOn {logging_on}) -> {c:?}",
            self.models[m].name(),
            name,
            guid.as_ref().map(|g| g.as_c_str() == self.models[m].guid.as_c_str()),
        ));
        if valid == c.is_null() {
            fail(
                self,
                format!(
                    "fmi2Instantiate returned {c:?}, expected {}",
                    if valid { "an instance" } else { "NULL" }
                ),
            );
        }
        if !valid && with_cb && self.log.errors() == 0 {
            // (errors are only counted for this sequence's collector; a prior error may exist)
        }
        if !c.is_null() && logging_on {
            // loggingOn enables every category.
            self.log_enabled = [true; 5];
        }
        (c, (!c.is_null()).then_some(m))
    }

    // ---------------------------------------------------------- one call

    fn step(&mut self) {
        let op = self.choose_op();
        let api = api();
        let errors_before = self.log.errors();
        match op {
            Op::GetTypesPlatform => {
                let p = unsafe { CStr::from_ptr((api.get_types_platform)()) };
                self.trace.push("fmi2GetTypesPlatform".into());
                if p.to_bytes() != b"default" {
                    fail(self, format!("fmi2GetTypesPlatform = {p:?}"));
                }
            }
            Op::GetVersion => {
                let p = unsafe { CStr::from_ptr((api.get_version)()) };
                self.trace.push("fmi2GetVersion".into());
                if p.to_bytes() != b"2.0" {
                    fail(self, format!("fmi2GetVersion = {p:?}"));
                }
            }
            Op::Instantiate => {
                let had = !self.c.is_null();
                let saved_log = self.log_enabled;
                let (c, m) = self.instantiate();
                if had {
                    // A second instance next to the current one: free it right away.
                    self.log_enabled = saved_log;
                    unsafe { (api.free_instance)(c) };
                } else if let Some(m) = m {
                    self.c = c;
                    self.model = m;
                    self.sh = Some(Shadow::new(m));
                }
            }
            Op::FreeInstance => {
                let (c, live) = self.component();
                self.trace.push(format!("fmi2FreeInstance(live {live})"));
                if live {
                    self.free_slots();
                    self.c = null_mut();
                    self.sh = None;
                    self.log_enabled = [true, true, true, true, false];
                }
                unsafe { (api.free_instance)(c) };
            }
            _ => self.instance_call(op, errors_before),
        }
    }

    fn instance_call(&mut self, op: Op, errors_before: usize) {
        let api = api();
        let (c, live) = self.component();
        let legal = live && (allowed(op) & self.sh.as_ref().unwrap().state) != 0;
        let info = self.info();
        let lines_before = self.log.lines.lock().unwrap().len();
        let enabled_before = self.log_enabled;
        // `valid`: the arguments are valid (only meaningful if legal). `ok`: statuses accepted
        // for a legal call with valid arguments.
        let mut valid = true;
        let mut ok: Vec<Status> = vec![OK];
        let desc: String;
        let got: Status;
        // Deferred shadow updates on fmi2OK.
        enum After {
            Nothing,
            SetState(u32),
            Setup(f64, Option<f64>),
            Reset,
            Exit,
            Taint {
                tainted: bool,
                wild: bool,
                max_internal_step: Option<f64>,
                control_period: Option<f64>,
                reals: Vec<(Vr, f64)>,
            },
            SlotFrom(usize, Shadow),
            SlotFree(usize),
            Restore(Shadow),
            Blob(Vec<u8>),
            Step(f64),
        }
        let mut after = After::Nothing;
        // After a set of tunable parameters: the values fmi2GetReal/fmi2GetBoolean must then
        // return for these value references (the written ones, or the previous ones if refused).
        let mut verify: Option<(BaseType, Vec<Vr>, Vec<f64>)> = None;
        let stepping = self.sh.as_ref().is_some_and(|s| s.state == STEP_COMPLETE);
        match op {
            Op::SetDebugLogging => {
                let on = self.rng.chance(0.5);
                let n = self.rng.below(4);
                let mut owned: Vec<CString> = Vec::new();
                let mut ptrs: Vec<*const c_char> = Vec::new();
                let mut indices = Vec::new();
                let mut unknown_seen = false;
                let mut null_seen = false;
                for _ in 0..n {
                    match self.rng.below(10) {
                        0 => {
                            ptrs.push(null());
                            null_seen = true;
                        }
                        1 => {
                            owned.push(CString::new("logNoSuchThing").unwrap());
                            ptrs.push(owned.last().unwrap().as_ptr());
                            unknown_seen = true;
                        }
                        _ => {
                            let k = self.rng.below(LOG_CATEGORIES.len());
                            owned.push(CString::new(LOG_CATEGORIES[k]).unwrap());
                            ptrs.push(owned.last().unwrap().as_ptr());
                            indices.push(k);
                        }
                    }
                }
                let null_array = n > 0 && self.rng.chance(0.05);
                desc = format!("fmi2SetDebugLogging(on {on}, {n} categories, null array {null_array}, unknown {unknown_seen}, null name {null_seen})");
                got = unsafe {
                    (api.set_debug_logging)(
                        c,
                        on as Boolean,
                        n,
                        if null_array { null() } else { ptrs.as_ptr() },
                    )
                };
                if null_array || null_seen || unknown_seen {
                    // Refused as a whole: no category changes, not even the names before the
                    // bad one (checked by the log-line filter check below).
                    valid = false;
                } else {
                    if n == 0 {
                        indices = vec![5];
                    }
                    if legal {
                        self.apply_logging(on, &indices);
                    }
                }
                drop(owned);
            }
            Op::SetupExperiment => {
                let tol_def = self.rng.chance(0.4);
                let tol = self.rng.pick(&[
                    1e-6,
                    1e-4,
                    1e-6,
                    1e-4,
                    1e-8,
                    0.0,
                    -1.0,
                    f64::NAN,
                    f64::INFINITY,
                ]);
                let start = if self.rng.chance(0.7) {
                    0.0
                } else {
                    self.rng
                        .pick(&[1.5, -2.0, 1e3, f64::NAN, f64::INFINITY, -0.25])
                };
                let stop_def = self.rng.chance(0.3);
                let stop = self.rng.pick(&[
                    start + 0.05,
                    start + 10.0,
                    start + 10.0,
                    start + 0.2,
                    start,
                    start - 1.0,
                    f64::NAN,
                    f64::INFINITY,
                    0.02,
                ]);
                desc = format!("fmi2SetupExperiment(tol {tol_def}/{tol}, start {start}, stop {stop_def}/{stop})");
                got = unsafe {
                    (api.setup_experiment)(
                        c,
                        tol_def as Boolean,
                        tol,
                        start,
                        stop_def as Boolean,
                        stop,
                    )
                };
                if !start.is_finite()
                    || (stop_def && !(stop.is_finite() && stop >= start))
                    || (tol_def && !(tol.is_finite() && tol > 0.0))
                {
                    valid = false;
                }
                after = After::Setup(start, stop_def.then_some(stop));
            }
            Op::EnterInit => {
                desc = "fmi2EnterInitializationMode".into();
                got = unsafe { (api.enter_initialization_mode)(c) };
                after = After::SetState(INIT);
            }
            Op::ExitInit => {
                desc = "fmi2ExitInitializationMode".into();
                got = unsafe { (api.exit_initialization_mode)(c) };
                if self.sh.as_ref().is_some_and(|s| s.tainted) {
                    ok = vec![OK, ERROR];
                }
                after = After::Exit;
            }
            Op::Terminate => {
                desc = "fmi2Terminate".into();
                got = unsafe { (api.terminate)(c) };
                after = After::SetState(TERMINATED_ST);
            }
            Op::Reset => {
                desc = "fmi2Reset".into();
                got = unsafe { (api.reset)(c) };
                after = After::Reset;
            }
            Op::GetReal | Op::GetInteger | Op::GetBoolean | Op::GetString => {
                let base = match op {
                    Op::GetInteger => BaseType::Integer,
                    Op::GetBoolean => BaseType::Boolean,
                    _ => BaseType::Real,
                };
                let prefer = if base == BaseType::Real {
                    info.real_outputs.clone()
                } else {
                    Vec::new()
                };
                let (vrs, known) = self.vrs(base, &prefer);
                let n = vrs.len();
                let null_vr = n > 0 && self.rng.chance(0.03);
                let null_val = n > 0 && self.rng.chance(0.03);
                let mut reals = vec![0.0f64; n];
                let mut ints = vec![0i32; n];
                let mut strs = vec![null::<c_char>(); n];
                let vp = if null_vr { null() } else { vrs.as_ptr() };
                got = unsafe {
                    match op {
                        Op::GetReal => (api.get_real)(
                            c,
                            vp,
                            n,
                            if null_val {
                                null_mut()
                            } else {
                                reals.as_mut_ptr()
                            },
                        ),
                        Op::GetInteger => (api.get_integer)(
                            c,
                            vp,
                            n,
                            if null_val {
                                null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        Op::GetBoolean => (api.get_boolean)(
                            c,
                            vp,
                            n,
                            if null_val {
                                null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        _ => (api.get_string)(
                            c,
                            vp,
                            n,
                            if null_val {
                                null_mut()
                            } else {
                                strs.as_mut_ptr()
                            },
                        ),
                    }
                };
                desc = format!("{op:?}({vrs:?}, null vr {null_vr}, null value {null_val})");
                valid = !(null_vr || null_val || !known || (op == Op::GetString && n > 0));
                if got == OK && op == Op::GetReal && legal {
                    // Inputs and parameters hold what the shadow says was last written.
                    let sh = self.sh.as_ref().unwrap();
                    for (&vr, &x) in vrs.iter().zip(&reals) {
                        let settable = info.variable(BaseType::Real, vr).is_some_and(|v| {
                            matches!(v.causality, Causality::Input | Causality::Parameter)
                        });
                        let want = sh.real(info, vr);
                        if settable && x.to_bits() != want.to_bits() {
                            fail(
                                self,
                                format!("fmi2GetReal: value reference {vr} = {x}, the shadow has {want}"),
                            );
                        }
                    }
                }
                if got == OK && op == Op::GetBoolean && ints.iter().any(|&b| b != 0 && b != 1) {
                    fail(
                        self,
                        format!("fmi2GetBoolean returned non-0/1 values {ints:?}"),
                    );
                }
            }
            Op::SetReal | Op::SetInteger | Op::SetBoolean | Op::SetString => {
                let base = match op {
                    Op::SetInteger => BaseType::Integer,
                    Op::SetBoolean => BaseType::Boolean,
                    _ => BaseType::Real,
                };
                let prefer: Vec<Vr> = match base {
                    BaseType::Real if stepping => info
                        .real_inputs
                        .iter()
                        .chain(&info.real_params)
                        .copied()
                        .filter(|&vr| info.settable(BaseType::Real, vr, true))
                        .collect(),
                    BaseType::Real => info
                        .real_inputs
                        .iter()
                        .chain(&info.real_params)
                        .copied()
                        .collect(),
                    BaseType::Integer => info.integer_params.clone(),
                    BaseType::Boolean => info.boolean_params.clone(),
                };
                let (vrs, known) = self.vrs(base, &prefer);
                let n = vrs.len();
                let null_vr = n > 0 && self.rng.chance(0.03);
                let null_val = n > 0 && self.rng.chance(0.03);
                valid = !null_vr && !null_val && known;
                let mut tainted = false;
                let mut wild = false;
                let mut max_internal_step = None;
                let mut control_period = None;
                let mut written: Vec<(Vr, f64)> = Vec::new();
                for &vr in &vrs {
                    if !info.settable(base, vr, stepping) {
                        valid = false;
                    }
                }
                // Between steps a set touching a (tunable) parameter makes the model re-validate
                // all parameters; if it refuses, the call is an fmi2Error that writes nothing.
                let tuning = stepping
                    && vrs.iter().any(|&vr| {
                        info.variable(base, vr)
                            .is_some_and(|v| v.causality == Causality::Parameter)
                    });
                let vp = if null_vr { null() } else { vrs.as_ptr() };
                match op {
                    Op::SetReal => {
                        let vals: Vec<f64> = vrs.iter().map(|&vr| self.real_value(vr)).collect();
                        for (&vr, &v) in vrs.iter().zip(&vals) {
                            if !v.is_finite() {
                                valid = false;
                            }
                            if let Some(var) = info.variable(BaseType::Real, vr) {
                                match var.name.as_str() {
                                    "maxInternalStep" => max_internal_step = Some(v),
                                    "controlPeriod" => control_period = Some(v),
                                    _ => {}
                                }
                                if var.causality == Causality::Parameter
                                    && v.to_bits() != var.start.unwrap_or(0.0).to_bits()
                                {
                                    tainted = true;
                                }
                                if var.causality == Causality::Input && v.abs() > 10.0 {
                                    wild = true;
                                }
                            }
                        }
                        written = vrs.iter().copied().zip(vals.iter().copied()).collect();
                        if legal && valid && tuning {
                            let sh = self.sh.as_ref().unwrap();
                            let value = |name: &str| {
                                let vr = info.iface.by_name(name).unwrap().value_reference;
                                // the last write of this call wins
                                written
                                    .iter()
                                    .rev()
                                    .find(|w| w.0 == vr)
                                    .map_or_else(|| sh.real(info, vr), |w| w.1)
                            };
                            let refused = tuning_refused(info.iface, value);
                            ok = vec![if refused { ERROR } else { OK }];
                            let expect = vrs
                                .iter()
                                .map(|&vr| {
                                    if refused {
                                        sh.real(info, vr)
                                    } else {
                                        written.iter().rev().find(|w| w.0 == vr).unwrap().1
                                    }
                                })
                                .collect();
                            verify = Some((BaseType::Real, vrs.clone(), expect));
                        }
                        desc = format!("fmi2SetReal({vrs:?}, {vals:?}, null vr {null_vr}, null value {null_val})");
                        got = unsafe {
                            (api.set_real)(c, vp, n, if null_val { null() } else { vals.as_ptr() })
                        };
                    }
                    Op::SetInteger => {
                        let vals: Vec<i32> = vrs
                            .iter()
                            .map(|&vr| match info.enum_items(vr) {
                                Some(k) if self.rng.chance(0.92) => self.rng.range(1, k) as i32,
                                Some(k) => {
                                    self.rng.pick(&[0, k as i32 + 1, -3, i32::MAX, i32::MIN])
                                }
                                None => self.rng.pick(&[0, 1, -1, i32::MAX, i32::MIN, 7]),
                            })
                            .collect();
                        for (&vr, &v) in vrs.iter().zip(&vals) {
                            if let Some(k) = info.enum_items(vr) {
                                if v < 1 || v as i64 > k as i64 {
                                    valid = false;
                                }
                            } else if info.variable(BaseType::Integer, vr).is_some_and(|var| {
                                var.causality == Causality::Parameter && Some(v as f64) != var.start
                            }) {
                                // a plain Integer parameter off its start value may be outside
                                // its declared range: fmi2ExitInitializationMode may refuse it
                                tainted = true;
                            }
                        }
                        desc = format!("fmi2SetInteger({vrs:?}, {vals:?}, null vr {null_vr}, null value {null_val})");
                        got = unsafe {
                            (api.set_integer)(
                                c,
                                vp,
                                n,
                                if null_val { null() } else { vals.as_ptr() },
                            )
                        };
                    }
                    Op::SetBoolean => {
                        let vals: Vec<i32> = vrs
                            .iter()
                            .map(|_| self.rng.pick(&[0, 1, 1, 0, 2, -1]))
                            .collect();
                        if legal && valid && tuning {
                            // No rule involves a Boolean, and the Real parameters in use were
                            // validated already: always accepted.
                            let expect = vrs
                                .iter()
                                .map(|&vr| {
                                    let k = vrs.iter().rposition(|&x| x == vr).unwrap();
                                    (vals[k] != 0) as i32 as f64
                                })
                                .collect();
                            verify = Some((BaseType::Boolean, vrs.clone(), expect));
                        }
                        desc = format!("fmi2SetBoolean({vrs:?}, {vals:?}, null vr {null_vr}, null value {null_val})");
                        got = unsafe {
                            (api.set_boolean)(
                                c,
                                vp,
                                n,
                                if null_val { null() } else { vals.as_ptr() },
                            )
                        };
                    }
                    _ => {
                        let s = c"text";
                        let vals: Vec<*const c_char> = vrs.iter().map(|_| s.as_ptr()).collect();
                        if n > 0 {
                            valid = false; // no String variables
                        }
                        desc = format!(
                            "fmi2SetString({vrs:?}, null vr {null_vr}, null value {null_val})"
                        );
                        got = unsafe {
                            (api.set_string)(
                                c,
                                vp,
                                n,
                                if null_val { null() } else { vals.as_ptr() },
                            )
                        };
                    }
                }
                after = After::Taint {
                    tainted,
                    wild,
                    max_internal_step,
                    control_period,
                    reals: written,
                };
            }
            Op::GetFmuState => {
                let r = self.rng.below(10);
                if r == 0 {
                    desc = "fmi2GetFMUstate(NULL)".into();
                    got = unsafe { (api.get_fmu_state)(c, null_mut()) };
                    valid = false;
                } else if r == 1 {
                    let junk = self.junk_ptr();
                    let mut tmp = junk;
                    desc = "fmi2GetFMUstate(&junk)".into();
                    got = unsafe { (api.get_fmu_state)(c, &mut tmp) };
                    valid = false;
                    if tmp != junk {
                        fail(self, "fmi2GetFMUstate overwrote a junk *FMUstate".into());
                    }
                } else {
                    let i = self.rng.below(N_SLOTS);
                    let before = self.slots[i];
                    desc = format!("fmi2GetFMUstate(slot {i} = {before:?})");
                    got = unsafe { (api.get_fmu_state)(c, &mut self.slots[i]) };
                    if got == OK {
                        if self.slots[i].is_null() || (!before.is_null() && before != self.slots[i])
                        {
                            fail(
                                self,
                                format!("fmi2GetFMUstate slot {before:?} -> {:?}", self.slots[i]),
                            );
                        }
                        after = After::SlotFrom(i, self.sh.clone().unwrap());
                    } else if self.slots[i] != before {
                        fail(self, "a failed fmi2GetFMUstate changed *FMUstate".into());
                    }
                }
            }
            Op::SetFmuState => {
                let r = self.rng.below(10);
                let (p, snap) = if r == 0 {
                    (null_mut(), None)
                } else if r == 1 {
                    (self.junk_ptr(), None)
                } else {
                    let i = self.rng.below(N_SLOTS);
                    (self.slots[i], self.slot_shadow[i].clone())
                };
                desc = format!("fmi2SetFMUstate({p:?}, valid {})", snap.is_some());
                got = unsafe { (api.set_fmu_state)(c, p) };
                match snap {
                    Some(s) => after = After::Restore(s),
                    None => valid = false,
                }
            }
            Op::FreeFmuState => {
                let r = self.rng.below(10);
                if r == 0 {
                    desc = "fmi2FreeFMUstate(NULL)".into();
                    got = unsafe { (api.free_fmu_state)(c, null_mut()) };
                    valid = false;
                } else if r == 1 {
                    let mut tmp = self.junk_ptr();
                    desc = "fmi2FreeFMUstate(&junk)".into();
                    got = unsafe { (api.free_fmu_state)(c, &mut tmp) };
                    valid = false;
                } else {
                    let i = self.rng.below(N_SLOTS);
                    desc = format!("fmi2FreeFMUstate(slot {i} = {:?})", self.slots[i]);
                    got = unsafe { (api.free_fmu_state)(c, &mut self.slots[i]) };
                    if got == OK {
                        if !self.slots[i].is_null() {
                            fail(self, "fmi2FreeFMUstate did not null *FMUstate".into());
                        }
                        after = After::SlotFree(i);
                    }
                }
            }
            Op::SerializedSize | Op::Serialize => {
                let r = self.rng.below(10);
                let (p, slot_shadow) = if r == 0 {
                    (null_mut(), None)
                } else if r == 1 {
                    (self.junk_ptr(), None)
                } else {
                    let i = self.rng.below(N_SLOTS);
                    (self.slots[i], self.slot_shadow[i].clone())
                };
                let good = slot_shadow.is_some();
                valid = good;
                let need = self.ser_size[self.model];
                if op == Op::SerializedSize {
                    let null_size = self.rng.chance(0.05);
                    let mut size = usize::MAX;
                    desc = format!("fmi2SerializedFMUstateSize({p:?}, null size {null_size})");
                    got = unsafe {
                        (api.serialized_fmu_state_size)(
                            c,
                            p,
                            if null_size { null_mut() } else { &mut size },
                        )
                    };
                    valid &= !null_size;
                    if got == OK && size != need {
                        fail(
                            self,
                            format!("fmi2SerializedFMUstateSize = {size}, expected {need}"),
                        );
                    }
                } else {
                    let (cap, null_buf) = match self.rng.below(10) {
                        0 => (need.saturating_sub(1 + self.rng.below(need)), false),
                        1 => (need, true),
                        2 => (need + 17, false),
                        _ => (need, false),
                    };
                    let mut buf = vec![0u8; cap.max(1)];
                    desc =
                        format!("fmi2SerializeFMUstate({p:?}, size {cap}, null buffer {null_buf})");
                    got = unsafe {
                        (api.serialize_fmu_state)(
                            c,
                            p,
                            if null_buf {
                                null_mut()
                            } else {
                                buf.as_mut_ptr() as *mut c_char
                            },
                            cap,
                        )
                    };
                    valid &= !null_buf && cap >= need;
                    if got == OK && valid {
                        buf.truncate(need);
                        after = After::Blob(buf);
                    }
                    // the shadow of the serialized state is that of its slot
                    if let (After::Blob(b), Some(s)) = (&after, slot_shadow) {
                        let b = b.clone();
                        if self.blobs.len() >= MAX_BLOBS {
                            let k = self.rng.below(MAX_BLOBS);
                            self.blobs.swap_remove(k);
                        }
                        self.blobs.push(Blob {
                            bytes: b,
                            shadow: s,
                        });
                        after = After::Nothing;
                    }
                }
            }
            Op::DeSerialize => {
                let null_state = self.rng.chance(0.05);
                let i = self.rng.below(N_SLOTS);
                let mut bytes: Vec<u8>;
                let mut snap: Option<Shadow> = None;
                let mut null_bytes = false;
                let what;
                match self.rng.below(10) {
                    0..=3 if !self.blobs.is_empty() => {
                        let k = self.rng.below(self.blobs.len());
                        bytes = self.blobs[k].bytes.clone();
                        if self.blobs[k].shadow.model == self.model {
                            snap = Some(self.blobs[k].shadow.clone());
                        }
                        what = "blob";
                    }
                    4 if !self.blobs.is_empty() => {
                        let k = self.rng.below(self.blobs.len());
                        bytes = self.blobs[k].bytes.clone();
                        let j = self.rng.below(bytes.len());
                        bytes[j] ^= 1 << self.rng.below(8);
                        what = "flipped blob";
                    }
                    5 if !self.blobs.is_empty() => {
                        let k = self.rng.below(self.blobs.len());
                        bytes = self.blobs[k].bytes.clone();
                        bytes.truncate(self.rng.below(bytes.len()));
                        what = "truncated blob";
                    }
                    6 => {
                        let m = self.rng.below(self.foreign.len());
                        bytes = self.foreign[m].clone();
                        what = "model-start blob";
                        if m == self.model {
                            // a state of this model saved right after instantiation
                            snap = Some(Shadow::new(m));
                        }
                    }
                    7 => {
                        bytes = (0..self.rng.below(400))
                            .map(|_| self.rng.next() as u8)
                            .collect();
                        what = "random bytes";
                    }
                    8 => {
                        bytes = vec![0u8; 16];
                        null_bytes = true;
                        what = "null bytes";
                    }
                    _ => {
                        bytes = Vec::new();
                        what = "empty";
                    }
                }
                let before = self.slots[i];
                desc = format!("fmi2DeSerializeFMUstate({what}, {} bytes, slot {i} = {before:?}, null state {null_state})", bytes.len());
                got = unsafe {
                    (api.deserialize_fmu_state)(
                        c,
                        if null_bytes {
                            null()
                        } else {
                            bytes.as_ptr() as *const c_char
                        },
                        bytes.len(),
                        if null_state {
                            null_mut()
                        } else {
                            &mut self.slots[i]
                        },
                    )
                };
                valid = !null_state && snap.is_some();
                if got == OK && valid {
                    if self.slots[i].is_null() || (!before.is_null() && before != self.slots[i]) {
                        fail(
                            self,
                            format!(
                                "fmi2DeSerializeFMUstate slot {before:?} -> {:?}",
                                self.slots[i]
                            ),
                        );
                    }
                    after = After::SlotFrom(i, snap.unwrap());
                } else if self.slots[i] != before {
                    fail(
                        self,
                        "a failed fmi2DeSerializeFMUstate changed *FMUstate".into(),
                    );
                }
            }
            Op::GetDirectionalDerivative
            | Op::SetRealInputDerivatives
            | Op::GetRealOutputDerivatives => {
                let vr = [0u32, 1, u32::MAX];
                let order = [1i32, 2, 0];
                let dv = [1.0, f64::NAN, 0.0];
                let mut out = [0.0f64; 3];
                let n = self.rng.below(4);
                let nul = self.rng.chance(0.3);
                let vp = if nul { null() } else { vr.as_ptr() };
                got = unsafe {
                    match op {
                        Op::GetDirectionalDerivative => (api.get_directional_derivative)(
                            c,
                            vp,
                            n,
                            vp,
                            n,
                            if nul { null() } else { dv.as_ptr() },
                            if nul { null_mut() } else { out.as_mut_ptr() },
                        ),
                        Op::SetRealInputDerivatives => (api.set_real_input_derivatives)(
                            c,
                            vp,
                            n,
                            if nul { null() } else { order.as_ptr() },
                            dv.as_ptr(),
                        ),
                        _ => (api.get_real_output_derivatives)(
                            c,
                            vp,
                            n,
                            order.as_ptr(),
                            if nul { null_mut() } else { out.as_mut_ptr() },
                        ),
                    }
                };
                desc = format!("{op:?}(n {n}, null {nul})");
                valid = false; // not supported: always fmi2Error
            }
            Op::DoStep => {
                let sh = self.sh.clone().unwrap_or_else(|| Shadow::new(self.model));
                let t = if self.rng.chance(0.9) {
                    sh.time
                } else {
                    self.rng.pick(&[
                        sh.time + 0.5,
                        sh.time - 1.0,
                        sh.time + 1e-3,
                        f64::NAN,
                        f64::INFINITY,
                        -sh.time - 1.0,
                    ])
                };
                let (h, huge) = match self.rng.below(100) {
                    0..=64 => ((1 + self.rng.below(100)) as f64 * 1e-4, false),
                    65..=74 => (self.rng.unit() * 0.01 + 1e-9, false),
                    75..=77 => (self.rng.pick(&[0.02, 0.05, 0.1]), false),
                    78..=81 => (self.rng.pick(&[0.0, -0.0]), false),
                    82..=85 => (self.rng.pick(&[-1e-3, -1.0, -1e300]), false),
                    86..=89 => (
                        self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
                        false,
                    ),
                    _ => (self.rng.pick(&[1e4, 1e8, 1e12, 1e300, f64::MAX]), true),
                };
                let no_set = self.rng.below(3) as Boolean;
                desc = format!(
                    "fmi2DoStep(t {t:e}, h {h:e}) [shadow t {:e}, stop {:?}]",
                    sh.time, sh.stop
                );
                got = unsafe { (api.do_step)(c, t, h, no_set) };
                let tol = 1e-8 * sh.time.abs().max(1.0);
                let past_stop = sh
                    .stop
                    .is_some_and(|stop| t + h > stop + 1e-8 * stop.abs().max(1.0));
                if !t.is_finite()
                    || !h.is_finite()
                    || h <= 0.0
                    || (t - sh.time).abs() > tol
                    || past_stop
                {
                    valid = false;
                } else if self.step_refused(&sh, h) {
                    ok = vec![ERROR];
                } else if huge {
                    ok = vec![OK, DISCARD, ERROR];
                } else if sh.tainted || sh.wild {
                    ok = vec![OK, DISCARD];
                }
                after = After::Step(t + h);
            }
            Op::CancelStep => {
                desc = "fmi2CancelStep".into();
                got = unsafe { (api.cancel_step)(c) };
            }
            Op::GetStatus
            | Op::GetRealStatus
            | Op::GetIntegerStatus
            | Op::GetBooleanStatus
            | Op::GetStringStatus => {
                let kind: c_int = if self.rng.chance(0.9) {
                    self.rng.below(4) as c_int
                } else {
                    self.rng.pick(&[-1, 4, 99])
                };
                let null_val = self.rng.chance(0.05);
                let mut sv: Status = -7;
                let mut rv = f64::NAN;
                let mut iv: i32 = -7;
                let mut strv: *const c_char = null();
                got = unsafe {
                    match op {
                        Op::GetStatus => {
                            (api.get_status)(c, kind, if null_val { null_mut() } else { &mut sv })
                        }
                        Op::GetRealStatus => (api.get_real_status)(
                            c,
                            kind,
                            if null_val { null_mut() } else { &mut rv },
                        ),
                        Op::GetIntegerStatus => (api.get_integer_status)(
                            c,
                            kind,
                            if null_val { null_mut() } else { &mut iv },
                        ),
                        Op::GetBooleanStatus => (api.get_boolean_status)(
                            c,
                            kind,
                            if null_val { null_mut() } else { &mut iv },
                        ),
                        _ => (api.get_string_status)(
                            c,
                            kind,
                            if null_val { null_mut() } else { &mut strv },
                        ),
                    }
                };
                desc = format!("{op:?}(kind {kind}, null value {null_val})");
                valid = !null_val;
                let available = matches!(
                    (op, kind),
                    (Op::GetStatus, DO_STEP_STATUS)
                        | (Op::GetRealStatus, LAST_SUCCESSFUL_TIME)
                        | (Op::GetBooleanStatus, TERMINATED)
                );
                if !available {
                    ok = vec![DISCARD];
                }
                if got == OK && legal {
                    let sh = self.sh.as_ref().unwrap();
                    let failed = sh.state == STEP_FAILED;
                    match op {
                        Op::GetStatus if sv != if failed { DISCARD } else { OK } => fail(
                            self,
                            format!("fmi2GetStatus(fmi2DoStepStatus) = {}", status_name(sv)),
                        ),
                        Op::GetBooleanStatus if iv != failed as i32 => {
                            fail(self, format!("fmi2GetBooleanStatus(fmi2Terminated) = {iv}"))
                        }
                        Op::GetRealStatus => {
                            if let Some(last) = sh.last_ok {
                                if rv.to_bits() != last.to_bits() {
                                    fail(self, format!("fmi2GetRealStatus(fmi2LastSuccessfulTime) = {rv}, expected {last}"));
                                }
                            }
                        }
                        _ => {}
                    }
                }
            }
            Op::GetTypesPlatform | Op::GetVersion | Op::Instantiate | Op::FreeInstance => {
                unreachable!()
            }
        }
        self.trace.push(format!(
            "{desc} -> {} (legal {legal}, valid args {valid})",
            status_name(got)
        ));
        self.check_log_filter(live, lines_before, enabled_before);
        if !live {
            self.check(op, got, &[ERROR], false, errors_before);
            return;
        }
        self.coverage[op as usize][got.clamp(0, 5) as usize] += 1;
        let expect: Vec<Status> = if !legal || !valid { vec![ERROR] } else { ok };
        self.check(op, got, &expect, true, errors_before);
        if let Some((base, vrs, want)) = verify {
            self.tuning[(got == ERROR) as usize] += 1;
            self.verify_values(base, &vrs, &want);
        }
        if got == ERROR {
            self.enter_error();
            return;
        }
        if got == OK && matches!(after, After::Step(_)) {
            self.verify_finite_outputs();
        }
        let sh = self.sh.as_mut().unwrap();
        match after {
            After::Nothing => {}
            After::SetState(s) => sh.state = s,
            After::Setup(start, stop) => {
                sh.start = start;
                sh.time = start;
                sh.last_ok = Some(start);
                sh.stop = stop;
            }
            After::Reset => *sh = Shadow::new(sh.model),
            After::Exit => sh.state = STEP_COMPLETE,
            After::Taint {
                tainted,
                wild,
                max_internal_step,
                control_period,
                reals,
            } => {
                sh.reals.extend(reals);
                sh.tainted |= tainted;
                sh.wild |= wild;
                if max_internal_step.is_some() {
                    sh.max_internal_step = max_internal_step;
                }
                if control_period.is_some() {
                    sh.control_period = control_period;
                }
            }
            After::SlotFrom(i, s) => self.slot_shadow[i] = Some(s),
            After::SlotFree(i) => self.slot_shadow[i] = None,
            After::Restore(s) => *sh = s,
            After::Blob(_) => {}
            After::Step(end) => {
                if got == OK {
                    sh.time = end;
                    sh.last_ok = Some(end);
                } else if got == DISCARD {
                    sh.state = STEP_FAILED;
                    sh.last_ok = None;
                }
            }
        }
    }

    /// fmi2GetReal/fmi2GetBoolean (legal in every state after a set between steps, including
    /// the error state) return `want` for `vrs`.
    fn verify_values(&mut self, base: BaseType, vrs: &[Vr], want: &[f64]) {
        let api = api();
        let mut reals = vec![f64::NAN; vrs.len()];
        let mut bools = vec![-7i32; vrs.len()];
        let s = unsafe {
            if base == BaseType::Real {
                (api.get_real)(self.c, vrs.as_ptr(), vrs.len(), reals.as_mut_ptr())
            } else {
                (api.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), bools.as_mut_ptr())
            }
        };
        let got: Vec<f64> = if base == BaseType::Real {
            reals
        } else {
            bools.iter().map(|&b| b as f64).collect()
        };
        self.trace.push(format!(
            "  check {base:?} {vrs:?} = {got:?} -> {}",
            status_name(s)
        ));
        let same = got
            .iter()
            .zip(want)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        if s != OK || !same {
            fail(
                self,
                format!(
                    "after the set, {base:?} values {vrs:?} are {got:?} ({}), expected {want:?}",
                    status_name(s)
                ),
            );
        }
    }

    /// After a step that answered fmi2OK every Real output is finite: a diverging model must
    /// say fmi2Discard (issue 11), whatever inputs and parameters the sequence gave it.
    fn verify_finite_outputs(&mut self) {
        let vrs: Vec<Vr> = self
            .info()
            .iface
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.var_type.base() == BaseType::Real)
            .map(|v| v.value_reference)
            .collect();
        let mut reals = vec![0.0; vrs.len()];
        let s = unsafe { (api().get_real)(self.c, vrs.as_ptr(), vrs.len(), reals.as_mut_ptr()) };
        if let Some((vr, v)) = vrs.iter().zip(&reals).find(|(_, v)| !v.is_finite()) {
            fail(
                self,
                format!("fmi2DoStep returned fmi2OK but output vr {vr} = {v}"),
            );
        } else if s != OK {
            fail(
                self,
                format!(
                    "fmi2GetReal of the outputs after fmi2OK -> {}",
                    status_name(s)
                ),
            );
        }
    }

    /// The models refuse (fmi2Error, before integrating anything) a step that would need more
    /// than 1e6 internal plant steps of maxInternalStep (flexible_joint.rs check_substeps) or
    /// more than 1e6 controller samples of controlPeriod (flexible_joint_mrac.rs check_samples).
    /// Both parameters are fixed, so the values set before initialization are the ones in use.
    fn step_refused(&self, sh: &Shadow, h: f64) -> bool {
        let iface = self.info().iface;
        let value = |set: Option<f64>, name: &str| {
            iface
                .by_name(name)
                .map(|v| set.unwrap_or(v.start.unwrap_or(0.0)))
        };
        let substeps = value(sh.max_internal_step, "maxInternalStep").is_some_and(|m| {
            let n = (h / m * (1.0 - 1e-12)).ceil();
            m > 0.0 && n > 1e6
        });
        let samples =
            value(sh.control_period, "controlPeriod").is_some_and(|p| p > 0.0 && h / p > 1e6);
        // The controller FMU (qd is its input) takes one sample per controlPeriod and refuses a
        // step that would skip one (ts_fuzzy_mrac.rs).
        let controller = iface
            .by_name("qd")
            .is_some_and(|v| v.causality == Causality::Input);
        let skips = controller
            && value(sh.control_period, "controlPeriod").is_some_and(|p| h > p * (1.0 + 1e-9));
        substeps || samples || skips
    }

    fn apply_logging(&mut self, on: bool, indices: &[usize]) {
        for &k in indices {
            if k == 5 {
                self.log_enabled = [on; 5];
            } else {
                self.log_enabled[k] = on;
            }
        }
    }
}

fn env_u64(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.trim().parse().ok())
}

#[test]
fn random_call_sequences_follow_the_state_machine() {
    let seed = env_u64("MISUSE_SEED").unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos() as u64
    });
    let default = if cfg!(debug_assertions) {
        5_000
    } else {
        100_000
    };
    let count = env_u64("MISUSE_SEQUENCES").unwrap_or(default);
    let first = env_u64("MISUSE_FIRST").unwrap_or(0);
    let models = models();
    let mut coverage = [[0usize; 6]; 34];
    let mut tuning = [0usize; 2];
    eprintln!(
        "misuse: MISUSE_SEED={seed} MISUSE_SEQUENCES={count} MISUSE_FIRST={first} over {} models {:?}",
        models.len(),
        models.iter().map(|m| m.name()).collect::<Vec<_>>()
    );

    // Per model: a valid serialized state taken right after instantiation, and its size.
    let mut foreign = Vec::new();
    let mut ser_size = Vec::new();
    for m in &models {
        let f = Fmu::new(m, "probe", false);
        let mut s: FmuState = null_mut();
        assert_eq!(f.get_state(&mut s), OK);
        let b = f.serialize(s);
        f.free_state(&mut s);
        ser_size.push(b.len());
        foreign.push(b);
    }
    // Junk memory, never containing the instance handle's magic word.
    let mut junk_rng = Rng(seed ^ 0xdead_beef);
    let mut junk: Vec<u64> = (0..4096)
        .map(|_| {
            let w = junk_rng.next();
            if w == HANDLE_MAGIC {
                0
            } else {
                w
            }
        })
        .collect();

    // Watchdog: a hang inside the library must not hang CI silently.
    use std::sync::atomic::{AtomicU64, Ordering};
    static CURRENT: AtomicU64 = AtomicU64::new(u64::MAX);
    static TICKS: AtomicU64 = AtomicU64::new(0);
    std::thread::spawn(move || {
        let mut last = (u64::MAX, 0u64);
        let mut stuck = 0;
        loop {
            std::thread::sleep(std::time::Duration::from_secs(1));
            let now = (
                CURRENT.load(Ordering::Relaxed),
                TICKS.load(Ordering::Relaxed),
            );
            stuck = if now == last && now.0 != u64::MAX {
                stuck + 1
            } else {
                0
            };
            last = now;
            if stuck >= 20 {
                eprintln!(
                    "misuse WATCHDOG: sequence {} has not finished in 20 s (a call hangs). Replay: MISUSE_SEED={seed} MISUSE_FIRST={} MISUSE_SEQUENCES=1",
                    now.0, now.0
                );
                std::process::abort();
            }
        }
    });
    let t0 = std::time::Instant::now();
    let mut calls = 0usize;
    let mut statuses = [0usize; 6];
    for index in first..first + count {
        CURRENT.store(index, Ordering::Relaxed);
        TICKS.fetch_add(1, Ordering::Relaxed);
        let mut rng = Rng(seed ^ index.wrapping_mul(0xa076_1d64_78bd_642f));
        rng.next();
        let log = Collector::new();
        let mut w = World {
            rng,
            models: &models,
            foreign: &foreign,
            ser_size: &ser_size,
            junk: &mut junk,
            log,
            c: null_mut(),
            sh: None,
            log_enabled: [true, true, true, true, false],
            slots: [null_mut(); N_SLOTS],
            slot_shadow: [None, None, None],
            blobs: Vec::new(),
            trace: vec![format!("sequence {index} of MISUSE_SEED={seed}")],
            coverage: &mut coverage,
            tuning: &mut tuning,
            model: 0,
        };
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let (c, m) = w.instantiate();
            if let Some(m) = m {
                w.c = c;
                w.model = m;
                w.sh = Some(Shadow::new(m));
            }
            let n = w.rng.range(5, 30);
            for _ in 0..n {
                w.step();
            }
            if !w.c.is_null() {
                w.free_slots();
                unsafe { (api().free_instance)(w.c) };
                w.c = null_mut();
            }
            w.trace.len()
        }));
        match run {
            Ok(n) => calls += n,
            Err(e) => {
                let msg = e
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                panic!(
                    "misuse sequence {index} failed (replay: MISUSE_SEED={seed} MISUSE_FIRST={index} MISUSE_SEQUENCES=1):\n{msg}"
                );
            }
        }
        for l in w.log.lines() {
            assert_eq!(l.format, "%s", "logger format {:?}", l.format);
            if (0..6).contains(&l.status) {
                statuses[l.status as usize] += 1;
            }
        }
    }
    CURRENT.store(u64::MAX, Ordering::Relaxed);
    eprintln!("misuse: returns per function [OK, Warning, Discard, Error, Fatal, Pending]:");
    for op in ALL_OPS {
        let c = coverage[op as usize];
        if c.iter().sum::<usize>() > 0 {
            eprintln!("  {op:?}: {c:?}");
        }
    }
    eprintln!(
        "misuse: sets of tunable parameters between steps: {} accepted, {} refused",
        tuning[0], tuning[1]
    );
    assert!(
        count < 1000 || (tuning[0] > 0 && tuning[1] > 0),
        "the fuzzer never had a tunable parameter set accepted and refused: {tuning:?}"
    );
    for (op, st) in [
        (Op::DoStep, OK),
        (Op::ExitInit, OK),
        (Op::SetFmuState, OK),
        (Op::DeSerialize, OK),
        (Op::Serialize, OK),
    ] {
        assert!(
            count < 1000 || coverage[op as usize][st as usize] > 0,
            "the fuzzer never reached {op:?} -> {}: the generator is broken",
            status_name(st)
        );
    }
    eprintln!(
        "misuse: {count} sequences, {calls} calls in {:.2} s; log lines by status {statuses:?}",
        t0.elapsed().as_secs_f64()
    );
}

#[test]
fn random_model_exchange_sequences_follow_the_state_machine() {
    let seed = env_u64("MISUSE_SEED").unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos() as u64
    });
    let default = if cfg!(debug_assertions) {
        5_000
    } else {
        100_000
    };
    let count = env_u64("MISUSE_ME_SEQUENCES").unwrap_or(default) as usize;
    eprintln!("misuse (Model Exchange): MISUSE_SEED={seed} MISUSE_ME_SEQUENCES={count}");
    model_exchange::random_model_exchange_sequences(seed, count);
}
