//! Logging through the master's callback: category filtering (fmi2SetDebugLogging) and the
//! variadic call with "%s" so a '%' in a message can never be read as a format directive.
//! The FMI 3.0 layer logs through the same filter into its fixed-arity callback.

use super::types::{CallbackFunctions, Status};
use crate::fmi::log_category::LogCategory;
use std::ffi::{c_char, c_void, CString};

const N: usize = LogCategory::COUNT;

/// A fixed-arity message callback: (environment, status, category, message), the shape of
/// FMI 3.0's fmi3LogMessageCallback.
pub type MessageFn = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

/// Where messages go.
#[derive(Clone, Copy)]
pub enum Sink {
    /// fmi2CallbackLogger (variadic).
    Fmi2(CallbackFunctions),
    /// A `MessageFn` with its environment; `rewrite` adapts the text first (the FMI 3.0 layer
    /// renames the engine's FMI 2.0 function names).
    Message {
        environment: *mut c_void,
        callback: Option<MessageFn>,
        rewrite: fn(&str) -> String,
    },
}

/// The master's sink and instance name, plus the enabled categories.
#[derive(Clone)]
pub struct Log {
    sink: Sink,
    instance_name: CString,
    enabled: [bool; N],
}

// The component environment is an opaque pointer owned by the master, handed back unchanged;
// FMI lets a master drive different instances from different threads.
unsafe impl Send for Log {}

impl Log {
    pub fn new(callbacks: CallbackFunctions, instance_name: CString, logging_on: bool) -> Self {
        Self::with_sink(Sink::Fmi2(callbacks), instance_name, logging_on)
    }

    pub fn with_sink(sink: Sink, instance_name: CString, logging_on: bool) -> Self {
        let mut enabled = [false; N];
        for c in [
            LogCategory::StatusWarning,
            LogCategory::StatusDiscard,
            LogCategory::StatusError,
            LogCategory::StatusFatal,
        ] {
            enabled[c.index()] = true;
        }
        let mut log = Self {
            sink,
            instance_name,
            enabled,
        };
        if logging_on {
            log.enabled = [true; N];
        }
        log
    }

    /// fmi2SetDebugLogging: no categories means all of them.
    pub fn set_categories(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; N];
            return Ok(());
        }
        // Applied to a copy so a call naming an unknown category changes nothing.
        let mut enabled = self.enabled;
        for name in categories {
            let category = LogCategory::by_name(name).ok_or_else(|| {
                format!("fmi2SetDebugLogging: unknown log category \"{name}\"; nothing was changed")
            })?;
            if category == LogCategory::All {
                enabled = [on; N];
            } else {
                enabled[category.index()] = on;
            }
        }
        self.enabled = enabled;
        Ok(())
    }

    fn category_for(status: Status) -> LogCategory {
        match status {
            Status::Ok | Status::Pending => LogCategory::Calls,
            Status::Warning => LogCategory::StatusWarning,
            Status::Discard => LogCategory::StatusDiscard,
            Status::Error => LogCategory::StatusError,
            Status::Fatal => LogCategory::StatusFatal,
        }
    }

    /// Whether a trace of calls is wanted (lets callers skip formatting when it is not).
    pub fn tracing(&self) -> bool {
        self.enabled[LogCategory::Calls.index()]
    }

    pub fn log(&self, status: Status, message: &str) {
        let category = Self::category_for(status);
        if !self.enabled[category.index()] {
            return;
        }
        match self.sink {
            Sink::Fmi2(callbacks) => emit(
                &callbacks,
                &self.instance_name,
                status,
                category.name(),
                message,
            ),
            Sink::Message {
                environment,
                callback: Some(callback),
                rewrite,
            } => {
                let message = CString::new(rewrite(message).replace('\0', " ")).unwrap_or_default();
                let category = CString::new(category.name()).unwrap_or_default();
                // SAFETY: the master promised a valid callback for the lifetime of the
                // instance; both strings are NUL-terminated and outlive the call.
                unsafe { callback(environment, status, category.as_ptr(), message.as_ptr()) };
            }
            Sink::Message { callback: None, .. } => {}
        }
    }
}

/// Calls the logger if there is one. Interior NULs are replaced so the message survives.
pub fn emit(
    callbacks: &CallbackFunctions,
    instance_name: &CString,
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
