//! The Rust defaults of `control/` and `plant/` are the declared start values.

use super::declarations::{FLEXIBLE_JOINT, TS_FUZZY_MRAC};
use crate::control::ControllerConfig;
use crate::fmi::interface::Interface;
use crate::plant::FlexibleJointParams;

fn start(iface: &Interface, name: &str) -> f64 {
    iface
        .by_name(name)
        .and_then(|v| v.start)
        .unwrap_or(f64::NAN)
}

#[test]
fn controller_defaults_match_the_control_module() {
    let iface = Interface::new(&TS_FUZZY_MRAC).unwrap();
    let c = ControllerConfig::default();
    let pairs = [
        ("omega0", c.omega0),
        ("gammaBar", c.gamma_bar),
        ("sigma", c.sigma),
        ("Omega", c.omega_sector),
        ("uMax", c.u_max),
        ("Ihat", c.nominal.link_inertia),
        ("Jhat", c.nominal.rotor_inertia),
        ("Lhat", c.nominal.length),
        ("ghat", c.nominal.gravity),
        ("Mhat", c.nominal.mass),
        ("khat", c.nominal.stiffness),
        ("Q1[1]", c.q1_diag[0]),
        ("adaptive", c.adaptive as i32 as f64),
        ("normalized", c.normalized as i32 as f64),
    ];
    for (name, value) in pairs {
        assert_eq!(start(&iface, name), value, "{name}");
    }
}

#[test]
fn plant_defaults_match_the_plant_module() {
    let iface = Interface::new(&FLEXIBLE_JOINT).unwrap();
    let p = FlexibleJointParams::default();
    for (name, value) in [
        ("I", p.link_inertia),
        ("J", p.rotor_inertia),
        ("k", p.stiffness),
        ("M0", p.mass_mean),
        ("Mfreq", p.mass_frequency),
    ] {
        assert_eq!(start(&iface, name), value, "{name}");
    }
    // x0[3] holds gravity at rest: the spring torque equals the gravity torque (ERRATA #12).
    let x3 = start(&iface, "x0[3]");
    let q = start(&iface, "x0[1]");
    assert!((p.stiffness * (x3 - q) - p.mass_mean * p.gravity * p.length * q.sin()).abs() < 1e-12);
    assert_eq!(x3, p.rest_motor_angle(q));
}
