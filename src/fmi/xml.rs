//! The pieces of modelDescription.xml that FMI 2.0 and FMI 3.0 write alike: attribute escaping,
//! the unit definitions and the list of enumeration types in use.

use super::interface::Interface;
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
