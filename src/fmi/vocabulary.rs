//! The FMI vocabulary shared by every standard version: causality, variability, initial, types
//! and units. Dependency-free: `build.rs` includes this module to write modelDescription.xml.

/// What a variable is to the master (FMI's `causality`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before (or, tunable, between) steps.
    Parameter,
    /// Set by the master at every step.
    Input,
    /// Computed by the FMU.
    Output,
    /// Computed inside the FMU and readable, not connected: the state derivatives of Model Exchange.
    Local,
}

impl Causality {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// When a variable may change (FMI's `variability`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Only before initialization ends.
    Fixed,
    /// Also between steps (the model re-checks it).
    Tunable,
    /// Only at steps or events (Integers, Booleans, clocked variables).
    Discrete,
    /// At any time (Reals).
    Continuous,
}

impl Variability {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// How a variable's initial value is determined (FMI's `initial`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value.
    Exact,
    /// Computed by the FMU during initialization.
    Calculated,
}

impl Initial {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// An enumeration type (declared once in TypeDefinitions, referenced by name).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumType {
    /// The type's name (a variable's `declaredType`).
    pub name: &'static str,
    /// (item name, description); item values are 1, 2, ... in this order.
    pub items: &'static [(&'static str, &'static str)],
}

impl EnumType {
    /// The message refusing `value` for the parameter `parameter`, listing the items:
    /// "fuzzyModel = 7 must be 1 (EFM) or 2 (LFM)".
    pub fn refusal(&self, parameter: &str, value: i32) -> String {
        let items: Vec<String> = self
            .items
            .iter()
            .enumerate()
            .map(|(k, (name, _))| format!("{} ({name})", k + 1))
            .collect();
        let list = match items.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => "one of no items".to_string(),
        };
        format!("{parameter} = {value} must be {list}")
    }
}

/// A variable's type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VarType {
    /// 64-bit floating point (FMI 3.0 Float64).
    Real,
    /// 32-bit integer (FMI 3.0 Int32).
    Integer,
    /// Boolean.
    Boolean,
    /// An item of the enumeration type (1-based).
    Enumeration(&'static EnumType),
}

impl VarType {
    /// The type as a reader sees it: Real, Integer, Boolean or the enumeration's name.
    pub fn display_name(&self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::Enumeration(e) => e.name,
        }
    }

    /// The base type whose value-reference space (and Get/Set function) the variable uses.
    pub const fn base(&self) -> BaseType {
        match self {
            VarType::Real => BaseType::Real,
            VarType::Integer | VarType::Enumeration(_) => BaseType::Integer,
            VarType::Boolean => BaseType::Boolean,
        }
    }
}

/// The value-reference space a variable lives in (FMI 2.0: one per Get/Set type).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    /// Reals.
    Real,
    /// Integers and enumerations.
    Integer,
    /// Booleans.
    Boolean,
}

impl BaseType {
    /// Every base type.
    pub const ALL: [BaseType; 3] = [BaseType::Real, BaseType::Integer, BaseType::Boolean];
}

/// A unit of measure with its SI base-unit exponents (kg, m, s, A, rad), for UnitDefinitions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDef {
    /// The unit's name, as variables cite it ("N.m/rad").
    pub name: &'static str,
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of A (ampere).
    pub a: i32,
    /// Exponent of rad.
    pub rad: i32,
}

impl UnitDef {
    /// A unit from its exponents of [kg, m, s, rad].
    pub const fn new(name: &'static str, [kg, m, s, rad]: [i32; 4]) -> Self {
        Self::electrical(name, [kg, m, s, 0, rad])
    }

    /// A unit from its exponents of [kg, m, s, A, rad] (the electrical units: V, A, Ω, H).
    pub const fn electrical(name: &'static str, [kg, m, s, a, rad]: [i32; 5]) -> Self {
        Self {
            name,
            kg,
            m,
            s,
            a,
            rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::EnumType;

    #[test]
    fn refusal_lists_every_item() {
        let t = EnumType {
            name: "T",
            items: &[("a", ""), ("b", ""), ("c", "")],
        };
        assert_eq!(t.refusal("p", 7), "p = 7 must be 1 (a), 2 (b) or 3 (c)");
        let one = EnumType {
            name: "O",
            items: &[("only", "")],
        };
        assert_eq!(one.refusal("q", 0), "q = 0 must be 1 (only)");
    }
}
