//! Support for the libFuzzer targets: the 34 FMI 2.0 functions declared by their C names (the
//! symbols come from the `tsfuzzy_fmu` rlib linked into each target, so no internal module path
//! is used), the models read from the committed `modelDescription/*.xml` (GUID and variables),
//! a logger callback, and the serialized-state framing (length field and FNV-1a checksum) that
//! the checksum-fixing mode rewrites so mutations reach the body.
//!
//! Only the C ABI is exercised: what a master can do, the fuzzer does.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::sync::atomic::{AtomicUsize, Ordering};

// Link the library: its `#[no_mangle] extern "C"` functions satisfy the declarations below.
use tsfuzzy_fmu as _;

pub mod fmi3;

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Vr = c_uint;
pub type Status = c_int;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

/// The logger as the library calls it: format "%s" and one `const char*` vararg, which on
/// x86_64 SysV travels exactly like a sixth pointer argument.
pub type LoggerFn = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

extern "C" {
    pub fn fmi2GetTypesPlatform() -> *const c_char;
    pub fn fmi2GetVersion() -> *const c_char;
    pub fn fmi2SetDebugLogging(
        c: Component,
        on: c_int,
        n: usize,
        cats: *const *const c_char,
    ) -> Status;
    pub fn fmi2Instantiate(
        name: *const c_char,
        kind: c_int,
        guid: *const c_char,
        resources: *const c_char,
        functions: *const CallbackFunctions,
        visible: c_int,
        logging_on: c_int,
    ) -> Component;
    pub fn fmi2FreeInstance(c: Component);
    pub fn fmi2SetupExperiment(
        c: Component,
        tol_def: c_int,
        tol: f64,
        start: f64,
        stop_def: c_int,
        stop: f64,
    ) -> Status;
    pub fn fmi2EnterInitializationMode(c: Component) -> Status;
    pub fn fmi2ExitInitializationMode(c: Component) -> Status;
    pub fn fmi2Terminate(c: Component) -> Status;
    pub fn fmi2Reset(c: Component) -> Status;
    pub fn fmi2GetReal(c: Component, vr: *const Vr, n: usize, v: *mut f64) -> Status;
    pub fn fmi2GetInteger(c: Component, vr: *const Vr, n: usize, v: *mut c_int) -> Status;
    pub fn fmi2GetBoolean(c: Component, vr: *const Vr, n: usize, v: *mut c_int) -> Status;
    pub fn fmi2GetString(c: Component, vr: *const Vr, n: usize, v: *mut *const c_char) -> Status;
    pub fn fmi2SetReal(c: Component, vr: *const Vr, n: usize, v: *const f64) -> Status;
    pub fn fmi2SetInteger(c: Component, vr: *const Vr, n: usize, v: *const c_int) -> Status;
    pub fn fmi2SetBoolean(c: Component, vr: *const Vr, n: usize, v: *const c_int) -> Status;
    pub fn fmi2SetString(c: Component, vr: *const Vr, n: usize, v: *const *const c_char) -> Status;
    pub fn fmi2GetFMUstate(c: Component, s: *mut FmuState) -> Status;
    pub fn fmi2SetFMUstate(c: Component, s: FmuState) -> Status;
    pub fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> Status;
    pub fn fmi2SerializedFMUstateSize(c: Component, s: FmuState, size: *mut usize) -> Status;
    pub fn fmi2SerializeFMUstate(
        c: Component,
        s: FmuState,
        bytes: *mut c_char,
        size: usize,
    ) -> Status;
    pub fn fmi2DeSerializeFMUstate(
        c: Component,
        bytes: *const c_char,
        size: usize,
        s: *mut FmuState,
    ) -> Status;
    pub fn fmi2GetDirectionalDerivative(
        c: Component,
        unknown: *const Vr,
        n_unknown: usize,
        known: *const Vr,
        n_known: usize,
        dv_known: *const f64,
        dv_unknown: *mut f64,
    ) -> Status;
    pub fn fmi2SetRealInputDerivatives(
        c: Component,
        vr: *const Vr,
        n: usize,
        order: *const c_int,
        v: *const f64,
    ) -> Status;
    pub fn fmi2GetRealOutputDerivatives(
        c: Component,
        vr: *const Vr,
        n: usize,
        order: *const c_int,
        v: *mut f64,
    ) -> Status;
    pub fn fmi2DoStep(c: Component, t: f64, h: f64, no_set_prior: c_int) -> Status;
    pub fn fmi2CancelStep(c: Component) -> Status;
    pub fn fmi2GetStatus(c: Component, kind: c_int, v: *mut Status) -> Status;
    pub fn fmi2GetRealStatus(c: Component, kind: c_int, v: *mut f64) -> Status;
    pub fn fmi2GetIntegerStatus(c: Component, kind: c_int, v: *mut c_int) -> Status;
    pub fn fmi2GetBooleanStatus(c: Component, kind: c_int, v: *mut c_int) -> Status;
    pub fn fmi2GetStringStatus(c: Component, kind: c_int, v: *mut *const c_char) -> Status;
    // Model Exchange (fmi2Functions.h)
    pub fn fmi2SetTime(c: Component, t: f64) -> Status;
    pub fn fmi2SetContinuousStates(c: Component, x: *const f64, nx: usize) -> Status;
    pub fn fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize) -> Status;
    pub fn fmi2GetDerivatives(c: Component, dx: *mut f64, nx: usize) -> Status;
    pub fn fmi2GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize) -> Status;
    pub fn fmi2GetEventIndicators(c: Component, z: *mut f64, ni: usize) -> Status;
    pub fn fmi2EnterEventMode(c: Component) -> Status;
    pub fn fmi2EnterContinuousTimeMode(c: Component) -> Status;
    pub fn fmi2NewDiscreteStates(c: Component, info: *mut EventInfo) -> Status;
    pub fn fmi2CompletedIntegratorStep(
        c: Component,
        no_set_prior: c_int,
        enter_event_mode: *mut c_int,
        terminate: *mut c_int,
    ) -> Status;
}

