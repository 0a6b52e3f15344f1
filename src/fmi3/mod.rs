//! The FMI 3.0 Co-Simulation layer. It knows no model (the crate root hands it the model table
//! with `fmi3_instantiate!`) and reuses the FMI 2.0 layer's engine: each FMI 3.0 instance owns
//! an `fmi2::instance::Instance` (values, `Model`, step checks, FMU-state snapshots and byte
//! format), guarded first by the FMI 3.0 state machine so FMI 3.0 rules decide legality.

pub mod exports;
pub mod instance;
pub mod model_description;
pub mod scheduled_execution;
pub mod state_machine;
pub mod value_references;
pub mod variables;
