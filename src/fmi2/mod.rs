//! The FMI 2.0 Co-Simulation layer: the only module that knows C. It knows no model: the crate
//! root hands it the table of models (`fmi2_exports!`), each a `ModelSpec` with its GUID,
//! interface and constructor, and models plug in through the `Model` trait.

pub mod exports;
pub mod ffi;
pub mod handle;
pub mod instance;
pub mod logger;
pub mod model;
pub mod model_description;
pub mod model_exchange;
pub mod serialization;
pub mod state_machine;
pub mod states;
pub mod types;
pub mod values;
