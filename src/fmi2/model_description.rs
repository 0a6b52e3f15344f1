//! The FMI 2.0 modelDescription.xml of an `Interface`: the schema (fmi2ModelDescription.xsd
//! and the elements it includes) as `serde` structs that `quick-xml` writes and reads, their
//! construction from the interface, and the GUID, a hash of the document. Needs only `serde` and
//! `quick-xml`: the library uses it for test-only models and `build.rs` includes it for the
//! shipped ones. ModelStructure is derived by rule: every output is listed in Outputs with no
//! direct feedthrough (our outputs change only in fmi2DoStep), and every calculated output in
//! InitialUnknowns. Declared ranges appear as min/max (the closed hull of the range).

use crate::fmi::interface::{Interface, Variable};
use crate::fmi::schema::{
    self, Causality, DefaultExperiment, Initial, Item, LogCategories, UnitDefinitions, Variability,
    CAPABILITIES as CAN,
};
use crate::fmi::vocabulary::{self, VarType};
use serde::{Deserialize, Serialize};

/// `<fmiModelDescription>` of FMI 2.0.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    /// "2.0".
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// The model identifier.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// The hash of the document written with an empty guid (`generate`).
    #[serde(rename = "@guid")]
    pub guid: String,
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
    /// From `SOURCE_DATE_EPOCH` at build time; absent without it, so the GUID stays stable.
    #[serde(
        rename = "@generationDateAndTime",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_date_and_time: Option<String>,
    /// "structured" (`x[1]`, `der(x[1])`).
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: String,
    /// 0: no event indicators.
    #[serde(rename = "@numberOfEventIndicators")]
    pub number_of_event_indicators: u32,
    /// Only for a model with continuous states.
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    /// Every model.
    #[serde(rename = "CoSimulation")]
    pub co_simulation: CoSimulation,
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
    /// Every variable, in the interface's order.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// Outputs, derivatives and initial unknowns.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

/// `<ModelExchange>`: the optional FMI 2.0 ME capabilities this layer implements (written
/// only for a model with continuous states).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ModelExchange {
    /// The model identifier (the binary's name).
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// false.
    #[serde(rename = "@needsExecutionTool")]
    pub needs_execution_tool: bool,
    /// true: fmi2CompletedIntegratorStep does nothing.
    #[serde(rename = "@completedIntegratorStepNotNeeded")]
    pub completed_integrator_step_not_needed: bool,
    /// false.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: bool,
    /// true: memory is allocated in Rust.
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub can_not_use_memory_management_functions: bool,
    /// true.
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub can_get_and_set_fmu_state: bool,
    /// true.
    #[serde(rename = "@canSerializeFMUstate")]
    pub can_serialize_fmu_state: bool,
    /// false.
    #[serde(rename = "@providesDirectionalDerivative")]
    pub provides_directional_derivative: bool,
}

/// `<CoSimulation>`: the optional FMI 2.0 CS capabilities this layer implements, whatever the
/// model.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct CoSimulation {
    /// The model identifier (the binary's name).
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// false.
    #[serde(rename = "@needsExecutionTool")]
    pub needs_execution_tool: bool,
    /// true.
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    pub can_handle_variable_communication_step_size: bool,
    /// false.
    #[serde(rename = "@canInterpolateInputs")]
    pub can_interpolate_inputs: bool,
    /// 0.
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub max_output_derivative_order: u32,
    /// false.
    #[serde(rename = "@canRunAsynchronuously")]
    pub can_run_asynchronuously: bool,
    /// false.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: bool,
    /// true: memory is allocated in Rust.
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub can_not_use_memory_management_functions: bool,
    /// true.
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub can_get_and_set_fmu_state: bool,
    /// true.
    #[serde(rename = "@canSerializeFMUstate")]
    pub can_serialize_fmu_state: bool,
    /// false.
    #[serde(rename = "@providesDirectionalDerivative")]
    pub provides_directional_derivative: bool,
}

impl ModelExchange {
    /// What `src/fmi2/model_exchange.rs` implements.
    pub fn new(model_identifier: &str) -> Self {
        ModelExchange {
            model_identifier: model_identifier.to_string(),
            needs_execution_tool: CAN.needs_execution_tool,
            completed_integrator_step_not_needed: true,
            can_be_instantiated_only_once_per_process: CAN
                .can_be_instantiated_only_once_per_process,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: CAN.can_get_and_set_fmu_state,
            can_serialize_fmu_state: CAN.can_serialize_fmu_state,
            provides_directional_derivative: CAN.provides_directional_derivative,
        }
    }
}

