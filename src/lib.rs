//! Adaptive Takagi-Sugeno fuzzy model-reference control of a flexible-joint arm, shipped as
//! FMI 2.0 Co-Simulation FMUs. See docs/architecture.md for the architecture.

#![deny(unsafe_op_in_unsafe_fn)]

pub mod control;
pub mod engine;
pub mod fmi;
pub mod fmi2;
pub mod fmi3;
pub mod models;
pub mod plant;

// The FMI 2.0 layer knows no model: it receives the table of shipped models here.
fmi2_instantiate!(models::registry::MODELS);
// The FMI 3.0 Co-Simulation layer, over the same models.
fmi3_instantiate!(models::registry::MODELS);
