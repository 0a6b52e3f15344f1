//! The FMI 3.0 modelDescription.xml of an `Interface`: the schema (fmi3ModelDescription.xsd and
//! the elements it includes) as `serde` structs that `quick-xml` writes and reads, and their
//! construction: Co-Simulation for every model, Model Exchange for a model that declares state
//! derivatives, Scheduled Execution for a sampled-data model. The instantiation token is the FMI
//! 2.0 GUID (a hash of the FMI 2.0 XML of the same declarations), so both archives of a model name
//! the same interface and the one binary checks both. The families x[1..4], K[1..3,1..4], ... of
//! the declarations are FMI 3.0 arrays with `Dimension`s (`variables.rs`).

use super::value_references::{CLOCK_NAME, CLOCK_VR, TIME_VR};
use super::variables::{Fmi3Variable, Fmi3Variables};
use crate::fmi::interface::{Interface, Variable};
use crate::fmi::schema::{
    self, Causality, DefaultExperiment, Initial, Item, LogCategories, UnitDefinitions, Variability,
    CAPABILITIES as CAN,
};
use crate::fmi::vocabulary::{self, VarType};
use serde::{Deserialize, Serialize};

/// `<fmiModelDescription>` of FMI 3.0.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    /// "3.0".
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// The model identifier.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// The FMI 2.0 GUID of the same declarations, so one binary checks both archives.
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: String,
    /// What the model is.
    #[serde(rename = "@description")]
    pub description: String,
    /// `AUTHOR`.
    #[serde(rename = "@author")]
    pub author: String,
    /// The crate version.
    #[serde(rename = "@version")]
    pub version: String,
    /// The crate licence.
    #[serde(rename = "@license")]
    pub license: String,
    /// `tsfuzzy_fmu <version>`.
    #[serde(rename = "@generationTool")]
    pub generation_tool: String,
    /// "structured" (`x`, `der(x)`).
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: String,
    /// Only for a model with continuous states (not in the Scheduled Execution archive).
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    /// Every model (not in the Scheduled Execution archive).
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub co_simulation: Option<CoSimulation>,
    /// Only in the Scheduled Execution archive.
    #[serde(
        rename = "ScheduledExecution",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub scheduled_execution: Option<ScheduledExecution>,
    /// The units some variable uses.
    #[serde(rename = "UnitDefinitions")]
    pub unit_definitions: UnitDefinitions,
    /// The enumeration types in use, if any.
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub type_definitions: Option<TypeDefinitions>,
    /// Every log category.
    #[serde(rename = "LogCategories")]
    pub log_categories: LogCategories,
    /// Start, stop time and step size.
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: DefaultExperiment,
    /// `time`, the clock (Scheduled Execution), then every variable or array.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// Outputs, state derivatives and initial unknowns.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

