//! The FMI 3.0 C ABI as the `fmi3_call_sequences` target calls it: every exported `fmi3*`
//! function declared by its C name (fmi3FunctionTypes.h), and the FMI 3.0 variables of each
//! model (value reference, type, element count) in one function, `variables`.

#![allow(non_snake_case, clippy::too_many_arguments)]

use super::{models, ModelInfo, Status};
use std::ffi::{c_char, c_void};

pub type Instance = *mut c_void;
pub type FmuState = *mut c_void;
pub type Vr = u32;
/// fmi3LogMessageCallback(instanceEnvironment, status, category, message).
pub type LogMessage = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);
type P = *mut c_void;

extern "C" {
    pub fn fmi3GetVersion() -> *const c_char;
    pub fn fmi3SetDebugLogging(
        c: Instance,
        on: bool,
        n: usize,
        categories: *const *const c_char,
    ) -> Status;
    pub fn fmi3InstantiateModelExchange(
        name: *const c_char,
        token: *const c_char,
        resources: *const c_char,
        visible: bool,
        logging_on: bool,
        env: *mut c_void,
        log: Option<LogMessage>,
    ) -> Instance;
    pub fn fmi3InstantiateCoSimulation(
        name: *const c_char,
        token: *const c_char,
        resources: *const c_char,
        visible: bool,
        logging_on: bool,
        event_mode_used: bool,
        early_return_allowed: bool,
        required: *const Vr,
        n_required: usize,
        env: *mut c_void,
        log: Option<LogMessage>,
        intermediate_update: P,
    ) -> Instance;
    pub fn fmi3InstantiateScheduledExecution(
        name: *const c_char,
        token: *const c_char,
        resources: *const c_char,
        visible: bool,
        logging_on: bool,
        env: *mut c_void,
        log: Option<LogMessage>,
        clock_update: P,
        lock: P,
        unlock: P,
    ) -> Instance;
    pub fn fmi3FreeInstance(c: Instance);
    pub fn fmi3EnterInitializationMode(
        c: Instance,
        tol_defined: bool,
        tol: f64,
        start: f64,
        stop_defined: bool,
        stop: f64,
    ) -> Status;
    pub fn fmi3ExitInitializationMode(c: Instance) -> Status;
    pub fn fmi3EnterEventMode(c: Instance) -> Status;
    pub fn fmi3Terminate(c: Instance) -> Status;
    pub fn fmi3Reset(c: Instance) -> Status;

    pub fn fmi3GetFloat32(c: Instance, vr: *const Vr, nvr: usize, v: *mut f32, n: usize) -> Status;
    pub fn fmi3GetFloat64(c: Instance, vr: *const Vr, nvr: usize, v: *mut f64, n: usize) -> Status;
    pub fn fmi3GetInt8(c: Instance, vr: *const Vr, nvr: usize, v: *mut i8, n: usize) -> Status;
    pub fn fmi3GetUInt8(c: Instance, vr: *const Vr, nvr: usize, v: *mut u8, n: usize) -> Status;
    pub fn fmi3GetInt16(c: Instance, vr: *const Vr, nvr: usize, v: *mut i16, n: usize) -> Status;
    pub fn fmi3GetUInt16(c: Instance, vr: *const Vr, nvr: usize, v: *mut u16, n: usize) -> Status;
    pub fn fmi3GetInt32(c: Instance, vr: *const Vr, nvr: usize, v: *mut i32, n: usize) -> Status;
    pub fn fmi3GetUInt32(c: Instance, vr: *const Vr, nvr: usize, v: *mut u32, n: usize) -> Status;
    pub fn fmi3GetInt64(c: Instance, vr: *const Vr, nvr: usize, v: *mut i64, n: usize) -> Status;
    pub fn fmi3GetUInt64(c: Instance, vr: *const Vr, nvr: usize, v: *mut u64, n: usize) -> Status;
    pub fn fmi3GetBoolean(c: Instance, vr: *const Vr, nvr: usize, v: *mut bool, n: usize)
        -> Status;
    pub fn fmi3GetString(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        v: *mut *const c_char,
        n: usize,
    ) -> Status;
    pub fn fmi3GetBinary(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        sizes: *mut usize,
        v: *mut *const u8,
        n: usize,
    ) -> Status;
    pub fn fmi3GetClock(c: Instance, vr: *const Vr, nvr: usize, v: *mut bool) -> Status;
    pub fn fmi3SetFloat32(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        v: *const f32,
        n: usize,
    ) -> Status;
    pub fn fmi3SetFloat64(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        v: *const f64,
        n: usize,
    ) -> Status;
    pub fn fmi3SetInt8(c: Instance, vr: *const Vr, nvr: usize, v: *const i8, n: usize) -> Status;
    pub fn fmi3SetUInt8(c: Instance, vr: *const Vr, nvr: usize, v: *const u8, n: usize) -> Status;
    pub fn fmi3SetInt16(c: Instance, vr: *const Vr, nvr: usize, v: *const i16, n: usize) -> Status;
    pub fn fmi3SetUInt16(c: Instance, vr: *const Vr, nvr: usize, v: *const u16, n: usize)
        -> Status;
    pub fn fmi3SetInt32(c: Instance, vr: *const Vr, nvr: usize, v: *const i32, n: usize) -> Status;
    pub fn fmi3SetUInt32(c: Instance, vr: *const Vr, nvr: usize, v: *const u32, n: usize)
        -> Status;
    pub fn fmi3SetInt64(c: Instance, vr: *const Vr, nvr: usize, v: *const i64, n: usize) -> Status;
    pub fn fmi3SetUInt64(c: Instance, vr: *const Vr, nvr: usize, v: *const u64, n: usize)
        -> Status;
    pub fn fmi3SetBoolean(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        v: *const bool,
        n: usize,
    ) -> Status;
    pub fn fmi3SetString(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        v: *const *const c_char,
        n: usize,
    ) -> Status;
    pub fn fmi3SetBinary(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        sizes: *const usize,
        v: *const *const u8,
        n: usize,
    ) -> Status;
    pub fn fmi3SetClock(c: Instance, vr: *const Vr, nvr: usize, v: *const bool) -> Status;

    pub fn fmi3GetNumberOfVariableDependencies(c: Instance, vr: Vr, n: *mut usize) -> Status;
    pub fn fmi3GetVariableDependencies(
        c: Instance,
        dependent: Vr,
        element_of_dependent: *mut usize,
        independents: *mut Vr,
        element_of_independents: *mut usize,
        kinds: *mut i32,
        n: usize,
    ) -> Status;
    pub fn fmi3GetFMUState(c: Instance, s: *mut FmuState) -> Status;
    pub fn fmi3SetFMUState(c: Instance, s: FmuState) -> Status;
    pub fn fmi3FreeFMUState(c: Instance, s: *mut FmuState) -> Status;
    pub fn fmi3SerializedFMUStateSize(c: Instance, s: FmuState, size: *mut usize) -> Status;
    pub fn fmi3SerializeFMUState(c: Instance, s: FmuState, bytes: *mut u8, size: usize) -> Status;
    pub fn fmi3DeserializeFMUState(
        c: Instance,
        bytes: *const u8,
        size: usize,
        s: *mut FmuState,
    ) -> Status;
    pub fn fmi3GetDirectionalDerivative(
        c: Instance,
        unknowns: *const Vr,
        n_unknowns: usize,
        knowns: *const Vr,
        n_knowns: usize,
        seed: *const f64,
        n_seed: usize,
        sensitivity: *mut f64,
        n_sensitivity: usize,
    ) -> Status;
    pub fn fmi3GetAdjointDerivative(
        c: Instance,
        unknowns: *const Vr,
        n_unknowns: usize,
        knowns: *const Vr,
        n_knowns: usize,
        seed: *const f64,
        n_seed: usize,
        sensitivity: *mut f64,
        n_sensitivity: usize,
    ) -> Status;
    pub fn fmi3EnterConfigurationMode(c: Instance) -> Status;
    pub fn fmi3ExitConfigurationMode(c: Instance) -> Status;
    pub fn fmi3GetIntervalDecimal(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        intervals: *mut f64,
        qualifiers: *mut i32,
    ) -> Status;
    pub fn fmi3GetIntervalFraction(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        counters: *mut u64,
        resolutions: *mut u64,
        qualifiers: *mut i32,
    ) -> Status;
    pub fn fmi3GetShiftDecimal(c: Instance, vr: *const Vr, nvr: usize, shifts: *mut f64) -> Status;
    pub fn fmi3GetShiftFraction(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        counters: *mut u64,
        resolutions: *mut u64,
    ) -> Status;
    pub fn fmi3SetIntervalDecimal(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        intervals: *const f64,
    ) -> Status;
    pub fn fmi3SetIntervalFraction(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        counters: *const u64,
        resolutions: *const u64,
    ) -> Status;
    pub fn fmi3SetShiftDecimal(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        shifts: *const f64,
    ) -> Status;
    pub fn fmi3SetShiftFraction(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        counters: *const u64,
        resolutions: *const u64,
    ) -> Status;
    pub fn fmi3EvaluateDiscreteStates(c: Instance) -> Status;
    pub fn fmi3UpdateDiscreteStates(
        c: Instance,
        discrete_states_need_update: *mut bool,
        terminate: *mut bool,
        nominals_changed: *mut bool,
        values_changed: *mut bool,
        next_event_time_defined: *mut bool,
        next_event_time: *mut f64,
    ) -> Status;
    pub fn fmi3EnterContinuousTimeMode(c: Instance) -> Status;
    pub fn fmi3CompletedIntegratorStep(
        c: Instance,
        no_set_prior: bool,
        enter_event_mode: *mut bool,
        terminate: *mut bool,
    ) -> Status;
    pub fn fmi3SetTime(c: Instance, t: f64) -> Status;
    pub fn fmi3SetContinuousStates(c: Instance, x: *const f64, nx: usize) -> Status;
    pub fn fmi3GetContinuousStateDerivatives(c: Instance, dx: *mut f64, nx: usize) -> Status;
    pub fn fmi3GetEventIndicators(c: Instance, z: *mut f64, ni: usize) -> Status;
    pub fn fmi3GetContinuousStates(c: Instance, x: *mut f64, nx: usize) -> Status;
    pub fn fmi3GetNominalsOfContinuousStates(c: Instance, x: *mut f64, nx: usize) -> Status;
    pub fn fmi3GetNumberOfEventIndicators(c: Instance, n: *mut usize) -> Status;
    pub fn fmi3GetNumberOfContinuousStates(c: Instance, n: *mut usize) -> Status;
    pub fn fmi3EnterStepMode(c: Instance) -> Status;
    pub fn fmi3GetOutputDerivatives(
        c: Instance,
        vr: *const Vr,
        nvr: usize,
        orders: *const i32,
        v: *mut f64,
        n: usize,
    ) -> Status;
    pub fn fmi3DoStep(
        c: Instance,
        t: f64,
        h: f64,
        no_set_prior: bool,
        event_handling_needed: *mut bool,
        terminate: *mut bool,
        early_return: *mut bool,
        last_successful_time: *mut f64,
    ) -> Status;
    pub fn fmi3ActivateModelPartition(c: Instance, clock: Vr, t: f64) -> Status;
}

