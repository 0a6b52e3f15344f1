//! Every controller parameter written once: its FMU name, default and valid range.
//! [`ControllerConfig::default`](super::ControllerConfig) and
//! [`ControllerConfig::validate`](super::ControllerConfig::validate) read these constants, and
//! the FMU declarations (`src/models/declarations.rs`) publish them as start values and min/max.
//! Depends on nothing but [`crate::param`], so `build.rs` compiles it with the declarations.

use crate::param::Param;
use std::f64::consts::PI;

/// Rule base, as the item of the FMU's `FuzzyModel` enumeration: 1 = EFM (the default), 2 = LFM.
pub const FUZZY_MODEL: Param<i32> = Param::new("fuzzyModel", 1);
/// Adapt the gains (false = the fixed nominal-gain PDC baseline).
pub const ADAPTIVE: Param<bool> = Param::new("adaptive", true);
/// ω0 (rad/s), reference-model bandwidth (ω0 = 1 is the paper's Eq. 39).
pub const OMEGA0: Param<f64> = Param::new("omega0", 40.0).above(0.0).at_most(80.0);
/// γ̄, normalised adaptation gain.
pub const GAMMA_BAR: Param<f64> = Param::new("gammaBar", 300.0).at_least(0.0);
/// σ (1/s), leakage of the gains toward their initial values.
pub const SIGMA: Param<f64> = Param::new("sigma", 0.1).at_least(0.0);
/// Normalise the adaptive law's gradient.
pub const NORMALIZED: Param<bool> = Param::new("normalized", true);
/// Diagonal of Q1 in the Lyapunov equation of the ω0 = 1 reference model (positive definite).
pub const Q1: [Param<f64>; 4] = [
    Param::new("Q1[1]", 1.0).above(0.0),
    Param::new("Q1[2]", 1.0).above(0.0),
    Param::new("Q1[3]", 1.0).above(0.0),
    Param::new("Q1[4]", 1.0).above(0.0),
];
/// Î (kg·m²), nominal link inertia.
pub const IHAT: Param<f64> = Param::new("Ihat", 0.03).above(0.0);
/// Ĵ (kg·m²), nominal rotor inertia.
pub const JHAT: Param<f64> = Param::new("Jhat", 0.004).above(0.0);
/// L̂ (m), nominal distance from the axis to the link centre of mass.
pub const LHAT: Param<f64> = Param::new("Lhat", 1.0).at_least(0.0);
/// ĝ (m/s²), nominal gravity.
pub const GHAT: Param<f64> = Param::new("ghat", 9.8).at_least(0.0);
/// M̂ (kg), nominal link mass (the plant's mean mass M0).
pub const MHAT: Param<f64> = Param::new("Mhat", 0.2687).at_least(0.0);
/// k̂ (N·m/rad), nominal stiffness: the paper's k(0) = 28 against a true 31.
pub const KHAT: Param<f64> = Param::new("khat", 28.0).above(0.0);
/// Ω (rad), half-width of the EFM's sector; sin(Ω)/Ω must stay positive.
pub const OMEGA_SECTOR: Param<f64> = Param::new("Omega", 2.85)
    .above(0.0)
    .below(PI)
    .because(": sin(x)/x must stay positive on the sector");
/// Torque limit (N·m), applied symmetrically.
pub const U_MAX: Param<f64> = Param::new("uMax", 10.0).above(0.0);
/// Start the reference model at the measured state instead of on the trajectory.
pub const REFERENCE_FROM_PLANT: Param<bool> = Param::new("referenceFromPlant", false);

/// Estimator, as the item of the FMU's `Estimator` enumeration: 1 = ESO, 2 = differences,
/// 3 = encoders (the default).
pub const ESTIMATOR: Param<i32> = Param::new("estimator", 3);
/// ESO bandwidth ωo (rad/s).
pub const ESO_BANDWIDTH: Param<f64> = Param::new("esoBandwidth", 150.0).above(0.0).at_most(600.0);
/// Upper stiffness bound k_b (N·m/rad) of the ESO's input gain.
pub const ESO_STIFFNESS: Param<f64> = Param::new("esoStiffness", 40.0).above(0.0);
/// Subtract the ESO's disturbance estimate from the torque.
pub const DISTURBANCE_COMPENSATION: Param<bool> = Param::new("disturbanceCompensation", false);

