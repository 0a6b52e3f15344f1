//! The elements of modelDescription.xml that FMI 2.0 and FMI 3.0 share, as `serde` structs of
//! the schema (fmi2Unit.xsd / fmi3Unit.xsd, the enumeration `Item`, `Category`,
//! `DefaultExperiment`) and the attribute enumerations, with their construction from an
//! `Interface`. `quick-xml` writes and reads them (attributes are the fields renamed `@name`);
//! each standard's module puts them into its own document.

use super::interface::{Interface, Variable};
use super::log_category::LogCategory;
use super::vocabulary::{self, EnumType, VarType};
use serde::{Deserialize, Serialize};

/// The `author` attribute of every modelDescription.xml.
pub const AUTHOR: &str = "tsfuzzy_fmu maintainers";

/// The `generationTool` attribute of every modelDescription.xml.
pub fn generation_tool() -> String {
    format!("tsfuzzy_fmu {}", env!("CARGO_PKG_VERSION"))
}

/// The attributes of `<fmiModelDescription>` that both standards write with the same values
/// (each standard's root struct holds them as its own fields, in its schema's order).
pub struct About {
    /// `modelName`: the model identifier.
    pub model_name: String,
    /// `description`: what the model is.
    pub description: String,
    /// `author`: [`AUTHOR`].
    pub author: String,
    /// `version`: the crate version.
    pub version: String,
    /// `license`: the crate licence.
    pub license: String,
    /// `generationTool`: [`generation_tool`].
    pub generation_tool: String,
    /// `variableNamingConvention`: "structured" (`x[1]`, `der(x[1])`).
    pub variable_naming_convention: String,
}

impl About {
    /// The attributes for `iface`.
    pub fn new(iface: &Interface) -> Self {
        About {
            model_name: iface.model_identifier.to_string(),
            description: iface.description.to_string(),
            author: AUTHOR.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            license: env!("CARGO_PKG_LICENSE").to_string(),
            generation_tool: generation_tool(),
            variable_naming_convention: "structured".to_string(),
        }
    }
}

/// What the bindings implement under either standard, stated in each interface element
/// (`<CoSimulation>`, `<ModelExchange>`, `<ScheduledExecution>`) under that standard's
/// attribute names.
pub struct Capabilities {
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canGetAndSetFMUstate` (FMI 2.0) / `canGetAndSetFMUState` (FMI 3.0).
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate` / `canSerializeFMUState`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative` / `providesDirectionalDerivatives`.
    pub provides_directional_derivative: bool,
}

/// No execution tool, any number of instances per process, FMU states kept and serialised
/// (`engine::states`, `engine::serialization`), no directional derivatives.
pub const CAPABILITIES: Capabilities = Capabilities {
    needs_execution_tool: false,
    can_be_instantiated_only_once_per_process: false,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: false,
};

/// A variable's start value as an Integer or enumeration item (both standards' `start`).
pub fn int_start(v: &Variable) -> Option<i32> {
    v.start.map(|s| s as i32)
}

/// A Boolean variable's start value.
pub fn bool_start(v: &Variable) -> Option<bool> {
    v.start.map(|s| s != 0.0)
}

/// The `min` and `max` of a Real variable: the closed hull of its declared range.
pub fn real_bounds(v: &Variable) -> (Option<f64>, Option<f64>) {
    (v.min.map(|b| b.value), v.max.map(|b| b.value))
}

/// Whether `v` is a continuous state (some variable is its derivative): in Model Exchange such
/// an output depends on itself.
pub fn is_state(iface: &Interface, v: &Variable) -> bool {
    iface
        .variables
        .iter()
        .any(|d| d.derivative_of == Some(v.name.as_str()))
}

/// Whether `v` is an initial unknown of ModelStructure: a calculated output or derivative.
pub fn is_initial_unknown(v: &Variable) -> bool {
    matches!(
        v.causality,
        vocabulary::Causality::Output | vocabulary::Causality::Local
    ) && v.initial == Some(vocabulary::Initial::Calculated)
}

/// The XML declaration that starts every document, then the serialised root element.
pub fn document(root: &impl Serialize) -> String {
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut xml);
    ser.indent(' ', 2);
    root.serialize(ser)
        .expect("a model description is always serialisable");
    xml.push('\n');
    xml
}

/// The `causality` attribute (both standards; `independent` is FMI 3.0's `time`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// "parameter".
    Parameter,
    /// "input".
    Input,
    /// "output".
    Output,
    /// "local".
    Local,
    /// "independent" (FMI 3.0's `time`).
    Independent,
}

impl From<vocabulary::Causality> for Causality {
    fn from(c: vocabulary::Causality) -> Self {
        match c {
            vocabulary::Causality::Parameter => Causality::Parameter,
            vocabulary::Causality::Input => Causality::Input,
            vocabulary::Causality::Output => Causality::Output,
            vocabulary::Causality::Local => Causality::Local,
        }
    }
}

/// The `variability` attribute.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    /// "fixed".
    Fixed,
    /// "tunable".
    Tunable,
    /// "discrete".
    Discrete,
    /// "continuous".
    Continuous,
}

impl From<vocabulary::Variability> for Variability {
    fn from(v: vocabulary::Variability) -> Self {
        match v {
            vocabulary::Variability::Fixed => Variability::Fixed,
            vocabulary::Variability::Tunable => Variability::Tunable,
            vocabulary::Variability::Discrete => Variability::Discrete,
            vocabulary::Variability::Continuous => Variability::Continuous,
        }
    }
}

/// The `initial` attribute.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    /// "exact".
    Exact,
    /// "calculated".
    Calculated,
}

impl From<vocabulary::Initial> for Initial {
    fn from(i: vocabulary::Initial) -> Self {
        match i {
            vocabulary::Initial::Exact => Initial::Exact,
            vocabulary::Initial::Calculated => Initial::Calculated,
        }
    }
}

/// `<UnitDefinitions>`: the units some variable uses.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct UnitDefinitions {
    /// One per unit in use.
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit name>` with its SI base-unit exponents.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Unit {
    /// The unit's name, as variables cite it.
    #[serde(rename = "@name")]
    pub name: String,
    /// Its SI base-unit exponents.
    #[serde(rename = "BaseUnit")]
    pub base_unit: BaseUnit,
}

/// `<BaseUnit kg m s A rad/>`: only the non-zero exponents are written.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct BaseUnit {
    /// Exponent of kg.
    #[serde(rename = "@kg", default, skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    /// Exponent of m.
    #[serde(rename = "@m", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    /// Exponent of s.
    #[serde(rename = "@s", default, skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    /// Exponent of A.
    #[serde(rename = "@A", default, skip_serializing_if = "Option::is_none")]
    pub a: Option<i32>,
    /// Exponent of rad.
    #[serde(rename = "@rad", default, skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
}

