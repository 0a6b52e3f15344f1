//! Writes an `Interface` as FMI 3.0 modelDescription.xml: Co-Simulation for every model, and
//! Model Exchange for a model that declares state derivatives. The instantiation token
//! is the FMI 2.0 GUID (a hash of the FMI 2.0 XML of the same declarations), so both archives
//! of a model name the same interface and the one binary checks both. The families x[1..4],
//! K[1..3,1..4], ... of the declarations are FMI 3.0 arrays with `Dimension`s (`variables.rs`).

use super::value_references::{CLOCK_NAME, CLOCK_VR, TIME_VR};
use super::variables::{Fmi3Variable, Fmi3Variables};
use crate::fmi::interface::{Interface, Variable};
use crate::fmi::vocabulary::{Causality, Initial, VarType};
use crate::fmi::xml::{
    attrs, enum_items, enum_types, log_categories_and_experiment, unit_definitions, AUTHOR,
};
use std::fmt::Write as _;

/// The capabilities every FMI 3.0 interface element of this layer states alike.
const COMMON_CAPABILITIES: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
    ("providesDirectionalDerivatives", "false"),
    ("providesAdjointDerivatives", "false"),
    ("providesPerElementDependencies", "false"),
];

/// Co-Simulation, beyond the common ones (whatever the model).
pub const CS_CAPABILITIES: &[(&str, &str)] = &[
    ("canHandleVariableCommunicationStepSize", "true"),
    ("maxOutputDerivativeOrder", "0"),
    ("providesIntermediateUpdate", "false"),
    ("mightReturnEarlyFromDoStep", "false"),
    ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ("hasEventMode", "false"),
    ("providesEvaluateDiscreteStates", "false"),
];

/// Model Exchange (a model with continuous states), beyond the common ones.
pub const ME_CAPABILITIES: &[(&str, &str)] = &[
    ("needsCompletedIntegratorStep", "false"),
    ("providesEvaluateDiscreteStates", "false"),
];

/// Scheduled Execution (fmu/fmi3/scheduled/) states only the common ones.
pub const SE_CAPABILITIES: &[(&str, &str)] = &[];