/// The FMI 3.0 types the models use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type3 {
    Float64,
    Int32,
    /// An enumeration.
    Int64,
    Boolean,
}

/// One FMI 3.0 variable: its value reference, type, number of elements (1 for a scalar) and
/// the start value of each element.
#[derive(Clone, Debug)]
pub struct Var3 {
    pub name: String,
    pub vr: Vr,
    pub ty: Type3,
    pub count: usize,
    pub causality: String,
    pub variability: String,
    pub starts: Vec<f64>,
}

/// The FMI 3.0 variables of model `m` (index into `models()`), `time` included. THE one place
/// that knows how FMI 3.0 value references and element counts derive from the model: the
/// library's own table (`tsfuzzy_fmu::fmi3::variables::Fmi3Variables`, the one public item of the
/// library this crate names besides the C functions: arrays with `Dimension` have the value
/// reference of their first element and move `count` values), `time` = 3000; the start value of
/// each element comes from the committed FMI 2.0 XML (by the element's scalar name).
pub fn variables(m: usize) -> &'static [Var3] {
    static V: std::sync::OnceLock<Vec<Vec<Var3>>> = std::sync::OnceLock::new();
    &V.get_or_init(|| models().iter().map(table).collect())[m]
}

fn table(m: &ModelInfo) -> Vec<Var3> {
    use tsfuzzy_fmu::fmi::vocabulary::BaseType;
    let spec = tsfuzzy_fmu::models::registry::MODELS
        .iter()
        .find(|s| s.model_identifier == m.identifier)
        .expect("model in the registry");
    let iface = (spec.interface)();
    let table = tsfuzzy_fmu::fmi3::variables::Fmi3Variables::new(iface);
    let mut out: Vec<Var3> = table
        .iter()
        .map(|v| Var3 {
            name: v.name.clone(),
            vr: v.value_reference,
            ty: match v.base {
                BaseType::Real => Type3::Float64,
                BaseType::Integer if v.enumeration => Type3::Int64,
                BaseType::Integer => Type3::Int32,
                BaseType::Boolean => Type3::Boolean,
            },
            count: v.count(),
            causality: v.causality.as_str().to_owned(),
            variability: v.variability.as_str().to_owned(),
            starts: v
                .elements
                .iter()
                .map(|&e| {
                    let name = &iface.variables[e].name;
                    m.vars
                        .iter()
                        .find(|x| &x.name == name)
                        .map_or(0.0, |x| x.start)
                })
                .collect(),
        })
        .collect();
    out.push(Var3 {
        name: "time".into(),
        vr: 3000,
        ty: Type3::Float64,
        count: 1,
        causality: "independent".into(),
        variability: "continuous".into(),
        starts: vec![0.0],
    });
    out
}
