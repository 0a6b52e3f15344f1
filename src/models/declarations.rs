//! Every variable of every FMU, declared once: name, value reference, causality, variability,
//! type, unit, description, start value and range. Masters and users' models connect to these
//! names and value references: add variables, never rename or renumber them
//! (`tests/data/value_references.tsv` holds them, `tests/interface_contract.rs` checks it).
//! The names, defaults and ranges of the domain's parameters come from `control::defaults` and
//! `plant::defaults` (each number written once, there); the rest is written here. Dependency-free
//! (only `crate::fmi` and those two files): `build.rs` includes this file to write the XML.
//!
//! Value references are relative to their block; each model places its blocks at the bases
//! written in its `declare_model!`. A new variable in a block takes the next free value
//! reference of the block *in every model that places it* (the interface check refuses a
//! collision at build time).

use crate::control::defaults as ctl;
use crate::fmi::declaration::{BoolVar, Decl, IntVar, RealVar};
use crate::fmi::vocabulary::{EnumType, UnitDef};
use crate::plant::defaults as arm;
use crate::{declare_block, declare_model};

const PI: f64 = std::f64::consts::PI;

/// Every unit our FMUs use, with SI base-unit exponents [kg, m, s, rad].
pub const UNITS: &[UnitDef] = &[
    UnitDef::new("rad", [0, 0, 0, 1]),
    UnitDef::new("rad/s", [0, 0, -1, 1]),
    UnitDef::new("rad/s2", [0, 0, -2, 1]),
    UnitDef::new("rad/s3", [0, 0, -3, 1]),
    UnitDef::new("rad/s4", [0, 0, -4, 1]),
    UnitDef::new("N.m", [1, 2, -2, 0]),
    UnitDef::new("N.m/rad", [1, 2, -2, -1]),
    UnitDef::new("N.m.s/rad", [1, 2, -1, -1]),
    UnitDef::new("kg", [1, 0, 0, 0]),
    UnitDef::new("kg.m2", [1, 2, 0, 0]),
    UnitDef::new("m", [0, 1, 0, 0]),
    UnitDef::new("m/s2", [0, 1, -2, 0]),
    UnitDef::new("s", [0, 0, 1, 0]),
    UnitDef::new("1/s", [0, 0, -1, 0]),
    UnitDef::electrical("V", [1, 2, -3, -1, 0]),
    UnitDef::electrical("A", [0, 0, 0, 1, 0]),
    UnitDef::electrical("A/s", [0, 0, -1, 1, 0]),
    UnitDef::electrical("Ohm", [1, 2, -3, -2, 0]),
    UnitDef::electrical("H", [1, 2, -2, -2, 0]),
    UnitDef::electrical("N.m/A", [1, 2, -2, -1, 0]),
];

/// The rule bases of `fuzzyModel`.
pub const FUZZY_MODEL: EnumType = EnumType {
    name: "FuzzyModel",
    items: &[
        (
            "EFM",
            "exact sector model, 2 rules (sin x1 = (mu1 + mu2 alpha) x1 on |x1| <= Omega)",
        ),
        ("LFM", "linearization model, 3 rules at x1 = -pi, 0, pi"),
    ],
};

/// The desired trajectories of the closed loop's `trajectory`.
pub const TRAJECTORY: EnumType = EnumType {
    name: "Trajectory",
    items: &[
        (
            "regulation",
            "qd = 0: regulate the link to 0 from the initial state",
        ),
        ("sine", "qd = qdAmp sin(qdFreq t)"),
        (
            "smoothStep",
            "C4-smooth rise from 0 to qdAmp over qdRiseTime, then hold",
        ),
    ],
};

/// The velocity measurements of `velocitySensor`.
pub const VELOCITY_SENSOR: EnumType = EnumType {
    name: "VelocitySensor",
    items: &[
        (
            "tachometer",
            "true velocity plus white Gaussian noise of standard deviation velocityNoise",
        ),
        (
            "encoderDifference",
            "backward difference of the measured angles over the sample period",
        ),
    ],
};

/// The link-side estimators of `estimator`.
pub const ESTIMATOR: EnumType = EnumType {
    name: "Estimator",
    items: &[
        (
            "ESO",
            "extended-state observer fed by the measured link angle (robust to sensor noise)",
        ),
        (
            "differences",
            "backward differences of the measured link velocity (exact sensors only)",
        ),
        (
            "encoders",
            "observers on both sides of the joint fed by both encoders (and the tachometers when useTachometers), stiffness identified online, lumped terms compensated",
        ),
    ],
};

/// Number of gain rows exposed (the LFM's 3 rules; with EFM row 3 stays 0).
pub const GAIN_ROWS: usize = 3;

declare_block! {
    /// The plant's physical parameters (tunable).
    pub struct PlantPhysicsVars, PlantPhysicsDecls = PLANT_PHYSICS {
        i: RealVar = [Decl::real_param(arm::LINK_INERTIA, 0).tunable().unit("kg.m2")
            .doc("link inertia about the joint axis")],
        j: RealVar = [Decl::real_param(arm::ROTOR_INERTIA, 1).tunable().unit("kg.m2")
            .doc("rotor inertia")],
        l: RealVar = [Decl::real_param(arm::LENGTH, 2).tunable().unit("m")
            .doc("distance from the joint axis to the link centre of mass")],
        g: RealVar = [Decl::real_param(arm::GRAVITY, 3).tunable().unit("m/s2")
            .doc("gravitational acceleration")],
        k: RealVar = [Decl::real_param(arm::STIFFNESS, 4).tunable().unit("N.m/rad")
            .doc("true joint stiffness")],
        m0: RealVar = [Decl::real_param(arm::MASS_MEAN, 5).tunable().unit("kg")
            .doc("mean link mass")],
        mamp: RealVar = [Decl::real_param(arm::MASS_AMPLITUDE, 6).tunable().unit("kg")
            .doc("amplitude of the link-mass variation M(t) = M0 + Mamp sin(Mfreq t)")],
        mfreq: RealVar = [Decl::real_param(arm::MASS_FREQUENCY, 7).tunable().unit("rad/s")
            .doc("angular frequency of the link-mass variation")],
    }
}

