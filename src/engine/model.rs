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
        /// Why, for the log.
        message: String,
        /// Where the outputs are still valid.
        last_successful_time: f64,
    },
    /// The call was wrong (fmi2Error).
    Error(String),
}

/// A model as the engine drives it, whatever standard the master speaks.
pub trait Model: Send {
    /// Check the parameters and precompute what does not change per step; set the calculated
    /// outputs. Called at fmi2ExitInitializationMode (and to answer fmi2Get in initialization
    /// mode). Idempotent.
    fn initialize(&mut self, values: &mut Values, start_time: f64) -> Result<(), String>;

    /// Advance from t to t + h (h > 0 and finite, checked by the caller). No allocation on success.
    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<(), StepError>;

    /// Whether `do_step` checks its own results: on `Ok` it has written only finite values, on
    /// `Err` nothing at all. The layer then keeps no copy of the values to put back and does not
    /// scan them after the step (the values it holds otherwise are finite: fmi2SetReal and
    /// fmi2DeSerializeFMUstate accept nothing else). False unless a model says so.
    fn step_checks_itself(&self) -> bool {
        false
    }

    /// A master changed tunable parameters between steps (already written to `values`): check
    /// them and update what was precomputed from them, keeping the dynamic state. On Err the
    /// layer restores the previous values.
    fn parameters_changed(&mut self, values: &mut Values) -> Result<(), String> {
        let _ = values;
        Ok(())
    }

    /// Number of f64 words of internal state (beyond `values`) for FMU-state serialization.
    fn internal_len(&self) -> usize;
    /// Write the internal state (`internal_len` words) into `out`.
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

    /// A copy of the model, for an FMU-state snapshot.
    fn box_clone(&self) -> Box<dyn Model>;
}

/// A model the library can instantiate: its identity, the GUID of its modelDescription.xml,
/// its interface and constructor. The layer receives a table of these from the crate root.
pub struct ModelSpec {
    /// The modelIdentifier of its modelDescription.xml.
    pub model_identifier: &'static str,
    /// The GUID of its FMI 2.0 modelDescription.xml (the FMI 3.0 instantiation token).
    pub guid: &'static str,
    /// Its interface, built once.
    pub interface: &'static (dyn Fn() -> &'static Interface + Sync),
    /// A new model with the start values' state.
    pub create: &'static (dyn Fn() -> Box<dyn Model> + Sync),
}

/// Finds a model that is not in the table by the GUID and the resource folder of the FMU the
/// master unpacked (a model generated from a file it carries); Err says why there is none.
pub type Resolver =
    fn(guid: &str, resources: Option<&std::path::Path>) -> Result<&'static ModelSpec, String>;

impl ModelSpec {
    /// The model of `table` whose GUID is `guid` (fmi2Instantiate picks the model this way).
    pub fn find(table: &'static [ModelSpec], guid: &str) -> Option<&'static ModelSpec> {
        table.iter().find(|m| !guid.is_empty() && m.guid == guid)
    }
}
