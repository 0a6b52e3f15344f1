//! 8 instances of every registered model stepped concurrently on 8 threads (each thread drives
//! one instance of every model, interleaved), each with a distinct deterministic input sequence,
//! must give results bit-identical to the same instance run alone on the main thread. Also checks
//! that every log line reached the collector of its own instance (componentEnvironment).
//! Run: `cargo test --release --test concurrency`.

mod common;

use common::*;
use std::sync::Barrier;

const THREADS: usize = 8;
const H: f64 = 1e-3;

fn steps() -> usize {
    if cfg!(debug_assertions) {
        400
    } else {
        2000
    }
}

/// One instance's full run: every Real after every step, plus a serialized FMU state at the end.
fn run_alone(info: &ModelInfo, seed: u64, name: &str) -> (Vec<u64>, Vec<u8>) {
    let f = Fmu::new(info, name, false);
    f.initialize();
    let (bits, _) = run_steps(&f, seed, 0, steps(), 0.0, H);
    let mut s: FmuState = std::ptr::null_mut();
    assert_eq!(f.get_state(&mut s), OK);
    let bytes = f.serialize(s);
    f.free_state(&mut s);
    (bits, bytes)
}

#[test]
fn concurrent_instances_are_bit_identical_to_sequential_runs() {
    let models = models();
    // Reference: every (thread seed, model) alone on the main thread.
    let reference: Vec<Vec<(Vec<u64>, Vec<u8>)>> = (0..THREADS)
        .map(|t| {
            models
                .iter()
                .map(|m| run_alone(m, 1000 + t as u64, &format!("ref-{t}-{}", m.name())))
                .collect()
        })
        .collect();
    // Distinct inputs give distinct trajectories (otherwise the comparison proves little).
    for (mi, m) in models.iter().enumerate() {
        if !m.real_inputs.is_empty() {
            assert_ne!(
                reference[0][mi].0,
                reference[1][mi].0,
                "{}: inputs do not matter?",
                m.name()
            );
        }
    }

    let barrier = Barrier::new(THREADS);
    let results: Vec<Vec<(Vec<u64>, Vec<u8>)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|t| {
                let models = &models;
                let barrier = &barrier;
                scope.spawn(move || {
                    let seed = 1000 + t as u64;
                    // loggingOn: every call is traced, which also exercises the logger from
                    // 8 threads at once.
                    let fmus: Vec<Fmu> = models
                        .iter()
                        .map(|m| Fmu::new(m, &format!("thr-{t}-{}", m.name()), true))
                        .collect();
                    for f in &fmus {
                        f.initialize();
                    }
                    barrier.wait();
                    let mut bits: Vec<Vec<u64>> = vec![Vec::new(); fmus.len()];
                    let mut times = vec![0.0; fmus.len()];
                    // Interleave: a few steps of each model in turn.
                    let chunk = 25;
                    let mut k = 0;
                    while k < steps() {
                        let n = chunk.min(steps() - k);
                        for (i, f) in fmus.iter().enumerate() {
                            let (b, t1) = run_steps(f, seed, k, n, times[i], H);
                            bits[i].extend(b);
                            times[i] = t1;
                        }
                        k += n;
                    }
                    fmus.iter()
                        .zip(bits)
                        .map(|(f, b)| {
                            let mut s: FmuState = std::ptr::null_mut();
                            assert_eq!(f.get_state(&mut s), OK);
                            let bytes = f.serialize(s);
                            f.free_state(&mut s);
                            for l in f.log.lines() {
                                assert_eq!(
                                    l.instance, f.name,
                                    "log line routed to the wrong collector: {l:?}"
                                );
                                assert_eq!(l.format, "%s");
                            }
                            assert!(
                                f.log.lines().len() > steps(),
                                "{}: trace lines missing",
                                f.name
                            );
                            (b, bytes)
                        })
                        .collect()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("thread panicked"))
            .collect()
    });

    for t in 0..THREADS {
        for (mi, m) in models.iter().enumerate() {
            let (ref_bits, ref_state) = &reference[t][mi];
            let (bits, state) = &results[t][mi];
            assert_eq!(
                first_difference(ref_bits, bits),
                None,
                "{} thread {t}: concurrent run differs from the sequential one (index, sequential, concurrent)",
                m.name()
            );
            assert_eq!(
                ref_state,
                state,
                "{} thread {t}: final serialized FMU state differs",
                m.name()
            );
        }
    }
}

#[test]
fn instances_can_move_between_threads() {
    // FMI allows an instance to be driven from different threads one at a time.
    for m in models() {
        let (ref_bits, _) = run_alone(&m, 77, "alone");
        let f = Fmu::new(&m, "mover", false);
        f.initialize();
        let mut all = Vec::new();
        let mut t = 0.0;
        let mut f = Some(f);
        let per = steps() / 4;
        for part in 0..4 {
            let fmu = f.take().unwrap();
            let (fmu, bits, t1) = std::thread::spawn(move || {
                let (b, t1) = run_steps(&fmu, 77, part * per, per, t, H);
                (fmu, b, t1)
            })
            .join()
            .unwrap();
            all.extend(bits);
            t = t1;
            f = Some(fmu);
        }
        let n = all.len();
        assert_eq!(first_difference(&ref_bits[..n], &all), None, "{}", m.name());
    }
}
