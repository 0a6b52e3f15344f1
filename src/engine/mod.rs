//! The instance engine under both standards: what an FMU instance is and does, in safe Rust,
//! whatever standard the master speaks. `fmi2` and `fmi3` are the C bindings of their standard
//! over it (and import nothing from each other); the engine imports neither, and knows no model
//! (the crate root hands the bindings the table of `ModelSpec`s).
//!
//! - `model`: the `Model` trait a model implements and the `ModelSpec` table entry;
//! - `values`, `instance`: the variable values and one instance (life-cycle state, per-step
//!   backup, divergence check, FMU-state snapshots), its life cycle in `state_machine`;
//! - `states`, `serialization`: the registry of live FMU states and their checked byte format;
//! - `handle`: the busy guard around an instance (one call at a time, deferred free, panics
//!   caught); `logger`: category filtering in front of the master's callback (`logger::Sink`);
//! - `status`, `c_arrays`: the status every function answers and the C-array checks both
//!   bindings share.

pub mod c_arrays;
pub mod handle;
pub mod instance;
pub mod logger;
pub mod model;
pub mod serialization;
pub mod state_machine;
pub mod states;
pub mod status;
pub mod values;

pub use status::Status;
