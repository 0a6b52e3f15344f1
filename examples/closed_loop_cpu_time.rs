//! The closed-loop FMU's 30 s run (FlexibleJointMrac, default parameters, 30,000 fmi2DoStep of
//! 1 ms + one fmi2GetReal of x[1..4] and u each, as `closed_loop_30s/FlexibleJointMrac` in
//! benches/fmi_step.rs) timed in this thread's CPU time (CLOCK_THREAD_CPUTIME_ID) next to wall
//! time: on a machine shared with other jobs the thread's CPU time leaves out the time the run
//! waits for a core, which wall-clock benchmarks cannot.
//!
//! `cargo run --release --example closed_loop_cpu_time -- [runs]`

#[path = "../tests/common/linked.rs"]
mod linked;

use tsfuzzy_fmu::fmi2::exports::*;
use tsfuzzy_fmu::fmi2::types::{Status, FMI2_FALSE};

const ID: &str = "FlexibleJointMrac";
const STEPS: usize = 30_000;

fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime failed");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn one_run() -> (f64, f64, f64) {
    let vrs: Vec<u32> = ["x[1]", "x[2]", "x[3]", "x[4]", "u"]
        .iter()
        .map(|n| linked::vr(ID, n))
        .collect();
    let mut y = [0.0; 5];
    let c = linked::instantiate(ID, "cpu_time");
    // SAFETY: c is a live component; y holds vrs.len() values.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let (cpu0, wall0) = (thread_cpu_s(), std::time::Instant::now());
        for k in 0..STEPS {
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, FMI2_FALSE), Status::Ok);
            assert_eq!(
                fmi2GetReal(c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()),
                Status::Ok
            );
        }
        let (cpu, wall) = (thread_cpu_s() - cpu0, wall0.elapsed().as_secs_f64());
        fmi2FreeInstance(c);
        (cpu, wall, y[0])
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let _ = one_run(); // warm-up
    let (mut cpu, mut wall) = (Vec::new(), Vec::new());
    let mut x1 = 0.0;
    for _ in 0..runs {
        let (c, w, x) = one_run();
        cpu.push(c);
        wall.push(w);
        x1 = x;
    }
    let min_cpu = cpu.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "{ID}, 30 s at 1 ms, {runs} runs: thread CPU time median {:.2} ms (min {:.2} ms), wall median {:.2} ms; x1(30 s) = {x1:.6}",
        median(cpu) * 1e3,
        min_cpu * 1e3,
        median(wall) * 1e3
    );
}