impl CoSimulation {
    /// What `src/fmi2/exports.rs` implements (memory is allocated in Rust, not by the master's
    /// callbacks; FMU states are kept and serialised).
    pub fn new(model_identifier: &str) -> Self {
        CoSimulation {
            model_identifier: model_identifier.to_string(),
            needs_execution_tool: CAN.needs_execution_tool,
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: CAN
                .can_be_instantiated_only_once_per_process,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: CAN.can_get_and_set_fmu_state,
            can_serialize_fmu_state: CAN.can_serialize_fmu_state,
            provides_directional_derivative: CAN.provides_directional_derivative,
        }
    }
}

/// `<TypeDefinitions>`: the enumeration types in use, each a `<SimpleType>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct TypeDefinitions {
    /// One per enumeration type.
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

/// `<SimpleType name><Enumeration>items</Enumeration></SimpleType>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SimpleType {
    /// The enumeration type's name (a variable's declaredType).
    #[serde(rename = "@name")]
    pub name: String,
    /// Its items.
    #[serde(rename = "Enumeration")]
    pub enumeration: Enumeration,
}

/// The `<Enumeration>` of a SimpleType.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Enumeration {
    /// Values 1, 2, ... in declaration order.
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<ModelVariables>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ModelVariables {
    /// Every variable.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `<ScalarVariable>` with its one type element.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    /// The variable's name (structured: `x[1]`, `der(x[1])`).
    #[serde(rename = "@name")]
    pub name: String,
    /// Its value reference (per base type in FMI 2.0).
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// What it is.
    #[serde(rename = "@description")]
    pub description: String,
    /// parameter, input, output or local.
    #[serde(rename = "@causality")]
    pub causality: Causality,
    /// fixed, tunable, discrete or continuous.
    #[serde(rename = "@variability")]
    pub variability: Variability,
    /// exact or calculated, where the standard wants it stated.
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    /// The Real, Integer, Boolean or Enumeration element.
    #[serde(rename = "$value")]
    pub value: TypeElement,
}

/// The type element of a ScalarVariable.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum TypeElement {
    /// A Real variable.
    Real(Real),
    /// An Integer variable.
    Integer(Integer),
    /// A Boolean variable.
    Boolean(Boolean),
    /// An enumeration variable.
    Enumeration(EnumerationVariable),
}

/// `<Real unit derivative start min max/>`; `derivative` is the 1-based index of the state
/// (Model Exchange).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Real {
    /// Its unit (a `Unit` of UnitDefinitions).
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Model Exchange: the 1-based index of the state this is the derivative of.
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<u32>,
    /// The start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// The lower bound of the declared range.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// The upper bound of the declared range.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

