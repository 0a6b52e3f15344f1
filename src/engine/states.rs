//! The registry of live FMU states. An `fmi2FMUstate` handed to the master is an opaque token
//! (never an address, never reused), looked up here on every use, so a stale, copied, foreign
//! or junk pointer is refused without touching memory, and each state is used only by the
//! instance that owns it (and only for its model). States still live at fmi2FreeInstance are
//! freed with their instance; an instance may hold at most `MAX_PER_INSTANCE` of them.

use super::instance::Snapshot;
use std::collections::BTreeMap;
use std::sync::{Mutex, MutexGuard};

/// An FMU state as the master holds it (fmi2FMUstate, fmi3FMUState): an opaque token.
pub type FmuState = *mut std::ffi::c_void;

/// Live states one instance may hold: far more than any master's backtracking needs, and a
/// bound on what a master that forgets fmi2FreeFMUstate can make us allocate.
pub const MAX_PER_INSTANCE: usize = 1024;

/// High bits of every token: a non-canonical x86-64/AArch64 address, so never a real pointer.
const TAG: u64 = 0x4653_0000_0000_0000;

struct Entry {
    owner: u64,
    model: &'static str,
    /// None while the owning instance's call has taken it out (restore, serialize, overwrite).
    snapshot: Option<Box<Snapshot>>,
}

struct Registry {
    next: u64,
    live: BTreeMap<u64, Entry>,
    per_owner: BTreeMap<u64, usize>,
}

fn registry() -> MutexGuard<'static, Registry> {
    static R: Mutex<Registry> = Mutex::new(Registry {
        next: 0,
        live: BTreeMap::new(),
        per_owner: BTreeMap::new(),
    });
    // A panic while the lock is held cannot leave the maps inconsistent (each operation is
    // one insert or remove), so a poisoned lock is still usable.
    R.lock().unwrap_or_else(|e| e.into_inner())
}

/// Why a state pointer was refused; `message` says it for the log.
#[derive(Debug, PartialEq)]
pub enum Refusal {
    /// Null, never issued, or already freed.
    Unknown,
    /// A live state of another model (named).
    OtherModel(&'static str),
    /// A live state of another instance.
    OtherInstance,
}

impl Refusal {
    /// The refusal as a log message.
    pub fn message(&self) -> String {
        match self {
            Refusal::Unknown => {
                "FMUstate is null, unknown or already freed (not a live state of this library)"
                    .into()
            }
            Refusal::OtherModel(m) => format!("the state belongs to another model ({m})"),
            Refusal::OtherInstance => "the state belongs to another instance (FMU states are per instance; serialize it to move it)".into(),
        }
    }
}

fn key(state: FmuState) -> u64 {
    state as usize as u64
}

fn check(e: &Entry, owner: u64, model: &str) -> Result<(), Refusal> {
    if e.model != model {
        Err(Refusal::OtherModel(e.model))
    } else if e.owner != owner {
        Err(Refusal::OtherInstance)
    } else {
        Ok(())
    }
}

/// Registers a new state of `owner`; refused (the snapshot is dropped) beyond the cap, with a
/// message that names the standard's function to free states with (`free_function`).
pub fn insert(
    owner: u64,
    snapshot: Box<Snapshot>,
    free_function: &str,
) -> Result<FmuState, String> {
    let mut r = registry();
    let count = r.per_owner.get(&owner).copied().unwrap_or(0);
    if count >= MAX_PER_INSTANCE {
        return Err(format!("this instance already holds {count} live FMU states (the limit); free some with {free_function}"));
    }
    r.next += 1;
    let token = TAG | r.next;
    let model = snapshot.model_identifier;
    r.live.insert(
        token,
        Entry {
            owner,
            model,
            snapshot: Some(snapshot),
        },
    );
    *r.per_owner.entry(owner).or_insert(0) += 1;
    Ok(token as usize as FmuState)
}

/// Whether `state` is a live state at all (of any instance).
pub fn is_live(state: FmuState) -> bool {
    registry().live.contains_key(&key(state))
}

/// Takes the snapshot out for the owner's use; give it back with `put_back`.
pub fn take(state: FmuState, owner: u64, model: &str) -> Result<Box<Snapshot>, Refusal> {
    let mut r = registry();
    let e = r.live.get_mut(&key(state)).ok_or(Refusal::Unknown)?;
    check(e, owner, model)?;
    e.snapshot.take().ok_or(Refusal::Unknown)
}

/// Return a snapshot taken out by `take`.
pub fn put_back(state: FmuState, snapshot: Box<Snapshot>) {
    if let Some(e) = registry().live.get_mut(&key(state)) {
        e.snapshot = Some(snapshot);
    }
}

/// fmi2FreeFMUstate: forgets the state (its snapshot is dropped after the lock is released).
pub fn remove(state: FmuState, owner: u64, model: &str) -> Result<(), Refusal> {
    let entry = {
        let mut r = registry();
        let e = r.live.get(&key(state)).ok_or(Refusal::Unknown)?;
        check(e, owner, model)?;
        if let Some(n) = r.per_owner.get_mut(&owner) {
            *n -= 1;
        }
        r.live.remove(&key(state))
    };
    drop(entry);
    Ok(())
}

/// fmi2FreeInstance: frees every state `owner` still holds.
pub fn free_all(owner: u64) {
    let gone: Vec<Entry> = {
        let mut r = registry();
        if r.per_owner.remove(&owner).unwrap_or(0) == 0 {
            return;
        }
        let keys: Vec<u64> = r
            .live
            .iter()
            .filter(|(_, e)| e.owner == owner)
            .map(|(&k, _)| k)
            .collect();
        keys.iter().filter_map(|k| r.live.remove(k)).collect()
    };
    drop(gone);
}
