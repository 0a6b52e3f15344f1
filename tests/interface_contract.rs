//! What masters and readers rely on, checked against the declarations:
//! - every value reference in `tests/data/value_references.tsv` (today's interface) keeps its
//!   name, type, causality and unit (new variables are fine, changed ones are not);
//! - the README's "FMU interfaces" tables are the generator's output
//!   (`cargo run --bin interface_tables`);
//! - the FMI layers (`src/fmi`, `src/fmi2`, `src/fmi3`) name no model: it imports nothing from `crate::models`.

use std::path::Path;
use tsfuzzy_fmu::models::{documentation, registry};

fn repo(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn value_references_of_existing_variables_never_change() {
    let table = repo("tests/data/value_references.tsv");
    let mut rows = 0;
    for line in table.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let [model, name, vr, ty, causality, unit] = f[..] else {
            panic!("malformed row {line:?}");
        };
        let spec = registry::by_identifier(model).unwrap_or_else(|| panic!("model {model} gone"));
        let v = (spec.interface)()
            .by_name(name)
            .unwrap_or_else(|| panic!("{model}: variable {name} was removed or renamed"));
        let now = (
            v.value_reference.to_string(),
            v.var_type.display_name(),
            v.causality.as_str(),
            v.unit.unwrap_or(""),
        );
        assert_eq!(
            now,
            (vr.to_string(), ty, causality, unit),
            "{model}.{name} changed"
        );
        rows += 1;
    }
    assert!(rows >= 134, "only {rows} rows read");
}

#[test]
fn readme_interface_tables_are_generated() {
    let readme = repo("README.md");
    let start = readme.find("## FMU interfaces").expect("README section");
    let section = &readme[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 4)];
    let tables = &section[section.find("#### ").expect("a model heading")..];
    let generated = documentation::readme_tables();
    let stale = tables
        .trim_end()
        .lines()
        .zip(generated.trim_end().lines())
        .enumerate()
        .find(|(_, (a, b))| a != b);
    assert!(
        stale.is_none() && tables.trim_end().lines().count() == generated.trim_end().lines().count(),
        "README.md is stale (first difference at table line {:?}): paste the output of `cargo run --bin interface_tables`",
        stale
    );
}

#[test]
fn the_fmi_layer_imports_nothing_from_the_models() {
    for dir in ["src/fmi", "src/fmi2", "src/fmi3"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            for (i, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                assert!(
                    !code.contains("models::") && !code.contains("mod models"),
                    "{}:{}: the FMI layer must not name crate::models: {line}",
                    path.display(),
                    i + 1
                );
            }
        }
    }
}