/// `<Integer start/>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Integer {
    /// The start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<Boolean start/>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Boolean {
    /// The start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// `<Enumeration declaredType start/>` of a ScalarVariable.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct EnumerationVariable {
    /// The enumeration type (a SimpleType's name).
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    /// The start value (an item's value).
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<ModelStructure>`: Outputs, Derivatives (Model Exchange) and InitialUnknowns.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ModelStructure {
    /// Every output.
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Unknowns>,
    /// Model Exchange: every state derivative.
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivatives: Option<Unknowns>,
    /// Every calculated output (and local).
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub initial_unknowns: Option<Unknowns>,
}

/// A list of `<Unknown>`s.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Unknowns {
    /// The unknowns of the list.
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// `<Unknown index dependencies/>`: 1-based ScalarVariable indices.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Unknown {
    /// The 1-based ScalarVariable index.
    #[serde(rename = "@index")]
    pub index: u32,
    /// Indices it depends on (empty: no direct feedthrough); absent in Derivatives and
    /// InitialUnknowns.
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies: Option<Vec<u32>>,
}

/// The XML text and its GUID. The GUID hashes the document with an empty guid attribute.
pub fn generate(iface: &Interface) -> (String, String) {
    let mut md = ModelDescription::new(iface, "");
    let guid = format_guid(fnv1a_128(schema::document(&md).as_bytes()));
    md.guid = guid.clone();
    (schema::document(&md), guid)
}

/// The type element; `derivative` is the Real's derivative: the index of its state (ME).
fn type_element(v: &Variable, derivative: Option<u32>) -> TypeElement {
    let (min, max) = schema::real_bounds(v);
    match v.var_type {
        VarType::Real => TypeElement::Real(Real {
            unit: v.unit.map(str::to_string),
            derivative,
            start: v.start,
            min,
            max,
        }),
        VarType::Integer => TypeElement::Integer(Integer {
            start: schema::int_start(v),
        }),
        VarType::Boolean => TypeElement::Boolean(Boolean {
            start: schema::bool_start(v),
        }),
        VarType::Enumeration(e) => TypeElement::Enumeration(EnumerationVariable {
            declared_type: e.name.to_string(),
            start: schema::int_start(v),
        }),
    }
}

/// `SOURCE_DATE_EPOCH` (the reproducible-builds convention: seconds since 1970-01-01 UTC) as an
/// xs:dateTime. Without it the XML has no generationDateAndTime: the GUID is a hash of the XML,
/// so a build clock in it would change the GUID on every build.
fn generation_date(epoch: &str) -> Option<String> {
    let secs: i64 = epoch.trim().parse().ok()?;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // days -> proleptic Gregorian date (H. Hinnant's civil_from_days)
    let z = days + 719_468;
    let (era, doe) = (z.div_euclid(146_097), z.rem_euclid(146_097));
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    Some(format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    ))
}

impl ModelDescription {
    /// The description of `iface` with `guid`.
    pub fn new(iface: &Interface, guid: &str) -> Self {
        let id = iface.model_identifier;
        let me = iface.has_model_exchange();
        let enums = schema::enum_types(iface);
        let type_definitions = (!enums.is_empty()).then(|| TypeDefinitions {
            simple_types: enums
                .iter()
                .map(|e| SimpleType {
                    name: e.name.to_string(),
                    enumeration: Enumeration {
                        items: schema::items(e),
                    },
                })
                .collect(),
        });
        // The 1-based ScalarVariable index of a variable (the interface check made every
        // derivative's state exist).
        let index_of = |name: &str| {
            1 + iface
                .variables
                .iter()
                .position(|v| v.name == name)
                .unwrap_or(0) as u32
        };
        let variables = iface.variables.iter().map(|v| ScalarVariable {
            name: v.name.clone(),
            value_reference: v.value_reference,
            description: v.description.clone(),
            causality: v.causality.into(),
            variability: v.variability.into(),
            initial: v.initial.map(Into::into),
            value: type_element(v, v.derivative_of.map(index_of)),
        });
        let about = schema::About::new(iface);
        ModelDescription {
            fmi_version: "2.0".to_string(),
            model_name: about.model_name,
            guid: guid.to_string(),
            description: about.description,
            author: about.author,
            version: about.version,
            license: about.license,
            generation_tool: about.generation_tool,
            generation_date_and_time: option_env!("SOURCE_DATE_EPOCH").and_then(generation_date),
            variable_naming_convention: about.variable_naming_convention,
            number_of_event_indicators: 0,
            model_exchange: me.then(|| ModelExchange::new(id)),
            co_simulation: CoSimulation::new(id),
            unit_definitions: UnitDefinitions::new(iface),
            type_definitions,
            log_categories: LogCategories::new(),
            default_experiment: DefaultExperiment::new(iface),
            model_variables: ModelVariables {
                variables: variables.collect(),
            },
            model_structure: model_structure(iface),
        }
    }
}

fn model_structure(iface: &Interface) -> ModelStructure {
    let indexed = || (1..).zip(&iface.variables);
    // In Model Exchange an output that is a continuous state depends on that state; every other
    // output (and every output in Co-Simulation) changes only at a step or an event, with no
    // direct feedthrough from the inputs.
    let me = iface.has_model_exchange();
    let is_state = |v: &Variable| me && schema::is_state(iface, v);
    let outputs = indexed()
        .filter(|(_, v)| v.causality == vocabulary::Causality::Output)
        .map(|(index, v)| Unknown {
            index,
            dependencies: Some(if is_state(v) { vec![index] } else { vec![] }),
        });
    let derivatives = indexed()
        .filter(|(_, v)| v.derivative_of.is_some())
        .map(|(index, _)| Unknown {
            index,
            dependencies: None,
        });
    let initial = indexed()
        .filter(|(_, v)| schema::is_initial_unknown(v))
        .map(|(index, _)| Unknown {
            index,
            dependencies: None,
        });
    let list = |u: Vec<Unknown>| (!u.is_empty()).then_some(Unknowns { unknowns: u });
    ModelStructure {
        outputs: list(outputs.collect()),
        derivatives: if me {
            list(derivatives.collect())
        } else {
            None
        },
        initial_unknowns: list(initial.collect()),
    }
}

/// FNV-1a, 128-bit: a stable, dependency-free hash for the GUID.
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    h
}

/// A 128-bit hash as a GUID `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn format_guid(h: u128) -> String {
    let s = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &s[0..8],
        &s[8..12],
        &s[12..16],
        &s[16..20],
        &s[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::generation_date;

    #[test]
    fn source_date_epoch_is_written_as_utc_date_time() {
        assert_eq!(
            generation_date("0").as_deref(),
            Some("1970-01-01T00:00:00Z")
        );
        assert_eq!(
            generation_date("951782400").as_deref(),
            Some("2000-02-29T00:00:00Z")
        );
        assert_eq!(
            generation_date("1700000000").as_deref(),
            Some("2023-11-14T22:13:20Z")
        );
        assert_eq!(
            generation_date("-1").as_deref(),
            Some("1969-12-31T23:59:59Z")
        );
        assert_eq!(generation_date("soon"), None);
    }
}
