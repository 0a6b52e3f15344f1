//! The outcome of every call: fmi2Status and fmi3Status have the same values (FMI 3.0 drops
//! only `Pending`), so one `repr(C)` enum crosses both C boundaries unchanged.

/// fmi2Status / fmi3Status. Ordered by severity so the worse of two outcomes is `max`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK / fmi3OK.
    Ok = 0,
    /// fmi2Warning / fmi3Warning.
    Warning = 1,
    /// fmi2Discard / fmi3Discard: the step could not be completed, the instance is intact.
    Discard = 2,
    /// fmi2Error / fmi3Error: the call was wrong; the instance is in the error state.
    Error = 3,
    /// fmi2Fatal / fmi3Fatal: the instance is unusable.
    Fatal = 4,
    /// fmi2Pending (FMI 2.0 asynchronous steps only; never answered by this library).
    Pending = 5,
}
