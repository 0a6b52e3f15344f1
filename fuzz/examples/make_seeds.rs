//! Writes the seed corpora: valid serialized states of every model in every phase of its life
//! (raw and resealed inputs of `deserialize_state`, plus its template mode), and a few ordinary
//! call sequences for `call_sequences` (a full life cycle with steps, FMU states shared by two
//! instances, serialize/deserialize, reset; a Model Exchange run of the plant), and FMI 3.0
//! life cycles for `fmi3_call_sequences` (Co-Simulation of every model, Model Exchange of the
//! plant, FMU states, a re-entrant logger). Run by scripts/fuzz before fuzzing, so the seeds
//! always match the library's current state format:
//!
//! `cargo run --manifest-path fuzz/Cargo.toml --example make_seeds -- fuzz/seeds`

use std::path::PathBuf;
use std::ptr::null_mut;
use tsfuzzy_fmu_fuzz::*;

unsafe fn state_bytes(m: &ModelInfo, phase: u8) -> Vec<u8> {
    let cb = callbacks(null_mut());
    let c = instantiate(m, c"seed", &cb, false);
    assert!(!c.is_null());
    let init = |c| {
        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
    };
    match phase {
        0 => {}
        1 => {
            fmi2EnterInitializationMode(c);
        }
        2 => init(c),
        3 => {
            init(c);
            let inputs = m.vrs_where(Base::Real, "input");
            let mut t = 0.0;
            for k in 0..50 {
                let v: Vec<f64> = inputs
                    .iter()
                    .map(|&vr| 0.2 * ((k + vr as usize) as f64 * 0.1).sin())
                    .collect();
                fmi2SetReal(c, inputs.as_ptr(), inputs.len(), v.as_ptr());
                assert_eq!(fmi2DoStep(c, t, 1e-3, 1), OK);
                t += 1e-3;
            }
        }
        4 => {
            init(c);
            fmi2DoStep(c, 0.0, 1e-3, 1);
            fmi2Terminate(c);
        }
        _ => {
            init(c);
            fmi2EnterInitializationMode(c); // illegal: error state
        }
    }
    let mut s: FmuState = null_mut();
    assert_eq!(fmi2GetFMUstate(c, &mut s), OK);
    let b = serialize(c, s).expect("serialize");
    fmi2FreeFMUstate(c, &mut s);
    fmi2FreeInstance(c);
    b
}

fn write(dir: &PathBuf, name: &str, bytes: &[u8]) {
    std::fs::create_dir_all(dir).expect("create seed dir");
    std::fs::write(dir.join(name), bytes).expect("write seed");
}

fn main() {
    let root = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "fuzz/seeds".into()),
    );
    let de = root.join("deserialize_state");
    let cs = root.join("call_sequences");
    let mut n = 0;
    for (mi, m) in models().iter().enumerate() {
        for phase in 0..6u8 {
            let b = unsafe { state_bytes(m, phase) };
            for flags in [0u8, 1, 4 | 1, 8 | 1] {
                let mut input = vec![mi as u8, flags];
                input.extend_from_slice(&b);
                write(
                    &de,
                    &format!("{}-phase{phase}-flags{flags}", m.identifier),
                    &input,
                );
                n += 1;
            }
            // Template mode: the same state built in the library, one f64 overwritten at the
            // time field, resealed.
            let time_at = (HEADER_LEN + 4 + m.guid.as_bytes().len() + 5) as u16;
            let how = [0u8, 1, 2, 3, 7, 4][phase as usize];
            let input = [
                mi as u8,
                2 | 1,
                how,
                1,
                time_at as u8,
                (time_at >> 8) as u8,
                3,
            ];
            write(&de, &format!("{}-template{phase}", m.identifier), &input);
            n += 1;
        }
        // call_sequences: instantiate (op 0) in slot 0, setup (4), enter (5), exit (6), steps
        // (28) with h = 1e-3 at the believed time, GetFMUstate (17), serialize (21), deserialize
        // (22), SetFMUstate (18), GetReal (9), free state (19), reset (8), terminate (7).
        let mi = mi as u8;
        let mut seq = vec![0, 0, mi, 0, 0, 4, 0, 0, 0, 0, 0, 5, 0, 6, 0];
        for _ in 0..10 {
            seq.extend_from_slice(&[28, 0, 0, 0, 0]);
        }
        seq.extend_from_slice(&[
            17, 0, 0, 0, 21, 0, 0, 0, 0, 1, 0, 22, 0, 1, 0, 0, 0, 18, 0, 1, 0,
        ]);
        seq.extend_from_slice(&[9, 0, 4, 0, 1, 2, 3, 0, 0, 19, 0, 0, 0, 8, 0, 7, 0]);
        write(&cs, &format!("{}-lifecycle", m.identifier), &seq);
        // Two instances of different models sharing slot 0.
        let other = (mi + 1) % models().len() as u8;
        let seq = [
            0, 0, mi, 0, 0, 0, 1, other, 0, 0, 17, 0, 0, 0, 17, 1, 0, 0, 18, 0, 0, 0, 9, 0, 4, 0,
            1, 2, 3, 0, 0, 18, 1, 0, 0, 20, 0, 0, 0, 0, 21, 1, 0, 0, 0, 0, 22, 0, 0, 0, 0, 0,
        ];
        write(&cs, &format!("{}-shared-slot", m.identifier), &seq);
        n += 2;
    }
    n += fmi2_model_exchange_seeds(&cs) + fmi3_seeds(&root.join("fmi3_call_sequences"));
    println!("wrote {n} seeds under {}", root.display());
}

