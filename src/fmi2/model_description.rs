//! Writes an `Interface` as FMI 2.0 Co-Simulation modelDescription.xml and hashes it into the
//! GUID. Dependency-free: the library uses it for test-only models and `build.rs` includes it
//! for the shipped ones. ModelStructure is derived by rule: every output is listed in Outputs
//! with no direct feedthrough (our outputs change only in fmi2DoStep), and every calculated
//! output in InitialUnknowns. Declared ranges appear as min/max (the closed hull of the range).

use crate::fmi::interface::{Interface, Variable};
use crate::fmi::vocabulary::{Causality, Initial, VarType};
use crate::fmi::xml::{
    attrs, enum_items, enum_types, log_categories_and_experiment, unit_definitions, AUTHOR,
};
use std::fmt::Write as _;

/// The optional FMI 2.0 CS capabilities this layer implements, whatever the model.
pub const CAPABILITIES: &[(&str, bool)] = &[
    ("needsExecutionTool", false),
    ("canHandleVariableCommunicationStepSize", true),
    ("canInterpolateInputs", false),
    ("maxOutputDerivativeOrder", false),
    ("canRunAsynchronuously", false),
    ("canBeInstantiatedOnlyOncePerProcess", false),
    ("canNotUseMemoryManagementFunctions", true),
    ("canGetAndSetFMUstate", true),
    ("canSerializeFMUstate", true),
    ("providesDirectionalDerivative", false),
];

/// The FMI 2.0 ME capabilities, written only for a model with continuous states.
pub const ME_CAPABILITIES: &[(&str, bool)] = &[
    ("needsExecutionTool", false),
    ("completedIntegratorStepNotNeeded", true),
    ("canBeInstantiatedOnlyOncePerProcess", false),
    ("canNotUseMemoryManagementFunctions", true),
    ("canGetAndSetFMUstate", true),
    ("canSerializeFMUstate", true),
    ("providesDirectionalDerivative", false),
];

/// The XML text and its GUID. The GUID hashes the document with an empty guid attribute.
pub fn generate(iface: &Interface) -> (String, String) {
    let guid = format_guid(fnv1a_128(render(iface, "").as_bytes()));
    (render(iface, &guid), guid)
}

