//! The elements of modelDescription.xml that FMI 2.0 and FMI 3.0 share, as `serde` structs of
//! the schema (fmi2Unit.xsd / fmi3Unit.xsd, the enumeration `Item`, `Category`,
//! `DefaultExperiment`) and the attribute enumerations, with their construction from an
//! `Interface`. `quick-xml` writes and reads them (attributes are the fields renamed `@name`);
//! each standard's module puts them into its own document.

use super::interface::Interface;
use super::log_category::LogCategory;
use super::vocabulary::{self, EnumType, VarType};
use serde::{Deserialize, Serialize};

/// The `author` attribute of every modelDescription.xml.
pub const AUTHOR: &str = "tsfuzzy_fmu maintainers";

/// The `generationTool` attribute of every modelDescription.xml.
pub fn generation_tool() -> String {
    format!("tsfuzzy_fmu {}", env!("CARGO_PKG_VERSION"))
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

/// `<BaseUnit kg m s rad/>`: only the non-zero exponents are written.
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