/// fmi2EventInfo of fmi2FunctionTypes.h.
#[repr(C)]
#[derive(Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_changed: c_int,
    pub values_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

// ------------------------------------------------------------------ models from the XML

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: Vr,
    pub base: Base,
    pub causality: String,
    pub variability: String,
    /// An Enumeration (an FMI 2.0 Integer, an FMI 3.0 Int64).
    pub enumeration: bool,
    /// The declared start value (0 when there is none).
    pub start: f64,
}

#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub identifier: &'static str,
    pub guid: CString,
    pub vars: Vec<Var>,
}

impl ModelInfo {
    /// Number of continuous states (Model Exchange): the derivative variables `der(...)`.
    pub fn states(&self) -> usize {
        self.vars
            .iter()
            .filter(|v| v.causality == "local" && v.name.starts_with("der("))
            .count()
    }
    pub fn vrs(&self, base: Base) -> Vec<Vr> {
        self.vars
            .iter()
            .filter(|v| v.base == base)
            .map(|v| v.vr)
            .collect()
    }
    pub fn vrs_where(&self, base: Base, causality: &str) -> Vec<Vr> {
        self.vars
            .iter()
            .filter(|v| v.base == base && v.causality == causality)
            .map(|v| v.vr)
            .collect()
    }
}

const XML: [(&str, &str); 5] = [
    (
        "FlexibleJoint",
        include_str!("../../modelDescription/FlexibleJoint.xml"),
    ),
    (
        "TsFuzzyMrac",
        include_str!("../../modelDescription/TsFuzzyMrac.xml"),
    ),
    (
        "FlexibleJointMrac",
        include_str!("../../modelDescription/FlexibleJointMrac.xml"),
    ),
    (
        "Pendulum",
        include_str!("../../modelDescription/Pendulum.xml"),
    ),
    (
        "MotorPendulum",
        include_str!("../../modelDescription/MotorPendulum.xml"),
    ),
];

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