/// Default initial motor angle: the arm at rest at q = pi/6, the spring holding gravity with
/// the default M0, g, L, k (docs/formulation.md D10): pi/6 + M0 g L sin(pi/6) / k.
const X3_AT_REST: f64 = {
    use arm::{GRAVITY, LENGTH, MASS_MEAN, STIFFNESS};
    PI / 6.0 + MASS_MEAN.default * GRAVITY.default * LENGTH.default * 0.5 / STIFFNESS.default
};

declare_block! {
    /// The plant's initial state and integration step.
    pub struct PlantStartVars, PlantStartDecls = PLANT_START {
        x0: [RealVar; 4] as [Decl; 4] = [
            Decl::parameter("x0[1]", 0, PI / 6.0).unit("rad").doc("initial link angle"),
            Decl::parameter("x0[2]", 1, 0.0).unit("rad/s").doc("initial link velocity"),
            Decl::parameter("x0[3]", 2, X3_AT_REST).unit("rad")
                .doc("initial motor angle (default: the spring holds gravity at x0[1] = pi/6)"),
            Decl::parameter("x0[4]", 3, 0.0).unit("rad/s").doc("initial motor velocity"),
        ],
        max_internal_step: RealVar = [Decl::parameter("maxInternalStep", 4, 1e-3).unit("s")
            .above(0.0)
            .doc("longest RK4 step; each communication step is split into equal steps no longer than this")],
    }
}

declare_block! {
    /// The plant's measured outputs.
    pub struct PlantOutputVars, PlantOutputDecls = PLANT_OUTPUTS {
        x: [RealVar; 4] as [Decl; 4] = [
            Decl::output("x[1]", 0).unit("rad").doc("link angle q1"),
            Decl::output("x[2]", 1).unit("rad/s").doc("link velocity"),
            Decl::output("x[3]", 2).unit("rad").doc("motor angle q2"),
            Decl::output("x[4]", 3).unit("rad/s").doc("motor velocity"),
        ],
        m: RealVar = [Decl::output("M", 4).unit("kg").doc("current link mass M(t)")],
    }
}

declare_block! {
    /// The plant's state derivatives (Model Exchange), with the torque and M(t) of that instant.
    pub struct PlantDerivativeVars, PlantDerivativeDecls = PLANT_DERIVATIVES {
        der_x: [RealVar; 4] as [Decl; 4] = [
            Decl::derivative("der(x[1])", 0, "x[1]").unit("rad/s").doc("derivative of the link angle"),
            Decl::derivative("der(x[2])", 1, "x[2]").unit("rad/s2").doc("link acceleration"),
            Decl::derivative("der(x[3])", 2, "x[3]").unit("rad/s").doc("derivative of the motor angle"),
            Decl::derivative("der(x[4])", 3, "x[4]").unit("rad/s2").doc("motor acceleration"),
        ],
    }
}

declare_block! {
    /// The plant FMU's torque input.
    pub struct PlantInputVars, PlantInputDecls = PLANT_INPUTS {
        u: RealVar = [Decl::input("u", 0, 0.0).unit("N.m")
            .doc("motor torque, held constant over the communication step")],
    }
}

