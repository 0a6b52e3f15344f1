//! What masters and readers rely on, checked against the declarations:
//! - every value reference in `tests/data/value_references.tsv` (today's interface) keeps its
//!   name, type, causality and unit (new variables are fine, changed ones are not);
//! - the "FMU interfaces" tables of docs/interfaces.md are the generator's output
//!   (`cargo run --bin interface_tables`);
//! - the layers import one way: the domain (`src/control`, `src/plant`, and `src/param.rs` they
//!   share) names no FMI layer and no model; `src/fmi` (declarations) and `src/engine` name
//!   neither standard's binding, `src/fmi2` and `src/fmi3` name nothing of each other, and no FMI
//!   layer names a model (`crate::models`, `crate::control`, `crate::plant`).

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
    // The tables moved from the README to docs/interfaces.md (issue 18); the README links there.
    let doc = repo("docs/interfaces.md");
    let tables = &doc[doc.find("#### ").expect("a model heading")..];
    let generated = documentation::readme_tables();
    let stale = tables
        .trim_end()
        .lines()
        .zip(generated.trim_end().lines())
        .enumerate()
        .find(|(_, (a, b))| a != b);
    assert!(
        stale.is_none() && tables.trim_end().lines().count() == generated.trim_end().lines().count(),
        "docs/interfaces.md is stale (first difference at table line {:?}): paste the output of `cargo run --bin interface_tables`",
        stale
    );
}

/// Whether a line of code (comments cut off) names the crate module `module`: `crate::fmi2`,
/// `$crate::fmi2::..` and `crate::{fmi2, ..}` name `fmi2`; `crate::fmi::..` and
/// `crate::fmi2_instantiate` do not.
fn names_module(line: &str, module: &str) -> bool {
    let code = line.split("//").next().unwrap_or("");
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let pattern = format!("crate::{module}");
    let direct = code.match_indices(&pattern).any(|(i, _)| {
        let next = code[i + pattern.len()..].chars().next();
        !next.is_some_and(is_ident)
    });
    // A grouped import: the first path segment of every top-level item of `crate::{...}`.
    let grouped = code.match_indices("crate::{").any(|(i, _)| {
        let mut depth = 0;
        let mut item = String::new();
        let mut firsts = Vec::new();
        for c in code[i + "crate::{".len()..].chars() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => break,
                '}' => depth -= 1,
                ',' if depth == 0 => firsts.push(std::mem::take(&mut item)),
                _ if depth == 0 => item.push(c),
                _ => {}
            }
        }
        firsts.push(item);
        firsts
            .iter()
            .any(|it| it.trim().split("::").next() == Some(module))
    });
    direct || grouped || code.contains(&format!("mod {module};"))
}

/// Every .rs file under `dir` (or `dir` itself if it is a file), recursively.
fn rust_files(dir: &Path) -> Vec<std::path::PathBuf> {
    if dir.is_file() {
        return vec![dir.to_path_buf()];
    }
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

#[test]
fn the_import_scanner_sees_a_crate_path() {
    assert!(names_module("use crate::fmi2::handle::Guarded;", "fmi2"));
    assert!(names_module("let t: &[$crate::fmi2::x::Y] = $t;", "fmi2"));
    assert!(names_module(
        "    crate::models::registry::MODELS",
        "models"
    ));
    assert!(!names_module(
        "use crate::fmi::interface::Interface;",
        "fmi2"
    ));
    assert!(!names_module("use crate::fmi2::handle;", "fmi"));
    assert!(!names_module("crate::fmi2_instantiate!(T);", "fmi2"));
    assert!(!names_module("/// as `crate::fmi2::handle` does", "fmi2"));
    assert!(names_module("use crate::{fmi, param::Param};", "fmi"));
    assert!(names_module(
        "use crate::{param, models::declarations::X};",
        "models"
    ));
    assert!(!names_module("use crate::{param::{fmi, Param}};", "fmi"));
    assert!(!names_module(
        "use crate::{fmi2_instantiate, param};",
        "fmi2"
    ));
}

/// The layers import one way: the domain (`control`, `plant`, and the `param` vocabulary they
/// share) names no FMI layer and no model; declarations (`fmi`) <- engine <- the bindings of each
/// standard (`fmi2`, `fmi3`), which know nothing of each other; no FMI layer names a model
/// (`models` plugs in through the `Model` trait and the crate root).
#[test]
fn the_layers_import_one_way() {
    const FMI: [&str; 5] = ["fmi", "fmi2", "fmi3", "engine", "models"];
    const DOMAIN: [&str; 3] = ["models", "control", "plant"];
    let rules: [(&str, &[&str]); 7] = [
        ("src/param.rs", &[&FMI[..], &DOMAIN[1..]].concat()),
        ("src/control", &FMI),
        ("src/plant", &FMI),
        (
            "src/fmi",
            &[&["engine", "fmi2", "fmi3"][..], &DOMAIN].concat(),
        ),
        ("src/engine", &[&["fmi2", "fmi3"][..], &DOMAIN].concat()),
        ("src/fmi2", &[&["fmi3"][..], &DOMAIN].concat()),
        ("src/fmi3", &[&["fmi2"][..], &DOMAIN].concat()),
    ];
    let mut found = Vec::new();
    for (dir, forbidden) in rules {
        let files = rust_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join(dir));
        assert!(!files.is_empty(), "no Rust files in {dir}");
        for path in files {
            let text = std::fs::read_to_string(&path).unwrap();
            for (i, line) in text.lines().enumerate() {
                for module in forbidden {
                    if names_module(line, module) {
                        found.push(format!(
                            "{}:{}: names crate::{module}: {line}",
                            path.display(),
                            i + 1
                        ));
                    }
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "imports against the layering:\n{}",
        found.join("\n")
    );
}