fn parse(identifier: &'static str, xml: &str) -> ModelInfo {
    let head = &xml[xml.find("<fmiModelDescription").expect("root element")..];
    let guid = attr(head, "guid").expect("guid attribute").to_owned();
    let mut vars = Vec::new();
    for chunk in xml.split("<ScalarVariable").skip(1) {
        let tag = &chunk[..chunk.find('>').expect("tag end")];
        let body = &chunk[tag.len()..];
        let type_tag = &body[body.find('<').expect("type element") + 1..];
        let type_tag = &type_tag[..type_tag.find('>').unwrap_or(type_tag.len())];
        let element = type_tag.split([' ', '/', '>']).next().unwrap_or("");
        let start = attr(type_tag, "start").map_or(0.0, |s| match s {
            "true" => 1.0,
            "false" => 0.0,
            s => s.parse().unwrap_or(0.0),
        });
        let base = match element {
            "Real" => Base::Real,
            "Boolean" => Base::Boolean,
            "Integer" | "Enumeration" => Base::Integer,
            other => panic!("unknown variable type element {other}"),
        };
        vars.push(Var {
            name: attr(tag, "name").expect("name").to_owned(),
            vr: attr(tag, "valueReference")
                .expect("valueReference")
                .parse()
                .expect("vr"),
            base,
            causality: attr(tag, "causality").unwrap_or("local").to_owned(),
            variability: attr(tag, "variability").unwrap_or("continuous").to_owned(),
            enumeration: element == "Enumeration",
            start,
        });
    }
    ModelInfo {
        identifier,
        guid: CString::new(guid).expect("guid"),
        vars,
    }
}

/// Every model of the library, in a fixed order (index = model byte % 3).
pub fn models() -> &'static [ModelInfo] {
    static M: std::sync::OnceLock<Vec<ModelInfo>> = std::sync::OnceLock::new();
    M.get_or_init(|| XML.iter().map(|(id, xml)| parse(id, xml)).collect())
}

// ------------------------------------------------------------------ logging

/// What the logger saw (counted across all instances of one input).
pub static LOG_LINES: AtomicUsize = AtomicUsize::new(0);

/// Reads every string the library passes, so ASan checks each of them, and refuses any format
/// other than "%s" (a crash, so the fuzzer reports it).
pub unsafe extern "C" fn logger(
    _env: *mut c_void,
    instance: *const c_char,
    _status: Status,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    assert!(!instance.is_null() && !category.is_null() && !format.is_null());
    let f = CStr::from_ptr(format).to_bytes();
    if f != b"%s" {
        std::process::abort();
    }
    let _ = CStr::from_ptr(instance).to_bytes().len() + CStr::from_ptr(category).to_bytes().len();
    if !message.is_null() {
        let _ = CStr::from_ptr(message).to_bytes().len();
    }
    LOG_LINES.fetch_add(1, Ordering::Relaxed);
}

pub fn callbacks(env: *mut c_void) -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env,
    }
}

/// fmi2Instantiate of model `m` with our logger; NULL only on a library bug (checked by callers).
pub unsafe fn instantiate(
    m: &ModelInfo,
    name: &CStr,
    cb: &CallbackFunctions,
    logging_on: bool,
) -> Component {
    fmi2Instantiate(
        name.as_ptr(),
        CO_SIMULATION,
        m.guid.as_ptr(),
        c"file:///nonexistent".as_ptr(),
        cb,
        0,
        logging_on as c_int,
    )
}

/// A status the library may return at all; anything else (or fmi2Fatal, which means a panic was
/// caught inside the library, or fmi2Pending, which DoStep never returns) is a bug.
pub fn check(function: &str, s: Status) -> Status {
    if !(OK..=ERROR).contains(&s) {
        panic!("{function} returned status {s} (fmi2Fatal/fmi2Pending/garbage is a library bug)");
    }
    s
}

/// The models accept a step of up to 1e6 internal steps of maxInternalStep or 1e6 controller
/// samples of controlPeriod (seconds of work, by design: what the master asked for). To keep
/// "> 1 s for one input" meaning a hang, a step the models would accept is shortened to at
/// most 1e5 of either; steps they refuse (more than 1e6) are left alone. The two parameters
/// are read from the instance (they may come from a restored state); if they cannot be read
/// the step is refused by the state machine anyway.
pub unsafe fn bounded_step(c: Component, m: &ModelInfo, h: f64) -> f64 {
    let vrs: Vec<Vr> = m
        .vars
        .iter()
        .filter(|v| {
            v.base == Base::Real && (v.name == "maxInternalStep" || v.name == "controlPeriod")
        })
        .map(|v| v.vr)
        .collect();
    let mut p = vec![0.0; vrs.len()];
    if vrs.is_empty() || fmi2GetReal(c, vrs.as_ptr(), vrs.len(), p.as_mut_ptr()) != OK {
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

// ------------------------------------------------------------------ CPU budget per input

#[repr(C)]
struct Timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: c_int, ts: *mut Timespec) -> c_int;
}

/// CLOCK_THREAD_CPUTIME_ID on Linux.
const THREAD_CPU_CLOCK: c_int = 3;

