//! The generic FMI 2.0 Co-Simulation layer: the only module that knows C. Independent of any
//! model: models plug in through the `Model` trait and the registry in `crate::models`.

pub mod exports;
pub mod instance;
pub mod logger;
pub mod model;
pub mod serialization;
pub mod state_machine;
pub mod types;
pub mod values;
