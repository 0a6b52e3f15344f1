//! Design probe (development tool, no FMI): the sampled controller against the true arm with
//! 16-bit encoders and 1e-2 rad/s tachometer noise (`exact`, `diff`, `vn=` change that), in Rust
//! alone, over a list of true stiffness values. Prints RMS 5–30 s, RMS 0–30 s, peak |u| and the std
//! of the per-sample torque change; `reg` adds regulation from π/6. The figures of record come from
//! the FMUs (studies/, tests/python/test_robust.py); this is for trying a design change in seconds.
//!
//! `cargo run --release --example design_probe -- [eso|enc] [lfm] [fixed] [tach|tachexact] [noid]
//!  [khat=..] [Ihat=..] [Jhat=..] [Mhat=..] [vch=..] [wo=..] [gb=..] [w0=..] [sg=..] [I=..] [J=..] [M0=..] [Mamp=..] [Mfreq=..] [b1=..]
//!  [b2=..] [fc=..] [tn=..] [band=..] [k=.. ...] [reg] [mc=N [cheatI] [cheatJ] [cheatM] [oracleI] [oracleJ]]`
//!
//! `mc=N` runs N arms of the ± 30 % Monte-Carlo family (its own draws), adaptive against fixed;
//! `cheatI`/`cheatJ`/`cheatM` give the controller the true I, J or M0 there (both runs);
//! `oracleI`/`oracleJ` tell only the adaptive run the true I or J. `Ihat=`, `Jhat=`, `Mhat=` set the
//! controller's nominal values. `PROBE_DUMP=FILE`
//! writes every sample, `PROBE_VERBOSE=1` prints the estimates once a second (`=N`: every N samples; 1 counts as 1000).
//! `noiid` turns the inertia identification off; `lcounts=`, `mcounts=` set the encoders' counts
//! per turn (0: exact). `reg` prints regulation from π/6 on each arm of the list (its maximum |x1|
//! after 5 s too); `band=` sets `standstillBand` (0: no standstill fade, docs/formulation.md §7h).
use tsfuzzy_fmu::control::{Controller, ControllerConfig, FuzzyModel, Trajectory};
use tsfuzzy_fmu::plant::sensor::{SensorConfig, Sensors, VelocitySensor};
use tsfuzzy_fmu::plant::{advance, FlexibleJointParams};

const H: f64 = 1e-3;

struct Metrics {
    rms: f64,
    rms_late: f64,
    max_late: f64,
    peak_u: f64,
    du_std: f64,
    lost: bool,
}