fn thread_cpu_seconds() -> f64 {
    let mut ts = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid out-pointer; the clock id exists on Linux.
    unsafe { clock_gettime(THREAD_CPU_CLOCK, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// At most this much CPU time for one input, whatever the machine's load: libFuzzer's
/// `-timeout` is wall-clock time, which a busy shared machine stretches; this check is not.
pub const CPU_SECONDS_PER_INPUT: f64 = 1.0;

/// Fails the input (a crash with a reproducer) if it used more than `CPU_SECONDS_PER_INPUT`
/// of CPU time when dropped.
pub struct CpuBudget(f64);

impl CpuBudget {
    pub fn start() -> Self {
        CpuBudget(thread_cpu_seconds())
    }
}

impl Drop for CpuBudget {
    fn drop(&mut self) {
        let used = thread_cpu_seconds() - self.0;
        if used > CPU_SECONDS_PER_INPUT && !std::thread::panicking() {
            panic!("one input used {used:.2} s of CPU time (limit {CPU_SECONDS_PER_INPUT} s)");
        }
    }
}

// ------------------------------------------------------------------ serialized-state framing

/// Offsets of the format in src/engine/serialization.rs: magic (8) | version u32 | total length u64.
pub const LENGTH_AT: usize = 12;
pub const HEADER_LEN: usize = 20;
pub const CHECKSUM_LEN: usize = 8;

pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Rewrite the declared length and the checksum so the library's framing checks pass.
pub fn reseal(b: &mut [u8]) {
    if b.len() < HEADER_LEN + CHECKSUM_LEN {
        return;
    }
    let n = b.len();
    b[LENGTH_AT..LENGTH_AT + 8].copy_from_slice(&(n as u64).to_le_bytes());
    let sum = fnv1a_64(&b[..n - CHECKSUM_LEN]);
    b[n - CHECKSUM_LEN..].copy_from_slice(&sum.to_le_bytes());
}

/// The FMU time stored in a serialized state (after the GUID, the state code and the flag byte),
/// so a target can call fmi2DoStep at the restored communication point.
pub fn stored_time(b: &[u8]) -> Option<f64> {
    let glen = u32::from_le_bytes(b.get(HEADER_LEN..HEADER_LEN + 4)?.try_into().ok()?) as usize;
    let at = HEADER_LEN
        .checked_add(4)?
        .checked_add(glen)?
        .checked_add(5)?;
    Some(f64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

/// Serialize state `s` through instance `c` (size query + copy); None if the library refuses.
pub unsafe fn serialize(c: Component, s: FmuState) -> Option<Vec<u8>> {
    let mut size = 0usize;
    if check(
        "fmi2SerializedFMUstateSize",
        fmi2SerializedFMUstateSize(c, s, &mut size),
    ) != OK
    {
        return None;
    }
    assert!(size < 1 << 20, "serialized state of {size} bytes");
    let mut buf = vec![0u8; size];
    if check(
        "fmi2SerializeFMUstate",
        fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut c_char, size),
    ) != OK
    {
        return None;
    }
    Some(buf)
}

/// A byte cursor over the fuzzer's input: every read succeeds (0 once exhausted).
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }
    pub fn done(&self) -> bool {
        self.pos >= self.data.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub fn below(&mut self, n: usize) -> usize {
        self.u8() as usize % n.max(1)
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub fn u64(&mut self) -> u64 {
        (self.u32() as u64) | ((self.u32() as u64) << 32)
    }
    pub fn take(&mut self, n: usize) -> &'a [u8] {
        let start = self.pos.min(self.data.len());
        let end = self.pos.saturating_add(n).min(self.data.len());
        self.pos = self.pos.saturating_add(n);
        &self.data[start..end]
    }
    /// A double that is usually interesting (0, ±1, tiny, huge, NaN, ±inf, typical step sizes).
    pub fn f64(&mut self) -> f64 {
        const SPECIAL: [f64; 24] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-3,
            1e-2,
            0.1,
            0.5,
            2.0,
            10.0,
            1e3,
            1e6,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::EPSILON,
            1e-12,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            31.0,
        ];
        let k = self.u8();
        if (k as usize) < SPECIAL.len() * 8 {
            SPECIAL[k as usize % SPECIAL.len()]
        } else {
            f64::from_bits(self.u64())
        }
    }
}
