//! Logging through the master's callback: category filtering (fmi2SetDebugLogging) and the
//! variadic call with "%s" so a '%' in a message can never be read as a format directive.

use super::types::{CallbackFunctions, Status};
use crate::models::log_categories::LOG_CATEGORIES;
use std::ffi::CString;

const WARNING: usize = 0;
const DISCARD: usize = 1;
const ERROR: usize = 2;
const FATAL: usize = 3;
const CALLS: usize = 4;
const ALL: usize = 5;

/// A copy of the master's callbacks and instance name, plus the enabled categories.
#[derive(Clone)]
pub struct Log {
    callbacks: CallbackFunctions,
    instance_name: CString,
    enabled: [bool; LOG_CATEGORIES.len()],
}

// The component environment is an opaque pointer owned by the master, handed back unchanged;
// FMI lets a master drive different instances from different threads.
unsafe impl Send for Log {}

impl Log {
    pub fn new(callbacks: CallbackFunctions, instance_name: CString, logging_on: bool) -> Self {
        let mut enabled = [false; LOG_CATEGORIES.len()];
        for e in &mut enabled[WARNING..=FATAL] {
            *e = true;
        }
        let mut log = Self {
            callbacks,
            instance_name,
            enabled,
        };
        if logging_on {
            log.enabled = [true; LOG_CATEGORIES.len()];
        }
        log
    }

    /// fmi2SetDebugLogging: no categories means all of them.
    pub fn set_categories(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        // Applied to a copy so a call naming an unknown category changes nothing.
        let mut enabled = self.enabled;
        for name in categories {
            let index = LOG_CATEGORIES
                .iter()
                .position(|(n, _)| n == name)
                .ok_or_else(|| {
                    format!(
                        "fmi2SetDebugLogging: unknown log category \"{name}\"; nothing was changed"
                    )
                })?;
            if index == ALL {
                enabled = [on; LOG_CATEGORIES.len()];
            } else {
                enabled[index] = on;
            }
        }
        self.enabled = enabled;
        Ok(())
    }

    fn category_for(status: Status) -> usize {
        match status {
            Status::Ok | Status::Pending => CALLS,
            Status::Warning => WARNING,
            Status::Discard => DISCARD,
            Status::Error => ERROR,
            Status::Fatal => FATAL,
        }
    }

    /// Whether a trace of calls is wanted (lets callers skip formatting when it is not).
    pub fn tracing(&self) -> bool {
        self.enabled[CALLS]
    }

    pub fn log(&self, status: Status, message: &str) {
        let category = Self::category_for(status);
        if !self.enabled[category] {
            return;
        }
        emit(
            &self.callbacks,
            &self.instance_name,
            status,
            LOG_CATEGORIES[category].0,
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