/// An interface element: `modelIdentifier`, the capabilities every FMI 3.0 interface type of
/// this layer states alike, then those of `$name`'s own (`$field` = `$value`).
macro_rules! interface_element {
    ($(#[$doc:meta])* $name:ident { $($attr:literal $field:ident: $ty:ty = $value:expr,)* }) => {
        $(#[$doc])*
        #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
        pub struct $name {
            /// The model identifier (the binary's name).
            #[serde(rename = "@modelIdentifier")]
            pub model_identifier: String,
            /// false.
            #[serde(rename = "@needsExecutionTool")]
            pub needs_execution_tool: bool,
            /// false.
            #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
            pub can_be_instantiated_only_once_per_process: bool,
            /// true.
            #[serde(rename = "@canGetAndSetFMUState")]
            pub can_get_and_set_fmu_state: bool,
            /// true.
            #[serde(rename = "@canSerializeFMUState")]
            pub can_serialize_fmu_state: bool,
            /// false.
            #[serde(rename = "@providesDirectionalDerivatives")]
            pub provides_directional_derivatives: bool,
            /// false.
            #[serde(rename = "@providesAdjointDerivatives")]
            pub provides_adjoint_derivatives: bool,
            /// false.
            #[serde(rename = "@providesPerElementDependencies")]
            pub provides_per_element_dependencies: bool,
            $(
                #[doc = concat!("The attribute `", $attr, "` (this layer: `", stringify!($value), "`).")]
                #[serde(rename = $attr)]
                pub $field: $ty,
            )*
        }

        impl $name {
            /// What this layer implements, whatever the model.
            pub fn new(model_identifier: &str) -> Self {
                $name {
                    model_identifier: model_identifier.to_string(),
                    needs_execution_tool: CAN.needs_execution_tool,
                    can_be_instantiated_only_once_per_process: CAN.can_be_instantiated_only_once_per_process,
                    can_get_and_set_fmu_state: CAN.can_get_and_set_fmu_state,
                    can_serialize_fmu_state: CAN.can_serialize_fmu_state,
                    provides_directional_derivatives: CAN.provides_directional_derivative,
                    provides_adjoint_derivatives: false,
                    provides_per_element_dependencies: false,
                    $($field: $value,)*
                }
            }
        }
    };
}

interface_element! {
    /// `<CoSimulation>` (every model).
    CoSimulation {
        "@canHandleVariableCommunicationStepSize" can_handle_variable_communication_step_size: bool = true,
        "@maxOutputDerivativeOrder" max_output_derivative_order: u32 = 0,
        "@providesIntermediateUpdate" provides_intermediate_update: bool = false,
        "@mightReturnEarlyFromDoStep" might_return_early_from_do_step: bool = false,
        "@canReturnEarlyAfterIntermediateUpdate" can_return_early_after_intermediate_update: bool = false,
        "@hasEventMode" has_event_mode: bool = false,
        "@providesEvaluateDiscreteStates" provides_evaluate_discrete_states: bool = false,
    }
}

interface_element! {
    /// `<ModelExchange>` (a model with continuous states).
    ModelExchange {
        "@needsCompletedIntegratorStep" needs_completed_integrator_step: bool = false,
        "@providesEvaluateDiscreteStates" provides_evaluate_discrete_states: bool = false,
    }
}

interface_element! {
    /// `<ScheduledExecution>` (fmu/fmi3/scheduled/): only the common capabilities.
    ScheduledExecution {}
}

/// `<TypeDefinitions>`: the enumeration types in use.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct TypeDefinitions {
    /// One per enumeration type.
    #[serde(rename = "EnumerationType", default)]
    pub enumeration_types: Vec<EnumerationType>,
}

/// `<EnumerationType name>` with its items.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct EnumerationType {
    /// The enumeration type's name (a variable's declaredType).
    #[serde(rename = "@name")]
    pub name: String,
    /// Values 1, 2, ... in declaration order.
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<ModelVariables>`: the variables in value-reference order, each its type's element.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ModelVariables {
    /// Every variable element, in order.
    #[serde(rename = "$value", default)]
    pub variables: Vec<ModelVariable>,
}

/// One element of ModelVariables.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum ModelVariable {
    /// A Float64 variable or array.
    Float64(Float64),
    /// An Int32 variable or array.
    Int32(Int32),
    /// A Boolean variable or array.
    Boolean(Boolean),
    /// An enumeration variable or array.
    Enumeration(Enumeration),
    /// The sample clock.
    Clock(Clock),
}

/// `<Dimension start/>`: the fixed size of one array dimension.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Dimension {
    /// The number of elements along this dimension.
    #[serde(rename = "@start")]
    pub start: u32,
}

/// The attributes every variable element carries, before its type's own.
pub struct Attributes {
    /// The variable's name (an array's without indices).
    pub name: String,
    /// Its value reference (an array's: that of its first element).
    pub value_reference: u32,
    /// What it is (an array's: see `description`).
    pub description: String,
    /// parameter, input, output or local.
    pub causality: Causality,
    /// fixed, tunable, discrete or continuous (discrete when clocked).
    pub variability: Variability,
    /// Scheduled Execution: the clock the variable ticks with.
    pub clocks: Option<u32>,
    /// exact or calculated, where the standard wants it stated.
    pub initial: Option<Initial>,
    /// An array's dimensions; empty for a scalar.
    pub dimensions: Vec<Dimension>,
}

/// A variable element: the common attributes, then `$name`'s own (all optional, set after
/// `new`), then the array's `Dimension`s. An array's `start` is one space-separated list,
/// row-major.
macro_rules! variable_element {
    ($(#[$doc:meta])* $name:ident { $($attr:literal $field:ident: $ty:ty,)* }) => {
        $(#[$doc])*
        #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
        pub struct $name {
            /// The variable's name (an array's without indices).
            #[serde(rename = "@name")]
            pub name: String,
            /// Its value reference (unique across types in FMI 3.0).
            #[serde(rename = "@valueReference")]
            pub value_reference: u32,
            /// What it is.
            #[serde(rename = "@description")]
            pub description: String,
            /// parameter, input, output, local or independent.
            #[serde(rename = "@causality")]
            pub causality: Causality,
            /// fixed, tunable, discrete or continuous.
            #[serde(rename = "@variability")]
            pub variability: Variability,
            /// Scheduled Execution: the clock it ticks with.
            #[serde(rename = "@clocks", default, skip_serializing_if = "Option::is_none")]
            pub clocks: Option<u32>,
            /// exact or calculated, where the standard wants it stated.
            #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
            pub initial: Option<Initial>,
            $(
                #[doc = concat!("The attribute `", $attr, "`, if stated.")]
                #[serde(rename = $attr, default, skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
            /// An array's dimensions; empty for a scalar.
            #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
            pub dimensions: Vec<Dimension>,
        }

        impl $name {
            /// The element with the common attributes `a` and none of its own yet.
            pub fn new(a: Attributes) -> Self {
                $name {
                    name: a.name,
                    value_reference: a.value_reference,
                    description: a.description,
                    causality: a.causality,
                    variability: a.variability,
                    clocks: a.clocks,
                    initial: a.initial,
                    $($field: None,)*
                    dimensions: a.dimensions,
                }
            }
        }
    };
}

variable_element! {
    /// `<Float64>`; `derivative` is the value reference of the state it is the derivative of.
    Float64 {
        "@unit" unit: String,
        "@start" start: Vec<f64>,
        "@min" min: f64,
        "@max" max: f64,
        "@derivative" derivative: u32,
    }
}

variable_element! {
    /// `<Int32>`.
    Int32 {
        "@start" start: Vec<i32>,
        "@min" min: i32,
    }
}

variable_element! {
    /// `<Boolean>`.
    Boolean {
        "@start" start: Vec<bool>,
    }
}

variable_element! {
    /// `<Enumeration declaredType>`.
    Enumeration {
        "@declaredType" declared_type: String,
        "@start" start: Vec<i32>,
    }
}

/// `<Clock>`: the periodic input clock of Scheduled Execution.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Clock {
    /// "sampleClock".
    #[serde(rename = "@name")]
    pub name: String,
    /// `CLOCK_VR`.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// What it is: which parameter its interval is.
    #[serde(rename = "@description")]
    pub description: String,
    /// input: the importer ticks it.
    #[serde(rename = "@causality")]
    pub causality: Causality,
    /// discrete.
    #[serde(rename = "@variability")]
    pub variability: Variability,
    /// fixed.
    #[serde(rename = "@intervalVariability")]
    pub interval_variability: String,
    /// The sample period's start value.
    #[serde(rename = "@intervalDecimal")]
    pub interval_decimal: f64,
    /// 0.
    #[serde(rename = "@shiftDecimal")]
    pub shift_decimal: f64,
}

/// `<ModelStructure>`: outputs, state derivatives (Model Exchange), initial unknowns.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ModelStructure {
    /// Every output.
    #[serde(rename = "Output", default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<Output>,
    /// Model Exchange: every state derivative.
    #[serde(
        rename = "ContinuousStateDerivative",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub continuous_state_derivatives: Vec<Unknown>,
    /// Every calculated output and derivative, by value reference (none when clocked).
    #[serde(
        rename = "InitialUnknown",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub initial_unknowns: Vec<Unknown>,
}

/// `<Output valueReference dependencies/>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Output {
    /// The output's value reference.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// Value references it depends on (empty: no direct feedthrough).
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies: Option<Vec<u32>>,
}

/// `<ContinuousStateDerivative valueReference/>`, `<InitialUnknown valueReference/>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Unknown {
    /// The value reference.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
}

