//! What an `fmi2Component` or `fmi3Instance` points to: the instance plus a busy flag, so that one instance runs
//! one call at a time. A call that arrives while the instance is inside another one (from a
//! second thread, or re-entered from the master's logger callback) is refused with fmi2Error
//! and a log line instead of racing on the instance's memory. `fmi2FreeInstance` on a busy
//! instance (a logger that frees its own instance while an error is being reported) is deferred:
//! the call in progress frees the instance when it returns, so nothing ever touches a freed
//! instance. Generic over the instance type: each binding guards its own instances (each
//! standard with its own magic word: an fmi2Component passed to an fmi3 function is refused).

use super::logger::Log;
use super::states;
use super::Status;
use std::cell::UnsafeCell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

const IDLE: u8 = 0;
const BUSY: u8 = 1;
const FREED: u8 = 2;

/// What a handle needs from the instance it guards.
pub trait Guarded {
    /// Marks a live handle of this instance type (so a stale or foreign pointer is refused
    /// instead of used, best effort).
    const MAGIC: u64;
    /// Where refusals and caught panics are logged.
    fn log(&self) -> &Log;
    /// The owner id of the instance's FMU states (freed with the instance).
    fn owner_id(&self) -> u64;
    /// After a fatal error every call answers Fatal.
    fn is_fatal(&self) -> bool;
    /// After a caught panic: every later call answers Fatal.
    fn make_fatal(&mut self);
}

/// The instance of one binding behind its C handle, with the busy guard.
pub struct Handle<T: Guarded> {
    /// `T::MAGIC` while the handle is live, 0 once freed.
    pub magic: u64,
    busy: AtomicU8,
    /// fmi2FreeInstance arrived while busy: the running call frees the instance on its way out.
    free_pending: AtomicBool,
    /// A copy of the logger taken at fmi2Instantiate, used only to refuse a call on a busy
    /// instance without reading the instance (errors are logged whatever fmi2SetDebugLogging
    /// said since).
    busy_log: Log,
    inst: UnsafeCell<T>,
}

impl<T: Guarded> Handle<T> {
    /// A live, idle handle around `inst`.
    pub fn new(inst: T) -> Self {
        Handle {
            magic: T::MAGIC,
            busy: AtomicU8::new(IDLE),
            free_pending: AtomicBool::new(false),
            busy_log: inst.log().clone(),
            inst: UnsafeCell::new(inst),
        }
    }
}

/// The live handle behind a component, or None for null or a pointer without our magic word.
///
/// # Safety
/// `c` is null or a pointer returned by `fmi2Instantiate` or an `fmi3Instantiate*` (possibly freed since: the magic word
/// catches that common misuse, best effort).
unsafe fn handle<'a, T: Guarded>(c: *mut std::ffi::c_void) -> Option<&'a Handle<T>> {
    let p = c as *const Handle<T>;
    if p.is_null() {
        return None;
    }
    // SAFETY: reading the magic word unaligned, before forming a reference, is valid for any
    // pointer an instantiate function returned.
    let magic = unsafe { std::ptr::addr_of!((*p).magic).read_unaligned() };
    // SAFETY: the magic word says this is a live Handle; only shared references are formed.
    (magic == T::MAGIC).then(|| unsafe { &*p })
}

/// Runs `f` with exclusive access to the instance, or refuses the call (fmi2Error) if the
/// instance is null, unknown, or busy in another call.
///
/// # Safety
/// As for `handle`.
pub unsafe fn exclusive<T: Guarded>(
    c: *mut std::ffi::c_void,
    function: &str,
    f: impl FnOnce(&mut T) -> Status,
) -> Status {
    // SAFETY: the caller's contract.
    let Some(h) = (unsafe { handle::<T>(c) }) else {
        return Status::Error;
    };
    if h.busy
        .compare_exchange(IDLE, BUSY, Ordering::Acquire, Ordering::Relaxed)
        .is_err()
    {
        h.busy_log.log(
            Status::Error,
            &format!("{function}: the instance is busy in another call (from another thread or from a callback); refused, nothing was done"),
        );
        return Status::Error;
    }
    // SAFETY: the busy flag makes this the only reference to the instance until it is cleared.
    let status = f(unsafe { &mut *h.inst.get() });
    // One atomic read-modify-write per call (the acquire above): releasing is a plain store,
    // after which the handle is not touched (a free may follow at once).
    if h.free_pending.load(Ordering::Relaxed) {
        // fmi2FreeInstance was called during the call (by the logger): ours to free now.
        // SAFETY: still busy, so nobody else references the handle.
        unsafe { destroy::<T>(c) };
    } else {
        h.busy.store(IDLE, Ordering::Release);
    }
    status
}

/// What every call on an instance does around its body, in both standards: `exclusive`, then
/// Fatal after a fatal error, the call trace (log category Calls), and a panic of the body
/// caught and answered with Fatal (a panic never crosses the C boundary).
///
/// # Safety
/// As for `handle`.
pub unsafe fn call<T: Guarded>(
    c: *mut std::ffi::c_void,
    function: &str,
    f: impl FnOnce(&mut T) -> Status,
) -> Status {
    // SAFETY: the caller's contract; `exclusive` hands the instance to one call at a time.
    unsafe {
        exclusive(c, function, |inst: &mut T| {
            if inst.is_fatal() {
                return Status::Fatal;
            }
            if inst.log().tracing() {
                inst.log().log(Status::Ok, function);
            }
            match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
                Ok(status) => status,
                Err(_) => {
                    inst.make_fatal();
                    let msg = format!(
                        "{function}: internal error (panic caught); the instance is unusable"
                    );
                    inst.log().log(Status::Fatal, &msg);
                    Status::Fatal
                }
            }
        })
    }
}

/// fmi2FreeInstance / fmi3FreeInstance: frees now if idle, or defers to the call in progress.
///
/// # Safety
/// As for `handle`.
pub unsafe fn free<T: Guarded>(c: *mut std::ffi::c_void) {
    // SAFETY: the caller's contract.
    let Some(h) = (unsafe { handle::<T>(c) }) else {
        return;
    };
    match h
        .busy
        .compare_exchange(IDLE, FREED, Ordering::Acquire, Ordering::Relaxed)
    {
        // SAFETY: FREED: no call runs and none can start.
        Ok(_) => unsafe { destroy::<T>(c) },
        // A call is running: it frees the instance when it returns. (From another thread, which
        // the standard forbids, that call may have finished checking already: then the
        // instance is never freed, but never used after a free either.)
        Err(BUSY) => h.free_pending.store(true, Ordering::Relaxed),
        // Already freed.
        Err(_) => {}
    }
}

/// Drops the handle, its instance and every FMU state the instance still owns.
///
/// # Safety
/// `c` is a live handle that nobody else references any more.
unsafe fn destroy<T: Guarded>(c: *mut std::ffi::c_void) {
    let p = c as *mut Handle<T>;
    // SAFETY: the caller's contract; the box came from Box::into_raw in the instantiate function.
    unsafe {
        states::free_all((*(*p).inst.get()).owner_id());
        (*p).magic = 0;
        drop(Box::from_raw(p));
    }
}
