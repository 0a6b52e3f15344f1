//! Logging of an instance: category filtering (fmi2SetDebugLogging / fmi3SetDebugLogging) in
//! front of the master's callback, which each binding wraps as a `Sink` (FMI 2.0's variadic
//! logger, FMI 3.0's fixed-arity message callback).

use super::Status;
use crate::fmi::log_category::LogCategory;
use std::ffi::{CStr, CString};
use std::sync::Arc;

const N: usize = LogCategory::COUNT;

/// Where an instance's messages go: the master's callback, called the way its standard says.
/// Called only for enabled categories, possibly from the thread of a refused concurrent call.
pub trait Sink: Send + Sync {
    /// Hand one message to the master (`category` is a log category name of modelDescription.xml).
    fn emit(&self, instance_name: &CStr, status: Status, category: &str, message: &str);
}

/// The master's sink and instance name, plus the enabled categories.
#[derive(Clone)]
pub struct Log {
    sink: Arc<dyn Sink>,
    instance_name: CString,
    enabled: [bool; N],
}

impl Log {
    /// The error and warning categories are on; all of them with `logging_on` (loggingOn).
    pub fn new(sink: Arc<dyn Sink>, instance_name: CString, logging_on: bool) -> Self {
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

    /// fmi2SetDebugLogging / fmi3SetDebugLogging (`function`, which a refusal names): no
    /// categories means all of them.
    pub fn set_categories(
        &mut self,
        function: &str,
        on: bool,
        categories: &[&str],
    ) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; N];
            return Ok(());
        }
        // Applied to a copy so a call naming an unknown category changes nothing.
        let mut enabled = self.enabled;
        for name in categories {
            let category = LogCategory::by_name(name).ok_or_else(|| {
                format!("{function}: unknown log category \"{name}\"; nothing was changed")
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

    /// Hand `message` to the sink if the category of `status` is enabled.
    pub fn log(&self, status: Status, message: &str) {
        let category = Self::category_for(status);
        if self.enabled[category.index()] {
            self.sink
                .emit(&self.instance_name, status, category.name(), message);
        }
    }
}
