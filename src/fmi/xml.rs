//! The pieces of modelDescription.xml that FMI 2.0 and FMI 3.0 write alike: attribute escaping,
//! the unit definitions, the enumeration types in use and their items, the log categories and
//! the default experiment.

use super::interface::Interface;
use super::log_category::LogCategory;
use super::vocabulary::{EnumType, VarType};

/// The `author` attribute of every modelDescription.xml.
pub const AUTHOR: &str = "tsfuzzy_fmu maintainers";

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// ` name="value"` for each pair.
pub fn attrs(pairs: &[(&str, String)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect()
}

/// `<UnitDefinitions>` with the units some variable uses, through `line(depth, text)`.
pub fn unit_definitions(iface: &Interface, line: &mut dyn FnMut(usize, &str)) {
    line(1, "<UnitDefinitions>");
    for u in iface.units {
        if !iface.variables.iter().any(|v| v.unit == Some(u.name)) {
            continue;
        }
        line(
            2,
            &format!("<Unit{}>", attrs(&[("name", u.name.to_string())])),
        );
        let exps: Vec<(&str, String)> = [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)]
            .into_iter()
            .filter(|&(_, e)| e != 0)
            .map(|(k, e)| (k, e.to_string()))
            .collect();
        line(3, &format!("<BaseUnit{}/>", attrs(&exps)));
        line(2, "</Unit>");
    }
    line(1, "</UnitDefinitions>");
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

/// The `<Item>`s of an enumeration type at `depth` (values 1, 2, ... in declaration order; the
/// same element in FMI 2.0's SimpleType/Enumeration and FMI 3.0's EnumerationType).
pub fn enum_items(e: &EnumType, depth: usize, line: &mut dyn FnMut(usize, &str)) {
    for (k, (name, description)) in e.items.iter().enumerate() {
        let item = [
            ("name", name.to_string()),
            ("value", (k + 1).to_string()),
            ("description", description.to_string()),
        ];
        line(depth, &format!("<Item{}/>", attrs(&item)));
    }
}

/// `<LogCategories>` and `<DefaultExperiment>`, written alike by both standards.
pub fn log_categories_and_experiment(iface: &Interface, line: &mut dyn FnMut(usize, &str)) {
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
}
