//! The FMUs: their variable declarations (shared with build.rs) and their `Model` impls,
//! which wire `control/` and `plant/` to value references, plus the table of shipped models.

pub mod controller_io;
pub mod declarations;
pub mod documentation;
pub mod flexible_joint;
pub mod flexible_joint_mrac;
pub mod pendulum;
pub mod registry;
pub mod run_metrics;
pub mod sensor_io;
pub mod ts_fuzzy_mrac;
pub mod ts_generated;

#[cfg(test)]
mod tests;
