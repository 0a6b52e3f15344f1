//! C types of the FMI 3.0 API (fmi3PlatformTypes.h, fmi3FunctionTypes.h). The fixed-width
//! integers (`int32_t`, `uint32_t`, ...) are Rust's own `i32`, `u32`, ... (libc deprecates its
//! aliases of them); C99 `bool` is Rust's `bool`.

use libc::{c_char, c_double, c_void, size_t};

/// fmi3Instance: the handle of an instance (a `Handle` inside).
pub type Fmi3Instance = *mut c_void;
/// fmi3InstanceEnvironment: the master's pointer, handed back to its logger.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// fmi3FMUState: an opaque token of the FMU-state registry.
pub type Fmi3FmuState = *mut c_void;
/// fmi3ValueReference (uint32_t).
pub type Fmi3ValueReference = u32;
/// fmi3Float64.
pub type Fmi3Float64 = c_double;
/// fmi3Int32 (int32_t).
pub type Fmi3Int32 = i32;
/// fmi3Boolean (C99 bool).
pub type Fmi3Boolean = bool;
/// fmi3Char.
pub type Fmi3Char = c_char;
/// fmi3String.
pub type Fmi3String = *const Fmi3Char;
/// The `size_t` of fmi3PlatformTypes.h: array lengths and serialized-state sizes.
pub type SizeT = size_t;

/// fmi3Status: the engine's status, whose values are FMI 3.0's.
pub use crate::engine::Status;

/// fmi3LogMessageCallback(instanceEnvironment, status, category, message).
pub type LogMessage = unsafe extern "C" fn(Fmi3InstanceEnvironment, Status, Fmi3String, Fmi3String);
