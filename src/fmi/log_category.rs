//! Log categories declared in every modelDescription.xml and honoured by SetDebugLogging.

/// Status categories are enabled by default so a master always sees why a call failed;
/// `logCalls` traces every call and is enabled by `loggingOn` or by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCategory {
    /// `logStatusWarning`.
    StatusWarning,
    /// `logStatusDiscard`: discarded steps.
    StatusDiscard,
    /// `logStatusError`: why a call answered Error.
    StatusError,
    /// `logStatusFatal`: caught panics.
    StatusFatal,
    /// `logCalls`: one trace line per call.
    Calls,
    /// `logAll`: every category.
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
    /// The number of categories.
    pub const COUNT: usize = Self::ALL.len();

    /// The name masters pass to SetDebugLogging (and the XML declares).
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

    /// What the category logs (the XML's description).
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

    /// The category of a name from SetDebugLogging (None: unknown).
    pub fn by_name(name: &str) -> Option<LogCategory> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The position in [`LogCategory::ALL`], for a per-category table.
    pub fn index(self) -> usize {
        self as usize
    }
}
