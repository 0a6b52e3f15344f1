//! What an `fmi2Component` points to: the engine's busy-guarded `Handle` around an engine
//! instance, marked with the FMI 2.0 magic word.

use crate::engine::handle::Guarded;
use crate::engine::instance::Instance;
use crate::engine::logger::Log;

/// Marks a live fmi2Component so a stale or foreign pointer is refused instead of used.
pub const HANDLE_MAGIC: u64 = 0x5453_465a_5a59_494e;

impl Guarded for Instance {
    const MAGIC: u64 = HANDLE_MAGIC;
    fn log(&self) -> &Log {
        &self.log
    }
    fn owner_id(&self) -> u64 {
        self.id
    }
    fn is_fatal(&self) -> bool {
        Instance::is_fatal(self)
    }
    fn make_fatal(&mut self) {
        Instance::make_fatal(self);
    }
}

/// The handle type behind an fmi2Component.
pub type Handle = crate::engine::handle::Handle<Instance>;
