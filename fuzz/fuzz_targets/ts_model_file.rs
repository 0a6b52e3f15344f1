//! TS model files (docs/ts-model.md) into the Rust checker and the design step of the
//! generated controllers: `control::ts_model::parse`, `control::ts_mrac::TsDesign::new` at the
//! file's and at two other periods, and 200 samples of the controller on a fuzzed output signal
//! (and fuzzed measured derivatives, for a file that declares `[measurements]`).
//! (`models::ts_generated::Generated::new` is left out: the interface it declares lives as long
//! as the library, by design, which LeakSanitizer would report.)
//!
//! Input: `[mode, ...text]`. mode & 1: the text replaces the value of one key of the seed file
//! examples/ts/flexible_joint_lfm.toml (the key picked by mode >> 1), so mutations reach the
//! design with the rest of the file valid; otherwise the text is the whole file.
//!
//! Oracles: no panic, no hang (CpuBudget: 1 s of CPU per input, libFuzzer -timeout), an error
//! says what is wrong; an accepted design gives finite or refused samples, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::Arc;
use tsfuzzy_fmu::control::ts_model::{parse, MAX_ORDER};
use tsfuzzy_fmu::control::ts_mrac::{TsDesign, TsMrac, TsTuning};
use tsfuzzy_fmu_fuzz::CpuBudget;

const SEED: &str = include_str!("../../examples/ts/flexible_joint_lfm.toml");

/// The lines of the seed whose value the input may replace.
const KEYS: [&str; 11] = [
    "estimator_input_gain = ",
    "order = ",
    "u_max = ",
    "period = ",
    "estimator_bandwidth = ",
    "omega0 = ",
    "pattern = ",
    "gamma_bar = ",
    "a = ",
    "b = ",
    "membership = ",
];

fn text_of(data: &[u8]) -> Option<String> {
    let (&mode, rest) = data.split_first()?;
    let text = std::str::from_utf8(rest).ok()?;
    if mode & 1 == 0 {
        return Some(text.to_string());
    }
    let key = KEYS[(mode as usize >> 1) % KEYS.len()];
    let mut out = String::new();
    let mut done = false;
    for line in SEED.lines() {
        if !done && line.starts_with(key) {
            out.push_str(key);
            out.push_str(text);
            done = true;
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    Some(out)
}

fuzz_target!(|data: &[u8]| {
    let _budget = CpuBudget::start();
    let Some(text) = text_of(data) else { return };
    let model = match parse(&text, true) {
        Ok(m) => m,
        Err(e) => {
            // (the key may be empty: TOML allows `"" = 1`, refused as an unknown key)
            assert!(!e.message.is_empty(), "{e:?}");
            return;
        }
    };
    let periods = [model.period, model.period * 0.37, f64::from(data.len() as u32) * 1e-5];
    for period in periods {
        let Ok(design) = TsDesign::new(&model, period) else { continue };
        let n = design.n;
        let Ok(mut c) = TsMrac::new(Arc::new(design), TsTuning::from_model(&model)) else {
            continue;
        };
        let mut y: f64 = 0.0;
        for k in 0..200 {
            let t = k as f64 * period;
            let mut yd = [0.0; MAX_ORDER + 1];
            yd[0] = (t * 3.0).sin() * 0.5;
            yd[1.min(n)] += (t * 3.0).cos() * 1.5;
            let b = data.get(k % data.len().max(1)).copied().unwrap_or(0);
            // measured derivatives (read only where the file declares them, [measurements])
            let mut dy = [0.0; MAX_ORDER];
            for (i, d) in dy.iter_mut().enumerate().skip(1) {
                *d = yd[i] + f64::from(b) * 1e-3 * i as f64;
            }
            let out = c.step_measured(y + f64::from(b) * 1e-4, &dy, &yd, period);
            if !out.is_finite() {
                break;
            }
            y = 0.9 * y + 0.1 * out.u.clamp(-1.0, 1.0);
        }
    }
});
