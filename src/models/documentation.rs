//! documentation/index.html of each FMU: what the model computes, how a master drives it, and
//! the table of its variables, generated from the same interface table as the XML.

use crate::fmi::interface::{Interface, Variable};
use crate::fmi::vocabulary::Causality;

fn model_text(model_identifier: &str) -> &'static str {
    match model_identifier {
        "FlexibleJoint" => include_str!("doc/FlexibleJoint.html"),
        "TsFuzzyMrac" => include_str!("doc/TsFuzzyMrac.html"),
        "FlexibleJointMrac" => include_str!("doc/FlexibleJointMrac.html"),
        "Pendulum" => include_str!("doc/Pendulum.html"),
        "MotorPendulum" => include_str!("doc/MotorPendulum.html"),
        _ => "",
    }
}

/// "input", "output", "parameter (fixed)" or "parameter (tunable)".
fn kind(v: &Variable) -> String {
    match v.causality {
        Causality::Parameter => format!("parameter ({})", v.variability.as_str()),
        c => c.as_str().to_string(),
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The FMU's documentation/index.html: identity, GUID and a table of every variable.
pub fn index_html(iface: &Interface, guid: &str) -> String {
    let mut rows = String::new();
    for v in &iface.variables {
        let causality = kind(v);
        let ty = v.var_type.display_name();
        let start = v.start.map_or(String::new(), |s| format!("{s}"));
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{causality}</td><td>{ty}</td><td>{}</td><td>{start}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            v.value_reference,
            escape(&v.range_text()),
            v.unit.unwrap_or(""),
            escape(&v.description)
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title>\n<style>body{{font-family:sans-serif;max-width:60em;margin:auto}}td,th{{border:1px solid #ccc;padding:2px 6px}}table{{border-collapse:collapse}}</style></head><body>\n<h1>{id}</h1>\n<p>{desc}</p>\n<p>FMI 2.0 Co-Simulation, GUID <code>{guid}</code>.</p>\n{text}\n<h2>Variables</h2>\n<table><tr><th>name</th><th>causality</th><th>type</th><th>value reference</th><th>start</th><th>range</th><th>unit</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        id = iface.model_identifier,
        desc = escape(iface.description),
        text = model_text(iface.model_identifier),
    )
}

/// The variable table as Markdown, for docs/interfaces.md (`cargo run --bin interface_tables`).
pub fn markdown_table(iface: &Interface) -> String {
    let mut s = String::from(
        "| name | causality | type | start | range | unit | description |\n|---|---|---|---|---|---|---|\n",
    );
    for v in &iface.variables {
        let causality = kind(v);
        let ty = v.var_type.display_name();
        let start = v.start.map_or(String::new(), |s| format!("{s}"));
        s.push_str(&format!(
            "| `{}` | {causality} | {ty} | {start} | {} | {} | {} |\n",
            v.name,
            v.range_text(),
            v.unit.unwrap_or(""),
            v.description.replace('|', "/")
        ));
    }
    s
}

/// Every shipped model's heading, description and variable table, as in docs/interfaces.md.
pub fn readme_tables() -> String {
    let mut s = String::new();
    for m in super::declarations::ALL {
        let iface = Interface::new(m).unwrap_or_else(|e| panic!("{e}"));
        s.push_str(&format!(
            "#### {}\n\n{}\n{}\n",
            iface.model_identifier,
            iface.description,
            markdown_table(&iface)
        ));
    }
    s
}
