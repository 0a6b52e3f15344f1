//! Scheduled Execution over a long run: a scheduler that computes its ticks as t_k = k * h (not
//! by adding h) stays on the controller's clock for 10^6 ticks (1000 s at 1 ms; 200,000 in debug
//! builds), and `time` reads the scheduler's last tick exactly: an activation moves the FMU's
//! clock to the master's tick, as a Co-Simulation communication point does. (The first version
//! stepped from the FMU's own accumulated clock with an absolute tick tolerance of 1e-9 s, and
//! `cargo bench --bench fmi3_step` ran it off the grid after some 10^5 ticks.)

use std::ffi::CString;
use std::ptr::null_mut;
use tsfuzzy_fmu::fmi2::types::Status;
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::scheduled_execution::{fmi3ActivateModelPartition, fmi3GetIntervalDecimal};
use tsfuzzy_fmu::fmi3InstantiateScheduledExecution;
use tsfuzzy_fmu::models::registry;

#[test]
fn a_million_ticks_at_k_times_h_are_all_accepted() {
    let name = CString::new("long").unwrap();
    let guid = CString::new(registry::guid_of("TsFuzzyMrac")).unwrap();
    let ticks: u64 = if cfg!(debug_assertions) {
        200_000
    } else {
        1_000_000
    };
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
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Status::Ok
        );
        assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
        let (mut h, mut q) = ([0.0], [0i32]);
        assert_eq!(
            fmi3GetIntervalDecimal(c, &4000, 1, h.as_mut_ptr(), q.as_mut_ptr()),
            Status::Ok
        );
        let h = h[0];
        assert_eq!(h, 1e-3);
        let time = 3000u32;
        for k in 0..ticks {
            let t = k as f64 * h;
            let s = fmi3ActivateModelPartition(c, 4000, t);
            assert_eq!(s, Status::Ok, "tick {k} at t = {t}");
        }
        // `time` is the last tick as the scheduler gave it.
        let mut t = [0.0];
        assert_eq!(fmi3GetFloat64(c, &time, 1, t.as_mut_ptr(), 1), Status::Ok);
        assert_eq!(t[0], (ticks - 1) as f64 * h);
        fmi3FreeInstance(c);
    }
}
