//! The FMI 3.0 step path allocates nothing either: after initialization and a warm-up, 500
//! iterations of fmi3SetFloat64 (every Float64 input, arrays whole) + fmi3DoStep +
//! fmi3GetFloat64 (every Float64 output) + fmi3GetInt32/Int64/Boolean (every variable of those
//! types) allocate 0 times for every model. A counting #[global_allocator] (this test
//! binary is its own process with a single #[test]) counts while armed, on the test's thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;
use std::ptr::null_mut;
use std::sync::atomic::{AtomicUsize, Ordering};
use tsfuzzy_fmu::fmi::vocabulary::BaseType;
use tsfuzzy_fmu::fmi::Causality;
use tsfuzzy_fmu::fmi2::types::Status;
use tsfuzzy_fmu::fmi3::exports::*;
use tsfuzzy_fmu::fmi3::variables::Fmi3Variables;
use tsfuzzy_fmu::fmi3InstantiateCoSimulation;
use tsfuzzy_fmu::models::registry::MODELS;

#[path = "common/step_inputs.rs"]
mod step_inputs;
use step_inputs::input_value;

struct CountingAlloc;
thread_local! {
    /// Counting is armed on the thread that runs the calls under test only: the test harness's
    /// main thread may allocate at any moment (its channel wait), which is not the step path.
    static ARMED: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

fn counted<R>(f: impl FnOnce() -> R) -> (R, usize) {
    ALLOCATIONS.store(0, Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    let r = f();
    ARMED.with(|a| a.set(false));
    (r, ALLOCATIONS.load(Ordering::SeqCst))
}

#[test]
fn fmi3_step_path_does_not_allocate() {
    let (v, n) = counted(|| std::hint::black_box(vec![1u8; 64]));
    assert!(n >= 1, "counting allocator is not counting");
    drop(v);
    const H: f64 = 1e-3;
    let name = CString::new("no_alloc").unwrap();
    for spec in MODELS {
        let iface = (spec.interface)();
        let vars = Fmi3Variables::new(iface);
        // (FMI 3.0 value references, element names in value order, number of values).
        let select = |keep: &dyn Fn(&tsfuzzy_fmu::fmi3::variables::Fmi3Variable) -> bool| {
            let chosen: Vec<_> = vars.iter().filter(|v| keep(v)).collect();
            let vrs: Vec<u32> = chosen.iter().map(|v| v.value_reference).collect();
            let names: Vec<String> = chosen
                .iter()
                .flat_map(|v| v.elements.iter().map(|&e| iface.variables[e].name.clone()))
                .collect();
            let n = names.len();
            (vrs, names, n)
        };
        let real = |c: Causality| {
            move |v: &tsfuzzy_fmu::fmi3::variables::Fmi3Variable| {
                v.base == BaseType::Real && v.causality == c
            }
        };
        let (in_vr, inputs, n_in) = select(&real(Causality::Input));
        let (out_vr, _, n_out) = select(&real(Causality::Output));
        let (int_vr, _, n_int) = select(&|v| v.base == BaseType::Integer && !v.enumeration);
        let (enum_vr, _, n_enum) = select(&|v| v.enumeration);
        let (bool_vr, _, n_bool) = select(&|v| v.base == BaseType::Boolean);
        assert!(
            out_vr.len() < n_out,
            "{}: no array output",
            spec.model_identifier
        );
        let mut in_val = vec![0.0; n_in];
        let mut out_val = vec![0.0; n_out];
        let (mut ints, mut enums, mut bools) =
            (vec![0i32; n_int], vec![0i64; n_enum], vec![false; n_bool]);
        let token = CString::new(spec.guid).unwrap();
        let (mut a, mut b, mut d, mut last) = (false, false, false, 0.0);
        let mut allocations = [0usize; 4];
        unsafe {
            let c = fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                null_mut(),
                None,
                null_mut(),
            );
            assert!(!c.is_null());
            assert_eq!(
                fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                Status::Ok
            );
            assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
            for k in 0..510 {
                let t = k as f64 * H;
                for (v, n) in in_val.iter_mut().zip(&inputs) {
                    *v = input_value(n, t);
                }
                let (s, n1) = counted(|| {
                    fmi3SetFloat64(c, in_vr.as_ptr(), in_vr.len(), in_val.as_ptr(), n_in)
                });
                assert_eq!(s, Status::Ok, "{}", spec.model_identifier);
                let (s, n2) =
                    counted(|| fmi3DoStep(c, t, H, true, &mut a, &mut b, &mut d, &mut last));
                assert_eq!(s, Status::Ok, "{} at t = {t}", spec.model_identifier);
                let (s, n3) = counted(|| {
                    fmi3GetFloat64(
                        c,
                        out_vr.as_ptr(),
                        out_vr.len(),
                        out_val.as_mut_ptr(),
                        n_out,
                    )
                });
                assert_eq!(s, Status::Ok);
                let (s, n4) = counted(|| {
                    let a = fmi3GetInt32(c, int_vr.as_ptr(), n_int, ints.as_mut_ptr(), n_int);
                    let b = fmi3GetInt64(c, enum_vr.as_ptr(), n_enum, enums.as_mut_ptr(), n_enum);
                    let d = fmi3GetBoolean(c, bool_vr.as_ptr(), n_bool, bools.as_mut_ptr(), n_bool);
                    a.max(b).max(d)
                });
                assert_eq!(s, Status::Ok);
                if k >= 10 {
                    // the first steps are a warm-up (lazily initialized statics)
                    allocations[0] += n1;
                    allocations[1] += n2;
                    allocations[2] += n3;
                    allocations[3] += n4;
                }
            }
            fmi3FreeInstance(c);
        }
        assert_eq!(
            allocations,
            [0, 0, 0, 0],
            "{}: allocations in [fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64, fmi3GetInt32/Int64/Boolean]",
            spec.model_identifier
        );
    }
}
