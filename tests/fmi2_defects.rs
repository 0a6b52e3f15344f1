//! Regression tests for the defects of issue 10 (found by hand-written edge cases next to the
//! libFuzzer targets in fuzz/) and for the misuse the standard forbids but that must still answer
//! with a clear fmi2Error and a log message: never fmi2Fatal, a hang, a crash or a write to
//! freed memory.
//!
//! Written against the exported C ABI only: the 34 functions are declared by their C names and
//! resolved from the linked library, the GUIDs and variables come from modelDescription/*.xml
//! (those of the generated controller, which has no XML in the repository, from its model file:
//! its hash is the GUID, its resolver's interface the variables).
//! Every test runs its body in a child process (this test binary re-executed with
//! FMI2_DEFECTS_CHILD=<test>), so a crash or a hang is a failed test, not a dead test runner,
//! and the allocation counts of one test are not disturbed by the others.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::ptr::null_mut;
use std::sync::atomic::{AtomicBool, AtomicIsize, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use tsfuzzy_fmu as _;

// ------------------------------------------------------------------ allocator: live bytes and a quarantine

/// Counts live heap bytes, and while `QUARANTINE` is on keeps freed blocks (filled with 0xDB)
/// instead of releasing them, so a later write into freed memory is seen by `quarantine_end`.
struct Tracking;

static LIVE: AtomicIsize = AtomicIsize::new(0);
static QUARANTINE: AtomicBool = AtomicBool::new(false);
const QCAP: usize = 1 << 14;
static QLEN: AtomicUsize = AtomicUsize::new(0);
static QPTR: [AtomicUsize; QCAP] = [const { AtomicUsize::new(0) }; QCAP];
static QSIZE: [AtomicUsize; QCAP] = [const { AtomicUsize::new(0) }; QCAP];
static QALIGN: [AtomicUsize; QCAP] = [const { AtomicUsize::new(0) }; QCAP];
const POISON: u8 = 0xDB;

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LIVE.fetch_add(l.size() as isize, Ordering::Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size() as isize, Ordering::Relaxed);
        if QUARANTINE.load(Ordering::Relaxed) {
            let i = QLEN.fetch_add(1, Ordering::Relaxed);
            if i < QCAP {
                std::ptr::write_bytes(p, POISON, l.size());
                QPTR[i].store(p as usize, Ordering::Relaxed);
                QSIZE[i].store(l.size(), Ordering::Relaxed);
                QALIGN[i].store(l.align(), Ordering::Relaxed);
                return;
            }
        }
        System.dealloc(p, l)
    }
}

#[global_allocator]
static ALLOC: Tracking = Tracking;

fn live_bytes() -> isize {
    LIVE.load(Ordering::Relaxed)
}

fn quarantine_begin() {
    QLEN.store(0, Ordering::Relaxed);
    QUARANTINE.store(true, Ordering::SeqCst);
}

/// Stop quarantining; returns (blocks freed in between, blocks written after they were freed).
fn quarantine_end() -> (usize, usize) {
    QUARANTINE.store(false, Ordering::SeqCst);
    let n = QLEN.load(Ordering::Relaxed).min(QCAP);
    let mut written = 0;
    for i in 0..n {
        let (p, size, align) = (
            QPTR[i].load(Ordering::Relaxed) as *mut u8,
            QSIZE[i].load(Ordering::Relaxed),
            QALIGN[i].load(Ordering::Relaxed),
        );
        // SAFETY: the block was allocated with this layout and not yet given back to System.
        unsafe {
            if std::slice::from_raw_parts(p, size)
                .iter()
                .any(|&b| b != POISON)
            {
                written += 1;
            }
            System.dealloc(p, Layout::from_size_align_unchecked(size, align));
        }
    }
    (n, written)
}

// ------------------------------------------------------------------ the C ABI

type Component = *mut c_void;
type FmuState = *mut c_void;
type Vr = c_uint;
type Status = c_int;
const OK: Status = 0;
const DISCARD: Status = 2;
const ERROR: Status = 3;
const FATAL: Status = 4;
const CO_SIMULATION: c_int = 1;

type LoggerFn = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
struct CallbackFunctions {
    logger: Option<LoggerFn>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    component_environment: *mut c_void,
}

