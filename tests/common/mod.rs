//! Shared harness for the C-ABI tests: loads the built cdylib `libtsfuzzy_fmu.so` with libloading,
//! resolves all 34 FMI 2.0 functions as typed `extern "C"` pointers (mirroring
//! fmi2FunctionTypes.h), and provides a log collector reachable through componentEnvironment.
//!
//! Used by tests/c_abi.rs, tests/misuse.rs, tests/concurrency.rs and (via `#[path]`)
//! examples/lifecycle_cycles.rs. Set `TSFUZZY_FMU_LIB=/path/to/lib.so` to test another build.

#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

pub mod model_exchange;

use libloading::Library;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use tsfuzzy_fmu::engine::model::ModelSpec;
use tsfuzzy_fmu::fmi::{BaseType, Causality, Interface, VarType, Variability};
use tsfuzzy_fmu::models::registry;

// ------------------------------------------------------------------ C types (fmi2TypesPlatform.h)

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Vr = c_uint;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type FmiString = *const c_char;
pub type Byte = c_char;
/// fmi2Status as the C int it is.
pub type Status = c_int;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

pub const DO_STEP_STATUS: c_int = 0;
pub const PENDING_STATUS: c_int = 1;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

pub fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        _ => "<invalid status>",
    }
}

/// The logger as seen from Rust. The real type is variadic
/// (`..., fmi2String message, ...)`); the library always passes the format "%s" and exactly one
/// `const char*` vararg, which on x86_64 SysV is passed exactly like a sixth pointer argument.
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, FmiString, Status, FmiString, FmiString, FmiString);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

// ------------------------------------------------------------------ the 34 functions

macro_rules! fmi_api {
    ($($field:ident : $sym:literal => $ty:ty,)*) => {
        /// Every FMI 2.0 Co-Simulation function, resolved by name.
        pub struct Api {
            pub lib: Library,
            pub path: PathBuf,
            $(pub $field: $ty,)*
        }

        /// The exported names, in fmi2Functions.h order.
        pub const FUNCTION_NAMES: &[&str] = &[$($sym,)*];

        impl Api {
            pub fn load(path: &Path) -> Result<Api, String> {
                // SAFETY: loading our own cdylib; its initialisers are Rust statics only.
                let lib = unsafe { Library::new(path) }
                    .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
                $(
                    // SAFETY: the symbol's C type is the one in fmi2FunctionTypes.h.
                    let $field: $ty = unsafe {
                        *lib.get::<$ty>(concat!($sym, "\0").as_bytes())
                            .map_err(|e| format!("symbol {} missing: {e}", $sym))?
                    };
                )*
                Ok(Api { lib, path: path.to_owned(), $($field,)* })
            }
        }
    };
}