/// `<Element modelIdentifier=".." capabilities../>` of one interface type.
fn interface_element(element: &str, id: &str, extra: &[(&str, &str)]) -> String {
    let mut a = vec![("modelIdentifier", id.to_string())];
    let all = COMMON_CAPABILITIES.iter().chain(extra);
    a.extend(all.map(|&(k, v)| (k, v.to_string())));
    format!("<{element}{}/>", attrs(&a))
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

/// `clock`: in the Scheduled Execution archive, the clock that inputs and outputs tick with
/// (they are then discrete clocked variables).
fn variable(
    iface: &Interface,
    vars: &Fmi3Variables,
    v: &Fmi3Variable,
    clock: Option<u32>,
) -> Vec<String> {
    let head = v.head(iface);
    let elements: Vec<&Variable> = v.elements.iter().map(|&e| &iface.variables[e]).collect();
    // One unit for the whole array, or none when the elements differ (x: rad and rad/s).
    let unit = head
        .unit
        .filter(|_| elements.iter().all(|e| e.unit == head.unit));
    let clock = clock.filter(|_| matches!(v.causality, Causality::Input | Causality::Output));
    let variability = match clock {
        Some(_) => "discrete",
        None => v.variability.as_str(),
    };
    let mut a = vec![
        ("name", v.name.clone()),
        ("valueReference", v.value_reference.to_string()),
        ("description", description(iface, v, unit.is_some())),
        ("causality", v.causality.as_str().to_string()),
        ("variability", variability.to_string()),
    ];
    a.extend(clock.map(|c| ("clocks", c.to_string())));
    a.extend(v.initial.map(|i| ("initial", i.as_str().to_string())));
    // FMI 3.0 writes an array's start values as one space-separated list, row-major.
    let start = |f: &dyn Fn(f64) -> String| {
        let values: Option<Vec<String>> = elements.iter().map(|e| e.start.map(f)).collect();
        values.map(|s| ("start", s.join(" ")))
    };
    let element = match head.var_type {
        VarType::Real => {
            a.extend(unit.map(|u| ("unit", u.to_string())));
            a.extend(start(&|s| format!("{s}")));
            a.extend(head.min.map(|b| ("min", format!("{}", b.value))));
            a.extend(head.max.map(|b| ("max", format!("{}", b.value))));
            let state = head.derivative_of.and_then(|s| vars.containing(iface, s));
            a.extend(state.map(|s| ("derivative", s.value_reference.to_string())));
            "Float64"
        }
        VarType::Integer => {
            a.extend(start(&|s| format!("{}", s as i32)));
            a.extend(
                head.min
                    .map(|b| ("min", format!("{}", b.value.ceil() as i64))),
            );
            "Int32"
        }
        VarType::Boolean => {
            a.extend(start(&|s| format!("{}", s != 0.0)));
            "Boolean"
        }
        VarType::Enumeration(e) => {
            a.push(("declaredType", e.name.to_string()));
            a.extend(start(&|s| format!("{}", s as i32)));
            "Enumeration"
        }
    };
    if v.dims.is_empty() {
        return vec![format!("<{element}{}/>", attrs(&a))];
    }
    let mut lines = vec![format!("<{element}{}>", attrs(&a))];
    for d in &v.dims {
        lines.push(format!("  <Dimension start=\"{d}\"/>"));
    }
    lines.push(format!("</{element}>"));
    lines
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
    generate_archive(iface, token, Archive::Standard)
}

/// The Scheduled Execution XML, for a model that declares a sample period.
pub fn generate_scheduled(iface: &Interface, token: &str) -> Option<String> {
    iface
        .sample_period()
        .map(|_| generate_archive(iface, token, Archive::Scheduled))
}

fn generate_archive(iface: &Interface, token: &str, archive: Archive) -> String {
    let scheduled = archive == Archive::Scheduled;
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut line = |depth: usize, s: &str| {
        let _ = writeln!(x, "{}{s}", "  ".repeat(depth));
    };
    let root = [
        ("fmiVersion", "3.0".to_string()),
        ("modelName", iface.model_identifier.to_string()),
        ("instantiationToken", token.to_string()),
        ("description", iface.description.to_string()),
        ("author", AUTHOR.to_string()),
        ("version", env!("CARGO_PKG_VERSION").to_string()),
        ("license", env!("CARGO_PKG_LICENSE").to_string()),
        (
            "generationTool",
            format!("tsfuzzy_fmu {}", env!("CARGO_PKG_VERSION")),
        ),
        ("variableNamingConvention", "structured".to_string()),
    ];
    line(0, &format!("<fmiModelDescription{}>", attrs(&root)));
    let me = iface.has_model_exchange() && !scheduled;
    let id = iface.model_identifier;
    if scheduled {
        line(
            1,
            &interface_element("ScheduledExecution", id, SE_CAPABILITIES),
        );
    }
    if me {
        line(1, &interface_element("ModelExchange", id, ME_CAPABILITIES));
    }
    if !scheduled {
        line(1, &interface_element("CoSimulation", id, CS_CAPABILITIES));
    }

    unit_definitions(iface, &mut line);

    let enums = enum_types(iface);
    if !enums.is_empty() {
        line(1, "<TypeDefinitions>");
        for e in enums {
            line(
                2,
                &format!(
                    "<EnumerationType{}>",
                    attrs(&[("name", e.name.to_string())])
                ),
            );
            enum_items(e, 3, &mut line);
            line(2, "</EnumerationType>");
        }
        line(1, "</TypeDefinitions>");
    }

    log_categories_and_experiment(iface, &mut line);

    line(1, "<ModelVariables>");
    let time = [
        ("name", "time".to_string()),
        ("valueReference", TIME_VR.to_string()),
        ("description", "simulation time".to_string()),
        ("causality", "independent".to_string()),
        ("variability", "continuous".to_string()),
    ];
    line(2, &format!("<Float64{}/>", attrs(&time)));
    let period = iface.sample_period().filter(|_| scheduled);
    if let Some(p) = period {
        let clock = [
            ("name", CLOCK_NAME.to_string()),
            ("valueReference", CLOCK_VR.to_string()),
            (
                "description",
                format!(
                    "periodic sample clock; its interval is the parameter {}",
                    p.name
                ),
            ),
            ("causality", "input".to_string()),
            ("variability", "discrete".to_string()),
            ("intervalVariability", "fixed".to_string()),
            ("intervalDecimal", format!("{}", p.real_start())),
            ("shiftDecimal", "0".to_string()),
        ];
        line(2, &format!("<Clock{}/>", attrs(&clock)));
    }
    let clock = period.map(|_| CLOCK_VR);
    let vars = Fmi3Variables::new(iface);
    for v in vars.iter() {
        for l in variable(iface, &vars, v, clock) {
            line(2, &l);
        }
    }
    line(1, "</ModelVariables>");

    // Outputs change only in fmi3DoStep (or, in Model Exchange, are states): no direct
    // feedthrough from the inputs.
    line(1, "<ModelStructure>");
    let is_state = |v: &Fmi3Variable| {
        me && vars.iter().any(|d| {
            d.head(iface)
                .derivative_of
                .is_some_and(|s| vars.containing(iface, s) == Some(v))
        })
    };
    let is_derivative = |v: &Fmi3Variable| me && v.head(iface).derivative_of.is_some();
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let deps = if is_state(v) {
            v.value_reference.to_string()
        } else {
            String::new()
        };
        let a = [
            ("valueReference", v.value_reference.to_string()),
            ("dependencies", deps),
        ];
        line(2, &format!("<Output{}/>", attrs(&a)));
    }
    for v in vars.iter().filter(|v| is_derivative(v)) {
        line(
            2,
            &format!(
                "<ContinuousStateDerivative valueReference=\"{}\"/>",
                v.value_reference
            ),
        );
    }
    // Clocked outputs (Scheduled Execution) are computed at ticks, not initial unknowns.
    let mut initial: Vec<u32> = vars
        .iter()
        .filter(|_| clock.is_none())
        .filter(|v| v.initial == Some(Initial::Calculated))
        .filter(|v| v.causality == Causality::Output || is_derivative(v))
        .map(|v| v.value_reference)
        .collect();
    initial.sort_unstable();
    for vr in initial {
        line(2, &format!("<InitialUnknown valueReference=\"{vr}\"/>"));
    }
    line(1, "</ModelStructure>");
    line(0, "</fmiModelDescription>");
    x
}
