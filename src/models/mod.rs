//! The FMUs: their interfaces (variable tables shared with build.rs) and their `Model` impls,
//! which wire `control/` and `plant/` to value references.

pub mod controller_io;
pub mod documentation;
pub mod flexible_joint;
pub mod flexible_joint_mrac;
pub mod interfaces;
pub mod log_categories;
pub mod registry;
pub mod ts_fuzzy_mrac;
pub mod variables;

#[cfg(test)]
mod tests;