fmi_api! {
    get_types_platform: "fmi2GetTypesPlatform" => unsafe extern "C" fn() -> *const c_char,
    get_version: "fmi2GetVersion" => unsafe extern "C" fn() -> *const c_char,
    set_debug_logging: "fmi2SetDebugLogging" => unsafe extern "C" fn(Component, Boolean, usize, *const FmiString) -> Status,
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(FmiString, c_int, FmiString, FmiString, *const CallbackFunctions, Boolean, Boolean) -> Component,
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(Component),
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(Component, Boolean, Real, Real, Boolean, Real) -> Status,
    enter_initialization_mode: "fmi2EnterInitializationMode" => unsafe extern "C" fn(Component) -> Status,
    exit_initialization_mode: "fmi2ExitInitializationMode" => unsafe extern "C" fn(Component) -> Status,
    terminate: "fmi2Terminate" => unsafe extern "C" fn(Component) -> Status,
    reset: "fmi2Reset" => unsafe extern "C" fn(Component) -> Status,
    get_real: "fmi2GetReal" => unsafe extern "C" fn(Component, *const Vr, usize, *mut Real) -> Status,
    get_integer: "fmi2GetInteger" => unsafe extern "C" fn(Component, *const Vr, usize, *mut Integer) -> Status,
    get_boolean: "fmi2GetBoolean" => unsafe extern "C" fn(Component, *const Vr, usize, *mut Boolean) -> Status,
    get_string: "fmi2GetString" => unsafe extern "C" fn(Component, *const Vr, usize, *mut FmiString) -> Status,
    set_real: "fmi2SetReal" => unsafe extern "C" fn(Component, *const Vr, usize, *const Real) -> Status,
    set_integer: "fmi2SetInteger" => unsafe extern "C" fn(Component, *const Vr, usize, *const Integer) -> Status,
    set_boolean: "fmi2SetBoolean" => unsafe extern "C" fn(Component, *const Vr, usize, *const Boolean) -> Status,
    set_string: "fmi2SetString" => unsafe extern "C" fn(Component, *const Vr, usize, *const FmiString) -> Status,
    get_fmu_state: "fmi2GetFMUstate" => unsafe extern "C" fn(Component, *mut FmuState) -> Status,
    set_fmu_state: "fmi2SetFMUstate" => unsafe extern "C" fn(Component, FmuState) -> Status,
    free_fmu_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(Component, *mut FmuState) -> Status,
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status,
    serialize_fmu_state: "fmi2SerializeFMUstate" => unsafe extern "C" fn(Component, FmuState, *mut Byte, usize) -> Status,
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => unsafe extern "C" fn(Component, *const Byte, usize, *mut FmuState) -> Status,
    get_directional_derivative: "fmi2GetDirectionalDerivative" => unsafe extern "C" fn(Component, *const Vr, usize, *const Vr, usize, *const Real, *mut Real) -> Status,
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => unsafe extern "C" fn(Component, *const Vr, usize, *const Integer, *const Real) -> Status,
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => unsafe extern "C" fn(Component, *const Vr, usize, *const Integer, *mut Real) -> Status,
    do_step: "fmi2DoStep" => unsafe extern "C" fn(Component, Real, Real, Boolean) -> Status,
    cancel_step: "fmi2CancelStep" => unsafe extern "C" fn(Component) -> Status,
    get_status: "fmi2GetStatus" => unsafe extern "C" fn(Component, c_int, *mut Status) -> Status,
    get_real_status: "fmi2GetRealStatus" => unsafe extern "C" fn(Component, c_int, *mut Real) -> Status,
    get_integer_status: "fmi2GetIntegerStatus" => unsafe extern "C" fn(Component, c_int, *mut Integer) -> Status,
    get_boolean_status: "fmi2GetBooleanStatus" => unsafe extern "C" fn(Component, c_int, *mut Boolean) -> Status,
    get_string_status: "fmi2GetStringStatus" => unsafe extern "C" fn(Component, c_int, *mut FmiString) -> Status,
}

/// `target/<profile>/libtsfuzzy_fmu.so` next to the running test/example binary, built with
/// `cargo build --lib` if it is missing.
pub fn library_path() -> PathBuf {
    if let Some(p) = std::env::var_os("TSFUZZY_FMU_LIB") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("current_exe");
    let mut dir = exe.parent().expect("exe dir").to_path_buf();
    // target/<profile>/deps/<test> or target/<profile>/examples/<example>
    if matches!(
        dir.file_name().and_then(|n| n.to_str()),
        Some("deps") | Some("examples")
    ) {
        dir.pop();
    }
    // Cargo only copies ("uplifts") the cdylib to target/<profile>/ when the library itself is
    // a build root (`cargo build --lib`); `cargo test` leaves a possibly stale copy there and
    // puts the fresh one, from the same rustc run as the rlib this test links, in deps/.
    // Take the newest of the two.
    let mtime = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let candidates = [
        dir.join("deps").join("libtsfuzzy_fmu.so"),
        dir.join("libtsfuzzy_fmu.so"),
    ];
    let newest = candidates
        .iter()
        .filter_map(|p| mtime(p).map(|t| (t, p.clone())))
        .max_by_key(|(t, _)| *t)
        .map(|(_, p)| p);
    if let Some(p) = newest {
        return p;
    }
    let so = dir.join("libtsfuzzy_fmu.so");
    if !so.exists() {
        let profile = dir.file_name().and_then(|n| n.to_str()).unwrap_or("debug");
        let profile = if profile == "debug" { "dev" } else { profile };
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let target_dir = dir.parent().expect("target dir").to_path_buf();
        eprintln!(
            "{} is missing: running `{cargo} build --lib --profile {profile}`",
            so.display()
        );
        let status = std::process::Command::new(&cargo)
            .args(["build", "--lib", "--profile", profile, "--target-dir"])
            .arg(&target_dir)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .expect("run cargo build --lib");
        assert!(status.success(), "cargo build --lib failed");
        assert!(
            so.exists(),
            "{} still missing after cargo build",
            so.display()
        );
    }
    so
}

