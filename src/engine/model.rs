//! What the generic FMI layer needs from a model: initialise from its parameters, advance one
//! communication step, and save/restore what is not held in its variable values.

use super::values::Values;
use crate::fmi::interface::Interface;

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
    /// After `restore_internal`: refuse a restored FMU time that the internal state contradicts
    /// (a model that keeps its own clock). Nothing to contradict by default.
    fn check_restored_time(&self, time: f64) -> Result<(), String> {
        let _ = time;
        Ok(())
    }

    /// Restore internal state saved by `save_internal`; `values` already holds the restored
    /// parameters, so precomputed data can be rebuilt from them.
    fn restore_internal(
        &mut self,
        values: &mut Values,
        initialized: bool,
        start_time: f64,
        buf: &[f64],
    ) -> Result<(), String>;

    /// Model Exchange (only for an interface that declares state derivatives): compute the
    /// derivatives and the outputs at time `t` from the states and inputs held in `values`.
    /// Called whenever the master reads after changing time, states or inputs.
    fn evaluate(&mut self, values: &mut Values, t: f64) -> Result<(), String> {
        let _ = (values, t);
        Err("this model has no Model Exchange interface".into())
    }

    fn box_clone(&self) -> Box<dyn Model>;
}

/// A model the library can instantiate: its identity, the GUID of its modelDescription.xml,
/// its interface and constructor. The layer receives a table of these from the crate root.
pub struct ModelSpec {
    pub model_identifier: &'static str,
    pub guid: &'static str,
    pub interface: fn() -> &'static Interface,
    pub create: fn() -> Box<dyn Model>,
}

impl ModelSpec {
    /// The model of `table` whose GUID is `guid` (fmi2Instantiate picks the model this way).
    pub fn find(table: &'static [ModelSpec], guid: &str) -> Option<&'static ModelSpec> {
        table.iter().find(|m| !guid.is_empty() && m.guid == guid)
    }
}
