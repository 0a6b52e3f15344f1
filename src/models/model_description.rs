//! Serialises an `Interface` to FMI 2.0 modelDescription.xml with serde + quick-xml.
//! Compiled only into build.rs (serde and quick-xml are build-dependencies). ModelStructure is
//! derived by rule: every output is listed in Outputs with no direct feedthrough (our outputs
//! change only in fmi2DoStep), and every calculated output in InitialUnknowns.

use super::log_categories::LOG_CATEGORIES;
use super::variables::{BaseType, Causality, Initial, Interface, VarType, UNITS};
use serde::Serialize;

#[derive(Serialize)]
struct Fmi {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    units: UnitDefinitions,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    types: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
}

fn is_zero(v: &i32) -> bool {
    *v == 0
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    types: Vec<SimpleType>,
}

#[derive(Serialize)]
struct SimpleType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Enumeration")]
    enumeration: Enumeration,
}

#[derive(Serialize)]
struct Enumeration {
    #[serde(rename = "Item")]
    items: Vec<Item>,
}

#[derive(Serialize)]
struct Item {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
    #[serde(rename = "@stepSize")]
    step: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "$value")]
    ty: TypeElement,
}

#[derive(Serialize)]
enum TypeElement {
    Real {
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<f64>,
    },
    Integer {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
    Enumeration {
        #[serde(rename = "@declaredType")]
        declared_type: &'static str,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<&'static str>,
}

/// Checks the FMI 2.0 rules our tables could break, so a bad table fails the build, not fmpy.
fn check(iface: &Interface) -> Result<(), String> {
    for (i, a) in iface.variables.iter().enumerate() {
        if a.description.is_empty() {
            return Err(format!("{} has no description", a.name));
        }
        if let Some(u) = a.unit {
            if !UNITS.iter().any(|d| d.name == u) {
                return Err(format!("{}: unit {u} is not in UNITS", a.name));
            }
        }
        for b in &iface.variables[i + 1..] {
            if a.name == b.name {
                return Err(format!("duplicate variable name {}", a.name));
            }
            if a.var_type.base() == b.var_type.base() && a.value_reference == b.value_reference {
                return Err(format!("{} and {} share a value reference", a.name, b.name));
            }
        }
        let start_required = matches!(a.causality, Causality::Input | Causality::Parameter);
        if start_required != a.start.is_some() {
            return Err(format!(
                "{}: start value must be given exactly for inputs and parameters",
                a.name
            ));
        }
    }
    Ok(())
}

/// FNV-1a, 128-bit: a stable, dependency-free hash for the GUID.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    h
}

fn format_guid(h: u128) -> String {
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

/// The XML text and its GUID. The GUID hashes the document with an empty guid attribute.
pub fn generate(iface: &Interface) -> Result<(String, String), String> {
    check(iface)?;
    let mut doc = document(iface);
    let unhashed = render(&doc)?;
    doc.guid = format_guid(fnv1a_128(unhashed.as_bytes()));
    let guid = doc.guid.clone();
    Ok((render(&doc)?, guid))
}

fn render(doc: &Fmi) -> Result<String, String> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::with_root(&mut body, Some("fmiModelDescription"))
        .map_err(|e| e.to_string())?;
    ser.indent(' ', 2);
    doc.serialize(ser).map_err(|e| e.to_string())?;
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
    ))
}

fn document(iface: &Interface) -> Fmi {
    let mut enum_types: Vec<SimpleType> = Vec::new();
    let mut used_units: Vec<&'static str> = Vec::new();
    let mut variables = Vec::new();
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in iface.variables.iter().enumerate() {
        let index = i + 1;
        if v.causality == Causality::Output {
            outputs.push(Unknown {
                index,
                dependencies: Some(""),
            });
            if v.initial == Some(Initial::Calculated) {
                initial_unknowns.push(Unknown {
                    index,
                    dependencies: None,
                });
            }
        }
        if let Some(u) = v.unit {
            if !used_units.contains(&u) {
                used_units.push(u);
            }
        }
        let ty = match &v.var_type {
            VarType::Real => TypeElement::Real {
                unit: v.unit,
                start: v.start,
            },
            VarType::Integer => TypeElement::Integer {
                start: v.start.map(|s| s as i32),
            },
            VarType::Boolean => TypeElement::Boolean {
                start: v.start.map(|s| s != 0.0),
            },
            VarType::Enumeration(e) => {
                if !enum_types.iter().any(|t| t.name == e.name) {
                    enum_types.push(SimpleType {
                        name: e.name,
                        enumeration: Enumeration {
                            items: e
                                .items
                                .iter()
                                .enumerate()
                                .map(|(k, (name, description))| Item {
                                    name,
                                    value: k as i32 + 1,
                                    description,
                                })
                                .collect(),
                        },
                    });
                }
                TypeElement::Enumeration {
                    declared_type: e.name,
                    start: v.start.map(|s| s as i32),
                }
            }
        };
        debug_assert!(
            v.var_type.base() != BaseType::Real || matches!(ty, TypeElement::Real { .. })
        );
        variables.push(ScalarVariable {
            name: v.name.clone(),
            value_reference: v.value_reference,
            description: v.description.clone(),
            causality: v.causality.as_str(),
            variability: v.variability.as_str(),
            initial: v.initial.map(Initial::as_str),
            ty,
        });
    }
    Fmi {
        fmi_version: "2.0",
        model_name: iface.model_identifier,
        guid: String::new(),
        description: iface.description,
        generation_tool: format!("tsfuzzy_fmu {}", env!("CARGO_PKG_VERSION")),
        naming: "structured",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: iface.model_identifier,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_management: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        units: UnitDefinitions {
            units: UNITS
                .iter()
                .filter(|u| used_units.contains(&u.name))
                .map(|u| Unit {
                    name: u.name,
                    base: BaseUnit {
                        kg: u.kg,
                        m: u.m,
                        s: u.s,
                        rad: u.rad,
                    },
                })
                .collect(),
        },
        types: if enum_types.is_empty() {
            None
        } else {
            Some(TypeDefinitions { types: enum_types })
        },
        log_categories: LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(name, description)| Category { name, description })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start: 0.0,
            stop: iface.stop_time,
            step: iface.step_size,
        },
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: Unknowns { unknowns: outputs },
            initial_unknowns: Unknowns {
                unknowns: initial_unknowns,
            },
        },
    }
}