/// The loaded library, once per process.
pub fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| Api::load(&library_path()).unwrap_or_else(|e| panic!("{e}")))
}

// ------------------------------------------------------------------ logging

#[derive(Clone, Debug)]
pub struct LogLine {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub format: String,
    pub message: String,
}

/// One per instance: componentEnvironment points at it, so parallel tests never mix logs.
#[derive(Default)]
pub struct Collector {
    pub lines: Mutex<Vec<LogLine>>,
    /// When false, lines are only counted (the fuzzer's hot path).
    pub keep: bool,
    pub count: std::sync::atomic::AtomicUsize,
    pub error_count: std::sync::atomic::AtomicUsize,
}

impl Collector {
    pub fn new() -> Box<Collector> {
        Box::new(Collector {
            keep: true,
            ..Default::default()
        })
    }
    pub fn counting() -> Box<Collector> {
        Box::new(Collector::default())
    }
    pub fn env(&self) -> *mut c_void {
        self as *const Collector as *mut c_void
    }
    pub fn lines(&self) -> Vec<LogLine> {
        self.lines.lock().unwrap().clone()
    }
    pub fn messages(&self) -> Vec<String> {
        self.lines().into_iter().map(|l| l.message).collect()
    }
    pub fn clear(&self) {
        self.lines.lock().unwrap().clear();
        self.count.store(0, std::sync::atomic::Ordering::Relaxed);
        self.error_count
            .store(0, std::sync::atomic::Ordering::Relaxed);
    }
    pub fn contains(&self, needle: &str) -> bool {
        self.lines().iter().any(|l| l.message.contains(needle))
    }
    pub fn errors(&self) -> usize {
        self.error_count.load(std::sync::atomic::Ordering::Relaxed)
    }
    pub fn total(&self) -> usize {
        self.count.load(std::sync::atomic::Ordering::Relaxed)
    }
}

unsafe fn cstr_lossy(p: *const c_char) -> String {
    if p.is_null() {
        "<null>".into()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// The logger callback. Panics must not unwind into C: the body is caught and aborts instead.
pub unsafe extern "C" fn logger(
    env: *mut c_void,
    instance: FmiString,
    status: Status,
    category: FmiString,
    format: FmiString,
    message: FmiString,
) {
    let r = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        let c = &*(env as *const Collector);
        c.count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if status == ERROR {
            c.error_count
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        let format = cstr_lossy(format);
        if !c.keep && format == "%s" {
            return;
        }
        // Only read the vararg when the format is the documented "%s".
        let message = if format == "%s" {
            cstr_lossy(message)
        } else {
            format!("<unexpected format {format:?}>")
        };
        c.lines.lock().unwrap().push(LogLine {
            instance: cstr_lossy(instance),
            status,
            category: cstr_lossy(category),
            format,
            message,
        });
    });
    if r.is_err() {
        std::process::abort();
    }
}

pub fn callbacks(collector: &Collector) -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: collector.env(),
    }
}

// ------------------------------------------------------------------ model metadata

/// What a test needs to know about a registered model, taken from its interface.
#[derive(Clone)]
pub struct ModelInfo {
    pub spec: &'static ModelSpec,
    pub iface: &'static Interface,
    pub guid: CString,
    pub n_real: u32,
    pub n_integer: u32,
    pub n_boolean: u32,
    pub real_inputs: Vec<Vr>,
    pub real_outputs: Vec<Vr>,
    pub real_params: Vec<Vr>,
    pub integer_params: Vec<Vr>,
    pub boolean_params: Vec<Vr>,
}