declare_block! {
    /// Every controller parameter.
    pub struct ControllerParameterVars, ControllerParameterDecls = CONTROLLER_PARAMETERS {
        fuzzy_model: IntVar = [Decl::enum_param(ctl::FUZZY_MODEL, 0, &FUZZY_MODEL)
            .doc("TS rule base: 1 = EFM (exact sector, 2 rules), 2 = LFM (linearization, 3 rules)")],
        adaptive: BoolVar = [Decl::bool_param(ctl::ADAPTIVE, 0).tunable()
            .doc("adapt the PDC gains online; false = fixed nominal-gain PDC baseline")],
        omega0: RealVar = [Decl::real_param(ctl::OMEGA0, 0).unit("rad/s")
            .doc("reference-model speed: characteristic polynomial s^4 + 5w s^3 + 10w^2 s^2 + 10w^3 s + 4w^4 (w = 1 is the paper's Eq. 39)")],
        gamma_bar: RealVar = [Decl::real_param(ctl::GAMMA_BAR, 1).tunable()
            .doc("normalised adaptation gain; the law uses gamma = gammaBar omega0^5 / bhat")],
        sigma: RealVar = [Decl::real_param(ctl::SIGMA, 2).tunable().unit("1/s")
            .doc("sigma-modification rate pulling the gains toward their initial values")],
        normalized: BoolVar = [Decl::bool_param(ctl::NORMALIZED, 1).tunable()
            .doc("divide the adaptive law by 1 + z'Gphi z + gr r^2 (normalised gradient)")],
        q1: [RealVar; 4] as [Decl; 4] = [
            Decl::real_param(ctl::Q1[0], 3)
                .doc("Q1 diagonal entry 1 of the Lyapunov equation A1'P1 + P1A1 = -Q1 (omega0 = 1 model)"),
            Decl::real_param(ctl::Q1[1], 4).doc("Q1 diagonal entry 2"),
            Decl::real_param(ctl::Q1[2], 5).doc("Q1 diagonal entry 3"),
            Decl::real_param(ctl::Q1[3], 6).doc("Q1 diagonal entry 4"),
        ],
        ihat: RealVar = [Decl::real_param(ctl::IHAT, 7).unit("kg.m2")
            .doc("nominal link inertia for the initial gains")],
        jhat: RealVar = [Decl::real_param(ctl::JHAT, 8).unit("kg.m2")
            .doc("nominal rotor inertia for the initial gains")],
        lhat: RealVar = [Decl::real_param(ctl::LHAT, 9).unit("m")
            .doc("nominal centre-of-mass distance for the initial gains")],
        ghat: RealVar = [Decl::real_param(ctl::GHAT, 10).unit("m/s2")
            .doc("nominal gravity for the initial gains")],
        mhat: RealVar = [Decl::real_param(ctl::MHAT, 11).unit("kg")
            .doc("nominal link mass for the initial gains")],
        khat: RealVar = [Decl::real_param(ctl::KHAT, 12).unit("N.m/rad")
            .doc("nominal joint stiffness for the initial gains (the paper's k(0) = 28)")],
        omega_sector: RealVar = [Decl::real_param(ctl::OMEGA_SECTOR, 13).unit("rad")
            .doc("EFM sector half-width: alpha = sin(Omega)/Omega, must lie in (0, pi)")],
        u_max: RealVar = [Decl::real_param(ctl::U_MAX, 14).tunable().unit("N.m")
            .doc("torque limit: u is clamped to [-uMax, uMax]")],
        reference_from_plant: BoolVar = [Decl::bool_param(ctl::REFERENCE_FROM_PLANT, 2)
            .doc("start the reference model at the measured [x1, x2, 0, 0] instead of at [qd, qd_d1, qd_d2, qd_d3], so e(0) = 0 and the reference model itself carries the arm to qd")],
    }
}

declare_block! {
    /// The controller's measured-state and trajectory inputs.
    pub struct ControllerInputVars, ControllerInputDecls = CONTROLLER_INPUTS {
        x: [RealVar; 4] as [Decl; 4] = [
            Decl::input("x[1]", 0, 0.0).unit("rad").doc("measured link angle"),
            Decl::input("x[2]", 1, 0.0).unit("rad/s").doc("measured link velocity"),
            Decl::input("x[3]", 2, 0.0).unit("rad").doc("measured motor angle"),
            Decl::input("x[4]", 3, 0.0).unit("rad/s").doc("measured motor velocity"),
        ],
        qd: [RealVar; 5] as [Decl; 5] = [
            Decl::input("qd", 4, 0.0).unit("rad").doc("desired link angle"),
            Decl::input("qd_d1", 5, 0.0).unit("rad/s").doc("first derivative of qd (0 if unknown)"),
            Decl::input("qd_d2", 6, 0.0).unit("rad/s2").doc("second derivative of qd (0 if unknown)"),
            Decl::input("qd_d3", 7, 0.0).unit("rad/s3").doc("third derivative of qd (0 if unknown)"),
            Decl::input("qd_d4", 8, 0.0).unit("rad/s4").doc("fourth derivative of qd (0 if unknown)"),
        ],
    }
}

declare_block! {
    /// The controller's outputs.
    pub struct ControllerOutputVars, ControllerOutputDecls = CONTROLLER_OUTPUTS {
        u: RealVar = [Decl::output("u", 0).unit("N.m")
            .doc("motor torque to apply over the step that follows the sample")],
        xm: [RealVar; 4] as [Decl; 4] = [
            Decl::output("xm[1]", 1).unit("rad").doc("reference-model link angle"),
            Decl::output("xm[2]", 2).unit("rad/s").doc("reference-model link velocity"),
            Decl::output("xm[3]", 3).unit("rad/s2").doc("reference-model link acceleration"),
            Decl::output("xm[4]", 4).unit("rad/s3").doc("reference-model link jerk"),
        ],
        e1: RealVar = [Decl::output("e1", 5).unit("rad")
            .doc("tracking error x1 - xm1 at the last sample")],
        v: RealVar = [Decl::output("V", 6)
            .doc("tracking part e'Pe of the Lyapunov function at the last sample")],
        k: [[RealVar; 4]; GAIN_ROWS] = [Decl::output("K", 7).matrix(GAIN_ROWS as u32, 4)
            .doc("feedback gain of rule {1} on link-side coordinate z{2} (u = -sum m_j K_j z + ...)")],
        lg: [RealVar; GAIN_ROWS] = [Decl::output("Lg", 19).vector(GAIN_ROWS as u32)
            .doc("feed-forward gain of rule {1} on r")],
    }
}

declare_block! {
    /// The closed loop's desired-trajectory output.
    pub struct TrajectoryOutputVars, TrajectoryOutputDecls = TRAJECTORY_OUTPUTS {
        qd: RealVar = [Decl::output("qd", 0).unit("rad").doc("desired link angle")],
    }
}

