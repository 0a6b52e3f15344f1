//! What the generic FMI layer needs from a model: initialise from its parameters, advance one
//! communication step, and save/restore what is not held in its variable values.

use super::values::Values;
use crate::models::variables::Interface;

/// Why a step did not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step could not be completed but the instance is intact (fmi2Discard): e.g. the closed
    /// loop diverged. `last_successful_time` is where the outputs are still valid.
    Discard {
        message: String,
        last_successful_time: f64,
    },
    /// The call was wrong (fmi2Error).
    Error(String),
}

pub trait Model: Send {
    /// Check the parameters and precompute what does not change per step; set the calculated
    /// outputs. Called at fmi2ExitInitializationMode (and to answer fmi2Get in initialization
    /// mode). Idempotent.
    fn initialize(&mut self, values: &mut Values, start_time: f64) -> Result<(), String>;

    /// Advance from t to t + h (h > 0 and finite, checked by the caller). No allocation on success.
    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<(), StepError>;

    /// A master changed tunable parameters between steps (already written to `values`): check
    /// them and update what was precomputed from them, keeping the dynamic state. On Err the
    /// layer restores the previous values.
    fn parameters_changed(&mut self, values: &mut Values) -> Result<(), String> {
        let _ = values;
        Ok(())
    }

    /// Number of f64 words of internal state (beyond `values`) for FMU-state serialization.
    fn internal_len(&self) -> usize;
    fn save_internal(&self, out: &mut [f64]);
    /// Restore internal state saved by `save_internal`; `values` already holds the restored
    /// parameters, so precomputed data can be rebuilt from them.
    fn restore_internal(
        &mut self,
        values: &mut Values,
        initialized: bool,
        start_time: f64,
        buf: &[f64],
    ) -> Result<(), String>;

    fn box_clone(&self) -> Box<dyn Model>;
}

/// A model the library can instantiate: its identity, interface and constructor.
pub struct ModelSpec {
    pub model_identifier: &'static str,
    pub interface: fn() -> &'static Interface,
    pub create: fn() -> Box<dyn Model>,
}

impl ModelSpec {
    /// The GUID build.rs computed for this model's modelDescription.xml.
    pub fn guid(&self) -> &'static str {
        crate::models::registry::guid_of(self.model_identifier)
    }
}