impl ModelInfo {
    pub fn new(spec: &'static ModelSpec) -> ModelInfo {
        let iface = (spec.interface)();
        let pick = |base: BaseType, causality: Causality| -> Vec<Vr> {
            iface
                .variables
                .iter()
                .filter(|v| v.var_type.base() == base && v.causality == causality)
                .map(|v| v.value_reference)
                .collect()
        };
        ModelInfo {
            spec,
            iface,
            guid: CString::new(registry::guid_of(spec.model_identifier)).unwrap(),
            n_real: iface.count(BaseType::Real) as u32,
            n_integer: iface.count(BaseType::Integer) as u32,
            n_boolean: iface.count(BaseType::Boolean) as u32,
            real_inputs: pick(BaseType::Real, Causality::Input),
            real_outputs: pick(BaseType::Real, Causality::Output),
            real_params: pick(BaseType::Real, Causality::Parameter),
            integer_params: pick(BaseType::Integer, Causality::Parameter),
            boolean_params: pick(BaseType::Boolean, Causality::Parameter),
        }
    }

    pub fn name(&self) -> &'static str {
        self.spec.model_identifier
    }

    pub fn all_real_vrs(&self) -> Vec<Vr> {
        (0..self.n_real).collect()
    }

    pub fn variable(&self, base: BaseType, vr: Vr) -> Option<&'static tsfuzzy_fmu::fmi::Variable> {
        self.iface
            .variables
            .iter()
            .find(|v| v.var_type.base() == base && v.value_reference == vr)
    }

    /// FMI 2.0 (section 4.2.4 / table of fmi2SetXXX): before and during initialization the
    /// variables with a start value that are not calculated (inputs and parameters); after it only
    /// inputs and tunable parameters.
    pub fn settable(&self, base: BaseType, vr: Vr, stepping: bool) -> bool {
        match self.variable(base, vr) {
            None => false,
            Some(v) => match v.causality {
                Causality::Input => true,
                Causality::Parameter => !stepping || v.variability == Variability::Tunable,
                Causality::Output | Causality::Local => false,
            },
        }
    }

    /// Number of items of an enumeration variable, None for plain Integers.
    pub fn enum_items(&self, vr: Vr) -> Option<usize> {
        match self.variable(BaseType::Integer, vr).map(|v| &v.var_type) {
            Some(VarType::Enumeration(e)) => Some(e.items.len()),
            _ => None,
        }
    }
}

pub fn models() -> Vec<ModelInfo> {
    registry::MODELS.iter().map(ModelInfo::new).collect()
}

// ------------------------------------------------------------------ a thin instance wrapper

/// An instance with its own log collector; freed on drop.
pub struct Fmu {
    pub c: Component,
    pub log: Box<Collector>,
    pub info: ModelInfo,
    pub name: String,
}

// Instances may be moved to another thread (FMI allows any thread, one at a time).
unsafe impl Send for Fmu {}

impl Fmu {
    pub fn new(info: &ModelInfo, name: &str, logging_on: bool) -> Fmu {
        let log = Collector::new();
        Self::with_collector(info, name, logging_on, log)
    }

