//! Every modelDescription.xml (FMI 2.0, FMI 3.0, Scheduled Execution) is `quick-xml`'s
//! serialisation of the `serde` structs of its schema: each generated document and each file
//! committed in modelDescription/ parses back (quick-xml's deserializer) into exactly the
//! structs the generator built from the model's interface, and no other file lies there.

use std::path::{Path, PathBuf};
use tsfuzzy_fmu::fmi2::model_description as fmi2;
use tsfuzzy_fmu::fmi3::model_description::{self as fmi3, Archive};
use tsfuzzy_fmu::models::registry::MODELS;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription")
}

fn committed(rel: &str) -> String {
    let path = root().join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn parse<T: serde::de::DeserializeOwned>(what: &str, xml: &str) -> T {
    quick_xml::de::from_str(xml).unwrap_or_else(|e| panic!("{what}: quick-xml cannot read it: {e}"))
}

#[test]
fn every_description_reads_back_into_the_structs_it_was_written_from() {
    for spec in MODELS {
        let (id, iface) = (spec.model_identifier, (spec.interface)());
        let (xml, guid) = fmi2::generate(iface);
        assert_eq!(guid, spec.guid, "{id}: the compiled GUID is not the XML's");
        let want = fmi2::ModelDescription::new(iface, &guid);
        assert_eq!(
            parse::<fmi2::ModelDescription>(id, &xml),
            want,
            "{id} (FMI 2.0)"
        );
        let file = format!("{id}.xml");
        assert_eq!(
            parse::<fmi2::ModelDescription>(&file, &committed(&file)),
            want,
            "{file}"
        );

        let want = fmi3::ModelDescription::new(iface, &guid, Archive::Standard);
        let xml = fmi3::generate(iface, &guid);
        assert_eq!(
            parse::<fmi3::ModelDescription>(id, &xml),
            want,
            "{id} (FMI 3.0)"
        );
        let file = format!("fmi3/{id}.xml");
        assert_eq!(
            parse::<fmi3::ModelDescription>(&file, &committed(&file)),
            want,
            "{file}"
        );

        let scheduled = fmi3::generate_scheduled(iface, &guid);
        assert_eq!(scheduled.is_some(), iface.sample_period().is_some(), "{id}");
        if let Some(xml) = scheduled {
            let want = fmi3::ModelDescription::new(iface, &guid, Archive::Scheduled);
            assert_eq!(parse::<fmi3::ModelDescription>(id, &xml), want, "{id} (SE)");
            let file = format!("fmi3/scheduled/{id}.xml");
            let got = parse::<fmi3::ModelDescription>(&file, &committed(&file));
            assert_eq!(got, want, "{file}");
        }
    }
}

/// Every file under `dir`, relative to modelDescription/.
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(files(&path));
        } else {
            let rel = path.strip_prefix(root()).unwrap();
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
    out
}

#[test]
fn modeldescription_holds_only_the_generated_files() {
    let mut expected: Vec<String> = Vec::new();
    for spec in MODELS {
        let id = spec.model_identifier;
        expected.push(format!("{id}.xml"));
        expected.push(format!("fmi3/{id}.xml"));
        if (spec.interface)().sample_period().is_some() {
            expected.push(format!("fmi3/scheduled/{id}.xml"));
        }
    }
    let mut found = files(&root());
    found.sort();
    expected.sort();
    assert_eq!(
        found, expected,
        "modelDescription/ holds a stale or unknown file"
    );
}

#[test]
fn a_changed_value_reference_reads_back_as_a_different_description() {
    let spec = &MODELS[0];
    let (xml, guid) = fmi2::generate((spec.interface)());
    let want = fmi2::ModelDescription::new((spec.interface)(), &guid);
    let tampered = xml.replacen("valueReference=\"1\"", "valueReference=\"901\"", 1);
    assert_ne!(tampered, xml);
    assert_ne!(parse::<fmi2::ModelDescription>("tampered", &tampered), want);
    let dropped = xml.replacen(" causality=\"output\"", "", 1);
    assert!(quick_xml::de::from_str::<fmi2::ModelDescription>(&dropped).is_err());
}
