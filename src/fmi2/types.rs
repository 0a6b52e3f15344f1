//! C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

use libc::{c_char, c_double, c_int, c_uint, c_void, size_t};

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Real = c_double;
pub type Fmi2Integer = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2Char = c_char;
pub type Fmi2String = *const Fmi2Char;
pub type Fmi2Byte = c_char;
/// The `size_t` of fmi2TypesPlatform.h: array lengths and serialized-state sizes.
pub type SizeT = size_t;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// fmi2Status: the engine's status, whose values are FMI 2.0's.
pub use crate::engine::Status;

/// fmi2Type.
pub const FMI2_MODEL_EXCHANGE: c_int = 0;
pub const FMI2_CO_SIMULATION: c_int = 1;

/// fmi2StatusKind.
pub const FMI2_DO_STEP_STATUS: c_int = 0;
pub const FMI2_PENDING_STATUS: c_int = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
pub const FMI2_TERMINATED: c_int = 3;

/// The variadic logger: always called with the format "%s" and the message as its argument.
pub type Logger =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Status, Fmi2String, Fmi2String, ...);
pub type AllocateMemory = unsafe extern "C" fn(size_t, size_t) -> *mut c_void;
pub type FreeMemory = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, Status);

/// fmi2CallbackFunctions. Every pointer may be null; only the logger is used (we allocate in Rust
/// and declare canNotUseMemoryManagementFunctions).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<AllocateMemory>,
    pub free_memory: Option<FreeMemory>,
    pub step_finished: Option<StepFinished>,
    pub component_environment: Fmi2ComponentEnvironment,
}