extern "C" {
    fn fmi2SetDebugLogging(c: Component, on: c_int, n: usize, cats: *const *const c_char)
        -> Status;
    fn fmi2Instantiate(
        name: *const c_char,
        kind: c_int,
        guid: *const c_char,
        resources: *const c_char,
        functions: *const CallbackFunctions,
        visible: c_int,
        logging_on: c_int,
    ) -> Component;
    fn fmi2FreeInstance(c: Component);
    fn fmi2SetupExperiment(
        c: Component,
        tol_def: c_int,
        tol: f64,
        start: f64,
        stop_def: c_int,
        stop: f64,
    ) -> Status;
    fn fmi2EnterInitializationMode(c: Component) -> Status;
    fn fmi2ExitInitializationMode(c: Component) -> Status;
    fn fmi2Reset(c: Component) -> Status;
    fn fmi2GetReal(c: Component, vr: *const Vr, n: usize, v: *mut f64) -> Status;
    fn fmi2GetInteger(c: Component, vr: *const Vr, n: usize, v: *mut c_int) -> Status;
    fn fmi2GetBoolean(c: Component, vr: *const Vr, n: usize, v: *mut c_int) -> Status;
    fn fmi2SetReal(c: Component, vr: *const Vr, n: usize, v: *const f64) -> Status;
    fn fmi2SetInteger(c: Component, vr: *const Vr, n: usize, v: *const c_int) -> Status;
    fn fmi2SetBoolean(c: Component, vr: *const Vr, n: usize, v: *const c_int) -> Status;
    fn fmi2GetFMUstate(c: Component, s: *mut FmuState) -> Status;
    fn fmi2SetFMUstate(c: Component, s: FmuState) -> Status;
    fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> Status;
    fn fmi2SerializedFMUstateSize(c: Component, s: FmuState, size: *mut usize) -> Status;
    fn fmi2SerializeFMUstate(c: Component, s: FmuState, bytes: *mut c_char, size: usize) -> Status;
    fn fmi2DeSerializeFMUstate(
        c: Component,
        bytes: *const c_char,
        size: usize,
        s: *mut FmuState,
    ) -> Status;
    fn fmi2DoStep(c: Component, t: f64, h: f64, no_set_prior: c_int) -> Status;
}

// ------------------------------------------------------------------ models from the XML

struct Model {
    name: &'static str,
    guid: CString,
    /// The resource URI passed to fmi2Instantiate.
    resources: CString,
    reals: Vec<Vr>,
    real_inputs: Vec<Vr>,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

fn model(name: &'static str) -> Model {
    let xml = match name {
        "FlexibleJoint" => include_str!("../modelDescription/FlexibleJoint.xml"),
        "TsFuzzyMrac" => include_str!("../modelDescription/TsFuzzyMrac.xml"),
        "FlexibleJointMrac" => include_str!("../modelDescription/FlexibleJointMrac.xml"),
        "Pendulum" => include_str!("../modelDescription/Pendulum.xml"),
        "MotorPendulum" => include_str!("../modelDescription/MotorPendulum.xml"),
        GENERATED => return generated(),
        _ => panic!("no model {name}"),
    };
    let root = &xml[xml.find("<fmiModelDescription").unwrap()..];
    let mut m = Model {
        name,
        guid: CString::new(attr(root, "guid").unwrap()).unwrap(),
        resources: CString::new("file:///nonexistent").unwrap(),
        reals: vec![],
        real_inputs: vec![],
    };
    for chunk in xml.split("<ScalarVariable").skip(1) {
        let tag = &chunk[..chunk.find('>').unwrap()];
        let body = chunk[tag.len()..].trim_start_matches(['>', ' ', '\n', '\r']);
        if body.starts_with("<Real") {
            let vr: Vr = attr(tag, "valueReference").unwrap().parse().unwrap();
            m.reals.push(vr);
            if attr(tag, "causality") == Some("input") {
                m.real_inputs.push(vr);
            }
        }
    }
    m
}

/// The controller generated from examples/ts/flexible_joint_lfm.toml (`cargo fmu --ts-model`).
const GENERATED: &str = "FlexibleJointLfm";

/// The generated controller: its model file in a resources folder of its own (the FMU's
/// resources/), the GUID the file's hash, the Real variables those of its interface.
fn generated() -> Model {
    use tsfuzzy_fmu::fmi::{Causality, VarType};
    use tsfuzzy_fmu::models::ts_generated::{guid_of_text, resolve, RESOURCE_FILE};
    let text = include_str!("../examples/ts/flexible_joint_lfm.toml");
    let dir = generated_resources();
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(RESOURCE_FILE), text).unwrap();
    let guid = guid_of_text(text);
    let spec = resolve(&guid, Some(&dir)).unwrap();
    assert_eq!(spec.model_identifier, GENERATED);
    let iface = (spec.interface)();
    let reals = || {
        iface
            .variables
            .iter()
            .filter(|v| v.decl.var_type == VarType::Real)
    };
    Model {
        name: GENERATED,
        guid: CString::new(guid).unwrap(),
        resources: CString::new(format!("file://{}", dir.display())).unwrap(),
        reals: reals().map(|v| v.value_reference).collect(),
        real_inputs: reals()
            .filter(|v| v.decl.causality == Causality::Input)
            .map(|v| v.value_reference)
            .collect(),
    }
}

/// This process's resources folder of the generated controller (removed when the child's test ends).
fn generated_resources() -> std::path::PathBuf {
    std::env::temp_dir().join(format!("fmi2_defects_{}", std::process::id()))
}

/// Every model: the five shipped ones (the plants FlexibleJoint, Pendulum and MotorPendulum, the
/// controller, the closed loop) and a generated controller.
const MODELS: [&str; 6] = [
    "FlexibleJoint",
    "TsFuzzyMrac",
    "FlexibleJointMrac",
    "Pendulum",
    "MotorPendulum",
    GENERATED,
];

