//! Every plant and sensor parameter written once: its FMU name, default and valid range.
//! [`FlexibleJointParams`](super::FlexibleJointParams) and
//! [`SensorConfig`](super::sensor::SensorConfig) take their defaults and validation from these
//! constants, and the FMU declarations (`src/models/declarations.rs`) publish them as start values
//! and min/max. Depends on nothing but [`crate::param`], so `build.rs` compiles it with the
//! declarations. Defaults: the paper's arm, Eq. (42), frictionless, with exact sensors.

use crate::param::Param;
use std::f64::consts::PI;

/// I (kg·m²), link inertia about the joint axis.
pub const LINK_INERTIA: Param<f64> = Param::new("I", 0.03).above(0.0);
/// J (kg·m²), rotor inertia.
pub const ROTOR_INERTIA: Param<f64> = Param::new("J", 0.004).above(0.0);
/// L (m), distance from the joint axis to the link centre of mass.
pub const LENGTH: Param<f64> = Param::new("L", 1.0).at_least(0.0);
/// g (m/s²), gravitational acceleration (no range: any finite value).
pub const GRAVITY: Param<f64> = Param::new("g", 9.8);
/// k (N·m/rad), true joint stiffness.
pub const STIFFNESS: Param<f64> = Param::new("k", 31.0).at_least(0.0);
/// M0 (kg), mean link mass.
pub const MASS_MEAN: Param<f64> = Param::new("M0", 0.2687).at_least(0.0);
/// Mamp (kg), amplitude of M(t) = M0 + Mamp sin(Mfreq t); |Mamp| <= M0 is checked apart.
pub const MASS_AMPLITUDE: Param<f64> = Param::new("Mamp", 0.15);
/// Mfreq (rad/s), angular frequency of the link-mass variation.
pub const MASS_FREQUENCY: Param<f64> = Param::new("Mfreq", 3.0 * PI);

/// b1 (N·m·s/rad), viscous friction on the link.
pub const LINK_DAMPING: Param<f64> = Param::new("bLink", 0.0).at_least(0.0);
/// b2 (N·m·s/rad), viscous friction on the motor.
pub const MOTOR_DAMPING: Param<f64> = Param::new("bMotor", 0.0).at_least(0.0);
/// τc (N·m), smooth Coulomb friction on the motor.
pub const COULOMB_TORQUE: Param<f64> = Param::new("tauCoulomb", 0.0).at_least(0.0);
/// vc (rad/s), velocity scale of the smooth Coulomb friction.
pub const COULOMB_VELOCITY: Param<f64> = Param::new("coulombVelocity", 0.01).above(0.0);

/// Link encoder counts per revolution (0 = exact angle).
pub const LINK_COUNTS: Param<i32> = Param::new("linkEncoderCounts", 0).at_least(0.0);
/// Motor encoder counts per revolution (0 = exact angle).
pub const MOTOR_COUNTS: Param<i32> = Param::new("motorEncoderCounts", 0).at_least(0.0);
/// Velocity sensor, as the item of the FMU's `VelocitySensor` enumeration: 1 = tachometer
/// (the default), 2 = encoder difference.
pub const VELOCITY_SENSOR: Param<i32> = Param::new("velocitySensor", 1);
/// Seed of the sensor-noise generator.
pub const NOISE_SEED: Param<i32> = Param::new("noiseSeed", 1).at_least(0.0);
/// Standard deviation (rad/s) of the tachometer noise per sample.
pub const VELOCITY_NOISE: Param<f64> = Param::new("velocityNoise", 0.0).at_least(0.0);

// The motor-driven rigid pendulum (`Pendulum`) and the same pendulum driven through a DC motor
// with armature inductance (`MotorPendulum`): a small arm, a 0.3 m rod of 0.2 kg on a motor shaft
// (J = m (2 l)^2 / 3 for the rod alone), lightly damped; its small-swing frequency
// sqrt(m g l / J) is 7.0 rad/s.

/// J (kg·m²), inertia about the axis (for `MotorPendulum` with the rotor, whose share is small).
pub const PENDULUM_INERTIA: Param<f64> = Param::new("J", 0.006).above(0.0);
/// b (N·m·s/rad), viscous friction at the axis.
pub const PENDULUM_DAMPING: Param<f64> = Param::new("b", 0.002).at_least(0.0);
/// m (kg), pendulum mass.
pub const PENDULUM_MASS: Param<f64> = Param::new("m", 0.2).at_least(0.0);
/// g (m/s²), gravitational acceleration (no range: any finite value).
pub const PENDULUM_GRAVITY: Param<f64> = Param::new("g", 9.81);
/// l (m), distance from the axis to the centre of mass.
pub const PENDULUM_LENGTH: Param<f64> = Param::new("l", 0.15).at_least(0.0);
/// Ra (Ω), armature resistance.
pub const ARMATURE_RESISTANCE: Param<f64> = Param::new("Ra", 2.0).at_least(0.0);
/// La (H), armature inductance; Ra/La = 1000 rad/s is the electrical pole.
pub const ARMATURE_INDUCTANCE: Param<f64> = Param::new("La", 0.002).above(0.0);
/// Kt (N·m/A = V·s/rad), torque constant, equal to the back-EMF constant.
pub const TORQUE_CONSTANT: Param<f64> = Param::new("Kt", 0.25).at_least(0.0);
/// Pendulum encoder counts per revolution (default 16 bits; 0 = exact angle).
pub const PENDULUM_COUNTS: Param<i32> = Param::new("encoderCounts", 65536).at_least(0.0);