declare_block! {
    /// Trajectory-generator parameters of the closed-loop FMU.
    pub struct TrajectoryVars, TrajectoryDecls = TRAJECTORY_PARAMETERS {
        kind: IntVar = [Decl::enumeration("trajectory", 0, &TRAJECTORY, 2)
            .doc("desired trajectory: 1 = regulation to 0, 2 = sine, 3 = smooth step")],
        amp: RealVar = [Decl::parameter("qdAmp", 0, 0.5).unit("rad")
            .doc("amplitude of the sine, or height of the smooth step")],
        freq: RealVar = [Decl::parameter("qdFreq", 1, 1.0).unit("rad/s")
            .doc("angular frequency of the sine")],
        rise_time: RealVar = [Decl::parameter("qdRiseTime", 2, 2.0).unit("s").above(0.0)
            .doc("duration of the smooth step's rise")],
        control_period: RealVar = [Decl::real_param(ctl::CONTROL_PERIOD, 3).unit("s")
            .doc("fixed sample period of the internal controller, whatever the communication step")],
    }
}

declare_block! {
    /// The plant's sensor model (defaults: exact sensors).
    pub struct SensorVars, SensorDecls = SENSOR_PARAMETERS {
        link_counts: IntVar = [Decl::int_param(arm::LINK_COUNTS, 0)
            .doc("link encoder counts per revolution: the measured link angle is rounded to 2 pi / counts (0 = exact)")],
        motor_counts: IntVar = [Decl::int_param(arm::MOTOR_COUNTS, 1)
            .doc("motor encoder counts per revolution: the measured motor angle is rounded to 2 pi / counts (0 = exact)")],
        velocity: IntVar = [Decl::enum_param(arm::VELOCITY_SENSOR, 2, &VELOCITY_SENSOR)
            .doc("measured velocities: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles")],
        seed: IntVar = [Decl::int_param(arm::NOISE_SEED, 3)
            .doc("seed of the sensor-noise generator (same seed, same noise)")],
        noise: RealVar = [Decl::real_param(arm::VELOCITY_NOISE, 0).unit("rad/s")
            .doc("standard deviation of the tachometer noise on both velocities, per sample")],
    }
}

declare_block! {
    /// What the sensors report.
    pub struct SensorOutputVars, SensorOutputDecls = SENSOR_OUTPUTS {
        y: [RealVar; 4] as [Decl; 4] = [
            Decl::output("y[1]", 0).unit("rad").doc("measured link angle"),
            Decl::output("y[2]", 1).unit("rad/s").doc("measured link velocity"),
            Decl::output("y[3]", 2).unit("rad").doc("measured motor angle"),
            Decl::output("y[4]", 3).unit("rad/s").doc("measured motor velocity"),
        ],
    }
}

declare_block! {
    /// The controller's estimator of the link-side coordinates and its design.
    pub struct EstimatorVars, EstimatorDecls = ESTIMATOR_PARAMETERS {
        kind: IntVar = [Decl::enum_param(ctl::ESTIMATOR, 0, &ESTIMATOR)
            .doc("source of the link acceleration and jerk: 1 = extended-state observer on the measured link angle, 2 = backward differences of the measured link velocity, 3 = observers on both encoders with the stiffness identified online (default)")],
        bandwidth: RealVar = [Decl::real_param(ctl::ESO_BANDWIDTH, 0).unit("rad/s")
            .doc("ESO bandwidth: its error poles sit near this value (faster tracks the disturbance better and passes more encoder noise)")],
        stiffness: RealVar = [Decl::real_param(ctl::ESO_STIFFNESS, 1).unit("N.m/rad")
            .doc("upper bound of the true joint stiffness; the ESO input gain is esoStiffness/(Ihat Jhat) and must not underestimate the true one")],
        compensation: BoolVar = [Decl::bool_param(ctl::DISTURBANCE_COMPENSATION, 0).tunable()
            .doc("subtract the ESO's lumped-disturbance estimate fHat/b0 from the torque")],
    }
}

declare_block! {
    /// Friction of the arm (defaults 0: the frictionless arm of the paper).
    pub struct PlantFrictionVars, PlantFrictionDecls = PLANT_FRICTION {
        link_damping: RealVar = [Decl::real_param(arm::LINK_DAMPING, 0).tunable().unit("N.m.s/rad")
            .doc("viscous friction on the link: torque -bLink x2")],
        motor_damping: RealVar = [Decl::real_param(arm::MOTOR_DAMPING, 1).tunable().unit("N.m.s/rad")
            .doc("viscous friction on the motor: torque -bMotor x4")],
        coulomb: RealVar = [Decl::real_param(arm::COULOMB_TORQUE, 2).tunable().unit("N.m")
            .doc("Coulomb friction on the motor, smooth: torque -tauCoulomb tanh(x4 / coulombVelocity)")],
        coulomb_velocity: RealVar = [Decl::real_param(arm::COULOMB_VELOCITY, 3).tunable().unit("rad/s")
            .doc("velocity scale of the smooth Coulomb friction (the tanh reaches 76 % of tauCoulomb at this speed)")],
    }
}