/// call_sequences: an FMI 2.0 Model Exchange instance of the plant (model 0, variant 200)
/// through initialization, continuous-time mode with states set, derivatives, completed
/// integrator steps, an event iteration, and an FMU state round trip.
fn fmi2_model_exchange_seeds(dir: &PathBuf) -> usize {
    let mut seq = vec![
        0, 0, 0, 200, 0, 4, 0, 0, 0, 0, 0, 0, 5, 0, 0, 6, 0, 0, 43, 0, 0,
    ];
    for k in 0..5u8 {
        seq.extend_from_slice(&[36, 0, 0, 1, 37, 0, 0, 0, k, 1, 2, 3, 0]);
        seq.extend_from_slice(&[39, 0, 0, 0, 0, 38, 0, 0, 0, 0, 45, 0, 0, 0, 0, 0]);
    }
    seq.extend_from_slice(&[
        42, 0, 0, 44, 0, 0, 0, 43, 0, 0, 40, 0, 0, 0, 0, 41, 0, 0, 0, 0,
    ]);
    seq.extend_from_slice(&[17, 0, 0, 0, 18, 0, 0, 0, 7, 0, 0, 8, 0, 0]);
    write(dir, "FlexibleJoint-model-exchange", &seq);
    1
}

/// fmi3_call_sequences: `[op, instance, slot, arguments...]` (see the target).
fn fmi3_seeds(dir: &PathBuf) -> usize {
    let mut n = 0;
    for model in 0..models().len() as u8 {
        // Co-Simulation: instantiate, initialize, steps, get, FMU state get/serialize/
        // deserialize/set/free, terminate, reset, an unsupported function.
        let mut seq = vec![0, 0, model, 0, 0, 5, 0, 0, 0, 6, 0, 0];
        for _ in 0..10 {
            seq.extend_from_slice(&[26, 0, 0, 0, 0, 0, 0]);
        }
        seq.extend_from_slice(&[9, 0, 0, 2, 0, 1, 0, 0, 0]);
        seq.extend_from_slice(&[18, 0, 0, 0, 22, 0, 0, 0, 0, 0, 1, 0, 23, 0, 1, 0, 0, 0]);
        seq.extend_from_slice(&[26, 0, 0, 0, 0, 0, 0, 19, 0, 1, 0, 0, 20, 0, 0, 0]);
        seq.extend_from_slice(&[7, 0, 0, 8, 0, 0, 28, 0, 0, 3, 0, 0]);
        write(dir, &format!("model{model}-cs-lifecycle"), &seq);
        // Two instances sharing a slot, one of them with a re-entrant logger; an illegal call.
        let other = (model + 1) % models().len() as u8;
        let seq = [
            0, 0, model, 0, 1, 0, 1, other, 0, 0, 41, 1, 0, 3, 18, 0, 0, 0, 18, 1, 0, 0, 19, 1, 0,
            0, 0, 6, 1, 0, 9, 1, 0, 1, 0, 0, 0, 0, 41, 0, 0, 1, 6, 0, 0, 5, 0, 0, 0,
        ];
        write(dir, &format!("model{model}-shared-reentrant"), &seq);
        n += 2;
    }
    // Model Exchange of the plant (model 0, variant 180).
    let mut seq = vec![0, 0, 0, 180, 0, 5, 0, 0, 0, 6, 0, 0, 35, 0, 0, 0, 38, 0, 0];
    for k in 0..5u8 {
        seq.extend_from_slice(&[29, 0, 0, 1, 30, 0, 0, 0, k, 1, 2, 3, 0]);
        seq.extend_from_slice(&[32, 0, 0, 0, 0, 31, 0, 0, 0, 0, 40, 0, 0, 0, 0]);
    }
    seq.extend_from_slice(&[
        37, 0, 0, 39, 0, 0, 0, 38, 0, 0, 33, 0, 0, 0, 0, 34, 0, 0, 0, 0,
    ]);
    seq.extend_from_slice(&[18, 0, 0, 0, 19, 0, 0, 0, 0, 7, 0, 0, 8, 0, 0]);
    write(dir, "plant-model-exchange", &seq);
    // Scheduled Execution of the controller (model 1, variant 244): interval, activations.
    let mut seq = vec![
        0, 0, 1, 244, 0, 5, 0, 0, 0, 44, 0, 0, 1, 0, 0, 0, 0, 0, 6, 0, 0,
    ];
    for _ in 0..10 {
        seq.extend_from_slice(&[43, 0, 0, 0, 0]);
    }
    seq.extend_from_slice(&[44, 0, 0, 1, 0, 0, 1, 0, 9, 0, 0, 2, 0, 1, 0, 18, 0, 0, 0]);
    seq.extend_from_slice(&[43, 0, 0, 0, 0, 19, 0, 0, 0, 0, 43, 0, 0, 0, 0, 7, 0, 0]);
    write(dir, "controller-scheduled-execution", &seq);
    n + 2
}
