//! FMI 3.0 Scheduled Execution of a sampled-data model (the controller): the importer learns the
//! sample period from the FMU's periodic input clock `sampleClock` (interval = the model's
//! sample-period parameter, shift 0) and activates the one model partition at each tick. An
//! activation at tick t_k is the engine's step from t_k over one period — the very step a
//! Co-Simulation master makes — so a Scheduled Execution run is a Co-Simulation run bit for bit.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::exports::{guarded, Fmi3Instance, SizeT};
use super::instance::{Instance, Kind};
use super::state_machine::Call;
use super::value_references::{CLOCK_NAME, CLOCK_VR};
use crate::engine::c_arrays::{slice, slice_mut};
use crate::engine::instance::TIME_TOLERANCE;
use crate::engine::Status;

/// fmi3IntervalQualifier.
const INTERVAL_NOT_YET_KNOWN: i32 = 0;
const INTERVAL_UNCHANGED: i32 = 1;
const INTERVAL_CHANGED: i32 = 2;

/// Only a Scheduled Execution instance has the clock; any other value reference is unknown.
fn refuse_other_clocks(inst: &mut Instance, function: &str, vrs: &[u32]) -> Result<(), Status> {
    if inst.kind != Kind::ScheduledExecution && !vrs.is_empty() {
        return Err(inst.fail(&format!(
            "{function}: this instance has no clock ({CLOCK_NAME} belongs to the Scheduled Execution interface)"
        )));
    }
    match vrs.iter().find(|&&r| r != CLOCK_VR) {
        Some(r) => Err(inst.fail(&format!(
            "{function}: value reference {r} is not a clock of this FMU (its one clock is {CLOCK_NAME} = {CLOCK_VR})"
        ))),
        None => Ok(()),
    }
}

/// fmi3ActivateModelPartition: one controller sample, the engine's step from `activationTime`
/// (the next tick of the sample clock) over one period.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    c: Fmi3Instance,
    clock_reference: u32,
    activation_time: f64,
) -> Status {
    let function = "fmi3ActivateModelPartition";
    // SAFETY: the master's instance; the other arguments are plain values.
    unsafe {
        guarded(c, Call::ActivateModelPartition, function, |inst| {
            if let Err(s) = refuse_other_clocks(inst, function, &[clock_reference]) {
                return s;
            }
            let Some(period) = inst.sample_period() else {
                return inst.fail("fmi3ActivateModelPartition: the sample period is unknown");
            };
            let next = inst.engine.time();
            // The tolerance of a Co-Simulation communication point (rounding of k * period).
            let tol = TIME_TOLERANCE * next.abs().max(1.0);
            if !activation_time.is_finite() || (activation_time - next).abs() > tol {
                let msg = format!(
                    "{function}: activationTime = {activation_time} is not the next tick of {CLOCK_NAME} (every {period} s from the start time): the next tick is t = {next:.9} s"
                );
                return inst.fail(&msg);
            }
            // From the master's tick, as a Co-Simulation master's communication point: the
            // engine's clock follows the master's t_k and never drifts from k * period.
            let status = inst.engine.do_step(function, activation_time, period);
            if status == Status::Ok {
                inst.activation_time = Some(activation_time);
            }
            status
        })
    }
}

/// fmi3GetIntervalDecimal: the sample period, with its qualifier (not yet known during
/// initialization, changed once, then unchanged).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    c: Fmi3Instance,
    vr: *const u32,
    nvr: SizeT,
    intervals: *mut f64,
    qualifiers: *mut i32,
) -> Status {
    let function = "fmi3GetIntervalDecimal";
    // SAFETY: FMI requires the three arrays to hold nvr elements (null refused by `slice`).
    unsafe {
        guarded(c, Call::GetClockTiming, function, |inst| {
            let (Some(vrs), Some(out), Some(q)) = (
                slice(vr, nvr),
                slice_mut(intervals, nvr),
                slice_mut(qualifiers, nvr),
            ) else {
                return inst.fail("fmi3GetIntervalDecimal: null array with nValueReferences > 0");
            };
            if let Err(s) = refuse_other_clocks(inst, function, vrs) {
                return s;
            }
            let Some(period) = inst.sample_period() else {
                return inst.fail("fmi3GetIntervalDecimal: the sample period is unknown");
            };
            // A fixed clock: known once initialization is over, then never changed.
            let initializing = inst.state() == super::state_machine::State::InitializationMode;
            let qualifier = match (initializing, inst.interval_reported) {
                (true, _) => INTERVAL_NOT_YET_KNOWN,
                (false, false) => INTERVAL_CHANGED,
                (false, true) => INTERVAL_UNCHANGED,
            };
            out.fill(period);
            q.fill(qualifier);
            if !initializing && nvr > 0 {
                inst.interval_reported = true;
            }
            Status::Ok
        })
    }
}

/// fmi3GetShiftDecimal: the clock has no shift.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    c: Fmi3Instance,
    vr: *const u32,
    nvr: SizeT,
    shifts: *mut f64,
) -> Status {
    let function = "fmi3GetShiftDecimal";
    // SAFETY: FMI requires both arrays to hold nvr elements (null refused by `slice`).
    unsafe {
        guarded(c, Call::GetClockTiming, function, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(shifts, nvr)) else {
                return inst.fail("fmi3GetShiftDecimal: null array with nValueReferences > 0");
            };
            if let Err(s) = refuse_other_clocks(inst, function, vrs) {
                return s;
            }
            out.fill(0.0);
            Status::Ok
        })
    }
}