declare_block! {
    /// The encoder estimator and the stiffness identifier (estimator = 3).
    pub struct RobustVars, RobustDecls = ROBUST_PARAMETERS {
        bandwidth: RealVar = [Decl::real_param(ctl::OBSERVER_BANDWIDTH, 0).unit("rad/s")
            .doc("bandwidth of the two joint-side observers of estimator 3: faster follows the lumped terms better and passes more encoder noise into the torque")],
        tachometer_noise: RealVar = [Decl::real_param(ctl::TACHOMETER_NOISE, 1).unit("rad/s")
            .doc("standard deviation of the tachometer noise per sample, used when useTachometers (0 = exact)")],
        angle_noise: RealVar = [Decl::real_param(ctl::ANGLE_NOISE, 2).unit("rad")
            .doc("standard deviation of the angle measurements (2.77e-5 rad: the quantisation of a 16-bit encoder); only its ratio to tachometerNoise matters")],
        k_min: RealVar = [Decl::real_param(ctl::K_MIN, 3).unit("N.m/rad")
            .doc("lower physical bound of the joint stiffness: the identified kEstimate stays in [kMin, kMax]")],
        k_max: RealVar = [Decl::real_param(ctl::K_MAX, 4).unit("N.m/rad")
            .doc("upper physical bound of the joint stiffness")],
        id_bandwidth: RealVar = [Decl::real_param(ctl::IDENTIFICATION_BANDWIDTH, 5).unit("rad/s")
            .doc("bandwidth of the identifier's regressor filter lambda^2/(s + lambda)^2")],
        id_memory: RealVar = [Decl::real_param(ctl::IDENTIFICATION_MEMORY, 6).unit("s")
            .doc("forgetting time constant of the stiffness identifier (recursive least squares)")],
        startup_time: RealVar = [Decl::real_param(ctl::STARTUP_TIME, 7).unit("s")
            .doc("the reference starts at the measured link angle and blends into qd along a smooth step over this time (0 = start on qd)")],
        use_tachometers: BoolVar = [Decl::bool_param(ctl::USE_TACHOMETERS, 0)
            .doc("fuse the measured velocities x[2], x[4] into the observers with tachometerNoise (default: not trusted, velocities from the encoders)")],
        identify: BoolVar = [Decl::bool_param(ctl::IDENTIFY_STIFFNESS, 1)
            .doc("identify the joint stiffness online from the motor side (with adaptive; estimator 3)")],
    }
}

declare_block! {
    /// The spring-band identification of the inertias (estimator 3): bounds and estimates.
    pub struct InertiaIdVars, InertiaIdDecls = INERTIA_IDENTIFICATION {
        i_min: RealVar = [Decl::real_param(ctl::I_MIN, 0).unit("kg.m2")
            .doc("lower physical bound of the link inertia: the identified IEstimate stays in [IMin, IMax]")],
        i_max: RealVar = [Decl::real_param(ctl::I_MAX, 1).unit("kg.m2")
            .doc("upper physical bound of the link inertia")],
        j_min: RealVar = [Decl::real_param(ctl::J_MIN, 2).unit("kg.m2")
            .doc("lower physical bound of the rotor inertia: the identified JEstimate stays in [JMin, JMax]")],
        j_max: RealVar = [Decl::real_param(ctl::J_MAX, 3).unit("kg.m2")
            .doc("upper physical bound of the rotor inertia")],
        i_estimate: RealVar = [Decl::output("IEstimate", 4).unit("kg.m2")
            .doc("identified link inertia (Ihat until identified, and with estimators 1, 2 or identifyInertias false)")],
        j_estimate: RealVar = [Decl::output("JEstimate", 5).unit("kg.m2")
            .doc("identified rotor inertia (Jhat until identified, and with estimators 1, 2 or identifyInertias false)")],
        identify: BoolVar = [Decl::bool_param(ctl::IDENTIFY_INERTIAS, 0)
            .doc("identify the link and rotor inertias online in the band of the spring mode (with identifyStiffness, adaptive; estimator 3)")],
    }
}

declare_block! {
    /// The motor's Coulomb friction, identified with the stiffness (estimator 3): bound, model and
    /// estimate.
    pub struct FrictionIdVars, FrictionIdDecls = FRICTION_IDENTIFICATION {
        tc_max: RealVar = [Decl::real_param(ctl::TAU_COULOMB_MAX, 0).unit("N.m")
            .doc("upper physical bound of the motor's Coulomb friction: the identified tauCoulombEstimate stays in [0, tauCoulombMax]")],
        velocity: RealVar = [Decl::real_param(ctl::COULOMB_VELOCITY_HAT, 1).unit("rad/s")
            .doc("velocity scale of the controller's Coulomb model tauCoulombEstimate tanh(motor velocity / coulombVelocityHat)")],
        tc_estimate: RealVar = [Decl::output("tauCoulombEstimate", 2).unit("N.m")
            .doc("identified Coulomb friction of the motor, compensated in the torque (0 until identified, and with estimators 1, 2, identifyFriction false or adaptive false)")],
        identify: BoolVar = [Decl::bool_param(ctl::IDENTIFY_FRICTION, 0)
            .doc("identify the motor's Coulomb friction with the stiffness and compensate it (with identifyStiffness, adaptive; estimator 3)")],
    }
}

declare_block! {
    /// Standstill at the hanging position (estimator 3): where the fast link-side lumped terms
    /// leave the torque, and their weight.
    pub struct StandstillVars, StandstillDecls = STANDSTILL {
        band: RealVar = [Decl::real_param(ctl::STANDSTILL_BAND, 0).unit("rad")
            .doc("below this distance of the reference from rest at the hanging position (abs(qd) + abs(qd_d1)*1 s + abs(qd_d2)*1 s2, or the same of the reference model, whichever is larger) the fast link-side lumped terms fade linearly out of the torque, leaving their slow part: at rest there they carry only the encoders' rounding, which otherwise keeps the arm in a cycle of one to two counts (0 = never)")],
        weight: RealVar = [Decl::output("lumpedWeight", 1)
            .doc("weight of the fast link-side lumped terms in the torque: 1 while the reference moves or rests away from the hanging position, 0 at rest there (always 1 with estimators 1, 2 or standstillBand 0)")],
    }
}

