//! The step path of every registered model must not touch the heap: 1 000 iterations of
//! fmi2SetReal (all Real inputs) + fmi2DoStep + fmi2GetReal (all Real outputs), after
//! instantiation, initialization and a short warm-up, allocate exactly 0 times.
//!
//! A counting #[global_allocator] (wrapping System) counts alloc / alloc_zeroed / realloc while
//! armed on the test's own thread (the harness's main thread may allocate meanwhile: its wait
//! on the test's result channel). This test binary is its own process with a single #[test]. On the first counted allocation the
//! allocator records a backtrace (with counting disarmed, so the capture itself is not counted)
//! and the failure message names the model, the call (SetReal / DoStep / GetReal) and the stack.
//!
//! Run with `cargo test --release --test no_alloc -- --nocapture` (also passes in debug).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tsfuzzy_fmu::fmi::Causality;
use tsfuzzy_fmu::fmi2::exports::*;
use tsfuzzy_fmu::fmi2::types::{Status, FMI2_FALSE};
use tsfuzzy_fmu::models::registry::MODELS;

#[path = "common/linked.rs"]
mod linked;
#[path = "common/step_inputs.rs"]
mod step_inputs;
use step_inputs::input_value;

struct CountingAlloc;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static FIRST_BACKTRACE: Mutex<Option<String>> = Mutex::new(None);

thread_local! {
    /// Counting is armed on the thread that runs the calls under test only: the test harness's
    /// main thread may allocate at any moment (its channel wait), which is not the step path.
    static ARMED: Cell<bool> = const { Cell::new(false) };
}
thread_local! {
    /// Set while this thread captures a backtrace from inside the allocator (re-entrancy guard).
    static IN_HOOK: Cell<bool> = const { Cell::new(false) };
}

impl CountingAlloc {
    #[inline]
    fn note(&self) {
        if !ARMED.with(Cell::get) {
            return;
        }
        if IN_HOOK.with(|h| h.replace(true)) {
            return; // allocation made by our own backtrace capture
        }
        if ALLOCATIONS.fetch_add(1, Ordering::Relaxed) == 0 {
            let bt = std::backtrace::Backtrace::force_capture().to_string();
            if let Ok(mut slot) = FIRST_BACKTRACE.try_lock() {
                *slot = Some(bt);
            }
        }
        IN_HOOK.with(|h| h.set(false));
    }
}

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        self.note();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        self.note();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        self.note();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

/// Count the allocations made by `f`; the first one's backtrace is returned with the count.
fn counted<R>(f: impl FnOnce() -> R) -> (R, usize, Option<String>) {
    *FIRST_BACKTRACE.lock().unwrap() = None;
    ALLOCATIONS.store(0, Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    let r = f();
    ARMED.with(|a| a.set(false));
    let n = ALLOCATIONS.load(Ordering::SeqCst);
    let bt = FIRST_BACKTRACE.lock().unwrap().take();
    (r, n, bt)
}

const H: f64 = 1e-3;
const WARMUP: usize = 10;
const ITERATIONS: usize = 1000;

struct Phase {
    set: usize,
    step: usize,
    get: usize,
    first: Option<(&'static str, usize, String)>,
}

#[test]
fn step_path_does_not_allocate_for_any_model() {
    // The counter must see an allocation, or a pass below would mean nothing.
    let (v, n, bt) = counted(|| std::hint::black_box(vec![1u8; 64]));
    assert!(
        n >= 1 && bt.is_some(),
        "counting allocator is not counting ({n})"
    );
    drop(v);
    let mut report = Vec::new();
    let mut failed = false;
    for spec in MODELS {
        let id = spec.model_identifier;
        let (in_vr, in_names) = linked::real_vars(id, Causality::Input);
        let (out_vr, _) = linked::real_vars(id, Causality::Output);
        assert!(!out_vr.is_empty(), "{id} has no Real outputs");
        let c = linked::instantiate(id, &format!("no_alloc_{id}"));
        let mut inputs = vec![0.0; in_vr.len()];
        let fill = |inputs: &mut [f64], t: f64| {
            for (v, n) in inputs.iter_mut().zip(&in_names) {
                *v = input_value(n, t);
            }
        };
        unsafe {
            fill(&mut inputs, 0.0);
            assert_eq!(
                fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), inputs.as_ptr()),
                Status::Ok
            );
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok, "{id}: exit init");
        }
        let mut outputs = vec![0.0; out_vr.len()];
        let mut n = 0usize;
        // Warm-up (not counted): first-step branches, lazily initialized statics.
        for _ in 0..WARMUP {
            let t = n as f64 * H;
            fill(&mut inputs, t);
            unsafe {
                assert_eq!(
                    fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), inputs.as_ptr()),
                    Status::Ok
                );
                assert_eq!(
                    fmi2DoStep(c, t, H, FMI2_FALSE),
                    Status::Ok,
                    "{id}: warm-up step"
                );
                assert_eq!(
                    fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), outputs.as_mut_ptr()),
                    Status::Ok
                );
            }
            n += 1;
        }
        let mut ph = Phase {
            set: 0,
            step: 0,
            get: 0,
            first: None,
        };
        let note =
            |ph: &mut Phase, what: &'static str, k: usize, count: usize, bt: Option<String>| {
                if count > 0 && ph.first.is_none() {
                    ph.first = Some((what, k, bt.unwrap_or_else(|| "(no backtrace)".into())));
                }
            };
        for k in 0..ITERATIONS {
            let t = n as f64 * H;
            fill(&mut inputs, t); // outside the counted region
            let (s, a, bt) =
                counted(|| unsafe { fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), inputs.as_ptr()) });
            assert_eq!(s, Status::Ok, "{id}: fmi2SetReal");
            ph.set += a;
            note(&mut ph, "fmi2SetReal", k, a, bt);
            let (s, a, bt) = counted(|| unsafe { fmi2DoStep(c, t, H, FMI2_FALSE) });
            assert_eq!(s, Status::Ok, "{id}: fmi2DoStep at t = {t}");
            ph.step += a;
            note(&mut ph, "fmi2DoStep", k, a, bt);
            let (s, a, bt) = counted(|| unsafe {
                fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), outputs.as_mut_ptr())
            });
            assert_eq!(s, Status::Ok, "{id}: fmi2GetReal");
            ph.get += a;
            note(&mut ph, "fmi2GetReal", k, a, bt);
            n += 1;
        }
        assert!(
            outputs.iter().all(|v| v.is_finite()),
            "{id}: non-finite outputs {outputs:?}"
        );
        unsafe { fmi2FreeInstance(c) };

        let total = ph.set + ph.step + ph.get;
        let line = format!(
            "{id}: {ITERATIONS} × (SetReal {} inputs + DoStep + GetReal {} outputs): {total} allocations \
             (SetReal {}, DoStep {}, GetReal {})",
            in_vr.len(),
            out_vr.len(),
            ph.set,
            ph.step,
            ph.get
        );
        println!("{line}");
        report.push(line);
        if let Some((what, k, bt)) = ph.first {
            failed = true;
            report.push(format!(
                "  first allocation in {what} at iteration {k}; backtrace:\n{bt}"
            ));
        }
    }
    assert!(!failed, "the step path allocates:\n{}", report.join("\n"));
}