/// An array's description: its elements' common text, the template of one array declaration
/// with its indices named j and i, or each element's text (and unit, when they differ).
fn description(iface: &Interface, v: &Fmi3Variable, common_unit: bool) -> String {
    let head = v.head(iface);
    let elements: Vec<&Variable> = v.elements.iter().map(|&e| &iface.variables[e]).collect();
    if v.dims.is_empty() || elements.iter().all(|e| e.description == head.description) {
        return head.description.clone();
    }
    if elements.iter().all(|e| e.decl == head.decl) {
        let names = if v.dims.len() == 1 { "[i]" } else { "[j,i]" };
        let text = head
            .decl
            .description
            .replace("{1}", if v.dims.len() == 1 { "i" } else { "j" });
        return format!("{names}: {}", text.replace("{2}", "i"));
    }
    elements
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let unit = match (common_unit, e.unit) {
                (false, Some(u)) => format!(" ({u})"),
                _ => String::new(),
            };
            format!("[{}] {}{unit}", k + 1, e.description)
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The element of one FMI 3.0 variable. `clock`: in the Scheduled Execution archive, the clock
/// that inputs and outputs tick with (they are then discrete clocked variables).
fn variable(
    iface: &Interface,
    vars: &Fmi3Variables,
    v: &Fmi3Variable,
    clock: Option<u32>,
) -> ModelVariable {
    let head = v.head(iface);
    let elements: Vec<&Variable> = v.elements.iter().map(|&e| &iface.variables[e]).collect();
    // One unit for the whole array, or none when the elements differ (x: rad and rad/s).
    let unit = head
        .unit
        .filter(|_| elements.iter().all(|e| e.unit == head.unit));
    let clocked = matches!(
        v.causality,
        vocabulary::Causality::Input | vocabulary::Causality::Output
    );
    let clock = clock.filter(|_| clocked);
    let attributes = Attributes {
        name: v.name.clone(),
        value_reference: v.value_reference,
        description: description(iface, v, unit.is_some()),
        causality: v.causality.into(),
        variability: match clock {
            Some(_) => Variability::Discrete,
            None => v.variability.into(),
        },
        clocks: clock,
        initial: v.initial.map(Into::into),
        dimensions: v.dims.iter().map(|&start| Dimension { start }).collect(),
    };
    // FMI 3.0 writes an array's start values as one list, row-major.
    let start = |f: &dyn Fn(f64) -> f64| -> Option<Vec<f64>> {
        elements.iter().map(|e| e.start.map(f)).collect()
    };
    let int_start =
        || -> Option<Vec<i32>> { elements.iter().map(|e| schema::int_start(e)).collect() };
    match head.var_type {
        VarType::Real => {
            let mut x = Float64::new(attributes);
            x.unit = unit.map(str::to_string);
            x.start = start(&|s| s);
            (x.min, x.max) = schema::real_bounds(head);
            let state = head.derivative_of.and_then(|s| vars.containing(iface, s));
            x.derivative = state.map(|s| s.value_reference);
            ModelVariable::Float64(x)
        }
        VarType::Integer => {
            let mut x = Int32::new(attributes);
            x.start = int_start();
            x.min = head.min.map(|b| b.value.ceil() as i32);
            ModelVariable::Int32(x)
        }
        VarType::Boolean => {
            let mut x = Boolean::new(attributes);
            x.start = elements.iter().map(|e| schema::bool_start(e)).collect();
            ModelVariable::Boolean(x)
        }
        VarType::Enumeration(e) => {
            let mut x = Enumeration::new(attributes);
            x.declared_type = Some(e.name.to_string());
            x.start = int_start();
            ModelVariable::Enumeration(x)
        }
    }
}

/// Which interfaces an FMI 3.0 archive describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Archive {
    /// Co-Simulation, plus Model Exchange for a model with continuous states.
    Standard,
    /// Scheduled Execution of a sampled-data model: its periodic input clock, whose interval
    /// is the sample-period parameter, and inputs and outputs clocked by it.
    Scheduled,
}

