//! The controller's step against a yardstick build's, timed in one process and interleaved
//! block by block, so that both see the same machine.
//!
//! On a shared virtual machine the speed of a core changes by up to 2× from one minute to the
//! next (docs/performance.md): criterion runs of two builds a minute apart then compare the
//! machine as much as the code. Here every round times one block of 1,000 samples of each arm,
//! in an order that rotates from round to round, and the figure is the median over the rounds
//! of the ratio of this build's block to the yardstick's block of the same round.
//!
//! Arms, for the EFM and the LFM (the criterion benchmarks of benches/fmi_step.rs they mirror):
//! - `yardstick`: the other build's controller with estimator 1 (the ESO), adaptive, inputs held
//!   at row N/3 of the benchmark table (`controller_*/doStep_ESO`);
//! - `held`: this build's default controller, the same held inputs (`controller_*/doStep`);
//! - `running`: this build's default controller replaying the inputs of a recorded closed-loop
//!   run (tests/common/tracking_inputs.rs), fmi2SetReal of the 9 inputs and fmi2DoStep per sample
//!   (`controller_*/tracking_set9_doStep`), and `set`, the fmi2SetReal alone on the same inputs
//!   (`tracking_set9`); the running doStep is `running` − `set`, round by round.
//!
//! Both libraries are loaded with dlopen and called through the same kind of pointer, and the
//! value references are read from each build's own modelDescription.xml (quick-xml + serde).
//!
//! ```text
//! git worktree add --detach /tmp/yardstick 9cc042e
//! (cd /tmp/yardstick && cargo build --release --lib)
//! cargo build --release --lib && cargo run --release --example paired_step -- /tmp/yardstick [rounds] [checkout]
//! ```
//! `checkout` times another build of this crate in place of this one (a checkout built the same
//! way), e.g. the build before a change, for an A/B against the same yardstick.
//! It prints, per fuzzy model, the median ns per sample of each arm and the median ratios, also
//! times 215 ns (EFM) or 195 ns (LFM), the ESO step's figures the 300 ns bar of issue 17 was set
//! against.

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "../tests/common/held_inputs.rs"]
mod held_inputs;
#[path = "../tests/common/tracking_inputs.rs"]
mod tracking_inputs;

use common::{callbacks, Api, Collector, Component, Vr, CO_SIMULATION, OK};
use serde::Deserialize;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tsfuzzy_fmu::control::FuzzyModel;

/// Samples per timed block.
const BLOCK: usize = 1000;
/// Sample period.
const H: f64 = 1e-3;
/// The yardstick ESO step's figures (ns, EFM / LFM) when the bar was set (docs/performance.md).
const ESO_FIGURE_NS: [f64; 2] = [215.0, 195.0];
/// The controller's inputs in the benchmark's order.
const INPUTS: [&str; 9] = [
    "x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4",
];

/// Just what this harness reads of a modelDescription.xml; serde skips the rest, so the
/// description of an older build reads too.
#[derive(Deserialize)]
struct Description {
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "ModelVariables")]
    variables: Variables,
}

#[derive(Deserialize)]
struct Variables {
    #[serde(rename = "ScalarVariable")]
    scalars: Vec<Scalar>,
}

#[derive(Deserialize)]
struct Scalar {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    vr: Vr,
}

/// One build: its library and its TsFuzzyMrac description.
struct Build {
    api: Api,
    guid: CString,
    vrs: Vec<(String, Vr)>,
}

impl Build {
    fn load(root: &Path) -> Build {
        let lib = root.join("target/release/libtsfuzzy_fmu.so");
        let xml_path = root.join("modelDescription/TsFuzzyMrac.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .unwrap_or_else(|e| panic!("{}: {e}", xml_path.display()));
        let d: Description =
            quick_xml::de::from_str(&xml).unwrap_or_else(|e| panic!("{}: {e}", xml_path.display()));
        let api = Api::load(&lib).unwrap_or_else(|e| {
            panic!(
                "{e} (run `cargo build --release --lib` in {})",
                root.display()
            )
        });
        Build {
            api,
            guid: CString::new(d.guid).expect("guid"),
            vrs: d
                .variables
                .scalars
                .into_iter()
                .map(|s| (s.name, s.vr))
                .collect(),
        }
    }

    fn vr(&self, name: &str) -> Vr {
        self.vrs
            .iter()
            .find(|(n, _)| n == name)
            .map(|&(_, vr)| vr)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }
}

/// A TsFuzzyMrac instance of one build, initialized with the benchmark's settings.
struct Instance<'a> {
    b: &'a Build,
    c: Component,
    inputs: [Vr; 9],
    _log: Box<Collector>,
}

