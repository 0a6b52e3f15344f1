//! Adaptive Takagi-Sugeno fuzzy model-reference control of a flexible-joint arm, shipped as
//! FMI 2.0 Co-Simulation FMUs. See README.md for the architecture.

pub mod control;
pub mod fmi2;
pub mod models;
pub mod plant;
