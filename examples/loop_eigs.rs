//! Linear stability of the sampled closed loop (development tool): the default controller with
//! fixed gains on the true arm, exact sensors, regulation at q1 = 0 with a constant mass; the
//! Jacobian of the one-sample map (plant state + the controller's dynamic memory) by central
//! differences, and its eigenvalues. Prints the spectral radius and the slowest-decaying modes.
//!
//! `cargo run --release --example loop_eigs -- [I=..] [J=..] [k=..] [khat=..] [wo=..] [w0=..] [lfm]
//! [eso] [tachexact] [standstill] [g1=..] [g2=..]`: `g1`, `g2` scale the increments the controller
//! sees of the link and motor encoders (gain margins per channel: a quantiser acts like a gain in
//! [0, 4/π]); `tachexact` has the controller trust exact tachometers.
//!
//! The linearisation is taken at rest, where the default controller fades its fast link-side
//! lumped terms out (`standstillBand`, docs/formulation.md §7h). To describe the loop that runs
//! while the reference moves, the tool switches that fade off (`standstillBand = 0`) unless
//! `standstill` is given, which linearises the standstill loop instead.
use nalgebra::DMatrix;
use tsfuzzy_fmu::control::{Controller, ControllerConfig, ControllerState, Estimator, FuzzyModel};
use tsfuzzy_fmu::plant::{advance, FlexibleJointParams};

const H: f64 = 1e-3;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |p: &str| {
        args.iter()
            .find_map(|a| a.strip_prefix(p))
            .map(|v| v.parse::<f64>().expect("number"))
    };
    let mut cfg = ControllerConfig {
        adaptive: false,
        identify_stiffness: false,
        reference_from_plant: false,
        ..ControllerConfig::default()
    };
    if args.iter().any(|a| a == "lfm") {
        cfg.fuzzy_model = FuzzyModel::Lfm;
    }
    if args.iter().any(|a| a == "eso") {
        cfg.estimator = Estimator::Eso;
    }
    if args.iter().any(|a| a == "tachexact") {
        cfg.use_tachometers = true;
        cfg.tachometer_noise = 0.0;
    }
    if !args.iter().any(|a| a == "standstill") {
        cfg.standstill_band = 0.0;
    }
    if let Some(v) = get("khat=") {
        cfg.nominal.stiffness = v;
    }
    if let Some(v) = get("wo=") {
        cfg.observer_bandwidth = v;
    }
    if let Some(v) = get("w0=") {
        cfg.omega0 = v;
    }
    let mut p = FlexibleJointParams {
        mass_amplitude: 0.0,
        ..Default::default()
    };
    if let Some(v) = get("I=") {
        p.link_inertia = v;
    }
    if let Some(v) = get("J=") {
        p.rotor_inertia = v;
    }
    if let Some(v) = get("k=") {
        p.stiffness = v;
    }
    // Incremental gains on the two encoders (a quantizer's describing function is such a gain).
    let g1 = get("g1=").unwrap_or(1.0);
    let g2 = get("g2=").unwrap_or(1.0);
    let mut ctl = Controller::new(cfg).expect("config");
    let qd = [0.0; 5];
    let mut x = [0.0; 4];
    for _ in 0..200 {
        let out = ctl.step(&x, &qd, H);
        x = advance(&p, 0.0, &x, out.u, H, 1e-3);
    }
    // The controller words that carry dynamics (gains, ESO memory, identifier, clocks excluded).
    let n_ctl = ControllerState::LEN;
    let mut buf = vec![0.0; n_ctl];
    ctl.state().write_to(&mut buf);
    let rules = tsfuzzy_fmu::control::MAX_RULES;
    let base = 4 * rules + rules;
    let mut dyn_idx: Vec<usize> = (base..base + 4).collect(); // xm
    dyn_idx.extend([base + 4, base + 5]); // x2_prev, z3_prev
    let xi0 = base + 6;
    if cfg.estimator == Estimator::Eso {
        dyn_idx.extend(xi0..xi0 + 6);
    }
    let up = xi0 + 6;
    dyn_idx.extend([up, up + 1]); // u_prev, r_prev
                                  // The joint observers' memory only with the encoder estimator (the others leave it still).
    if cfg.estimator == Estimator::Encoders {
        let side = tsfuzzy_fmu::control::joint_observer::N;
        dyn_idx.extend(up + 2..up + 2 + 2 * side); // link, motor
        let after = up + 2 + 2 * side + tsfuzzy_fmu::control::stiffness_id::STATE_LEN;
        // beta, delta, q2 prev; the inertia identifier is off (fixed gains); then the motor-side
        // compensation
        dyn_idx.extend([after, after + 1, after + 2]);
        let comp = after + 3 + tsfuzzy_fmu::control::inertia_id::STATE_LEN;
        dyn_idx.push(comp);
    }
    let n = 4 + dyn_idx.len();
    let map = |v: &[f64]| -> Vec<f64> {
        let mut b = buf.clone();
        for (j, &i) in dyn_idx.iter().enumerate() {
            b[i] = v[4 + j];
        }
        let mut c = ctl.clone();
        *c.state_mut() = ControllerState::read_from(&b).expect("state");
        let xs = [v[0], v[1], v[2], v[3]];
        let ys = [g1 * v[0], v[1], g2 * v[2], v[3]];
        let out = c.step(&ys, &qd, H);
        let xn = advance(&p, 0.0, &xs, out.u, H, 1e-3);
        c.state().write_to(&mut b);
        let mut r = xn.to_vec();
        r.extend(dyn_idx.iter().map(|&i| b[i]));
        r
    };
    let mut v0 = x.to_vec();
    v0.extend(dyn_idx.iter().map(|&i| buf[i]));
    let mut jac = DMatrix::<f64>::zeros(n, n);
    for c in 0..n {
        let e = 1e-6 * (1.0 + v0[c].abs());
        let (mut a, mut b) = (v0.clone(), v0.clone());
        a[c] += e;
        b[c] -= e;
        let (fa, fb) = (map(&a), map(&b));
        for r in 0..n {
            jac[(r, c)] = (fa[r] - fb[r]) / (2.0 * e);
        }
    }
    // The observer chains' states span many decades (d⃛ scales with ωo⁴): balance the Jacobian
    // by a diagonal similarity (Parlett–Reinsch), which keeps its eigenvalues and makes their
    // computation well conditioned.
    balance(&mut jac);
    let eig = jac.complex_eigenvalues();
    let mut ev: Vec<_> = eig.iter().map(|z| (z.norm(), *z)).collect();
    ev.sort_by(|a, b| b.0.total_cmp(&a.0));
    print!("spectral radius {:.6}:", ev[0].0);
    let all = args.iter().any(|a| a == "all");
    for (m, z) in ev.iter().take(if all { ev.len() } else { 6 }) {
        let s = z.ln() / H;
        print!(" |{m:.5}| (s = {:.1}{:+.1}i)", s.re, s.im);
    }
    println!();
}

/// Parlett–Reinsch balancing: scale row i by 1/f and column i by f until the off-diagonal row and
/// column norms match (powers of 2, so the scaling itself is exact).
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let s = c + r;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                done = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}
