//! The public interface of every FMU: names, value references, units, defaults, descriptions.
//! Masters and users' models connect to these names: add variables, never rename them.
//! Dependency-free (included by build.rs); the models resolve their value references here.

#![allow(dead_code)]

use super::variables::{BoolVar, EnumType, IntVar, Interface, RealVar};

pub const PI: f64 = std::f64::consts::PI;

/// Default initial motor angle: the arm at rest at q = π/6, the spring holding gravity with the
/// default M0, g, L, k (ERRATA #12): π/6 + M0·g·L·sin(π/6)/k.
pub const X3_AT_REST: f64 = PI / 6.0 + 0.2687 * 9.8 * 1.0 * 0.5 / 31.0;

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

/// Value references of the plant's physical parameters and initial state.
#[derive(Clone, Copy, Debug)]
pub struct PlantParameterVars {
    pub i: RealVar,
    pub j: RealVar,
    pub l: RealVar,
    pub g: RealVar,
    pub k: RealVar,
    pub m0: RealVar,
    pub mamp: RealVar,
    pub mfreq: RealVar,
    pub x0: [RealVar; 4],
    pub max_internal_step: RealVar,
}

pub fn plant_parameters(f: &mut Interface) -> PlantParameterVars {
    let kgm2 = Some("kg.m2");
    PlantParameterVars {
        i: f.tunable_parameter("I", 0.03, kgm2, "link inertia about the joint axis"),
        j: f.tunable_parameter("J", 0.004, kgm2, "rotor inertia"),
        l: f.tunable_parameter("L", 1.0, Some("m"), "distance from the joint axis to the link centre of mass"),
        g: f.tunable_parameter("g", 9.8, Some("m/s2"), "gravitational acceleration"),
        k: f.tunable_parameter("k", 31.0, Some("N.m/rad"), "true joint stiffness"),
        m0: f.tunable_parameter("M0", 0.2687, Some("kg"), "mean link mass"),
        mamp: f.tunable_parameter("Mamp", 0.15, Some("kg"), "amplitude of the link-mass variation M(t) = M0 + Mamp sin(Mfreq t)"),
        mfreq: f.tunable_parameter("Mfreq", 3.0 * PI, Some("rad/s"), "angular frequency of the link-mass variation"),
        x0: [
            f.parameter("x0[1]", PI / 6.0, Some("rad"), "initial link angle"),
            f.parameter("x0[2]", 0.0, Some("rad/s"), "initial link velocity"),
            f.parameter("x0[3]", X3_AT_REST, Some("rad"), "initial motor angle (default: the spring holds gravity at x0[1] = pi/6)"),
            f.parameter("x0[4]", 0.0, Some("rad/s"), "initial motor velocity"),
        ],
        max_internal_step: f.parameter(
            "maxInternalStep",
            1e-4,
            Some("s"),
            "longest RK4 step; each communication step is split into equal steps no longer than this",
        ),
    }
}

/// Value references of the plant's measured outputs.
#[derive(Clone, Copy, Debug)]
pub struct PlantOutputVars {
    pub x: [RealVar; 4],
    pub m: RealVar,
}

pub fn plant_outputs(f: &mut Interface) -> PlantOutputVars {
    PlantOutputVars {
        x: [
            f.output("x[1]", Some("rad"), "link angle q1"),
            f.output("x[2]", Some("rad/s"), "link velocity"),
            f.output("x[3]", Some("rad"), "motor angle q2"),
            f.output("x[4]", Some("rad/s"), "motor velocity"),
        ],
        m: f.output("M", Some("kg"), "current link mass M(t)"),
    }
}

/// Value references of every controller parameter.
#[derive(Clone, Copy, Debug)]
pub struct ControllerParameterVars {
    pub fuzzy_model: IntVar,
    pub adaptive: BoolVar,
    pub omega0: RealVar,
    pub gamma_bar: RealVar,
    pub sigma: RealVar,
    pub normalized: BoolVar,
    pub q1: [RealVar; 4],
    pub ihat: RealVar,
    pub jhat: RealVar,
    pub lhat: RealVar,
    pub ghat: RealVar,
    pub mhat: RealVar,
    pub khat: RealVar,
    pub omega_sector: RealVar,
    pub u_max: RealVar,
    pub reference_from_plant: BoolVar,
}