/// The type element; `derivative` is the Real's derivative="<index of the state>" (ME).
fn type_element(v: &Variable, derivative: Option<(&'static str, String)>) -> String {
    let start = |f: &dyn Fn(f64) -> String| v.start.map(|s| ("start", f(s)));
    let mut a: Vec<(&str, String)> = Vec::new();
    let name = match v.var_type {
        VarType::Real => {
            a.extend(v.unit.map(|u| ("unit", u.to_string())));
            a.extend(derivative);
            a.extend(start(&|s| format!("{s}")));
            a.extend(v.min.map(|b| ("min", format!("{}", b.value))));
            a.extend(v.max.map(|b| ("max", format!("{}", b.value))));
            "Real"
        }
        VarType::Integer => {
            a.extend(start(&|s| format!("{}", s as i32)));
            "Integer"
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
    format!("<{name}{}/>", attrs(&a))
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

fn render(iface: &Interface, guid: &str) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut root = vec![
        ("fmiVersion", "2.0".to_string()),
        ("modelName", iface.model_identifier.to_string()),
        ("guid", guid.to_string()),
        ("description", iface.description.to_string()),
        ("author", AUTHOR.to_string()),
        ("version", env!("CARGO_PKG_VERSION").to_string()),
        ("license", env!("CARGO_PKG_LICENSE").to_string()),
        (
            "generationTool",
            format!("tsfuzzy_fmu {}", env!("CARGO_PKG_VERSION")),
        ),
    ];
    if let Some(date) = option_env!("SOURCE_DATE_EPOCH").and_then(generation_date) {
        root.push(("generationDateAndTime", date));
    }
    root.push(("variableNamingConvention", "structured".to_string()));
    root.push(("numberOfEventIndicators", "0".to_string()));
    let mut line = |depth: usize, s: &str| {
        let _ = writeln!(x, "{}{s}", "  ".repeat(depth));
    };
    line(0, &format!("<fmiModelDescription{}>", attrs(&root)));
    if iface.has_model_exchange() {
        let mut me = vec![("modelIdentifier", iface.model_identifier.to_string())];
        me.extend(ME_CAPABILITIES.iter().map(|&(k, v)| (k, v.to_string())));
        line(1, &format!("<ModelExchange{}/>", attrs(&me)));
    }
    let mut cs = vec![("modelIdentifier", iface.model_identifier.to_string())];
    for &(k, v) in CAPABILITIES {
        let v = match k {
            "maxOutputDerivativeOrder" => (v as u8).to_string(),
            _ => v.to_string(),
        };
        cs.push((k, v));
    }
    line(1, &format!("<CoSimulation{}/>", attrs(&cs)));

    unit_definitions(iface, &mut line);

    let enums = enum_types(iface);
    if !enums.is_empty() {
        line(1, "<TypeDefinitions>");
        for e in enums {
            line(
                2,
                &format!("<SimpleType{}>", attrs(&[("name", e.name.to_string())])),
            );
            line(3, "<Enumeration>");
            enum_items(e, 4, &mut line);
            line(3, "</Enumeration>");
            line(2, "</SimpleType>");
        }
        line(1, "</TypeDefinitions>");
    }

    log_categories_and_experiment(iface, &mut line);

    // The 1-based ScalarVariable index of a variable (the interface check made every
    // derivative's state exist).
    let index_of = |name: &str| {
        1 + iface
            .variables
            .iter()
            .position(|v| v.name == name)
            .unwrap_or(0)
    };
    line(1, "<ModelVariables>");
    for v in &iface.variables {
        let mut a = vec![
            ("name", v.name.clone()),
            ("valueReference", v.value_reference.to_string()),
            ("description", v.description.clone()),
            ("causality", v.causality.as_str().to_string()),
            ("variability", v.variability.as_str().to_string()),
        ];
        a.extend(v.initial.map(|i| ("initial", i.as_str().to_string())));
        line(2, &format!("<ScalarVariable{}>", attrs(&a)));
        let derivative = v
            .derivative_of
            .map(|state| ("derivative", index_of(state).to_string()));
        line(3, &type_element(v, derivative));
        line(2, "</ScalarVariable>");
    }
    line(1, "</ModelVariables>");

    let indexed = || (1..).zip(&iface.variables);
    // In Model Exchange an output that is a continuous state depends on that state; every other
    // output (and every output in Co-Simulation) changes only at a step or an event, with no
    // direct feedthrough from the inputs.
    let me = iface.has_model_exchange();
    let is_state = |v: &Variable| {
        me && iface
            .variables
            .iter()
            .any(|d| d.derivative_of == Some(v.name.as_str()))
    };
    line(1, "<ModelStructure>");
    line(2, "<Outputs>");
    for (index, v) in indexed().filter(|(_, v)| v.causality == Causality::Output) {
        let deps = if is_state(v) {
            index.to_string()
        } else {
            String::new()
        };
        line(
            3,
            &format!("<Unknown index=\"{index}\" dependencies=\"{deps}\"/>"),
        );
    }
    line(2, "</Outputs>");
    if me {
        line(2, "<Derivatives>");
        for (index, _) in indexed().filter(|(_, v)| v.derivative_of.is_some()) {
            line(3, &format!("<Unknown index=\"{index}\"/>"));
        }
        line(2, "</Derivatives>");
    }
    line(2, "<InitialUnknowns>");
    let initial_unknown = |v: &Variable| {
        matches!(v.causality, Causality::Output | Causality::Local)
            && v.initial == Some(Initial::Calculated)
    };
    for (index, _) in indexed().filter(|(_, v)| initial_unknown(v)) {
        line(3, &format!("<Unknown index=\"{index}\"/>"));
    }
    line(2, "</InitialUnknowns>");
    line(1, "</ModelStructure>");
    line(0, "</fmiModelDescription>");
    x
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
