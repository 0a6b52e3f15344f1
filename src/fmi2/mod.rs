//! The FMI 2.0 binding: the C functions of FMI 2.0 Co-Simulation and Model Exchange over the
//! engine (`crate::engine`), and the FMI 2.0 modelDescription.xml. It knows no model: the crate
//! root hands it the table of models (`fmi2_instantiate!`), each a `ModelSpec` with its GUID,
//! interface and constructor.

pub mod exports;
pub mod ffi;
pub mod handle;
pub mod logger;
pub mod model_description;
pub mod model_exchange;
pub mod types;
