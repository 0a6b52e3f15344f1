//! Writes an `Interface` as FMI 3.0 modelDescription.xml: Co-Simulation for every model, and
//! Model Exchange for a model that declares state derivatives. The instantiation token
//! is the FMI 2.0 GUID (a hash of the FMI 2.0 XML of the same declarations), so both archives
//! of a model name the same interface and the one binary checks both. Scalars only: arrays
//! such as x[1..4] are written element by element (no `Dimension`).

use super::value_references::{fmi3_vr, TIME_VR};
use crate::fmi::interface::{Interface, Variable};
use crate::fmi::log_category::LogCategory;
use crate::fmi::vocabulary::{Causality, Initial, VarType};
use crate::fmi::xml::{attrs, enum_types, unit_definitions};
use std::fmt::Write as _;

/// The FMI 3.0 CS capabilities this layer implements, whatever the model.
pub const CAPABILITIES: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
    ("providesDirectionalDerivatives", "false"),
    ("providesAdjointDerivatives", "false"),
    ("providesPerElementDependencies", "false"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("maxOutputDerivativeOrder", "0"),
    ("providesIntermediateUpdate", "false"),
    ("mightReturnEarlyFromDoStep", "false"),
    ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ("hasEventMode", "false"),
    ("providesEvaluateDiscreteStates", "false"),
];

/// The FMI 3.0 ME capabilities, written only for a model with continuous states.
pub const ME_CAPABILITIES: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
    ("providesDirectionalDerivatives", "false"),
    ("providesAdjointDerivatives", "false"),
    ("providesPerElementDependencies", "false"),
    ("needsCompletedIntegratorStep", "false"),
    ("providesEvaluateDiscreteStates", "false"),
];

fn variable(iface: &Interface, v: &Variable) -> String {
    let mut a = vec![
        ("name", v.name.clone()),
        ("valueReference", fmi3_vr(v).to_string()),
        ("description", v.description.clone()),
        ("causality", v.causality.as_str().to_string()),
        ("variability", v.variability.as_str().to_string()),
    ];
    a.extend(v.initial.map(|i| ("initial", i.as_str().to_string())));
    let start = |f: &dyn Fn(f64) -> String| v.start.map(|s| ("start", f(s)));
    let element = match v.var_type {
        VarType::Real => {
            a.extend(v.unit.map(|u| ("unit", u.to_string())));
            a.extend(start(&|s| format!("{s}")));
            a.extend(v.min.map(|b| ("min", format!("{}", b.value))));
            a.extend(v.max.map(|b| ("max", format!("{}", b.value))));
            let state = v.derivative_of.and_then(|s| iface.by_name(s));
            a.extend(state.map(|s| ("derivative", fmi3_vr(s).to_string())));
            "Float64"
        }
        VarType::Integer => {
            a.extend(start(&|s| format!("{}", s as i32)));
            a.extend(v.min.map(|b| ("min", format!("{}", b.value.ceil() as i64))));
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
    format!("<{element}{}/>", attrs(&a))
}

/// The FMI 3.0 XML of `iface` with `token` (the model's GUID) as instantiation token.
pub fn generate(iface: &Interface, token: &str) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut line = |depth: usize, s: &str| {
        let _ = writeln!(x, "{}{s}", "  ".repeat(depth));
    };
    let root = [
        ("fmiVersion", "3.0".to_string()),
        ("modelName", iface.model_identifier.to_string()),
        ("instantiationToken", token.to_string()),
        ("description", iface.description.to_string()),
        ("author", crate::fmi2::model_description::AUTHOR.to_string()),
        ("version", env!("CARGO_PKG_VERSION").to_string()),
        ("license", env!("CARGO_PKG_LICENSE").to_string()),
        (
            "generationTool",
            format!("tsfuzzy_fmu {}", env!("CARGO_PKG_VERSION")),
        ),
        ("variableNamingConvention", "structured".to_string()),
    ];
    line(0, &format!("<fmiModelDescription{}>", attrs(&root)));
    let me = iface.has_model_exchange();
    if me {
        let mut a = vec![("modelIdentifier", iface.model_identifier.to_string())];
        a.extend(ME_CAPABILITIES.iter().map(|&(k, v)| (k, v.to_string())));
        line(1, &format!("<ModelExchange{}/>", attrs(&a)));
    }
    let mut cs = vec![("modelIdentifier", iface.model_identifier.to_string())];
    cs.extend(CAPABILITIES.iter().map(|&(k, v)| (k, v.to_string())));
    line(1, &format!("<CoSimulation{}/>", attrs(&cs)));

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
            for (k, (name, description)) in e.items.iter().enumerate() {
                let item = [
                    ("name", name.to_string()),
                    ("value", (k + 1).to_string()),
                    ("description", description.to_string()),
                ];
                line(3, &format!("<Item{}/>", attrs(&item)));
            }
            line(2, "</EnumerationType>");
        }
        line(1, "</TypeDefinitions>");
    }

    line(1, "<LogCategories>");
    for c in LogCategory::ALL {
        let a = [
            ("name", c.name().to_string()),
            ("description", c.description().to_string()),
        ];
        line(2, &format!("<Category{}/>", attrs(&a)));
    }
    line(1, "</LogCategories>");
    let exp = [
        ("startTime", "0".to_string()),
        ("stopTime", format!("{}", iface.stop_time)),
        ("stepSize", format!("{}", iface.step_size)),
    ];
    line(1, &format!("<DefaultExperiment{}/>", attrs(&exp)));

    line(1, "<ModelVariables>");
    let time = [
        ("name", "time".to_string()),
        ("valueReference", TIME_VR.to_string()),
        ("description", "simulation time".to_string()),
        ("causality", "independent".to_string()),
        ("variability", "continuous".to_string()),
    ];
    line(2, &format!("<Float64{}/>", attrs(&time)));
    for v in &iface.variables {
        line(2, &variable(iface, v));
    }
    line(1, "</ModelVariables>");

    // Outputs change only in fmi3DoStep (or, in Model Exchange, are states): no direct
    // feedthrough from the inputs.
    line(1, "<ModelStructure>");
    let is_state = |v: &Variable| {
        me && iface
            .variables
            .iter()
            .any(|d| d.derivative_of == Some(v.name.as_str()))
    };
    for v in iface
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        let deps = if is_state(v) {
            fmi3_vr(v).to_string()
        } else {
            String::new()
        };
        let a = [
            ("valueReference", fmi3_vr(v).to_string()),
            ("dependencies", deps),
        ];
        line(2, &format!("<Output{}/>", attrs(&a)));
    }
    for v in iface
        .variables
        .iter()
        .filter(|v| me && v.derivative_of.is_some())
    {
        line(
            2,
            &format!(
                "<ContinuousStateDerivative valueReference=\"{}\"/>",
                fmi3_vr(v)
            ),
        );
    }
    let mut initial: Vec<u32> = iface
        .variables
        .iter()
        .filter(|v| v.initial == Some(Initial::Calculated))
        .filter(|v| v.causality == Causality::Output || (me && v.derivative_of.is_some()))
        .map(fmi3_vr)
        .collect();
    initial.sort_unstable();
    for vr in initial {
        line(2, &format!("<InitialUnknown valueReference=\"{vr}\"/>"));
    }
    line(1, "</ModelStructure>");
    line(0, "</fmiModelDescription>");
    x
}
