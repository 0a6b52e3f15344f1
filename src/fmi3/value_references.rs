//! FMI 3.0 value references are unique across all types (FMI 2.0's are per type): a Float64
//! keeps its FMI 2.0 value reference, an Int32 or Enumeration takes INT_BASE + it, a Boolean
//! BOOL_BASE + it, the independent variable `time` is TIME_VR and the sample clock CLOCK_VR.

use crate::fmi::interface::Variable;
use crate::fmi::vocabulary::BaseType;

/// An Int32 or Enumeration variable's FMI 3.0 value reference is this plus its FMI 2.0 one.
pub const INT_BASE: u32 = 1000;
/// A Boolean variable's FMI 3.0 value reference is this plus its FMI 2.0 one.
pub const BOOL_BASE: u32 = 2000;
/// The independent variable `time`.
pub const TIME_VR: u32 = 3000;
/// The periodic input clock of a sampled-data model (Scheduled Execution archive only).
pub const CLOCK_VR: u32 = 4000;
/// The name of the sample clock.
pub const CLOCK_NAME: &str = "sampleClock";

/// The FMI 3.0 value reference of a variable.
pub fn fmi3_vr(v: &Variable) -> u32 {
    v.value_reference
        + match v.var_type.base() {
            BaseType::Real => 0,
            BaseType::Integer => INT_BASE,
            BaseType::Boolean => BOOL_BASE,
        }
}
