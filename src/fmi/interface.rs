//! A model's interface expanded from its declarations into scalar variables with absolute
//! value references, checked against the FMI rules the declarations could break.

use super::declaration::{Decl, ModelDecl};
use super::vocabulary::{BaseType, Causality, UnitDef, VarType, Variability};

/// One scalar variable: its declaration (read through `Deref`: causality, type, start, ...)
/// with the expanded name, absolute value reference and description.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// The scalar's name: the declaration's, with indices for an array element (`x[1]`).
    pub name: String,
    /// The value reference a master uses (block base + declared offset + element).
    pub value_reference: u32,
    /// The declaration's description with the indices filled in.
    pub description: String,
    /// The declaration it expands from.
    pub decl: Decl,
}

impl std::ops::Deref for Variable {
    type Target = Decl;
    fn deref(&self) -> &Decl {
        &self.decl
    }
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

/// The whole interface of one FMU: identity, default experiment and variable table.
#[derive(Clone, Debug, PartialEq)]
pub struct Interface {
    /// The model identifier.
    pub model_identifier: &'static str,
    /// What the model is.
    pub description: &'static str,
    /// Default experiment: stop time (s).
    pub stop_time: f64,
    /// Default experiment: communication step (s).
    pub step_size: f64,
    /// The units variables may name.
    pub units: &'static [UnitDef],
    /// Every scalar variable, in the order of modelDescription.xml.
    pub variables: Vec<Variable>,
}

impl Interface {
    /// Expands and checks a model's declarations; Err names the offending variable.
    pub fn new(m: &ModelDecl) -> Result<Self, String> {
        let mut variables = Vec::new();
        for part in m.parts {
            for d in part.decls {
                let first = part.base.of(d.var_type.base()) + d.vr;
                for (name, offset, description) in d.expand() {
                    variables.push(Variable {
                        name,
                        value_reference: first + offset,
                        description,
                        decl: *d,
                    });
                }
            }
        }
        let iface = Interface {
            model_identifier: m.model_identifier,
            description: m.description,
            stop_time: m.stop_time,
            step_size: m.step_size,
            units: m.units,
            variables,
        };
        iface.check()?;
        if iface.variables.iter().filter(|v| v.sample_period).count() > 1 {
            return Err("more than one sample-period parameter".into());
        }
        Ok(iface)
    }

    /// Number of value references of a base type: its largest value reference + 1 (storage
    /// is indexed by value reference; unused references are refused by the directory).
    pub fn count(&self, base: BaseType) -> usize {
        self.variables
            .iter()
            .filter(|v| v.var_type.base() == base)
            .map(|v| v.value_reference as usize + 1)
            .max()
            .unwrap_or(0)
    }

    /// Look a variable up by name.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Model Exchange: (state, derivative) value-reference pairs in declaration order of the
    /// derivatives; empty for a model that offers Co-Simulation only.
    pub fn states(&self) -> Vec<(u32, u32)> {
        self.variables
            .iter()
            .filter_map(|d| {
                let state = self.by_name(d.derivative_of?)?;
                Some((state.value_reference, d.value_reference))
            })
            .collect()
    }

    /// The parameter that is the interval of the model's periodic input clock, if the model is
    /// a sampled-data model that offers FMI 3.0 Scheduled Execution.
    pub fn sample_period(&self) -> Option<&Variable> {
        self.variables.iter().find(|v| v.sample_period)
    }

    /// Whether the model has a Model Exchange interface (continuous states).
    pub fn has_model_exchange(&self) -> bool {
        self.variables.iter().any(|v| v.derivative_of.is_some())
    }

    /// The FMI rules a declaration could break, so a bad table fails the build, not fmpy.
    fn check(&self) -> Result<(), String> {
        for (i, a) in self.variables.iter().enumerate() {
            if a.description.is_empty() {
                return Err(format!("{} has no description", a.name));
            }
            if let Some(u) = a.unit {
                if !self.units.iter().any(|d| d.name == u) {
                    return Err(format!("{}: unit {u} is not in the model's units", a.name));
                }
            }
            for b in &self.variables[i + 1..] {
                if a.name == b.name {
                    return Err(format!("duplicate variable name {}", a.name));
                }
                if a.var_type.base() == b.var_type.base() && a.value_reference == b.value_reference
                {
                    return Err(format!("{} and {} share a value reference", a.name, b.name));
                }
            }
            if a.sample_period
                && (a.var_type != VarType::Real || a.causality != Causality::Parameter)
            {
                return Err(format!(
                    "{}: a sample period must be a Real parameter",
                    a.name
                ));
            }
            if let Some(state) = a.derivative_of {
                let ok = self.by_name(state).is_some_and(|s| {
                    s.var_type == VarType::Real && s.variability == Variability::Continuous
                });
                if !ok {
                    return Err(format!(
                        "{}: derivative of {state}, which is not a continuous Real variable",
                        a.name
                    ));
                }
            }
            let start_required = matches!(a.causality, Causality::Input | Causality::Parameter);
            if start_required != a.start.is_some() {
                return Err(format!(
                    "{}: start value must be given exactly for inputs and parameters",
                    a.name
                ));
            }
            if let Some(s) = a.start {
                if a.var_type == VarType::Real {
                    a.decl.check(s).map_err(|e| format!("start value: {e}"))?;
                }
            }
        }
        Ok(())
    }
}
