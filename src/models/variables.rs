//! The vocabulary of an FMU interface: variables with their FMI attributes, and the builder the
//! per-model declarations use. Dependency-free on purpose: `build.rs` includes this file to write
//! each modelDescription.xml, and the library uses the same tables for value-reference dispatch,
//! so the XML and the binary cannot disagree.

#![allow(dead_code)]

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    /// The attribute value in modelDescription.xml.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// An FMI 2.0 enumeration type (declared once in TypeDefinitions, referenced by name).
#[derive(Clone, Debug, PartialEq)]
pub struct EnumType {
    pub name: &'static str,
    /// (item name, description); item values are 1, 2, ... in this order.
    pub items: &'static [(&'static str, &'static str)],
}

#[derive(Clone, Debug, PartialEq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    Enumeration(EnumType),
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

    /// The FMI base type whose value-reference space (and fmi2Get/Set function) the variable uses.
    pub fn base(&self) -> BaseType {
        match self {
            VarType::Real => BaseType::Real,
            VarType::Integer | VarType::Enumeration(_) => BaseType::Integer,
            VarType::Boolean => BaseType::Boolean,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// Start value (Booleans as 0/1, Integers and enumerations as their integer value).
    pub start: Option<f64>,
    pub unit: Option<&'static str>,
    pub description: String,
}

impl Variable {
    /// Settable before and during initialization (FMI 2.0 table of fmi2SetXXX: variables with
    /// a start value that are not calculated).
    pub fn settable_before_step(&self) -> bool {
        matches!(self.causality, Causality::Input | Causality::Parameter)
    }

    /// Settable between steps: inputs and tunable parameters only.
    pub fn settable_while_stepping(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }
}

/// Handles to variables, typed by base type so a Real cannot be read as an Integer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealVar(pub u32);
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntVar(pub u32);
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoolVar(pub u32);

/// A unit of measure with its SI base-unit exponents (kg, m, s, rad), for UnitDefinitions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
}

/// Every unit any of our FMUs uses. Variables may only name units listed here (build.rs checks).
pub const UNITS: &[UnitDef] = &[
    UnitDef {
        name: "rad",
        kg: 0,
        m: 0,
        s: 0,
        rad: 1,
    },
    UnitDef {
        name: "rad/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 1,
    },
    UnitDef {
        name: "rad/s2",
        kg: 0,
        m: 0,
        s: -2,
        rad: 1,
    },
    UnitDef {
        name: "rad/s3",
        kg: 0,
        m: 0,
        s: -3,
        rad: 1,
    },
    UnitDef {
        name: "rad/s4",
        kg: 0,
        m: 0,
        s: -4,
        rad: 1,
    },
    UnitDef {
        name: "N.m",
        kg: 1,
        m: 2,
        s: -2,
        rad: 0,
    },
    UnitDef {
        name: "N.m/rad",
        kg: 1,
        m: 2,
        s: -2,
        rad: -1,
    },
    UnitDef {
        name: "kg",
        kg: 1,
        m: 0,
        s: 0,
        rad: 0,
    },
    UnitDef {
        name: "kg.m2",
        kg: 1,
        m: 2,
        s: 0,
        rad: 0,
    },
    UnitDef {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
        rad: 0,
    },
    UnitDef {
        name: "m/s2",
        kg: 0,
        m: 1,
        s: -2,
        rad: 0,
    },
    UnitDef {
        name: "s",
        kg: 0,
        m: 0,
        s: 1,
        rad: 0,
    },
    UnitDef {
        name: "1/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 0,
    },
];

/// The whole interface of one FMU: identity, default experiment and variable table.
#[derive(Clone, Debug, PartialEq)]
pub struct Interface {
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub stop_time: f64,
    pub step_size: f64,
    pub variables: Vec<Variable>,
    counts: [u32; 3],
}

impl Interface {
    pub fn new(model_identifier: &'static str, description: &'static str, stop_time: f64) -> Self {
        Self {
            model_identifier,
            description,
            stop_time,
            step_size: 1e-3,
            variables: Vec::new(),
            counts: [0; 3],
        }
    }

    /// Number of variables of a base type; their value references are 0..count.
    pub fn count(&self, base: BaseType) -> usize {
        self.counts[base as usize] as usize
    }

    fn push(
        &mut self,
        name: String,
        var_type: VarType,
        causality: Causality,
        start: Option<f64>,
        unit: Option<&'static str>,
        description: String,
    ) -> u32 {
        let base = var_type.base() as usize;
        let value_reference = self.counts[base];
        self.counts[base] += 1;
        let (variability, initial) = match (causality, &var_type) {
            (Causality::Parameter, _) => (Variability::Fixed, Some(Initial::Exact)),
            (_, VarType::Real) => (Variability::Continuous, None),
            _ => (Variability::Discrete, None),
        };
        let initial = if causality == Causality::Output {
            Some(Initial::Calculated)
        } else {
            initial
        };
        self.variables.push(Variable {
            name,
            value_reference,
            var_type,
            causality,
            variability,
            initial,
            start,
            unit,
            description,
        });
        value_reference
    }

    /// A fixed Real parameter.
    pub fn parameter(
        &mut self,
        name: impl Into<String>,
        start: f64,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> RealVar {
        RealVar(self.push(
            name.into(),
            VarType::Real,
            Causality::Parameter,
            Some(start),
            unit,
            description.into(),
        ))
    }

    /// A tunable Real parameter: a master may change it between steps; the model re-checks it.
    pub fn tunable_parameter(
        &mut self,
        name: impl Into<String>,
        start: f64,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> RealVar {
        let r = self.parameter(name, start, unit, description);
        self.mark_tunable();
        r
    }

    /// A tunable Boolean parameter.
    pub fn tunable_bool_parameter(
        &mut self,
        name: impl Into<String>,
        start: bool,
        description: impl Into<String>,
    ) -> BoolVar {
        let b = self.bool_parameter(name, start, description);
        self.mark_tunable();
        b
    }

    fn mark_tunable(&mut self) {
        if let Some(v) = self.variables.last_mut() {
            v.variability = Variability::Tunable;
        }
    }

    /// A fixed Boolean parameter.
    pub fn bool_parameter(
        &mut self,
        name: impl Into<String>,
        start: bool,
        description: impl Into<String>,
    ) -> BoolVar {
        let start = Some(if start { 1.0 } else { 0.0 });
        BoolVar(self.push(
            name.into(),
            VarType::Boolean,
            Causality::Parameter,
            start,
            None,
            description.into(),
        ))
    }

    /// A fixed enumeration parameter; `start` is the 1-based item number.
    pub fn enum_parameter(
        &mut self,
        name: impl Into<String>,
        ty: EnumType,
        start: i32,
        description: impl Into<String>,
    ) -> IntVar {
        IntVar(self.push(
            name.into(),
            VarType::Enumeration(ty),
            Causality::Parameter,
            Some(start as f64),
            None,
            description.into(),
        ))
    }

    /// A continuous Real input.
    pub fn input(
        &mut self,
        name: impl Into<String>,
        start: f64,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> RealVar {
        RealVar(self.push(
            name.into(),
            VarType::Real,
            Causality::Input,
            Some(start),
            unit,
            description.into(),
        ))
    }

    /// A continuous Real output, calculated by the FMU (no start value).
    pub fn output(
        &mut self,
        name: impl Into<String>,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> RealVar {
        RealVar(self.push(
            name.into(),
            VarType::Real,
            Causality::Output,
            None,
            unit,
            description.into(),
        ))
    }

    /// Look a variable up by name.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}