impl UnitDefinitions {
    /// The units of `iface` that some variable uses, in declaration order.
    pub fn new(iface: &Interface) -> Self {
        let exponent = |e: i32| (e != 0).then_some(e);
        let used = |name: &str| iface.variables.iter().any(|v| v.unit == Some(name));
        let units = iface.units.iter().filter(|u| used(u.name)).map(|u| Unit {
            name: u.name.to_string(),
            base_unit: BaseUnit {
                kg: exponent(u.kg),
                m: exponent(u.m),
                s: exponent(u.s),
                a: exponent(u.a),
                rad: exponent(u.rad),
            },
        });
        UnitDefinitions {
            units: units.collect(),
        }
    }
}

/// An `<Item name value description/>` of an enumeration type (FMI 2.0's
/// SimpleType/Enumeration and FMI 3.0's EnumerationType alike).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Item {
    /// The item's name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Its value: 1, 2, ... in declaration order.
    #[serde(rename = "@value")]
    pub value: i32,
    /// What it selects.
    #[serde(rename = "@description")]
    pub description: String,
}

/// The items of `e`: values 1, 2, ... in declaration order.
pub fn items(e: &EnumType) -> Vec<Item> {
    (1..)
        .zip(e.items)
        .map(|(value, (name, description))| Item {
            name: name.to_string(),
            value,
            description: description.to_string(),
        })
        .collect()
}

/// The enumeration types the variables use, each once, in order of first use.
pub fn enum_types(iface: &Interface) -> Vec<&'static EnumType> {
    let mut enums: Vec<&'static EnumType> = Vec::new();
    for v in &iface.variables {
        if let VarType::Enumeration(e) = v.var_type {
            if !enums.iter().any(|t| t.name == e.name) {
                enums.push(e);
            }
        }
    }
    enums
}

/// `<LogCategories>`: every `LogCategory`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct LogCategories {
    /// One per `LogCategory`.
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<Category name description/>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Category {
    /// The category's name (fmi2SetDebugLogging / fmi3SetDebugLogging).
    #[serde(rename = "@name")]
    pub name: String,
    /// What it logs.
    #[serde(rename = "@description")]
    pub description: String,
}

impl LogCategories {
    /// Every `LogCategory`.
    pub fn new() -> Self {
        let categories = LogCategory::ALL.iter().map(|c| Category {
            name: c.name().to_string(),
            description: c.description().to_string(),
        });
        LogCategories {
            categories: categories.collect(),
        }
    }
}

impl Default for LogCategories {
    fn default() -> Self {
        Self::new()
    }
}

/// `<DefaultExperiment startTime stopTime stepSize/>`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct DefaultExperiment {
    /// 0.
    #[serde(rename = "@startTime")]
    pub start_time: f64,
    /// The model's default stop time.
    #[serde(rename = "@stopTime")]
    pub stop_time: f64,
    /// The model's default communication step.
    #[serde(rename = "@stepSize")]
    pub step_size: f64,
}

impl DefaultExperiment {
    /// The default experiment of `iface`.
    pub fn new(iface: &Interface) -> Self {
        DefaultExperiment {
            start_time: 0.0,
            stop_time: iface.stop_time,
            step_size: iface.step_size,
        }
    }
}