    pub fn with_collector(
        info: &ModelInfo,
        name: &str,
        logging_on: bool,
        log: Box<Collector>,
    ) -> Fmu {
        let api = api();
        let cb = callbacks(&log);
        let cname = CString::new(name).unwrap();
        let c = unsafe {
            (api.instantiate)(
                cname.as_ptr(),
                CO_SIMULATION,
                info.guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &cb,
                0,
                logging_on as Boolean,
            )
        };
        assert!(
            !c.is_null(),
            "fmi2Instantiate({}) returned NULL: {:?}",
            info.name(),
            log.messages()
        );
        Fmu {
            c,
            log,
            info: info.clone(),
            name: name.into(),
        }
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> Status {
        unsafe {
            (api().setup_experiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> Status {
        unsafe { (api().enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> Status {
        unsafe { (api().exit_initialization_mode)(self.c) }
    }
    pub fn terminate(&self) -> Status {
        unsafe { (api().terminate)(self.c) }
    }
    pub fn reset(&self) -> Status {
        unsafe { (api().reset)(self.c) }
    }
    /// setup(0) + enter + exit, asserting fmi2OK.
    pub fn initialize(&self) {
        assert_eq!(self.setup(0.0, None), OK, "{:?}", self.log.messages());
        assert_eq!(self.enter_init(), OK, "{:?}", self.log.messages());
        assert_eq!(self.exit_init(), OK, "{:?}", self.log.messages());
    }
    pub fn set_real(&self, vr: &[Vr], v: &[f64]) -> Status {
        assert_eq!(vr.len(), v.len());
        unsafe { (api().set_real)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn get_real(&self, vr: &[Vr]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vr.len()];
        let s = unsafe { (api().get_real)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_integer(&self, vr: &[Vr]) -> (Status, Vec<i32>) {
        let mut out = vec![i32::MIN; vr.len()];
        let s = unsafe { (api().get_integer)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_boolean(&self, vr: &[Vr]) -> (Status, Vec<i32>) {
        let mut out = vec![-1; vr.len()];
        let s = unsafe { (api().get_boolean)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe { (api().do_step)(self.c, t, h, 1) }
    }
    pub fn get_state(&self, s: &mut FmuState) -> Status {
        unsafe { (api().get_fmu_state)(self.c, s) }
    }
    pub fn set_state(&self, s: FmuState) -> Status {
        unsafe { (api().set_fmu_state)(self.c, s) }
    }
    pub fn free_state(&self, s: &mut FmuState) -> Status {
        unsafe { (api().free_fmu_state)(self.c, s) }
    }
    /// SerializedFMUstateSize + SerializeFMUstate, asserting fmi2OK.
    pub fn serialize(&self, s: FmuState) -> Vec<u8> {
        let mut size = 0usize;
        let st = unsafe { (api().serialized_fmu_state_size)(self.c, s, &mut size) };
        assert_eq!(st, OK, "{:?}", self.log.messages());
        let mut buf = vec![0u8; size];
        let st =
            unsafe { (api().serialize_fmu_state)(self.c, s, buf.as_mut_ptr() as *mut Byte, size) };
        assert_eq!(st, OK, "{:?}", self.log.messages());
        buf
    }
    pub fn deserialize(&self, bytes: &[u8], s: &mut FmuState) -> Status {
        unsafe {
            (api().deserialize_fmu_state)(self.c, bytes.as_ptr() as *const Byte, bytes.len(), s)
        }
    }

    /// Every log line must have used the "%s" format.
    pub fn assert_formats(&self) {
        for l in self.log.lines() {
            assert_eq!(
                l.format, "%s",
                "logger called with format {:?}: {l:?}",
                l.format
            );
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (api().free_instance)(self.c) }
    }
}

// ------------------------------------------------------------------ deterministic runs

/// Deterministic, bounded input for input `i` at step `k` of a run with `seed`.
pub fn input_value(seed: u64, i: usize, k: usize) -> f64 {
    let phase = (seed % 97) as f64 * 0.173 + i as f64 * 0.61;
    0.3 * ((k as f64) * 0.011 * (1.0 + i as f64 * 0.3 + (seed % 7) as f64 * 0.05) + phase).sin()
}

/// Set inputs, step `steps` times with h from `t0`, reading every Real after each step.
/// Returns the bit patterns of every Real after every step and the final time.
pub fn run_steps(
    fmu: &Fmu,
    seed: u64,
    k0: usize,
    steps: usize,
    t0: f64,
    h: f64,
) -> (Vec<u64>, f64) {
    let all = fmu.info.all_real_vrs();
    let inputs = fmu.info.real_inputs.clone();
    let mut vals = vec![0.0; inputs.len()];
    let mut bits = Vec::with_capacity(steps * all.len());
    let mut t = t0;
    for k in k0..k0 + steps {
        for (i, v) in vals.iter_mut().enumerate() {
            *v = input_value(seed, i, k);
        }
        if !inputs.is_empty() {
            assert_eq!(fmu.set_real(&inputs, &vals), OK, "{:?}", fmu.log.messages());
        }
        let s = fmu.do_step(t, h);
        assert_eq!(
            s,
            OK,
            "{} step {k} at t = {t}: {:?}",
            fmu.info.name(),
            fmu.log.messages()
        );
        t += h;
        let (s, out) = fmu.get_real(&all);
        assert_eq!(s, OK, "{:?}", fmu.log.messages());
        bits.extend(out.iter().map(|x| x.to_bits()));
    }
    (bits, t)
}

/// The first index where two bit vectors differ, for readable failures.
pub fn first_difference(a: &[u64], b: &[u64]) -> Option<(usize, f64, f64)> {
    if a.len() != b.len() {
        return Some((a.len().min(b.len()), f64::NAN, f64::NAN));
    }
    a.iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .map(|i| (i, f64::from_bits(a[i]), f64::from_bits(b[i])))
}
