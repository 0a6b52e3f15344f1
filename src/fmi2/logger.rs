//! Logging through the master's callback: category filtering (fmi2SetDebugLogging) and the
//! variadic call with "%s" so a '%' in a message can never be read as a format directive.

use super::types::{CallbackFunctions, Status};
use crate::fmi::log_category::LogCategory;
use std::ffi::CString;

const N: usize = LogCategory::COUNT;

/// A copy of the master's callbacks and instance name, plus the enabled categories.
#[derive(Clone)]
pub struct Log {
    callbacks: CallbackFunctions,
    instance_name: CString,
    enabled: [bool; N],
}

// The component environment is an opaque pointer owned by the master, handed back unchanged;
// FMI lets a master drive different instances from different threads.
unsafe impl Send for Log {}

impl Log {
    pub fn new(callbacks: CallbackFunctions, instance_name: CString, logging_on: bool) -> Self {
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
            callbacks,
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
        emit(
            &self.callbacks,
            &self.instance_name,
            status,
            category.name(),
            message,
        );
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
