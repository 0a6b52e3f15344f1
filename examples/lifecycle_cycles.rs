//! 1,000 full life cycles of every registered model through the C ABI (libloading), for leak
//! checking under valgrind (scripts/valgrind_cycles.sh):
//! instantiate / setup / enter / set parameters / exit init / (set inputs, step) x 20 / get /
//! GetFMUstate / SerializedFMUstateSize / SerializeFMUstate / DeSerializeFMUstate /
//! SetFMUstate / FreeFMUstate / terminate / free, leaving one or two FMU states unfreed on
//! purpose in every cycle (fmi2FreeInstance must free them with their instance).
//! Also exercises a few error paths per cycle (wrong GUID, refused call, corrupted state), so
//! their allocations are leak-checked too.
//!
//! `cargo run --release --example lifecycle_cycles [cycles] [--leak]`

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use std::ptr::null_mut;

fn main() {
    let cycles: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    // `--leak`: deliberately leak one instance (checks that the valgrind script notices).
    let leak = std::env::args().any(|a| a == "--leak");
    let api = api();
    let models = models();
    let t0 = std::time::Instant::now();
    let mut checksum = 0u64;
    for cycle in 0..cycles {
        for m in &models {
            let f = Fmu::new(m, &format!("cycle{cycle}"), cycle % 100 == 0);
            assert_eq!(f.setup(0.0, Some(10.0)), OK);
            assert_eq!(f.enter_init(), OK);
            // Set every Real parameter to its own start value (exercises fmi2SetReal in init).
            let starts: Vec<f64> = m
                .real_params
                .iter()
                .map(|&vr| {
                    m.variable(tsfuzzy_fmu::fmi::BaseType::Real, vr)
                        .and_then(|v| v.start)
                        .unwrap_or(0.0)
                })
                .collect();
            assert_eq!(f.set_real(&m.real_params, &starts), OK);
            assert_eq!(f.exit_init(), OK);
            let (bits, t) = run_steps(&f, cycle as u64, 0, 20, 0.0, 1e-3);
            checksum = checksum.wrapping_add(bits.iter().fold(0u64, |a, &b| a.rotate_left(5) ^ b));

            let mut s: FmuState = null_mut();
            assert_eq!(f.get_state(&mut s), OK);
            let mut size = 0usize;
            assert_eq!(
                unsafe { (api.serialized_fmu_state_size)(f.c, s, &mut size) },
                OK
            );
            let mut buf = vec![0u8; size];
            assert_eq!(
                unsafe { (api.serialize_fmu_state)(f.c, s, buf.as_mut_ptr() as *mut Byte, size) },
                OK
            );
            let mut d: FmuState = null_mut();
            assert_eq!(f.deserialize(&buf, &mut d), OK);
            // Deserialize again into the existing state (the overwrite path).
            assert_eq!(f.deserialize(&buf, &mut d), OK);
            assert_eq!(f.set_state(d), OK);
            assert_eq!(f.do_step(t, 1e-3), OK);
            // Overwrite an existing state in place.
            assert_eq!(f.get_state(&mut s), OK);
            // A corrupted buffer is refused (error path allocations), then recover by SetFMUstate.
            let mut bad = buf.clone();
            bad[size / 2] ^= 0x10;
            let mut e: FmuState = null_mut();
            assert_eq!(f.deserialize(&bad, &mut e), ERROR);
            assert!(e.is_null());
            assert_eq!(f.set_state(s), OK);
            let (st, _) = f.get_real(&m.all_real_vrs());
            assert_eq!(st, OK);
            // States left allocated on purpose (every other cycle, plus one more each cycle):
            // fmi2FreeInstance frees them with their instance.
            if cycle % 2 == 0 {
                assert_eq!(f.free_state(&mut s), OK);
            }
            let mut unfreed: FmuState = null_mut();
            assert_eq!(f.get_state(&mut unfreed), OK);
            assert_eq!(f.free_state(&mut d), OK);
            assert_eq!(f.terminate(), OK);
            // Reset once in a while before freeing.
            if cycle % 10 == 0 {
                assert_eq!(f.reset(), OK);
            }
            if leak && cycle == 0 {
                std::mem::forget(f); // never freed: the valgrind script must notice
            } else {
                drop(f); // fmi2FreeInstance
            }

            // A refused instantiation logs and must not leak either.
            let log = Collector::new();
            let cb = callbacks(&log);
            let c = unsafe {
                (api.instantiate)(
                    c"bad".as_ptr(),
                    CO_SIMULATION,
                    c"{not-a-guid}".as_ptr(),
                    std::ptr::null(),
                    &cb,
                    0,
                    0,
                )
            };
            assert!(c.is_null());
        }
    }
    println!(
        "{cycles} cycles x {} models in {:.2} s (checksum {checksum:016x})",
        models.len(),
        t0.elapsed().as_secs_f64()
    );
}
