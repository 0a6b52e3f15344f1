//! FMUs driven through the linked library's own exports (the very functions the cdylib
//! exports, called without dlopen), for the benchmarks and the allocation test: instantiate a
//! shipped model by identifier with a null logger, start it, and look up value references.
//! Shared by tests/no_alloc.rs and benches/fmi_step.rs (via `#[path]`).

#![allow(dead_code)]

use std::ffi::CString;
use tsfuzzy_fmu::fmi::Causality;
use tsfuzzy_fmu::fmi2::exports::{fmi2EnterInitializationMode, fmi2SetupExperiment};
use tsfuzzy_fmu::fmi2::types::{
    CallbackFunctions, Fmi2Component, Status, FMI2_CO_SIMULATION, FMI2_FALSE,
};
use tsfuzzy_fmu::fmi2Instantiate;
use tsfuzzy_fmu::models::registry;

/// fmi2CallbackFunctions with every pointer null: no logger.
pub fn null_callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// fmi2Instantiate(model `id`) + fmi2SetupExperiment(start 0, no stop time) +
/// fmi2EnterInitializationMode; panics if any of them fails.
pub fn instantiate(id: &str, name: &str) -> Fmi2Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(registry::guid_of(id)).unwrap();
    assert!(!guid.as_bytes().is_empty(), "no GUID for {id}");
    let callbacks = null_callbacks();
    // SAFETY: NUL-terminated strings and a callbacks struct that outlive the call.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        )
    };
    assert!(!c.is_null(), "fmi2Instantiate({id}) failed");
    // SAFETY: c is a live component.
    unsafe {
        let setup = fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0);
        assert_eq!(setup, Status::Ok, "{id}: fmi2SetupExperiment");
        let enter = fmi2EnterInitializationMode(c);
        assert_eq!(enter, Status::Ok, "{id}: fmi2EnterInitializationMode");
    }
    c
}

/// The value reference of variable `name` of model `id`.
pub fn vr(id: &str, name: &str) -> u32 {
    let spec = registry::by_identifier(id).expect("registered");
    (spec.interface)()
        .by_name(name)
        .unwrap_or_else(|| panic!("{id}: no variable {name}"))
        .value_reference
}

/// Value references and names of the Real variables of model `id` with `causality`.
pub fn real_vars(id: &str, causality: Causality) -> (Vec<u32>, Vec<String>) {
    let spec = registry::by_identifier(id).expect("registered");
    (spec.interface)()
        .variables
        .iter()
        .filter(|v| v.causality == causality && v.var_type == tsfuzzy_fmu::fmi::VarType::Real)
        .map(|v| (v.value_reference, v.name.clone()))
        .unzip()
}