/// The FMI 3.0 XML of `iface` with `token` (the model's GUID) as instantiation token.
pub fn generate(iface: &Interface, token: &str) -> String {
    schema::document(&ModelDescription::new(iface, token, Archive::Standard))
}

/// The Scheduled Execution XML, for a model that declares a sample period.
pub fn generate_scheduled(iface: &Interface, token: &str) -> Option<String> {
    iface
        .sample_period()
        .map(|_| schema::document(&ModelDescription::new(iface, token, Archive::Scheduled)))
}

impl ModelDescription {
    /// The description of the `archive` of `iface`, with instantiation token `token`.
    pub fn new(iface: &Interface, token: &str, archive: Archive) -> Self {
        let scheduled = archive == Archive::Scheduled;
        let me = iface.has_model_exchange() && !scheduled;
        let id = iface.model_identifier;
        let enums = schema::enum_types(iface);
        let type_definitions = (!enums.is_empty()).then(|| TypeDefinitions {
            enumeration_types: enums
                .iter()
                .map(|e| EnumerationType {
                    name: e.name.to_string(),
                    items: schema::items(e),
                })
                .collect(),
        });
        let mut variables = vec![ModelVariable::Float64(Float64::new(Attributes {
            name: "time".to_string(),
            value_reference: TIME_VR,
            description: "simulation time".to_string(),
            causality: Causality::Independent,
            variability: Variability::Continuous,
            clocks: None,
            initial: None,
            dimensions: Vec::new(),
        }))];
        let period = iface.sample_period().filter(|_| scheduled);
        if let Some(p) = period {
            variables.push(ModelVariable::Clock(Clock {
                name: CLOCK_NAME.to_string(),
                value_reference: CLOCK_VR,
                description: format!(
                    "periodic sample clock; its interval is the parameter {}",
                    p.name
                ),
                causality: Causality::Input,
                variability: Variability::Discrete,
                interval_variability: "fixed".to_string(),
                interval_decimal: p.real_start(),
                shift_decimal: 0.0,
            }));
        }
        let clock = period.map(|_| CLOCK_VR);
        let vars = Fmi3Variables::new(iface);
        variables.extend(vars.iter().map(|v| variable(iface, &vars, v, clock)));
        let about = schema::About::new(iface);
        ModelDescription {
            fmi_version: "3.0".to_string(),
            model_name: about.model_name,
            instantiation_token: token.to_string(),
            description: about.description,
            author: about.author,
            version: about.version,
            license: about.license,
            generation_tool: about.generation_tool,
            variable_naming_convention: about.variable_naming_convention,
            model_exchange: me.then(|| ModelExchange::new(id)),
            co_simulation: (!scheduled).then(|| CoSimulation::new(id)),
            scheduled_execution: scheduled.then(|| ScheduledExecution::new(id)),
            unit_definitions: UnitDefinitions::new(iface),
            type_definitions,
            log_categories: LogCategories::new(),
            default_experiment: DefaultExperiment::new(iface),
            model_variables: ModelVariables { variables },
            model_structure: model_structure(iface, &vars, me, clock.is_some()),
        }
    }
}