pub fn controller_parameters(f: &mut Interface) -> ControllerParameterVars {
    let kgm2 = Some("kg.m2");
    ControllerParameterVars {
        fuzzy_model: f.enum_parameter("fuzzyModel", FUZZY_MODEL, 1, "TS rule base: 1 = EFM (exact sector, 2 rules), 2 = LFM (linearization, 3 rules)"),
        adaptive: f.tunable_bool_parameter("adaptive", true, "adapt the PDC gains online; false = fixed nominal-gain PDC baseline"),
        omega0: f.parameter("omega0", 20.0, Some("rad/s"), "reference-model speed: characteristic polynomial s^4 + 5w s^3 + 10w^2 s^2 + 10w^3 s + 4w^4 (w = 1 is the paper's Eq. 39)"),
        gamma_bar: f.tunable_parameter("gammaBar", 100.0, None, "normalised adaptation gain; the law uses gamma = gammaBar omega0^5 / bhat"),
        sigma: f.tunable_parameter("sigma", 0.1, Some("1/s"), "sigma-modification rate pulling the gains toward their initial values"),
        normalized: f.tunable_bool_parameter("normalized", false, "divide the adaptive law by 1 + z'Gphi z + gr r^2 (normalised gradient)"),
        q1: [
            f.parameter("Q1[1]", 1.0, None, "Q1 diagonal entry 1 of the Lyapunov equation A1'P1 + P1A1 = -Q1 (omega0 = 1 model)"),
            f.parameter("Q1[2]", 1.0, None, "Q1 diagonal entry 2"),
            f.parameter("Q1[3]", 1.0, None, "Q1 diagonal entry 3"),
            f.parameter("Q1[4]", 1.0, None, "Q1 diagonal entry 4"),
        ],
        ihat: f.parameter("Ihat", 0.03, kgm2, "nominal link inertia for the initial gains"),
        jhat: f.parameter("Jhat", 0.004, kgm2, "nominal rotor inertia for the initial gains"),
        lhat: f.parameter("Lhat", 1.0, Some("m"), "nominal centre-of-mass distance for the initial gains"),
        ghat: f.parameter("ghat", 9.8, Some("m/s2"), "nominal gravity for the initial gains"),
        mhat: f.parameter("Mhat", 0.2687, Some("kg"), "nominal link mass for the initial gains"),
        khat: f.parameter("khat", 28.0, Some("N.m/rad"), "nominal joint stiffness for the initial gains (the paper's k(0) = 28)"),
        omega_sector: f.parameter("Omega", 2.85, Some("rad"), "EFM sector half-width: alpha = sin(Omega)/Omega, must lie in (0, pi)"),
        u_max: f.tunable_parameter("uMax", 10.0, Some("N.m"), "torque limit: u is clamped to [-uMax, uMax]"),
        reference_from_plant: f.bool_parameter(
            "referenceFromPlant",
            false,
            "start the reference model at the measured [x1, x2, 0, 0] instead of at [qd, qd_d1, qd_d2, qd_d3], so e(0) = 0 and the reference model itself carries the arm to qd",
        ),
    }
}

/// Value references of the controller's measured-state and trajectory inputs.
#[derive(Clone, Copy, Debug)]
pub struct ControllerInputVars {
    pub x: [RealVar; 4],
    pub qd: [RealVar; 5],
}

pub fn controller_inputs(f: &mut Interface) -> ControllerInputVars {
    ControllerInputVars {
        x: [
            f.input("x[1]", 0.0, Some("rad"), "measured link angle"),
            f.input("x[2]", 0.0, Some("rad/s"), "measured link velocity"),
            f.input("x[3]", 0.0, Some("rad"), "measured motor angle"),
            f.input("x[4]", 0.0, Some("rad/s"), "measured motor velocity"),
        ],
        qd: [
            f.input("qd", 0.0, Some("rad"), "desired link angle"),
            f.input(
                "qd_d1",
                0.0,
                Some("rad/s"),
                "first derivative of qd (0 if unknown)",
            ),
            f.input(
                "qd_d2",
                0.0,
                Some("rad/s2"),
                "second derivative of qd (0 if unknown)",
            ),
            f.input(
                "qd_d3",
                0.0,
                Some("rad/s3"),
                "third derivative of qd (0 if unknown)",
            ),
            f.input(
                "qd_d4",
                0.0,
                Some("rad/s4"),
                "fourth derivative of qd (0 if unknown)",
            ),
        ],
    }
}

/// Number of gain rows exposed (the LFM's 3 rules; with EFM row 3 stays 0).
pub const GAIN_ROWS: usize = 3;

/// Value references of the controller's outputs.
#[derive(Clone, Copy, Debug)]
pub struct ControllerOutputVars {
    pub u: RealVar,
    pub xm: [RealVar; 4],
    pub e1: RealVar,
    pub v: RealVar,
    pub k: [[RealVar; 4]; GAIN_ROWS],
    pub lg: [RealVar; GAIN_ROWS],
}