declare_block! {
    /// What the controller identified.
    pub struct IdentificationOutputVars, IdentificationOutputDecls = IDENTIFICATION_OUTPUTS {
        k_estimate: RealVar = [Decl::output("kEstimate", 0).unit("N.m/rad")
            .doc("identified joint stiffness (khat until identified; khat with estimators 1, 2)")],
    }
}

declare_block! {
    /// What the estimator sees.
    pub struct EstimatorOutputVars, EstimatorOutputDecls = ESTIMATOR_OUTPUTS {
        z: [RealVar; 4] as [Decl; 4] = [
            Decl::output("zHat[1]", 0).unit("rad").doc("link angle used by the law (the measured one)"),
            Decl::output("zHat[2]", 1).unit("rad/s").doc("estimated link velocity"),
            Decl::output("zHat[3]", 2).unit("rad/s2").doc("estimated link acceleration"),
            Decl::output("zHat[4]", 3).unit("rad/s3").doc("estimated link jerk"),
        ],
        f: RealVar = [Decl::output("fHat", 4).unit("rad/s4")
            .doc("ESO estimate of the lumped disturbance in the link jerk's derivative (0 with differences)")],
    }
}

declare_block! {
    /// The controller FMU's sample period.
    pub struct SamplePeriodVars, SamplePeriodDecls = SAMPLE_PERIOD {
        period: RealVar = [Decl::real_param(ctl::CONTROL_PERIOD, 0).unit("s")
            .sample_period()
            .doc("sample period the controller is designed for; a communication step longer than it is refused, shorter steps hold the torque between samples")],
    }
}

declare_block! {
    /// The closed loop's run metrics, accumulated at every controller sample (definitions:
    /// src/models/run_metrics.rs), and the start of their late window.
    pub struct RunMetricVars, RunMetricDecls = RUN_METRICS {
        late_from: RealVar = [Decl::parameter("lateFrom", 0, 5.0).unit("s").at_least(0.0)
            .doc("start of the late window of rmsErrorLate")],
        rms: RealVar = [Decl::output("rmsError", 1).unit("rad")
            .doc("RMS of x[1] - qd over the controller samples t0, t0 + controlPeriod, ... the plant has reached")],
        rms_late: RealVar = [Decl::output("rmsErrorLate", 2).unit("rad")
            .doc("RMS of x[1] - qd over the controller samples at or after lateFrom (0 before the first)")],
        max_abs: RealVar = [Decl::output("maxAbsError", 3).unit("rad")
            .doc("max abs(x[1] - qd) over the controller samples")],
        peak_u: RealVar = [Decl::output("peakTorque", 4).unit("N.m")
            .doc("max abs(u) over the initial torque and the torque of every controller sample")],
        du_std: RealVar = [Decl::output("torqueChangeStd", 5).unit("N.m")
            .doc("population standard deviation of the per-sample torque change u(t_n) - u(t_n-1), from the initial torque on (0 before the first sample)")],
    }
}

declare_model! {
    /// Value references of the plant FMU.
    pub struct FlexibleJointVars = FLEXIBLE_JOINT("FlexibleJoint", UNITS, 5.0,
        "Single-link flexible-joint arm, Eq. (27), with time-varying link mass; torque held over each communication step, RK4") {
        u: PlantInputVars = at(0, 0, 0),
        out: PlantOutputVars = at(1, 0, 0),
        physics: PlantPhysicsVars = at(6, 0, 0),
        start: PlantStartVars = at(14, 0, 0),
        sensors: SensorVars = at(19, 0, 0),
        measured: SensorOutputVars = at(20, 0, 0),
        der: PlantDerivativeVars = at(24, 0, 0),
        friction: PlantFrictionVars = at(28, 0, 0),
    }
}

declare_model! {
    /// Value references of the controller FMU.
    pub struct TsFuzzyMracVars = TS_FUZZY_MRAC("TsFuzzyMrac", UNITS, 10.0,
        "Adaptive Takagi-Sugeno fuzzy model-reference controller (PDC with Lyapunov-based gain adaptation) for a flexible-joint arm; sampled-data at controlPeriod: one sample per period, longer steps refused, shorter steps hold the torque") {
        inp: ControllerInputVars = at(0, 0, 0),
        out: ControllerOutputVars = at(9, 0, 0),
        par: ControllerParameterVars = at(31, 0, 0),
        estimator: EstimatorVars = at(46, 1, 3),
        estimate: EstimatorOutputVars = at(48, 0, 0),
        sampling: SamplePeriodVars = at(53, 0, 0),
        robust: RobustVars = at(54, 0, 4),
        identified: IdentificationOutputVars = at(62, 0, 0),
        inertias: InertiaIdVars = at(63, 0, 6),
        friction_id: FrictionIdVars = at(69, 0, 7),
        standstill: StandstillVars = at(72, 0, 0),
    }
}

