//! Scheduled Execution over a long run: a scheduler that computes its ticks as t_k = t0 + k * h
//! (not by adding h) stays on the controller's clock, and `time` reads the scheduler's last tick
//! exactly: an activation moves the FMU's clock to the master's tick, as a Co-Simulation
//! communication point does. (The first version stepped from the FMU's own accumulated clock
//! with an absolute tick tolerance of 1e-9 s: `cargo bench --bench fmi3_step` ran it off the grid
//! after some 10^5 ticks from t0 = 0, and from t0 = 10^6 s, where one addition of h = 1 ms rounds
//! by 4.7e-11 s, it is refused within the first 25 ticks.)

use std::ffi::CString;
use std::ptr::null_mut;
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::scheduled_execution::{fmi3ActivateModelPartition, fmi3GetIntervalDecimal};
use tsfuzzy_fmu::fmi3::types::Status;
use tsfuzzy_fmu::fmi3InstantiateScheduledExecution;
use tsfuzzy_fmu::models::registry;

const CLOCK: u32 = 4000;
const TIME: u32 = 3000;

/// Activates the controller at t0 + k * h for k = 0..ticks; every activation must be accepted
/// and `time` must then read the last tick exactly.
fn ticks_from(t0: f64, ticks: u64) {
    let name = CString::new("long").unwrap();
    let guid = CString::new(registry::guid_of("TsFuzzyMrac")).unwrap();
    // SAFETY: valid strings, no logger; the instance is freed once.
    unsafe {
        let c = fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            guid.as_ptr(),
            std::ptr::null(),
            false,
            false,
            null_mut(),
            None,
            null_mut(),
            null_mut(),
            null_mut(),
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, t0, false, 0.0),
            Status::Ok
        );
        assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
        let (mut h, mut q) = ([0.0], [0i32]);
        assert_eq!(
            fmi3GetIntervalDecimal(c, &CLOCK, 1, h.as_mut_ptr(), q.as_mut_ptr()),
            Status::Ok
        );
        let h = h[0];
        assert_eq!(h, 1e-3);
        for k in 0..ticks {
            let t = t0 + k as f64 * h;
            let s = fmi3ActivateModelPartition(c, CLOCK, t);
            assert_eq!(s, Status::Ok, "tick {k} at t = {t} (t0 = {t0})");
        }
        // `time` is the last tick as the scheduler gave it.
        let mut t = [0.0];
        assert_eq!(fmi3GetFloat64(c, &TIME, 1, t.as_mut_ptr(), 1), Status::Ok);
        assert_eq!(t[0], t0 + (ticks - 1) as f64 * h);
        fmi3FreeInstance(c);
    }
}

#[test]
fn a_million_ticks_at_k_times_h_are_all_accepted() {
    // 1000 s at 1 ms; 200,000 ticks in debug builds.
    let ticks = if cfg!(debug_assertions) {
        200_000
    } else {
        1_000_000
    };
    ticks_from(0.0, ticks);
}

/// At t0 = 10^6 s (11.6 days of running) a time step of 1 ms is 8.6 million ulps of t: the
/// scheduler's t0 + k * h rounds once, a clock that adds h rounds at every tick, by 4.7e-11 s
/// the same way each time, and drifts off the ticks within a few dozen of them.
#[test]
fn ticks_far_from_time_zero_are_accepted_and_read_back_exactly() {
    ticks_from(1e6, 10_000);
}
