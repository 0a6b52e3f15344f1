//! Log categories declared in every modelDescription.xml and honoured by fmi2SetDebugLogging.
//! Dependency-free: included by build.rs.

/// (name, description). Status categories are enabled by default so a master always sees why a
/// call failed; `logCalls` traces every fmi2 call and is enabled by `loggingOn` or by name.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "warnings"),
    (
        "logStatusDiscard",
        "discarded steps (e.g. the closed loop diverged)",
    ),
    (
        "logStatusError",
        "errors: illegal call sequences, bad arguments, refused parameters",
    ),
    (
        "logStatusFatal",
        "fatal errors (an internal panic was caught)",
    ),
    ("logCalls", "a trace line for every fmi2 function call"),
    ("logAll", "all of the above"),
];