// ------------------------------------------------------------------ logging and re-entrancy

/// What the logger does besides recording the message.
#[derive(Clone, Copy, PartialEq)]
enum Action {
    Record,
    /// Call fmi2FreeInstance on the instance from inside the callback (once).
    FreeInstance,
    /// Call fmi2GetReal on the instance from inside the callback (once) and keep its status.
    ReenterGetReal,
}

struct Log {
    lines: Mutex<Vec<String>>,
    action: Mutex<Action>,
    c: Mutex<usize>,
    reentry_status: Mutex<Option<Status>>,
}

unsafe extern "C" fn logger(
    env: *mut c_void,
    _instance: *const c_char,
    _status: Status,
    _category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    let r = std::panic::catch_unwind(|| {
        let log = &*(env as *const Log);
        let msg = CStr::from_ptr(message).to_string_lossy().into_owned();
        log.lines.lock().unwrap().push(msg);
        let action = std::mem::replace(&mut *log.action.lock().unwrap(), Action::Record);
        let c = *log.c.lock().unwrap() as Component;
        match action {
            Action::Record => {}
            Action::FreeInstance => fmi2FreeInstance(c),
            Action::ReenterGetReal => {
                let vr = 0;
                let mut v = 0.0;
                let st = fmi2GetReal(c, &vr, 1, &mut v);
                *log.reentry_status.lock().unwrap() = Some(st);
            }
        }
    });
    if r.is_err() {
        std::process::abort();
    }
}

/// An instance with its own log; freed on drop unless `forget` was called.
struct Fmu {
    c: Component,
    log: Box<Log>,
    m: Model,
    live: bool,
}

impl Fmu {
    fn new(name: &'static str) -> Fmu {
        let m = model(name);
        let log = Box::new(Log {
            lines: Mutex::new(vec![]),
            action: Mutex::new(Action::Record),
            c: Mutex::new(0),
            reentry_status: Mutex::new(None),
        });
        let cb = CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut c_void,
        };
        let c = unsafe {
            fmi2Instantiate(
                c"defects".as_ptr(),
                CO_SIMULATION,
                m.guid.as_ptr(),
                m.resources.as_ptr(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate({name}) returned NULL");
        *log.c.lock().unwrap() = c as usize;
        Fmu {
            c,
            log,
            m,
            live: true,
        }
    }
    fn initialized(name: &'static str) -> Fmu {
        let f = Fmu::new(name);
        unsafe {
            assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(f.c), OK);
            assert_eq!(fmi2ExitInitializationMode(f.c), OK, "{:?}", f.messages());
        }
        f
    }
    fn messages(&self) -> Vec<String> {
        self.log.lines.lock().unwrap().clone()
    }
    fn logged(&self, needle: &str) -> bool {
        self.messages().iter().any(|l| l.contains(needle))
    }
    fn step(&self, t: f64, h: f64) -> Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    fn get_all(&self) -> (Status, Vec<f64>) {
        let mut out = vec![0.0; self.m.reals.len()];
        let s = unsafe { fmi2GetReal(self.c, self.m.reals.as_ptr(), out.len(), out.as_mut_ptr()) };
        (s, out)
    }
    fn get_state(&self, s: &mut FmuState) -> Status {
        unsafe { fmi2GetFMUstate(self.c, s) }
    }
    fn set_state(&self, s: FmuState) -> Status {
        unsafe { fmi2SetFMUstate(self.c, s) }
    }
    fn free_state(&self, s: &mut FmuState) -> Status {
        unsafe { fmi2FreeFMUstate(self.c, s) }
    }
    fn serialize(&self, s: FmuState) -> (Status, Vec<u8>) {
        let mut size = 0usize;
        let st = unsafe { fmi2SerializedFMUstateSize(self.c, s, &mut size) };
        if st != OK {
            return (st, vec![]);
        }
        let mut buf = vec![0u8; size];
        let st = unsafe { fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr() as *mut c_char, size) };
        (st, buf)
    }
    fn deserialize(&self, b: &[u8], s: &mut FmuState) -> Status {
        unsafe { fmi2DeSerializeFMUstate(self.c, b.as_ptr() as *const c_char, b.len(), s) }
    }
    /// Steps with bounded inputs; every step must succeed.
    fn run(&self, steps: usize, h: f64) -> f64 {
        let mut t = 0.0;
        for k in 0..steps {
            let v: Vec<f64> = self
                .m
                .real_inputs
                .iter()
                .map(|&vr| 0.1 * ((k + vr as usize) as f64 * 0.05).sin())
                .collect();
            let st =
                unsafe { fmi2SetReal(self.c, self.m.real_inputs.as_ptr(), v.len(), v.as_ptr()) };
            assert_eq!(st, OK);
            assert_eq!(
                self.step(t, h),
                OK,
                "{}: {:?}",
                self.m.name,
                self.messages()
            );
            t += h;
        }
        t
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        if self.live {
            unsafe { fmi2FreeInstance(self.c) }
        }
    }
}