fn run(
    cfg: ControllerConfig,
    p: FlexibleJointParams,
    s: SensorConfig,
    traj: Trajectory,
    q0: f64,
    t_end: f64,
) -> Metrics {
    let mut ctl = Controller::new(cfg).expect("config");
    let mut sens = Sensors::new(s);
    let mut x = [q0, 0.0, p.rest_motor_angle(q0), 0.0];
    let n = (t_end / H).round() as usize;
    let (mut ss, mut ssl, mut nl, mut peak, mut maxl) = (0.0, 0.0, 0usize, 0.0f64, 0.0f64);
    let (mut du1, mut du2, mut ndu, mut u_prev) = (0.0, 0.0, 0usize, None::<f64>);
    let mut lost = false;
    let mut dump = std::env::var("PROBE_DUMP")
        .ok()
        .map(|f| std::io::BufWriter::new(std::fs::File::create(f).expect("dump file")));
    for i in 0..n {
        let t = i as f64 * H;
        let qd = traj.sample(t);
        let y = if i == 0 {
            sens.start(&x)
        } else {
            sens.measure(&x, H)
        };
        let out = ctl.step(&y, &qd, H);
        if let Some(w) = dump.as_mut() {
            use std::io::Write;
            writeln!(
                w,
                "{t} {} {} {} {} {} {} {} {}",
                y[0], y[2], out.u, x[0], x[1], x[2], x[3], qd[0]
            )
            .expect("dump");
        }
        let e = x[0] - qd[0];
        ss += e * e;
        if t >= 5.0 {
            ssl += e * e;
            nl += 1;
            maxl = maxl.max(e.abs());
        }
        peak = peak.max(out.u.abs());
        if let Some(up) = u_prev {
            let d = out.u - up;
            du1 += d;
            du2 += d * d;
            ndu += 1;
        }
        u_prev = Some(out.u);
        let every = std::env::var("PROBE_VERBOSE")
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
            .filter(|&n| n > 1)
            .unwrap_or(1000);
        if std::env::var("PROBE_VERBOSE").is_ok() && i % every == 0 {
            let st = ctl.state();
            eprintln!(
                "t {t:6.3} k̂ {:.3} Î {:.5} (true {:.5}) Ĵ {:.5} τ̂c {:.4} |e| {:.2e} u {:.3}",
                st.id.k_hat,
                st.id.k_hat / st.inertia.kappa,
                p.link_inertia,
                st.inertia.j_hat,
                st.id.tau_c,
                e.abs(),
                out.u
            );
        }
        x = advance(&p, t, &x, out.u, H, 1e-3);
        if !x.iter().all(|v| v.is_finite() && v.abs() < 1e3) {
            lost = true;
            break;
        }
    }
    let mean = du1 / ndu.max(1) as f64;
    let inf = if lost { f64::INFINITY } else { 0.0 };
    Metrics {
        rms: (ss / n as f64).sqrt() + inf,
        rms_late: (ssl / nl.max(1) as f64).sqrt() + inf,
        max_late: maxl + inf,
        peak_u: peak,
        du_std: (du2 / ndu.max(1) as f64 - mean * mean).max(0.0).sqrt(),
        lost,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |a: &str| args.iter().any(|x| x == a);
    let mut cfg = ControllerConfig::default();
    if has("enc") {
        cfg.estimator = tsfuzzy_fmu::control::Estimator::Encoders;
    }
    if has("noid") {
        cfg.identify_stiffness = false;
    }
    if has("noiid") {
        cfg.identify_inertias = false;
    }
    if has("nofric") {
        cfg.identify_friction = false;
    }
    if has("dc") {
        cfg.disturbance_compensation = true;
    }
    if has("tach") {
        cfg.use_tachometers = true;
    }
    for a in &args {
        if let Some(v) = a.strip_prefix("khat=") {
            cfg.nominal.stiffness = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("vch=") {
            cfg.coulomb_velocity_hat = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("Ihat=") {
            cfg.nominal.link_inertia = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("Jhat=") {
            cfg.nominal.rotor_inertia = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("Mhat=") {
            cfg.nominal.mass = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("wo=") {
            cfg.observer_bandwidth = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("gb=") {
            cfg.gamma_bar = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("w0=") {
            cfg.omega0 = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("band=") {
            cfg.standstill_band = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("tn=") {
            cfg.use_tachometers = true;
            cfg.tachometer_noise = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("sg=") {
            cfg.sigma = v.parse().unwrap();
        }
    }
    if has("eso") {
        cfg.estimator = tsfuzzy_fmu::control::Estimator::Eso;
    }
    if has("lfm") {
        cfg.fuzzy_model = FuzzyModel::Lfm;
    }
    if has("fixed") {
        cfg.adaptive = false;
    }
    let noise: f64 = args
        .iter()
        .find_map(|a| a.strip_prefix("vn="))
        .map(|v| v.parse().unwrap())
        .unwrap_or(1e-2);
    if has("tachexact") {
        cfg.use_tachometers = true;
        cfg.tachometer_noise = 0.0;
    }
    let sensors = if has("diff") {
        SensorConfig {
            link_counts: 65536,
            motor_counts: 65536,
            velocity: VelocitySensor::EncoderDifference,
            velocity_noise: 0.0,
            seed: 1,
        }
    } else if has("exact") {
        SensorConfig::default()
    } else {
        SensorConfig {
            link_counts: 65536,
            motor_counts: 65536,
            velocity: VelocitySensor::Tachometer,
            velocity_noise: noise,
            seed: 1,
        }
    };
    let mut sensors = sensors;
    for a in &args {
        if let Some(v) = a.strip_prefix("lcounts=") {
            sensors.link_counts = v.parse().unwrap();
        }
        if let Some(v) = a.strip_prefix("mcounts=") {
            sensors.motor_counts = v.parse().unwrap();
        }
    }
    let ks: Vec<f64> = args
        .iter()
        .filter_map(|a| a.strip_prefix("k="))
        .map(|v| v.parse().unwrap())
        .collect();
    let ks = if ks.is_empty() {
        vec![
            10.0, 14.0, 18.0, 22.0, 28.0, 31.0, 36.0, 42.0, 50.0, 56.0, 80.0,
        ]
    } else {
        ks
    };
    println!(
        "{:>6} {:>10} {:>10} {:>8} {:>8}",
        "k", "rms5-30", "rms0-30", "peak_u", "du_std"
    );
    let plant = |k: f64| {
        let mut p = FlexibleJointParams {
            stiffness: k,
            ..Default::default()
        };
        for a in &args {
            let f = |pre: &str| a.strip_prefix(pre).map(|v| v.parse::<f64>().unwrap());
            if let Some(v) = f("I=") {
                p.link_inertia = v;
            }
            if let Some(v) = f("J=") {
                p.rotor_inertia = v;
            }
            if let Some(v) = f("M0=") {
                p.mass_mean = v;
            }
            if let Some(v) = f("Mamp=") {
                p.mass_amplitude = v;
            }
            if let Some(v) = f("Mfreq=") {
                p.mass_frequency = v;
            }
            if let Some(v) = f("b1=") {
                p.link_damping = v;
            }
            if let Some(v) = f("b2=") {
                p.motor_damping = v;
            }
            if let Some(v) = f("fc=") {
                p.coulomb_torque = v;
            }
        }
        p
    };
    for &k in &ks {
        let p = plant(k);
        let m = run(
            cfg,
            p,
            sensors,
            Trajectory::Sine {
                amp: 0.5,
                freq: 1.0,
            },
            0.0,
            30.0,
        );
        println!(
            "{k:>6} {:>10.3e} {:>10.3e} {:>8.3} {:>8.4}{}",
            m.rms_late,
            m.rms,
            m.peak_u,
            m.du_std,
            if m.lost { " LOST" } else { "" }
        );
    }
    if let Some(n) = args.iter().find_map(|a| a.strip_prefix("mc=")) {
        monte_carlo(cfg, sensors, n.parse().unwrap());
    }
    for &k in ks.iter().filter(|_| has("reg")) {
        let p = plant(k);
        let m = run(
            ControllerConfig {
                reference_from_plant: false,
                ..cfg
            },
            p,
            sensors,
            Trajectory::Regulation,
            std::f64::consts::PI / 6.0,
            10.0,
        );
        println!(
            "regulation from pi/6 (k = {k}): peak_u {:.3} rms {:.3e} late {:.3e} max after 5 s {:.3e}",
            m.peak_u, m.rms, m.rms_late, m.max_late
        );
    }
}

/// The Monte-Carlo family of studies/robust_monte_carlo.toml (k, I, J, M0 ± 30 %, Mamp up to
/// 0.161 kg at 1–12 rad/s, friction), drawn by a small xorshift generator (not the sweep's draws):
/// adaptive against the same design's fixed gains on each plant.
fn monte_carlo(cfg0: ControllerConfig, sensors: SensorConfig, n: usize) {
    let args: Vec<String> = std::env::args().collect();
    let has = |a: &str| args.iter().any(|x| x == a);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut uni = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let base = FlexibleJointParams::default();
    let (mut ad, mut fx, mut worse, mut lost) = (Vec::new(), Vec::new(), 0, 0);
    for i in 0..n {
        let p = FlexibleJointParams {
            stiffness: base.stiffness * uni(0.7, 1.3),
            link_inertia: base.link_inertia * uni(0.7, 1.3),
            rotor_inertia: base.rotor_inertia * uni(0.7, 1.3),
            mass_mean: base.mass_mean * uni(0.7, 1.3),
            mass_amplitude: uni(0.0, 0.161),
            mass_frequency: uni(1.0, 12.0),
            link_damping: uni(0.0, 0.02),
            motor_damping: uni(0.0, 0.01),
            coulomb_torque: uni(0.0, 0.05),
            ..base
        };
        let mut cfg = cfg0;
        if has("cheatI") {
            cfg.nominal.link_inertia = p.link_inertia;
        }
        if has("cheatJ") {
            cfg.nominal.rotor_inertia = p.rotor_inertia;
        }
        if has("cheatM") {
            cfg.nominal.mass = p.mass_mean;
        }
        let s = SensorConfig {
            seed: 1 + i as u64,
            ..sensors
        };
        let tr = Trajectory::Sine {
            amp: 0.5,
            freq: 1.0,
        };
        // `oracleI`/`oracleJ`: only the adaptive run is told the truth (what perfect
        // identification of that inertia would give); the fixed run keeps the designer's values.
        let mut cfg_a = cfg;
        if has("oracleI") {
            cfg_a.nominal.link_inertia = p.link_inertia;
        }
        if has("oracleJ") {
            cfg_a.nominal.rotor_inertia = p.rotor_inertia;
        }
        let a = run(cfg_a, p, s, tr, 0.0, 30.0);
        let f = run(
            ControllerConfig {
                adaptive: false,
                ..cfg
            },
            p,
            s,
            tr,
            0.0,
            30.0,
        );
        let bad = !f.lost && (a.lost || a.rms_late > 1.1 * f.rms_late);
        if a.lost {
            lost += 1;
        }
        if bad {
            worse += 1;
        }
        if bad || a.rms_late > 2e-3 {
            println!(
                "plant {i}: k {:.1} I/Î {:.3} J/Ĵ {:.3} M0 {:.3} Mamp {:.3} Mfreq {:.1} b1 {:.4} b2 {:.4} fc {:.4}: adaptive {:.3e}{} fixed {:.3e}",
                p.stiffness,
                p.link_inertia / cfg0.nominal.link_inertia,
                p.rotor_inertia / cfg0.nominal.rotor_inertia,
                p.mass_mean,
                p.mass_amplitude,
                p.mass_frequency,
                p.link_damping,
                p.motor_damping,
                p.coulomb_torque,
                a.rms_late,
                if a.lost { " LOST" } else { "" },
                f.rms_late
            );
        }
        ad.push(if a.lost { f64::INFINITY } else { a.rms_late });
        fx.push(if f.lost { f64::INFINITY } else { f.rms_late });
    }
    let q = |v: &mut Vec<f64>, p: f64| {
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * p).round() as usize]
    };
    println!(
        "MC {n}: adaptive median {:.3e} p95 {:.3e} | fixed median {:.3e} p95 {:.3e} | lost {lost} | worse than fixed by >10 %: {worse}",
        q(&mut ad, 0.5),
        q(&mut ad, 0.95),
        q(&mut fx, 0.5),
        q(&mut fx, 0.95)
    );
}
