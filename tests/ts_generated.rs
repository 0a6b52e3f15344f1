//! Generated controller models (src/models/ts_generated.rs): found at instantiation from the
//! model file in the FMU's resources when its hash is the GUID, refused otherwise with the
//! reason; bad files and designs refused naming the key.

use std::ffi::CString;
use tsfuzzy_fmu::fmi2::ffi::resource_folder;
use tsfuzzy_fmu::fmi2::types::{CallbackFunctions, FMI2_CO_SIMULATION, FMI2_FALSE};
use tsfuzzy_fmu::fmi2Instantiate;
use tsfuzzy_fmu::models::ts_generated::{guid_of_text, resolve, Generated, RESOURCE_FILE};

const LFM: &str = include_str!("../examples/ts/flexible_joint_lfm.toml");

fn resources(tag: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ts_generated_{}_{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(RESOURCE_FILE), text).unwrap();
    dir
}

fn instantiate(guid: &str, location: &str) -> bool {
    let callbacks = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let (name, guid, loc) = (
        CString::new("gen").unwrap(),
        CString::new(guid).unwrap(),
        CString::new(location).unwrap(),
    );
    // SAFETY: NUL-terminated strings and callbacks that outlive the call.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            loc.as_ptr(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        )
    };
    if !c.is_null() {
        // SAFETY: a live component from fmi2Instantiate.
        unsafe { tsfuzzy_fmu::fmi2::exports::fmi2FreeInstance(c) };
    }
    !c.is_null()
}

#[test]
fn the_model_is_built_from_the_resources_when_the_guid_is_its_hash() {
    let dir = resources("ok", LFM);
    let guid = guid_of_text(LFM);
    let uri = format!("file://{}", dir.display());
    assert!(instantiate(&guid, &uri));
    assert!(instantiate(&guid, &format!("{uri}/"))); // again: the cached model
    let spec = resolve(&guid, Some(&dir)).unwrap();
    assert_eq!(spec.model_identifier, "FlexibleJointLfm");
    let iface = (spec.interface)();
    for name in [
        "y", "yd", "yd_d4", "u", "zHat[4]", "fHat", "xm[4]", "K[3,4]", "Lg[3]", "V",
    ] {
        assert!(iface.by_name(name).is_some(), "{name}");
    }
    assert!(iface.by_name("yd_d5").is_none());
    // another GUID, or a file whose hash is not the GUID: refused with the reason
    let other = guid_of_text(&LFM.replace("sigma = 0.1", "sigma = 0.2"));
    assert!(!instantiate(&other, &uri));
    let e = resolve(&other, Some(&dir)).err().unwrap();
    assert!(e.contains("hashes to") && e.contains(&guid), "{e}");
    let e = resolve(&other, Some(&dir.join("nowhere"))).err().unwrap();
    assert!(e.contains("no generated model either"), "{e}");
    assert!(resolve(&other, None).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_file_that_breaks_the_design_is_refused_naming_the_key() {
    for (from, to, key) in [
        ("period = 0.001", "period = 0.01", "period"),
        (
            "name = \"FlexibleJointLfm\"",
            "name = \"TsFuzzyMrac\"",
            "name",
        ),
        ("b = 233333.3333333333", "b = -1.0", "rule[1].b"),
        (
            "estimator_bandwidth = 150.0",
            "estimator_bandwidth = 1000.0",
            "period",
        ),
        (
            "a = [614427.3333333334, 0.0, -7845.558, 0.0]",
            "a = [614427.3333333334, 0.0, -7845.558e6, 0.0]",
            "period",
        ),
    ] {
        let text = LFM.replacen(from, to, 1);
        assert_ne!(text, LFM, "{from}");
        let e = Generated::new(&text)
            .err()
            .unwrap_or_else(|| panic!("{to}: accepted"));
        assert_eq!(e.key, key, "{e}");
    }
    let text = format!("{LFM}\n[source]\noutput = \"x[3]\"\n");
    let e = Generated::new(&text).err().unwrap();
    assert_eq!(e.key, "premise", "{e}");
    assert!(Generated::new(LFM).is_ok());
}

#[test]
fn resource_location_uris() {
    for (uri, path) in [
        ("file:///tmp/a/resources", "/tmp/a/resources"),
        ("file:/tmp/a", "/tmp/a"),
        ("file://localhost/tmp/a%20b/", "/tmp/a b/"),
    ] {
        assert_eq!(
            resource_folder(uri).unwrap(),
            std::path::PathBuf::from(path),
            "{uri}"
        );
    }
    assert!(resource_folder("http://x/y").is_none());
    assert!(resource_folder("file:///tmp/%zz").is_none());
}
