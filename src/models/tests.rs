//! The declared defaults make sense as a whole (the declarations publish the defaults of
//! `control/defaults.rs` and `plant/defaults.rs`, so they cannot disagree with the XML): they pass their own
//! validation, and the default initial state is the arm at rest (docs/formulation.md D10).

use super::declarations::PLANT_START;
use crate::control::ControllerConfig;
use crate::plant::FlexibleJointParams;

#[test]
fn declared_defaults_pass_validation() {
    assert_eq!(ControllerConfig::default().validate(), Ok(()));
    assert_eq!(FlexibleJointParams::default().validate(), Ok(()));
}

#[test]
fn default_initial_state_is_at_rest() {
    let p = FlexibleJointParams::default();
    let [q, v1, x3, v2] = PLANT_START.x0.map(|d| d.real_start());
    assert_eq!((v1, v2), (0.0, 0.0));
    // The spring torque equals the gravity torque (docs/formulation.md D10).
    assert!((p.stiffness * (x3 - q) - p.mass_mean * p.gravity * p.length * q.sin()).abs() < 1e-12);
    assert_eq!(x3, p.rest_motor_angle(q));
}
