//! C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

use libc::{c_char, c_double, c_int, c_uint, c_void, size_t};

/// fmi2Component: the handle of an instance (a `Handle` inside).
pub type Fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment: the master's pointer, handed back to its logger.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate: an opaque token of the FMU-state registry.
pub type Fmi2FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Fmi2ValueReference = c_uint;
/// fmi2Real.
pub type Fmi2Real = c_double;
/// fmi2Integer.
pub type Fmi2Integer = c_int;
/// fmi2Boolean.
pub type Fmi2Boolean = c_int;
/// fmi2Char.
pub type Fmi2Char = c_char;
/// fmi2String.
pub type Fmi2String = *const Fmi2Char;
/// fmi2Byte.
pub type Fmi2Byte = c_char;
/// The `size_t` of fmi2TypesPlatform.h: array lengths and serialized-state sizes.
pub type SizeT = size_t;

/// fmi2True.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// fmi2False.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// fmi2Status: the engine's status, whose values are FMI 2.0's.
pub use crate::engine::Status;

/// fmi2Type fmi2ModelExchange.
pub const FMI2_MODEL_EXCHANGE: c_int = 0;
/// fmi2Type fmi2CoSimulation.
pub const FMI2_CO_SIMULATION: c_int = 1;

/// fmi2StatusKind fmi2DoStepStatus.
pub const FMI2_DO_STEP_STATUS: c_int = 0;
/// fmi2StatusKind fmi2PendingStatus.
pub const FMI2_PENDING_STATUS: c_int = 1;
/// fmi2StatusKind fmi2LastSuccessfulTime.
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
/// fmi2StatusKind fmi2Terminated.
pub const FMI2_TERMINATED: c_int = 3;

/// The variadic logger: always called with the format "%s" and the message as its argument.
pub type Logger =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Status, Fmi2String, Fmi2String, ...);
/// fmi2CallbackAllocateMemory (unused: the layer allocates in Rust).
pub type AllocateMemory = unsafe extern "C" fn(size_t, size_t) -> *mut c_void;
/// fmi2CallbackFreeMemory (unused).
pub type FreeMemory = unsafe extern "C" fn(*mut c_void);
/// fmi2StepFinished (unused: steps are synchronous).
pub type StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, Status);

/// fmi2CallbackFunctions. Every pointer may be null; only the logger is used (we allocate in Rust
/// and declare canNotUseMemoryManagementFunctions).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    /// The master's logger.
    pub logger: Option<Logger>,
    /// Unused (canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<AllocateMemory>,
    /// Unused.
    pub free_memory: Option<FreeMemory>,
    /// Unused (no asynchronous steps).
    pub step_finished: Option<StepFinished>,
    /// Handed back to the logger.
    pub component_environment: Fmi2ComponentEnvironment,
}