/// Design sample period h (s): the observers are discretised at it.
pub const CONTROL_PERIOD: Param<f64> = Param::new("controlPeriod", 1e-3).above(0.0).at_most(2e-3);

/// Bandwidth (rad/s) of the encoder estimator's two joint-side observers.
pub const OBSERVER_BANDWIDTH: Param<f64> = Param::new("observerBandwidth", 105.0)
    .above(0.0)
    .at_most(600.0);
/// Standard deviation (rad/s) of the tachometer noise per sample (0 = exact).
pub const TACHOMETER_NOISE: Param<f64> = Param::new("tachometerNoise", 1e-2).at_least(0.0);
/// Standard deviation (rad) of the angle measurements: a 16-bit encoder's quantisation.
pub const ANGLE_NOISE: Param<f64> = Param::new("angleNoise", 2.77e-5).above(0.0);
/// Lower physical bound (N·m/rad) of the identified stiffness.
pub const K_MIN: Param<f64> = Param::new("kMin", 5.0).above(0.0);
/// Upper physical bound (N·m/rad) of the identified stiffness.
pub const K_MAX: Param<f64> = Param::new("kMax", 120.0).above(0.0);
/// Bandwidth λ (rad/s) of the identifier's regressor filter.
pub const IDENTIFICATION_BANDWIDTH: Param<f64> = Param::new("identificationBandwidth", 20.0)
    .above(0.0)
    .at_most(200.0);
/// Forgetting time constant (s) of the stiffness identifier.
pub const IDENTIFICATION_MEMORY: Param<f64> = Param::new("identificationMemory", 2.0).above(0.0);
/// Time (s) over which the reference blends from the measured angle into the trajectory.
pub const STARTUP_TIME: Param<f64> = Param::new("startupTime", 1.0).at_least(0.0);
/// Distance of the reference from rest at the hanging position (rad; velocity counted per 1 s,
/// acceleration per 1 s²) below which the fast link-side lumped terms fade out of the torque
/// (0 = never).
pub const STANDSTILL_BAND: Param<f64> = Param::new("standstillBand", 0.005).at_least(0.0);
/// Fuse the tachometers into the observers of the encoder estimator.
pub const USE_TACHOMETERS: Param<bool> = Param::new("useTachometers", false);
/// Identify the stiffness online (encoder estimator, adaptive).
pub const IDENTIFY_STIFFNESS: Param<bool> = Param::new("identifyStiffness", true);
/// Identify the link and rotor inertias online in the spring band (with identifyStiffness).
pub const IDENTIFY_INERTIAS: Param<bool> = Param::new("identifyInertias", true);
/// Identify the motor's Coulomb friction with the stiffness, and compensate it.
pub const IDENTIFY_FRICTION: Param<bool> = Param::new("identifyFriction", true);
/// Upper physical bound (N·m) of the identified Coulomb motor friction.
pub const TAU_COULOMB_MAX: Param<f64> = Param::new("tauCoulombMax", 0.2).above(0.0);
/// Velocity scale (rad/s) of the controller's smooth Coulomb model tanh(q̇2/coulombVelocityHat).
pub const COULOMB_VELOCITY_HAT: Param<f64> = Param::new("coulombVelocityHat", 0.01).above(0.0);
/// Lower physical bound (kg·m²) of the identified link inertia (half the paper's 0.03).
pub const I_MIN: Param<f64> = Param::new("IMin", 0.015).above(0.0);
/// Upper physical bound (kg·m²) of the identified link inertia (twice the paper's 0.03).
pub const I_MAX: Param<f64> = Param::new("IMax", 0.06).above(0.0);
/// Lower physical bound (kg·m²) of the identified rotor inertia (half the paper's 0.004).
pub const J_MIN: Param<f64> = Param::new("JMin", 0.002).above(0.0);
/// Upper physical bound (kg·m²) of the identified rotor inertia (twice the paper's 0.004).
pub const J_MAX: Param<f64> = Param::new("JMax", 0.008).above(0.0);
