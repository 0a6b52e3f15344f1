//! Adaptive Takagi–Sugeno fuzzy model-reference control of the flexible-joint arm, in the working
//! formulation of docs/formulation.md. Plain Rust: no FFI and no FMI.

pub mod adaptation;
pub mod config;
pub mod controller;
pub mod defaults;
pub mod differentiator;
pub mod estimator;
pub mod fuzzy;
pub mod inertia_id;
pub mod joint_observer;
pub mod lyapunov;
pub mod reference;
pub mod riccati;
pub mod state;
pub mod stiffness_id;
pub mod trajectory;
pub mod ts_model;
pub mod ts_mrac;

#[cfg(test)]
mod tests;

/// Largest rule count of the supported rule bases (LFM has 3, EFM 2).
pub const MAX_RULES: usize = 3;

pub use config::{ControllerConfig, Estimator, FuzzyModel, NominalPlant};
pub use controller::{Controller, ControllerOutput};
pub use state::ControllerState;
pub use trajectory::Trajectory;