pub fn controller_outputs(f: &mut Interface) -> ControllerOutputVars {
    let u = f.output(
        "u",
        Some("N.m"),
        "motor torque to apply over the step that follows the sample",
    );
    let xm = [
        f.output("xm[1]", Some("rad"), "reference-model link angle"),
        f.output("xm[2]", Some("rad/s"), "reference-model link velocity"),
        f.output("xm[3]", Some("rad/s2"), "reference-model link acceleration"),
        f.output("xm[4]", Some("rad/s3"), "reference-model link jerk"),
    ];
    let e1 = f.output(
        "e1",
        Some("rad"),
        "tracking error x1 - xm1 at the last sample",
    );
    let v = f.output(
        "V",
        None,
        "tracking part e'Pe of the Lyapunov function at the last sample",
    );
    let k = std::array::from_fn(|j| {
        std::array::from_fn(|i| {
            f.output(
                format!("K[{},{}]", j + 1, i + 1),
                None,
                format!("feedback gain of rule {} on link-side coordinate z{} (u = -sum m_j K_j z + ...)", j + 1, i + 1),
            )
        })
    });
    let lg = std::array::from_fn(|j| {
        f.output(
            format!("Lg[{}]", j + 1),
            None,
            format!("feed-forward gain of rule {} on r", j + 1),
        )
    });
    ControllerOutputVars {
        u,
        xm,
        e1,
        v,
        k,
        lg,
    }
}

/// Trajectory-generator parameters of the closed-loop FMU.
#[derive(Clone, Copy, Debug)]
pub struct TrajectoryVars {
    pub kind: IntVar,
    pub amp: RealVar,
    pub freq: RealVar,
    pub rise_time: RealVar,
    pub control_period: RealVar,
}

pub fn trajectory_parameters(f: &mut Interface) -> TrajectoryVars {
    TrajectoryVars {
        kind: f.enum_parameter(
            "trajectory",
            TRAJECTORY,
            2,
            "desired trajectory: 1 = regulation to 0, 2 = sine, 3 = smooth step",
        ),
        amp: f.parameter(
            "qdAmp",
            0.5,
            Some("rad"),
            "amplitude of the sine, or height of the smooth step",
        ),
        freq: f.parameter(
            "qdFreq",
            1.0,
            Some("rad/s"),
            "angular frequency of the sine",
        ),
        rise_time: f.parameter(
            "qdRiseTime",
            2.0,
            Some("s"),
            "duration of the smooth step's rise",
        ),
        control_period: f.parameter(
            "controlPeriod",
            1e-3,
            Some("s"),
            "fixed sample period of the internal controller, whatever the communication step",
        ),
    }
}

pub fn flexible_joint() -> (Interface, PlantParameterVars, RealVar, PlantOutputVars) {
    let mut f = Interface::new(
        "FlexibleJoint",
        "Single-link flexible-joint arm, Eq. (27), with time-varying link mass; torque held over each communication step, RK4",
        5.0,
    );
    let u = f.input(
        "u",
        0.0,
        Some("N.m"),
        "motor torque, held constant over the communication step",
    );
    let out = plant_outputs(&mut f);
    let par = plant_parameters(&mut f);
    (f, par, u, out)
}

pub fn ts_fuzzy_mrac() -> (
    Interface,
    ControllerParameterVars,
    ControllerInputVars,
    ControllerOutputVars,
) {
    let mut f = Interface::new(
        "TsFuzzyMrac",
        "Adaptive Takagi-Sugeno fuzzy model-reference controller (PDC with Lyapunov-based gain adaptation) for a flexible-joint arm; sampled-data, one sample per fmi2DoStep",
        10.0,
    );
    let inp = controller_inputs(&mut f);
    let out = controller_outputs(&mut f);
    let par = controller_parameters(&mut f);
    (f, par, inp, out)
}

/// Value references of the closed-loop FMU.
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoopVars {
    pub plant: PlantParameterVars,
    pub plant_out: PlantOutputVars,
    pub controller: ControllerParameterVars,
    pub controller_out: ControllerOutputVars,
    pub trajectory: TrajectoryVars,
    pub qd: RealVar,
}

pub fn flexible_joint_mrac() -> (Interface, ClosedLoopVars) {
    let mut f = Interface::new(
        "FlexibleJointMrac",
        "Closed loop: flexible-joint arm + adaptive TS-fuzzy MRAC + trajectory generator; the controller runs at controlPeriod whatever the communication step",
        30.0,
    );
    let plant_out = plant_outputs(&mut f);
    let controller_out = controller_outputs(&mut f);
    let qd = f.output("qd", Some("rad"), "desired link angle");
    let plant = plant_parameters(&mut f);
    let controller = controller_parameters(&mut f);
    let trajectory = trajectory_parameters(&mut f);
    (
        f,
        ClosedLoopVars {
            plant,
            plant_out,
            controller,
            controller_out,
            trajectory,
            qd,
        },
    )
}

/// Every model's interface, in packaging order.
pub fn all() -> Vec<Interface> {
    vec![
        flexible_joint().0,
        ts_fuzzy_mrac().0,
        flexible_joint_mrac().0,
    ]
}