impl<'a> Instance<'a> {
    fn new(b: &'a Build, model: FuzzyModel, estimator: Option<i32>, first: &[f64; 9]) -> Self {
        let log = Collector::new();
        let cb = callbacks(&log);
        // SAFETY: NUL-terminated strings and a callbacks struct that outlive the call.
        let c = unsafe {
            (b.api.instantiate)(
                c"paired_step".as_ptr(),
                CO_SIMULATION,
                b.guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate: {:?}", log.messages());
        let inputs = INPUTS.map(|n| b.vr(n));
        let fm = match model {
            FuzzyModel::Efm => 1,
            FuzzyModel::Lfm => 2,
        };
        let ok = |s, what: &str| assert_eq!(s, OK, "{what}: {:?}", log.messages());
        // SAFETY: c is live; every array holds the count passed.
        unsafe {
            ok((b.api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
            ok((b.api.enter_initialization_mode)(c), "enter");
            if let Some(item) = estimator {
                ok(
                    (b.api.set_integer)(c, &b.vr("estimator"), 1, &item),
                    "estimator",
                );
            }
            ok((b.api.set_integer)(c, &b.vr("fuzzyModel"), 1, &fm), "model");
            ok((b.api.set_boolean)(c, &b.vr("adaptive"), 1, &1), "adaptive");
            ok(
                (b.api.set_real)(c, inputs.as_ptr(), 9, first.as_ptr()),
                "inputs",
            );
            ok((b.api.exit_initialization_mode)(c), "exit");
        }
        Instance {
            b,
            c,
            inputs,
            _log: log,
        }
    }

    #[inline]
    fn set(&self, x: &[f64; 9]) {
        // SAFETY: c is live; 9 references and 9 values.
        let s = unsafe { (self.b.api.set_real)(self.c, self.inputs.as_ptr(), 9, x.as_ptr()) };
        assert_eq!(s, OK);
    }

    #[inline]
    fn step(&self, t: f64) {
        // SAFETY: c is live.
        let s = unsafe { (self.b.api.do_step)(self.c, t, H, 1) };
        assert_eq!(s, OK);
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: c is live and freed once.
        unsafe { (self.b.api.free_instance)(self.c) };
    }
}

/// What one round times.
#[derive(Clone, Copy)]
enum Arm {
    Yardstick,
    Held,
    Running,
    Set,
}

/// The state each arm carries from round to round.
struct Arms<'a> {
    model: FuzzyModel,
    ours: &'a Build,
    yard: Instance<'a>,
    held: Instance<'a>,
    n_yard: usize,
    n_held: usize,
    rec: tracking_inputs::Recording,
    running: Option<Instance<'a>>,
    n_run: usize,
    set: Instance<'a>,
    n_set: usize,
}

impl Arms<'_> {
    /// ns per sample of one block of `arm`.
    fn time(&mut self, arm: Arm) -> f64 {
        let t0 = Instant::now();
        match arm {
            Arm::Yardstick => {
                for _ in 0..BLOCK {
                    self.yard.step(self.n_yard as f64 * H);
                    self.n_yard += 1;
                }
            }
            Arm::Held => {
                for _ in 0..BLOCK {
                    self.held.step(self.n_held as f64 * H);
                    self.n_held += 1;
                }
            }
            Arm::Running => {
                let f = self.running.as_ref().expect("instance");
                for _ in 0..BLOCK {
                    f.set(&self.rec.inputs[self.n_run]);
                    f.step(self.n_run as f64 * H);
                    self.n_run += 1;
                }
            }
            Arm::Set => {
                for _ in 0..BLOCK {
                    self.set.set(&self.rec.inputs[self.n_set]);
                    self.n_set = (self.n_set + 1) % self.rec.inputs.len();
                }
            }
        }
        let ns = t0.elapsed().as_nanos() as f64 / BLOCK as f64;
        // Outside the timing: a replay that reached the end of its recording starts over on a
        // fresh instance (the recording holds a whole number of blocks).
        if self.n_run == self.rec.inputs.len() {
            self.running = None;
            self.running = Some(Instance::new(
                self.ours,
                self.model,
                None,
                &self.rec.inputs[0],
            ));
            self.n_run = 0;
        }
        ns
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn quartiles(v: &mut [f64]) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (q(0.25), q(0.75))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(yard_root) = args.get(1).map(PathBuf::from) else {
        eprintln!("usage: paired_step <yardstick checkout, built with cargo build --release --lib> [rounds] [checkout to time, default this one]");
        std::process::exit(2);
    };
    let rounds: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(4000);
    let ours = Build::load(
        &args
            .get(3)
            .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from),
    );
    let yard = Build::load(&yard_root);
    assert_eq!(tracking_inputs::STEPS % BLOCK, 0);
    println!(
        "paired_step: {rounds} rounds of {BLOCK} samples per arm; this build {}, yardstick {} (ESO, estimator 1)",
        ours.api.path.display(),
        yard.api.path.display()
    );
    for (model, name, figure) in [
        (FuzzyModel::Efm, "EFM", ESO_FIGURE_NS[0]),
        (FuzzyModel::Lfm, "LFM", ESO_FIGURE_NS[1]),
    ] {
        let table0 = held_inputs::row(0, H);
        let held_row = held_inputs::row(held_inputs::N / 3, H);
        let rec = tracking_inputs::record(model, tracking_inputs::STEPS);
        let mut arms = Arms {
            model,
            ours: &ours,
            yard: Instance::new(&yard, model, Some(1), &table0),
            held: Instance::new(&ours, model, None, &table0),
            n_yard: 0,
            n_held: 0,
            running: Some(Instance::new(&ours, model, None, &rec.inputs[0])),
            set: Instance::new(&ours, model, None, &rec.inputs[0]),
            rec,
            n_run: 0,
            n_set: 0,
        };
        arms.yard.set(&held_row);
        arms.held.set(&held_row);
        let order = [Arm::Yardstick, Arm::Held, Arm::Running, Arm::Set];
        // Warm-up: one pass over the recording, untimed in the figures.
        for r in 0..40 {
            for k in 0..order.len() {
                arms.time(order[(r + k) % order.len()]);
            }
        }
        let (mut y, mut h, mut run, mut set) = (vec![], vec![], vec![], vec![]);
        let (mut held_ratio, mut run_ratio) = (vec![], vec![]);
        for r in 0..rounds {
            let mut ns = [0.0; 4];
            for k in 0..order.len() {
                let i = (r + k) % order.len();
                ns[i] = arms.time(order[i]);
            }
            y.push(ns[0]);
            h.push(ns[1]);
            run.push(ns[2]);
            set.push(ns[3]);
            held_ratio.push(ns[1] / ns[0]);
            run_ratio.push((ns[2] - ns[3]) / ns[0]);
        }
        let (hq, rq) = (quartiles(&mut held_ratio), quartiles(&mut run_ratio));
        let (hm, rm) = (median(&mut held_ratio), median(&mut run_ratio));
        println!(
            "{name}: medians per sample: yardstick ESO {:.1} ns, held {:.1} ns, running set+doStep {:.1} ns, set {:.1} ns",
            median(&mut y),
            median(&mut h),
            median(&mut run),
            median(&mut set)
        );
        println!(
            "{name}: held / yardstick {hm:.3} (quartiles {:.3}–{:.3}) = {:.0} ns on the bar's scale; running doStep / yardstick {rm:.3} (quartiles {:.3}–{:.3}) = {:.0} ns",
            hq.0,
            hq.1,
            hm * figure,
            rq.0,
            rq.1,
            rm * figure
        );
    }
}