declare_model! {
    /// Value references of the closed-loop FMU.
    pub struct ClosedLoopVars = FLEXIBLE_JOINT_MRAC("FlexibleJointMrac", UNITS, 30.0,
        "Closed loop: flexible-joint arm + adaptive TS-fuzzy MRAC + trajectory generator; the controller runs at controlPeriod whatever the communication step") {
        plant_out: PlantOutputVars = at(0, 0, 0),
        controller_out: ControllerOutputVars = at(5, 0, 0),
        qd: TrajectoryOutputVars = at(27, 0, 0),
        physics: PlantPhysicsVars = at(28, 0, 0),
        start: PlantStartVars = at(36, 0, 0),
        controller: ControllerParameterVars = at(41, 0, 0),
        trajectory: TrajectoryVars = at(56, 1, 0),
        estimator: EstimatorVars = at(60, 2, 3),
        estimate: EstimatorOutputVars = at(62, 0, 0),
        sensors: SensorVars = at(67, 3, 0),
        measured: SensorOutputVars = at(68, 0, 0),
        metrics: RunMetricVars = at(72, 0, 0),
        friction: PlantFrictionVars = at(78, 0, 0),
        robust: RobustVars = at(82, 0, 4),
        identified: IdentificationOutputVars = at(90, 0, 0),
        inertias: InertiaIdVars = at(91, 0, 6),
        friction_id: FrictionIdVars = at(97, 0, 7),
        standstill: StandstillVars = at(100, 0, 0),
    }
}

declare_block! {
    /// The pendulum's physical parameters (tunable), shared by `Pendulum` and `MotorPendulum`.
    pub struct PendulumPhysicsVars, PendulumPhysicsDecls = PENDULUM_PHYSICS {
        j: RealVar = [Decl::real_param(arm::PENDULUM_INERTIA, 0).tunable().unit("kg.m2")
            .doc("inertia about the axis (of the pendulum with the motor's rotor)")],
        b: RealVar = [Decl::real_param(arm::PENDULUM_DAMPING, 1).tunable().unit("N.m.s/rad")
            .doc("viscous friction at the axis: torque -b x[2]")],
        m: RealVar = [Decl::real_param(arm::PENDULUM_MASS, 2).tunable().unit("kg")
            .doc("pendulum mass")],
        g: RealVar = [Decl::real_param(arm::PENDULUM_GRAVITY, 3).tunable().unit("m/s2")
            .doc("gravitational acceleration")],
        l: RealVar = [Decl::real_param(arm::PENDULUM_LENGTH, 4).tunable().unit("m")
            .doc("distance from the axis to the centre of mass: gravity torque -m g l sin x[1]")],
    }
}

declare_block! {
    /// The motor's electrical parameters (tunable).
    pub struct MotorVars, MotorDecls = MOTOR_PARAMETERS {
        ra: RealVar = [Decl::real_param(arm::ARMATURE_RESISTANCE, 0).tunable().unit("Ohm")
            .doc("armature resistance")],
        la: RealVar = [Decl::real_param(arm::ARMATURE_INDUCTANCE, 1).tunable().unit("H")
            .doc("armature inductance (the electrical pole is Ra/La)")],
        kt: RealVar = [Decl::real_param(arm::TORQUE_CONSTANT, 2).tunable().unit("N.m/A")
            .doc("torque constant, equal to the back-EMF constant (V.s/rad): torque Kt x[3], back EMF Kt x[2]")],
    }
}

declare_block! {
    /// The pendulum's torque input.
    pub struct PendulumInputVars, PendulumInputDecls = PENDULUM_INPUTS {
        u: RealVar = [Decl::input("u", 0, 0.0).unit("N.m")
            .doc("torque on the pendulum's axis, held constant over the communication step")],
    }
}

declare_block! {
    /// The motor-driven pendulum's voltage input.
    pub struct MotorPendulumInputVars, MotorPendulumInputDecls = MOTOR_PENDULUM_INPUTS {
        v: RealVar = [Decl::input("v", 0, 0.0).unit("V")
            .doc("armature voltage, held constant over the communication step")],
    }
}

declare_block! {
    /// The pendulum's state outputs.
    pub struct PendulumOutputVars, PendulumOutputDecls = PENDULUM_OUTPUTS {
        x: [RealVar; 2] as [Decl; 2] = [
            Decl::output("x[1]", 0).unit("rad").doc("pendulum angle q from the hanging position"),
            Decl::output("x[2]", 1).unit("rad/s").doc("pendulum velocity"),
        ],
    }
}

declare_block! {
    /// The motor-driven pendulum's state outputs.
    pub struct MotorPendulumOutputVars, MotorPendulumOutputDecls = MOTOR_PENDULUM_OUTPUTS {
        x: [RealVar; 3] as [Decl; 3] = [
            Decl::output("x[1]", 0).unit("rad").doc("pendulum angle q from the hanging position"),
            Decl::output("x[2]", 1).unit("rad/s").doc("pendulum velocity"),
            Decl::output("x[3]", 2).unit("A").doc("armature current"),
        ],
    }
}

declare_block! {
    /// The pendulum's state derivatives (Model Exchange).
    pub struct PendulumDerivativeVars, PendulumDerivativeDecls = PENDULUM_DERIVATIVES {
        der_x: [RealVar; 2] as [Decl; 2] = [
            Decl::derivative("der(x[1])", 0, "x[1]").unit("rad/s").doc("derivative of the angle"),
            Decl::derivative("der(x[2])", 1, "x[2]").unit("rad/s2").doc("angular acceleration"),
        ],
    }
}

declare_block! {
    /// The motor-driven pendulum's state derivatives (Model Exchange).
    pub struct MotorPendulumDerivativeVars, MotorPendulumDerivativeDecls = MOTOR_PENDULUM_DERIVATIVES {
        der_x: [RealVar; 3] as [Decl; 3] = [
            Decl::derivative("der(x[1])", 0, "x[1]").unit("rad/s").doc("derivative of the angle"),
            Decl::derivative("der(x[2])", 1, "x[2]").unit("rad/s2").doc("angular acceleration"),
            Decl::derivative("der(x[3])", 2, "x[3]").unit("A/s").doc("derivative of the armature current"),
        ],
    }
}