// ------------------------------------------------------------------ child processes

/// Runs `body` in a child process (this binary, filtered to test `name`); the parent fails on a
/// non-zero exit (crash, abort, failed assertion) or when the child needs more than `limit`.
fn isolated(name: &str, limit: Duration, body: fn()) {
    if std::env::var("FMI2_DEFECTS_CHILD").as_deref() == Ok(name) {
        body();
        let _ = std::fs::remove_dir_all(generated_resources());
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let mut child = std::process::Command::new(exe)
        .args([
            name,
            "--exact",
            "--include-ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("FMI2_DEFECTS_CHILD", name)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn the test binary");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{name}: no answer within {limit:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let out = child.wait_with_output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        status.success(),
        "{name}: child process failed ({status}):\n{text}"
    );
    assert!(
        text.contains("1 passed"),
        "{name}: the child ran no test:\n{text}"
    );
}

macro_rules! isolated_test {
    ($(#[$attr:meta])* $name:ident, $secs:expr, $body:expr) => {
        $(#[$attr])*
        #[test]
        fn $name() {
            isolated(stringify!($name), Duration::from_secs($secs), $body);
        }
    };
}

// ------------------------------------------------------------------ serialized-state fields

const HEADER_LEN: usize = 20;

fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

/// Rewrite the checksum (FNV-1a is no authentication: a forger can always do this).
fn reseal(b: &mut [u8]) {
    let n = b.len();
    let sum = fnv1a_64(&b[..n - 8]);
    b[n - 8..].copy_from_slice(&sum.to_le_bytes());
}

/// Offset of the f64 time fields: time, start time, stop time, last successful time.
fn time_field(b: &[u8], k: usize) -> usize {
    let glen = u32::from_le_bytes(b[HEADER_LEN..HEADER_LEN + 4].try_into().unwrap()) as usize;
    HEADER_LEN + 4 + glen + 4 + 1 + 8 * k
}

fn put_f64(b: &mut [u8], at: usize, v: f64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

/// A serialized state of `name` after `steps` steps of 1 ms, and the instance it came from.
fn saved(name: &'static str, steps: usize) -> (Fmu, Vec<u8>) {
    let f = Fmu::initialized(name);
    f.run(steps, 1e-3);
    let mut s = null_mut();
    assert_eq!(f.get_state(&mut s), OK);
    let (st, b) = f.serialize(s);
    assert_eq!(st, OK);
    assert_eq!(f.free_state(&mut s), OK);
    (f, b)
}

// ------------------------------------------------------------------ case 1

isolated_test!(
    case1_state_pointer_reused_across_models_never_gives_fatal,
    30,
    || {
        let ts = Fmu::initialized("TsFuzzyMrac");
        let fj = Fmu::initialized("FlexibleJoint");
        let mut s: FmuState = null_mut();
        assert_eq!(ts.get_state(&mut s), OK);
        // Another instance (of another model) must not overwrite ts's state.
        assert_eq!(fj.get_state(&mut s), ERROR);
        assert!(
            fj.logged("another") || fj.logged("belongs"),
            "{:?}",
            fj.messages()
        );
        assert_eq!(ts.set_state(s), OK, "{:?}", ts.messages());
        let (st, v) = ts.get_all();
        assert_eq!(st, OK, "{:?}", ts.messages());
        assert!(v.iter().all(|x| x.is_finite()));
        assert_ne!(ts.step(0.0, 1e-3), FATAL);
        // Set, serialize and free through the wrong instance are refused too.
        assert_eq!(fj.set_state(s), ERROR);
        assert_eq!(fj.serialize(s).0, ERROR);
        assert_eq!(fj.free_state(&mut s), ERROR);
        assert!(!s.is_null(), "a refused free cleared the pointer");
        assert_eq!(ts.free_state(&mut s), OK);
        assert!(s.is_null());
    }
);

isolated_test!(
    case1_state_of_another_instance_of_the_same_model_is_refused,
    30,
    || {
        let a = Fmu::initialized("FlexibleJointMrac");
        let b = Fmu::initialized("FlexibleJointMrac");
        let mut s: FmuState = null_mut();
        assert_eq!(a.get_state(&mut s), OK);
        assert_eq!(b.set_state(s), ERROR);
        assert!(b.logged("instance"), "{:?}", b.messages());
        assert_eq!(a.set_state(s), OK);
        assert_eq!(a.free_state(&mut s), OK);
    }
);

// ------------------------------------------------------------------ case 2

isolated_test!(case2_forged_time_is_refused_and_no_step_hangs, 20, || {
    let (f, good) = saved("FlexibleJointMrac", 20);
    for forged in [1e6, 1e3, f64::NAN, f64::INFINITY, -1.0] {
        let mut b = good.clone();
        let at = time_field(&b, 0);
        put_f64(&mut b, at, forged);
        reseal(&mut b);
        let mut s = null_mut();
        let st = f.deserialize(&b, &mut s);
        assert_eq!(st, ERROR, "time {forged} accepted: {:?}", f.messages());
        assert!(s.is_null());
    }
    // Even a state whose own fields agree cannot make one 1 ms step cost more than itself:
    // a correct state at t = 0.02 steps in well under a second.
    let mut s = null_mut();
    assert_eq!(f.deserialize(&good, &mut s), OK, "{:?}", f.messages());
    assert_eq!(f.set_state(s), OK);
    let t0 = Instant::now();
    assert_eq!(f.step(0.02, 1e-3), OK, "{:?}", f.messages());
    assert!(t0.elapsed() < Duration::from_secs(1));
    assert_eq!(f.free_state(&mut s), OK);
});

isolated_test!(
    case2_closed_loop_sample_counter_must_agree_with_time,
    20,
    || {
        let (f, good) = saved("FlexibleJointMrac", 20);
        // The closed loop's own clock is an internal word equal to the FMU time (bit for bit),
        // followed by the next-sample index: found by value, so the layout may grow.
        let t_at = time_field(&good, 0);
        let t_bits = good[t_at..t_at + 8].to_vec();
        let internal_time_at = (t_at + 32..good.len() - 16)
            .rev()
            .find(|&i| good[i..i + 8] == t_bits[..])
            .expect("the closed loop's clock among the internal words");
        let counter_at = internal_time_at + 8;
        assert_eq!(
            f64::from_le_bytes(good[counter_at..counter_at + 8].try_into().unwrap()),
            20.0,
            "next sample index after 20 samples"
        );
        for (at, v) in [
            (counter_at, 0.0),
            (counter_at, 1e9),
            (internal_time_at, 1e6),
            (internal_time_at, f64::NAN),
        ] {
            let mut b = good.clone();
            put_f64(&mut b, at, v);
            reseal(&mut b);
            let mut s = null_mut();
            let t0 = Instant::now();
            let st = f.deserialize(&b, &mut s);
            if st == OK {
                // Accepted only if harmless: the step comes back fast.
                assert_eq!(f.set_state(s), OK);
                let _ = f.step(0.02, 1e-3);
                assert!(t0.elapsed() < Duration::from_secs(1), "word at {at} = {v}");
                f.free_state(&mut s);
            } else {
                assert_eq!(st, ERROR);
                assert!(s.is_null());
            }
        }
    }
);

isolated_test!(case2_nan_times_are_refused_by_every_model, 20, || {
    for name in MODELS {
        let (f, good) = saved(name, 5);
        for k in 0..4 {
            // The stop time (k = 2) is NaN when undefined; the others must be finite.
            let bad: &[f64] = if k == 2 {
                &[f64::INFINITY, -1.0]
            } else {
                &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
            };
            for &v in bad {
                let mut b = good.clone();
                let at = time_field(&b, k);
                put_f64(&mut b, at, v);
                reseal(&mut b);
                let mut s = null_mut();
                assert_eq!(
                    f.deserialize(&b, &mut s),
                    ERROR,
                    "{name}: time field {k} = {v} accepted"
                );
                assert!(s.is_null());
            }
        }
    }
});

isolated_test!(
    case2_restored_start_time_far_in_the_past_never_gives_fatal,
    20,
    || {
        // Found by fuzz/deserialize_state: TsFuzzyMrac's sample counter overflowed when a
        // forged start time put the grid 1e300 s in the past.
        for name in MODELS {
            let (f, good) = saved(name, 5);
            let mut b = good.clone();
            let at = time_field(&b, 1);
            put_f64(&mut b, at, -1e300);
            reseal(&mut b);
            let mut s = null_mut();
            if f.deserialize(&b, &mut s) == OK {
                assert_eq!(f.set_state(s), OK);
                let st = f.step(5e-3, 1e-3);
                assert_ne!(st, FATAL, "{name}: {:?}", f.messages());
                f.free_state(&mut s);
            }
        }
    }
);

// ------------------------------------------------------------------ non-finite Reals in a state

/// Offset of the Real of value reference `vr` in a serialized state (after the four times and
/// the count of Reals; the Reals are stored in value-reference order).
fn real_field(b: &[u8], vr: Vr) -> usize {
    time_field(b, 4) + 4 + 8 * vr as usize
}

fn get_real(f: &Fmu, vr: Vr) -> f64 {
    let mut v = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(f.c, &vr, 1, &mut v) }, OK);
    v
}

/// FlexibleJoint's value references (modelDescription/FlexibleJoint.xml).
const FJ_U: Vr = 0;
const FJ_DER_X4: Vr = 27;

isolated_test!(
    computed_infinite_reals_round_trip_through_a_serialized_state,
    20,
    || {
        // An input torque of ±f64::MAX (finite, so fmi2SetReal takes it) overflows the motor
        // acceleration der(x[4]) = (k (x1 - x3) + u - friction) / J with J = 0.004 kg.m2 to ±inf:
        // a state this library writes, so it must read it back.
        for (u, der) in [(f64::MAX, f64::INFINITY), (-f64::MAX, f64::NEG_INFINITY)] {
            let f = Fmu::new("FlexibleJoint");
            unsafe {
                assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
                assert_eq!(fmi2EnterInitializationMode(f.c), OK);
                assert_eq!(fmi2SetReal(f.c, &FJ_U, 1, &u), OK);
                assert_eq!(fmi2ExitInitializationMode(f.c), OK, "{:?}", f.messages());
            }
            assert_eq!(get_real(&f, FJ_DER_X4), der, "der(x[4]) for u = {u:e}");
            let mut s = null_mut();
            assert_eq!(f.get_state(&mut s), OK);
            let (st, b) = f.serialize(s);
            assert_eq!(st, OK);
            assert_eq!(f.free_state(&mut s), OK);
            let at = real_field(&b, FJ_DER_X4);
            assert_eq!(f64::from_le_bytes(b[at..at + 8].try_into().unwrap()), der);
            // Read back by a fresh instance, which then holds exactly that state.
            let g = Fmu::initialized("FlexibleJoint");
            let mut d = null_mut();
            assert_eq!(
                g.deserialize(&b, &mut d),
                OK,
                "u = {u:e}: {:?}",
                g.messages()
            );
            assert_eq!(g.set_state(d), OK);
            assert_eq!(get_real(&g, FJ_DER_X4), der);
            assert_eq!(get_real(&g, FJ_U), u);
            assert_eq!(g.free_state(&mut d), OK);
        }
        // A computed Real forged to ±inf in a state of an ordinary run is read back too.
        let (f, good) = saved("FlexibleJoint", 5);
        for der in [f64::INFINITY, f64::NEG_INFINITY] {
            let mut b = good.clone();
            let at = real_field(&b, FJ_DER_X4);
            put_f64(&mut b, at, der);
            reseal(&mut b);
            let mut d = null_mut();
            assert_eq!(f.deserialize(&b, &mut d), OK, "{der}: {:?}", f.messages());
            assert_eq!(f.set_state(d), OK);
            assert_eq!(get_real(&f, FJ_DER_X4), der);
            assert_eq!(f.free_state(&mut d), OK);
        }
    }
);

isolated_test!(
    non_finite_parameters_and_inputs_in_a_serialized_state_are_refused,
    20,
    || {
        // Every Real a master can set: fmi2SetReal accepts no NaN or ±inf, and neither may a
        // serialized state; the refusal names the variable.
        let (f, good) = saved("FlexibleJoint", 5);
        let count = u32::from_le_bytes(
            good[time_field(&good, 4)..time_field(&good, 4) + 4]
                .try_into()
                .unwrap(),
        );
        assert_eq!(count as usize, f.m.reals.len(), "the Reals' count field");
        for (vr, name) in [
            (FJ_U, "u"),
            (6, "I"),
            (10, "k"),
            (18, "maxInternalStep"),
            (31, "coulombVelocity"),
        ] {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut b = good.clone();
                let at = real_field(&b, vr);
                put_f64(&mut b, at, v);
                reseal(&mut b);
                let mut d = null_mut();
                assert_eq!(f.deserialize(&b, &mut d), ERROR, "{name} = {v} accepted");
                assert!(d.is_null());
                let needle = format!("non-finite Real (value reference {vr}, {name})");
                let last = f.messages().pop().unwrap_or_default();
                assert!(last.contains(&needle), "{name} = {v}: {last}");
            }
        }
    }
);

// ------------------------------------------------------------------ case 3

isolated_test!(
    case3_absurd_step_sizes_are_refused_by_every_model,
    20,
    || {
        for name in MODELS {
            for h in [1e300, f64::MAX, 1e12] {
                let f = Fmu::initialized(name);
                assert_eq!(f.step(0.0, h), ERROR, "{name}: h = {h:e} accepted");
                assert!(f.logged("step"), "{name}: {:?}", f.messages());
                // The instance can be reset and used again.
                unsafe {
                    assert_eq!(fmi2Reset(f.c), OK);
                    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
                    assert_eq!(fmi2EnterInitializationMode(f.c), OK);
                    assert_eq!(fmi2ExitInitializationMode(f.c), OK);
                }
                assert_eq!(f.step(0.0, 1e-3), OK);
            }
        }
    }
);

// ------------------------------------------------------------------ case 4

isolated_test!(
    case4_serializing_through_another_instance_is_refused,
    20,
    || {
        let ts = Fmu::initialized("TsFuzzyMrac");
        let fj = Fmu::initialized("FlexibleJoint");
        ts.run(5, 1e-3);
        let mut s = null_mut();
        assert_eq!(ts.get_state(&mut s), OK);
        let (st, _) = fj.serialize(s);
        assert_eq!(st, ERROR, "serialized through an instance of another model");
        assert!(
            fj.logged("another") || fj.logged("belongs"),
            "{:?}",
            fj.messages()
        );
        // Through its own instance the bytes load into a fresh instance of the model.
        let (st, b) = ts.serialize(s);
        assert_eq!(st, OK);
        let other = Fmu::initialized("TsFuzzyMrac");
        let mut d = null_mut();
        assert_eq!(other.deserialize(&b, &mut d), OK, "{:?}", other.messages());
        assert_eq!(other.set_state(d), OK);
        assert_eq!(other.step(5e-3, 1e-3), OK, "{:?}", other.messages());
        assert_eq!(other.free_state(&mut d), OK);
        assert_eq!(ts.free_state(&mut s), OK);
    }
);

// ------------------------------------------------------------------ case 5

isolated_test!(
    case5_logger_that_frees_its_instance_causes_no_write_to_freed_memory,
    20,
    || {
        for name in MODELS {
            let mut f = Fmu::initialized(name);
            *f.log.action.lock().unwrap() = Action::FreeInstance;
            quarantine_begin();
            // An error path: the logger is called with the message, frees the instance.
            let st = f.step(0.0, -1.0);
            let (freed, written) = quarantine_end();
            f.live = false; // freed by the logger
            assert_eq!(st, ERROR, "{name}");
            assert!(freed > 0, "{name}: the instance was not freed");
            assert_eq!(
                written, 0,
                "{name}: {written} freed block(s) written after the free"
            );
        }
    }
);

isolated_test!(
    case5_a_call_from_inside_the_logger_on_the_same_instance_is_refused,
    20,
    || {
        let f = Fmu::initialized("TsFuzzyMrac");
        *f.log.action.lock().unwrap() = Action::ReenterGetReal;
        assert_eq!(f.step(0.0, -1.0), ERROR);
        assert_eq!(*f.log.reentry_status.lock().unwrap(), Some(ERROR));
        assert!(f.logged("busy"), "{:?}", f.messages());
        // The outer call's error stands; the instance recovers by fmi2Reset.
        assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    }
);

// ------------------------------------------------------------------ observed items

isolated_test!(
    states_left_allocated_are_freed_with_their_instance,
    60,
    || {
        let cycle = |states: usize| {
            let f = Fmu::initialized("FlexibleJointMrac");
            f.run(3, 1e-3);
            for k in 0..states {
                let mut s = null_mut();
                assert_eq!(f.get_state(&mut s), OK);
                // A few deserialized ones too (each rebuilds the controller: kept few).
                if k < 2 {
                    let mut d = null_mut();
                    let (_, b) = f.serialize(s);
                    assert_eq!(f.deserialize(&b, &mut d), OK);
                }
            }
        };
        cycle(50); // first use initialises the library's lazy statics and registries
        let before = live_bytes();
        for _ in 0..20 {
            cycle(50);
        }
        let grown = live_bytes() - before;
        // The test harness's own thread may allocate a little while this runs (seen: 144 bytes,
        // depending on the machine's load); one leaked state per instance would be 20 states of
        // more than 1 KiB each.
        assert!(
            grown <= 1024,
            "{grown} bytes still allocated after 20 instances x 52 states"
        );
    }
);

isolated_test!(live_states_per_instance_are_capped, 120, || {
    let f = Fmu::initialized("TsFuzzyMrac");
    let mut held = Vec::new();
    let refused_at = loop {
        let mut s = null_mut();
        match f.get_state(&mut s) {
            OK => held.push(s),
            ERROR => break held.len(),
            other => panic!("status {other}"),
        }
        assert!(
            held.len() <= 100_000,
            "100,000 live states and still no refusal"
        );
    };
    assert!(
        refused_at >= 64,
        "cap of {refused_at} states is too small for a master"
    );
    assert!(f.logged("states"), "{:?}", f.messages());
    // Freeing makes room again (after the error, fmi2SetFMUstate is a legal recovery).
    for s in held.iter_mut() {
        assert_eq!(f.free_state(s), OK);
    }
    let mut s = null_mut();
    let mut first = null_mut();
    let g = Fmu::initialized("TsFuzzyMrac");
    assert_eq!(g.get_state(&mut first), OK);
    assert_eq!(g.get_state(&mut s), OK);
    assert_eq!(g.free_state(&mut s), OK);
    assert_eq!(g.free_state(&mut first), OK);
});

isolated_test!(freeing_a_stale_copy_never_frees_a_live_state, 20, || {
    for name in MODELS {
        let f = Fmu::initialized(name);
        let mut s1 = null_mut();
        assert_eq!(f.get_state(&mut s1), OK);
        let mut copy = s1;
        assert_eq!(f.free_state(&mut s1), OK);
        // A new state may get the same address; the stale copy must still be refused.
        let mut s2 = null_mut();
        assert_eq!(f.get_state(&mut s2), OK);
        assert_eq!(f.free_state(&mut copy), ERROR, "{name}: stale copy freed");
        assert!(f.logged("FMUstate"), "{:?}", f.messages());
        assert_eq!(f.set_state(s2), OK, "{name}: the live state was lost");
        assert_eq!(f.set_state(copy), ERROR);
        assert_eq!(f.free_state(&mut s2), OK);
        assert_eq!(f.free_state(&mut s2), OK, "freeing null is a no-op");
    }
});

isolated_test!(
    two_threads_on_one_instance_get_a_busy_error_never_undefined_behaviour,
    60,
    || {
        let f = Fmu::initialized("FlexibleJointMrac");
        let c = f.c as usize;
        let n_real = f.m.reals.len();
        let busy = AtomicUsize::new(0);
        std::thread::scope(|scope| {
            scope.spawn(|| {
                let vrs: Vec<Vr> = (0..n_real as Vr).collect();
                let mut out = vec![0.0; n_real];
                for _ in 0..200_000 {
                    let st = unsafe {
                        fmi2GetReal(c as Component, vrs.as_ptr(), n_real, out.as_mut_ptr())
                    };
                    match st {
                        OK => {}
                        ERROR => {
                            busy.fetch_add(1, Ordering::Relaxed);
                        }
                        other => panic!("fmi2GetReal from a second thread: status {other}"),
                    }
                }
            });
            let mut t = 0.0;
            for _ in 0..20_000 {
                match f.step(t, 1e-3) {
                    OK => t += 1e-3,
                    ERROR => {
                        busy.fetch_add(1, Ordering::Relaxed);
                    }
                    other => panic!("fmi2DoStep: status {other}"),
                }
            }
        });
        // Every refusal was the busy guard (an instance in the error state would refuse steps
        // with "illegal call sequence" instead).
        let msgs = f.messages();
        assert!(
            msgs.iter().all(|m| m.contains("busy")),
            "{:?}",
            &msgs[..msgs.len().min(5)]
        );
    }
);

isolated_test!(
    counts_above_isize_max_are_refused_before_a_slice_is_formed,
    20,
    || {
        let vr: [Vr; 1] = [0];
        let mut rv = [0.0f64; 1];
        let mut iv = [0 as c_int; 1];
        let cats = [c"logAll".as_ptr()];
        let byte = [0 as c_char; 1];
        let (rvp, ivp) = (rv.as_mut_ptr(), iv.as_mut_ptr());
        // Above isize::MAX bytes whatever the element type; the third count only for the 8-byte
        // elements of fmi2GetReal and fmi2SetReal (the first two calls).
        for (k, n) in [
            usize::MAX,
            isize::MAX as usize + 1,
            isize::MAX as usize / 8 + 1,
        ]
        .into_iter()
        .enumerate()
        {
            // Each call on a fresh instance, so the size check (not the error state) refuses it.
            let calls: [(&str, &dyn Fn(Component) -> Status); 8] = [
                ("fmi2GetReal", &|c| unsafe {
                    fmi2GetReal(c, vr.as_ptr(), n, rvp)
                }),
                ("fmi2SetReal", &|c| unsafe {
                    fmi2SetReal(c, vr.as_ptr(), n, rvp)
                }),
                ("fmi2GetInteger", &|c| unsafe {
                    fmi2GetInteger(c, vr.as_ptr(), n, ivp)
                }),
                ("fmi2SetInteger", &|c| unsafe {
                    fmi2SetInteger(c, vr.as_ptr(), n, ivp)
                }),
                ("fmi2GetBoolean", &|c| unsafe {
                    fmi2GetBoolean(c, vr.as_ptr(), n, ivp)
                }),
                ("fmi2SetBoolean", &|c| unsafe {
                    fmi2SetBoolean(c, vr.as_ptr(), n, ivp)
                }),
                ("fmi2SetDebugLogging", &|c| unsafe {
                    fmi2SetDebugLogging(c, 1, n, cats.as_ptr())
                }),
                ("fmi2DeSerializeFMUstate", &|c| {
                    let mut s = null_mut();
                    let st = unsafe { fmi2DeSerializeFMUstate(c, byte.as_ptr(), n, &mut s) };
                    assert!(s.is_null());
                    st
                }),
            ];
            for (function, call) in calls.into_iter().take(if k == 2 { 2 } else { 8 }) {
                let f = Fmu::initialized("FlexibleJoint");
                assert_eq!(call(f.c), ERROR, "{function} with n = {n}");
                assert!(
                    f.logged("too large") || f.logged("exceeds"),
                    "{function}: {:?}",
                    f.messages()
                );
            }
        }
    }
);

// ------------------------------------------------------------------ what already holds

isolated_test!(every_model_round_trips_a_state_and_steps_on, 30, || {
    for name in MODELS {
        let (f, b) = saved(name, 10);
        let mut s = null_mut();
        assert_eq!(f.deserialize(&b, &mut s), OK, "{name}: {:?}", f.messages());
        assert_eq!(f.set_state(s), OK);
        let st = f.step(0.01, 1e-3);
        assert!(st == OK || st == DISCARD, "{name}: {st}");
        assert_eq!(f.free_state(&mut s), OK);
    }
});
