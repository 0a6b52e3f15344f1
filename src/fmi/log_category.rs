//! Log categories declared in every modelDescription.xml and honoured by SetDebugLogging.

/// Status categories are enabled by default so a master always sees why a call failed;
/// `logCalls` traces every call and is enabled by `loggingOn` or by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCategory {
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    Calls,
    All,
}

impl LogCategory {
    /// Every category, in the order of the XML.
    pub const ALL: [LogCategory; 6] = [
        LogCategory::StatusWarning,
        LogCategory::StatusDiscard,
        LogCategory::StatusError,
        LogCategory::StatusFatal,
        LogCategory::Calls,
        LogCategory::All,
    ];
    pub const COUNT: usize = Self::ALL.len();

    pub fn name(self) -> &'static str {
        match self {
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusDiscard => "logStatusDiscard",
            LogCategory::StatusError => "logStatusError",
            LogCategory::StatusFatal => "logStatusFatal",
            LogCategory::Calls => "logCalls",
            LogCategory::All => "logAll",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            LogCategory::StatusWarning => "warnings",
            LogCategory::StatusDiscard => "discarded steps (e.g. the closed loop diverged)",
            LogCategory::StatusError => {
                "errors: illegal call sequences, bad arguments, refused parameters"
            }
            LogCategory::StatusFatal => "fatal errors (an internal panic was caught)",
            LogCategory::Calls => "a trace line for every fmi2 function call",
            LogCategory::All => "all of the above",
        }
    }

    pub fn by_name(name: &str) -> Option<LogCategory> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    pub fn index(self) -> usize {
        self as usize
    }
}
