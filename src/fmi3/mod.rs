//! The FMI 3.0 binding (Co-Simulation, Model Exchange, Scheduled Execution) over the engine
//! (`crate::engine`). It knows no model (the crate root hands it the model table with
//! `fmi3_instantiate!`): each FMI 3.0 instance owns an `engine::instance::Instance` (values,
//! `Model`, step checks, FMU-state snapshots and byte format), guarded first by the FMI 3.0
//! state machine so FMI 3.0 rules decide legality.

pub mod exports;
pub mod instance;
pub mod model_description;
pub mod scheduled_execution;
pub mod state_machine;
pub mod types;
pub mod value_references;
pub mod variables;