/// Outputs change only in fmi3DoStep (or, in Model Exchange, are states): no direct
/// feedthrough from the inputs. Clocked outputs (Scheduled Execution) are computed at ticks,
/// not initial unknowns.
fn model_structure(
    iface: &Interface,
    vars: &Fmi3Variables,
    me: bool,
    clocked: bool,
) -> ModelStructure {
    let is_state = |v: &Fmi3Variable| {
        me && v
            .elements
            .iter()
            .any(|&e| schema::is_state(iface, &iface.variables[e]))
    };
    let is_derivative = |v: &Fmi3Variable| me && v.head(iface).derivative_of.is_some();
    let output = vocabulary::Causality::Output;
    let outputs = vars
        .iter()
        .filter(|v| v.causality == output)
        .map(|v| Output {
            value_reference: v.value_reference,
            dependencies: Some(if is_state(v) {
                vec![v.value_reference]
            } else {
                vec![]
            }),
        });
    let unknown = |v: &Fmi3Variable| Unknown {
        value_reference: v.value_reference,
    };
    let derivatives = vars.iter().filter(|v| is_derivative(v)).map(unknown);
    let mut initial: Vec<Unknown> = vars
        .iter()
        .filter(|_| !clocked)
        .filter(|v| schema::is_initial_unknown(v.head(iface)))
        .map(unknown)
        .collect();
    initial.sort_unstable_by_key(|u| u.value_reference);
    ModelStructure {
        outputs: outputs.collect(),
        continuous_state_derivatives: derivatives.collect(),
        initial_unknowns: initial,
    }
}
