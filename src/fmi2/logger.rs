//! The FMI 2.0 logger as the engine's `Sink`: the variadic fmi2CallbackLogger, always called
//! with the format "%s" so a '%' in a message can never be read as a format directive.

use super::types::{CallbackFunctions, Status};
use crate::engine::logger::Sink;
use std::ffi::{CStr, CString};

/// The master's fmi2CallbackFunctions, copied at fmi2Instantiate.
pub struct Fmi2Logger(pub CallbackFunctions);

// SAFETY: the component environment is an opaque pointer owned by the master, handed back
// unchanged; FMI lets a master drive different instances from different threads.
unsafe impl Send for Fmi2Logger {}
// SAFETY: as for Send: nothing is read through the pointer here.
unsafe impl Sync for Fmi2Logger {}

impl Sink for Fmi2Logger {
    fn emit(&self, instance_name: &CStr, status: Status, category: &str, message: &str) {
        emit(&self.0, instance_name, status, category, message);
    }
}

/// Calls the logger if there is one. Interior NULs are replaced so the message survives.
pub fn emit(
    callbacks: &CallbackFunctions,
    instance_name: &CStr,
    status: Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = callbacks.logger else {
        return;
    };
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    let category = CString::new(category).unwrap_or_default();
    // SAFETY: the master promised a valid logger for the lifetime of the instance; all strings
    // are NUL-terminated and outlive the call; "%s" consumes exactly the one vararg we pass.
    unsafe {
        logger(
            callbacks.component_environment,
            instance_name.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}