declare_block! {
    /// The pendulum's initial state and integration step.
    pub struct PendulumStartVars, PendulumStartDecls = PENDULUM_START {
        x0: [RealVar; 2] as [Decl; 2] = [
            Decl::parameter("x0[1]", 0, 0.0).unit("rad").doc("initial angle"),
            Decl::parameter("x0[2]", 1, 0.0).unit("rad/s").doc("initial velocity"),
        ],
        max_internal_step: RealVar = [Decl::parameter("maxInternalStep", 2, 1e-3).unit("s")
            .above(0.0)
            .doc("longest RK4 step; each communication step is split into equal steps no longer than this (and no longer than 0.05 over the fastest rate of the plant)")],
    }
}

declare_block! {
    /// The motor-driven pendulum's initial state and integration step.
    pub struct MotorPendulumStartVars, MotorPendulumStartDecls = MOTOR_PENDULUM_START {
        x0: [RealVar; 3] as [Decl; 3] = [
            Decl::parameter("x0[1]", 0, 0.0).unit("rad").doc("initial angle"),
            Decl::parameter("x0[2]", 1, 0.0).unit("rad/s").doc("initial velocity"),
            Decl::parameter("x0[3]", 2, 0.0).unit("A").doc("initial armature current"),
        ],
        max_internal_step: RealVar = [Decl::parameter("maxInternalStep", 3, 1e-3).unit("s")
            .above(0.0)
            .doc("longest RK4 step; each communication step is split into equal steps no longer than this and no longer than 0.05 over the fastest rate of the plant (the electrical pole Ra/La: 5e-5 s by default)")],
    }
}

declare_block! {
    /// The pendulum's angle encoder and velocity sensor (default: a 16-bit encoder, exact
    /// tachometer).
    pub struct PendulumSensorVars, PendulumSensorDecls = PENDULUM_SENSOR_PARAMETERS {
        counts: IntVar = [Decl::int_param(arm::PENDULUM_COUNTS, 0)
            .doc("encoder counts per revolution: the measured angle y[1] is x[1] rounded to 2 pi / counts (default 65536, 16 bits; 0 = exact)")],
        velocity: IntVar = [Decl::enum_param(arm::VELOCITY_SENSOR, 1, &VELOCITY_SENSOR)
            .doc("measured velocity: 1 = tachometer (true velocity + Gaussian noise velocityNoise), 2 = backward difference of the measured angles")],
        seed: IntVar = [Decl::int_param(arm::NOISE_SEED, 2)
            .doc("seed of the sensor-noise generator (same seed, same noise)")],
        noise: RealVar = [Decl::real_param(arm::VELOCITY_NOISE, 0).unit("rad/s")
            .doc("standard deviation of the tachometer noise, per sample")],
    }
}

declare_block! {
    /// What the pendulum's sensors report.
    pub struct PendulumMeasuredVars, PendulumMeasuredDecls = PENDULUM_MEASURED {
        y: [RealVar; 2] as [Decl; 2] = [
            Decl::output("y[1]", 0).unit("rad").doc("measured angle (encoder)"),
            Decl::output("y[2]", 1).unit("rad/s").doc("measured velocity"),
        ],
    }
}

declare_model! {
    /// Value references of the rigid-pendulum plant FMU.
    pub struct PendulumVars = PENDULUM("Pendulum", UNITS, 5.0,
        "Motor-driven rigid pendulum J x2' = u - b x2 - m g l sin x1 (x1' = x2), with a 16-bit angle encoder; torque held over each communication step, RK4") {
        u: PendulumInputVars = at(0, 0, 0),
        out: PendulumOutputVars = at(1, 0, 0),
        physics: PendulumPhysicsVars = at(3, 0, 0),
        start: PendulumStartVars = at(8, 0, 0),
        sensors: PendulumSensorVars = at(11, 0, 0),
        measured: PendulumMeasuredVars = at(12, 0, 0),
        der: PendulumDerivativeVars = at(14, 0, 0),
    }
}

declare_model! {
    /// Value references of the motor-driven pendulum plant FMU (third order, voltage input).
    pub struct MotorPendulumVars = MOTOR_PENDULUM("MotorPendulum", UNITS, 5.0,
        "Rigid pendulum driven through a DC motor with armature inductance: La x3' = v - Ra x3 - Kt x2, J x2' = Kt x3 - b x2 - m g l sin x1 (x1' = x2), with a 16-bit angle encoder; voltage held over each communication step, RK4") {
        v: MotorPendulumInputVars = at(0, 0, 0),
        out: MotorPendulumOutputVars = at(1, 0, 0),
        physics: PendulumPhysicsVars = at(4, 0, 0),
        motor: MotorVars = at(9, 0, 0),
        start: MotorPendulumStartVars = at(12, 0, 0),
        sensors: PendulumSensorVars = at(16, 0, 0),
        measured: PendulumMeasuredVars = at(17, 0, 0),
        der: MotorPendulumDerivativeVars = at(19, 0, 0),
    }
}

/// Every shipped model, in packaging order.
pub const ALL: &[crate::fmi::declaration::ModelDecl] = &[
    FLEXIBLE_JOINT,
    TS_FUZZY_MRAC,
    FLEXIBLE_JOINT_MRAC,
    PENDULUM,
    MOTOR_PENDULUM,
];
