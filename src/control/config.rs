//! Controller parameters, their defaults and their validation. Defaults and ranges come from the
//! FMU's variable declarations (`crate::models::declarations`), so each is written once; the
//! messages name the parameter by its FMU variable name so the FMI layer can pass them on.

use crate::fmi::declaration::Decl;
use crate::models::declarations::{
    CONTROLLER_PARAMETERS as P, ESTIMATOR_PARAMETERS as E, ROBUST_PARAMETERS as R,
    SAMPLE_PERIOD as S,
};

/// Which Takagi–Sugeno rule base approximates the gravity term sin(x1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FuzzyModel {
    /// Exact fuzzy model (sector nonlinearity, 2 rules), Eq. 33–36 corrected as docs/formulation.md D6.
    Efm,
    /// Linearised fuzzy model (3 rules at −π, 0, π), Eq. 38 as docs/formulation.md D7.
    Lfm,
}

/// How the controller obtains the link-side coordinates z3 = q̈1, z4 = q⃛1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    /// Extended-state observer fed by the measured link angle (robust to sensor noise).
    Eso,
    /// Backward differences of the sampled link velocity (the original formulation; exact
    /// sensors only).
    Differences,
    /// Observers on both sides of the joint, fed by both encoders (the deflection q2 − q1 is
    /// measured) and, when declared, the tachometers; the stiffness is identified online.
    Encoders,
}

impl Estimator {
    /// The estimator of the FMU's `estimator` enumeration item (1 = ESO, 2 = differences).
    pub fn from_item(item: i32) -> Option<Estimator> {
        match item {
            1 => Some(Estimator::Eso),
            2 => Some(Estimator::Differences),
            3 => Some(Estimator::Encoders),
            _ => None,
        }
    }
}

/// The designer's nominal arm: the only plant knowledge the controller has (docs/formulation.md D9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalPlant {
    /// Î, link inertia (kg·m²).
    pub link_inertia: f64,
    /// Ĵ, rotor inertia (kg·m²).
    pub rotor_inertia: f64,
    /// L̂, distance from the axis to the link centre of mass (m).
    pub length: f64,
    /// ĝ, gravitational acceleration (m/s²).
    pub gravity: f64,
    /// M̂, link mass (kg).
    pub mass: f64,
    /// k̂, joint stiffness (N·m/rad).
    pub stiffness: f64,
}

impl Default for NominalPlant {
    /// The paper's nominal values: k̂ = 28 against a true k = 31, M̂ = M0.
    fn default() -> Self {
        Self {
            link_inertia: P.ihat.real_start(),
            rotor_inertia: P.jhat.real_start(),
            length: P.lhat.real_start(),
            gravity: P.ghat.real_start(),
            mass: P.mhat.real_start(),
            stiffness: P.khat.real_start(),
        }
    }
}

impl NominalPlant {
    /// Nominal input gain b̂ = k̂/(ÎĴ) of the link-side Brunovsky form, q⁗1 = a·z + b·u.
    pub fn input_gain(&self) -> f64 {
        self.stiffness / (self.link_inertia * self.rotor_inertia)
    }

    /// Nominal gravity stiffness M̂ĝL̂/Î (rad/s²), multiplied by the rule slope g_j in each rule.
    pub fn gravity_rate(&self) -> f64 {
        self.mass * self.gravity * self.length / self.link_inertia
    }
}

/// Everything that parameterises a [`Controller`](super::Controller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Rule base (EFM or LFM).
    pub fuzzy_model: FuzzyModel,
    /// Adapt the gains; false gives the fixed-gain PDC baseline through the same code path.
    pub adaptive: bool,
    /// ω0 (rad/s), bandwidth of the reference model; 1 is the paper's Eq. 39.
    pub omega0: f64,
    /// γ̄, normalised adaptation gain; the applied gain is γ = γ̄·ω0⁵/b̂.
    pub gamma_bar: f64,
    /// σ (1/s), leakage of the gains toward their initial values (σ-modification).
    pub sigma: f64,
    /// Divide the gradient by 1 + zᵀΓ_φz + γ_r r².
    pub normalized: bool,
    /// Diagonal of Q1 in A_1ᵀP1 + P1A_1 = −Q1 (the ω0 = 1 reference model).
    pub q1_diag: [f64; 4],
    /// Nominal plant used for the initial (matching) gains.
    pub nominal: NominalPlant,
    /// Ω (rad), half-width of the sector on which the EFM is exact.
    pub omega_sector: f64,
    /// Torque limit (N·m), applied symmetrically.
    pub u_max: f64,
    /// Source of z3, z4.
    pub estimator: Estimator,
    /// ESO bandwidth ωo (rad/s).
    pub eso_bandwidth: f64,
    /// Stiffness bound k_b (N·m/rad) of the ESO input gain b0 = k_b/(ÎĴ): the upper end of the
    /// expected stiffness, since b0 must not underestimate the true input gain.
    pub eso_stiffness: f64,
    /// Subtract the ESO's lumped-disturbance estimate f̂/b0 from the torque.
    pub disturbance_compensation: bool,
    /// Design sample period h (s): the ESO is discretised at it.
    pub sample_period: f64,
    /// Start the reference model at the measured [x1, x2, 0, 0] (e(0) = 0) instead of on the
    /// trajectory.
    pub reference_from_plant: bool,
    /// Bandwidth (rad/s) of the encoder estimator's two side observers.
    pub observer_bandwidth: f64,
    /// Encoder estimator: fuse the tachometers (with `tachometer_noise`) into the observers.
    pub use_tachometers: bool,
    /// Standard deviation (rad/s) of the tachometer noise per sample; 0 = exact.
    pub tachometer_noise: f64,
    /// Standard deviation (rad) of the angle measurements (encoder quantisation).
    pub angle_noise: f64,
    /// Identify the stiffness online (encoder estimator; only when `adaptive`).
    pub identify_stiffness: bool,
    /// Physical bounds of the stiffness (N·m/rad): the projection interval of k̂.
    pub k_min: f64,
    pub k_max: f64,
    /// Bandwidth λ (rad/s) of the identifier's regressor filter λ²/(s + λ)².
    pub identification_bandwidth: f64,
    /// Forgetting time constant (s) of the identifier.
    pub identification_memory: f64,
    /// Time (s) over which the reference starts from the measured link angle and blends into
    /// the trajectory (0 = start on the trajectory).
    pub startup_time: f64,
}

impl Default for ControllerConfig {
    /// The default design of docs/formulation.md (ESO, ω0 = 40, normalised law).
    fn default() -> Self {
        Self {
            fuzzy_model: FuzzyModel::from_item(P.fuzzy_model.int_start())
                .unwrap_or(FuzzyModel::Efm),
            adaptive: P.adaptive.bool_start(),
            omega0: P.omega0.real_start(),
            gamma_bar: P.gamma_bar.real_start(),
            sigma: P.sigma.real_start(),
            normalized: P.normalized.bool_start(),
            q1_diag: P.q1.map(|d| d.real_start()),
            nominal: NominalPlant::default(),
            omega_sector: P.omega_sector.real_start(),
            u_max: P.u_max.real_start(),
            estimator: Estimator::from_item(E.kind.int_start()).unwrap_or(Estimator::Eso),
            eso_bandwidth: E.bandwidth.real_start(),
            eso_stiffness: E.stiffness.real_start(),
            disturbance_compensation: E.compensation.bool_start(),
            sample_period: S.period.real_start(),
            reference_from_plant: P.reference_from_plant.bool_start(),
            observer_bandwidth: R.bandwidth.real_start(),
            use_tachometers: R.use_tachometers.bool_start(),
            tachometer_noise: R.tachometer_noise.real_start(),
            angle_noise: R.angle_noise.real_start(),
            identify_stiffness: R.identify.bool_start(),
            k_min: R.k_min.real_start(),
            k_max: R.k_max.real_start(),
            identification_bandwidth: R.id_bandwidth.real_start(),
            identification_memory: R.id_memory.real_start(),
            startup_time: R.startup_time.real_start(),
        }
    }
}

impl ControllerConfig {
    /// Refuse parameters the design cannot use: each value against its declared range. Each
    /// message starts with the FMU parameter name.
    pub fn validate(&self) -> Result<(), String> {
        let (n, q) = (&self.nominal, &self.q1_diag);
        Decl::check_all(&[
            (P.omega0, self.omega0),
            (P.gamma_bar, self.gamma_bar),
            (P.sigma, self.sigma),
            (P.omega_sector, self.omega_sector),
            (P.u_max, self.u_max),
            (P.ihat, n.link_inertia),
            (P.jhat, n.rotor_inertia),
            (P.lhat, n.length),
            (P.ghat, n.gravity),
            (P.mhat, n.mass),
            (P.khat, n.stiffness),
            (P.q1[0], q[0]),
            (P.q1[1], q[1]),
            (P.q1[2], q[2]),
            (P.q1[3], q[3]),
            (E.bandwidth, self.eso_bandwidth),
            (E.stiffness, self.eso_stiffness),
            (S.period, self.sample_period),
            (R.bandwidth, self.observer_bandwidth),
            (R.tachometer_noise, self.tachometer_noise),
            (R.angle_noise, self.angle_noise),
            (R.k_min, self.k_min),
            (R.k_max, self.k_max),
            (R.id_bandwidth, self.identification_bandwidth),
            (R.id_memory, self.identification_memory),
            (R.startup_time, self.startup_time),
        ])?;
        if self.k_min >= self.k_max {
            return Err(format!(
                "kMin = {} must be below kMax = {}: they bound the identified stiffness",
                self.k_min, self.k_max
            ));
        }
        self.check_sampling()
    }

    /// The sample period the design tolerates: slower sampling loses the arm silently, so it is
    /// refused here with both numbers in the message.
    fn check_sampling(&self) -> Result<(), String> {
        let h = self.sample_period;
        let limit = self.max_sample_period();
        if h <= limit * (1.0 + 1e-9) {
            return Ok(());
        }
        let rule = match self.estimator {
            Estimator::Eso | Estimator::Encoders => format!(
                "omega0 h <= {MAX_OMEGA0_PERIOD_ESO}, esoBandwidth h <= {MAX_BANDWIDTH_PERIOD_ESO}"
            ),
            Estimator::Differences => format!("omega0 h <= {MAX_OMEGA0_PERIOD_DIFFERENCES}"),
        };
        Err(format!(
            "controlPeriod = {h} s is longer than this design tolerates ({limit} s: {rule}); sample faster or slow the design down"
        ))
    }

    /// Longest sample period the design tolerates.
    pub fn max_sample_period(&self) -> f64 {
        match self.estimator {
            Estimator::Eso | Estimator::Encoders => (MAX_OMEGA0_PERIOD_ESO / self.omega0)
                .min(MAX_BANDWIDTH_PERIOD_ESO / self.eso_bandwidth),
            Estimator::Differences => MAX_OMEGA0_PERIOD_DIFFERENCES / self.omega0,
        }
    }
}

/// Largest ω0·h and ωo·h at which the sampled design was measured to track this arm (16-bit
/// angles with tachometer noise, nominal plant; docs/formulation.md §8); beyond them the loop
/// saturates or diverges.
pub const MAX_OMEGA0_PERIOD_ESO: f64 = 0.08;
pub const MAX_BANDWIDTH_PERIOD_ESO: f64 = 0.6;
pub const MAX_OMEGA0_PERIOD_DIFFERENCES: f64 = 0.05;

impl FuzzyModel {
    /// The rule base of the FMU's `fuzzyModel` enumeration item (1 = EFM, 2 = LFM).
    pub fn from_item(item: i32) -> Option<FuzzyModel> {
        match item {
            1 => Some(FuzzyModel::Efm),
            2 => Some(FuzzyModel::Lfm),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(ControllerConfig::default().validate(), Ok(()));
    }

    #[test]
    fn sample_period_beyond_the_design_is_refused_with_both_numbers() {
        let base = ControllerConfig::default();
        assert_eq!(base.max_sample_period(), 2e-3);
        let slow = ControllerConfig {
            sample_period: 2e-3,
            omega0: 50.0,
            ..base
        };
        let err = slow.validate().expect_err("omega0 h = 0.1");
        assert!(err.starts_with("controlPeriod = 0.002 s"), "{err}");
        assert!(err.contains("0.0016"), "{err}");
        let original = ControllerConfig {
            estimator: Estimator::Differences,
            omega0: 20.0,
            sample_period: 2e-3,
            ..base
        };
        assert_eq!(original.validate(), Ok(()));
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let base = ControllerConfig::default();
        let cases: [(ControllerConfig, &str); 9] = [
            (
                ControllerConfig {
                    omega0: 0.0,
                    ..base
                },
                "omega0",
            ),
            (
                ControllerConfig {
                    gamma_bar: -1.0,
                    ..base
                },
                "gammaBar",
            ),
            (
                ControllerConfig {
                    sigma: -0.1,
                    ..base
                },
                "sigma",
            ),
            (
                ControllerConfig {
                    q1_diag: [1.0, 1.0, 0.0, 1.0],
                    ..base
                },
                "Q1[3]",
            ),
            (
                ControllerConfig {
                    omega_sector: 3.2,
                    ..base
                },
                "Omega",
            ),
            (ControllerConfig { u_max: 0.0, ..base }, "uMax"),
            (
                ControllerConfig {
                    omega0: f64::NAN,
                    ..base
                },
                "omega0",
            ),
            (
                ControllerConfig {
                    nominal: NominalPlant {
                        stiffness: -1.0,
                        ..base.nominal
                    },
                    ..base
                },
                "khat",
            ),
            (
                ControllerConfig {
                    nominal: NominalPlant {
                        rotor_inertia: f64::INFINITY,
                        ..base.nominal
                    },
                    ..base
                },
                "Jhat",
            ),
        ];
        for (cfg, name) in cases {
            let err = cfg.validate().expect_err(name);
            assert!(err.starts_with(name), "{err} should name {name}");
        }
    }
}

#[cfg(test)]
mod robust_tests {
    use super::*;
    use crate::control::Controller;

    #[test]
    fn crossed_stiffness_bounds_name_both() {
        let cfg = ControllerConfig {
            k_min: 50.0,
            k_max: 40.0,
            ..Default::default()
        };
        let err = cfg.validate().expect_err("kMin > kMax");
        assert!(err.contains("kMin") && err.contains("kMax"), "{err}");
    }

    #[test]
    fn an_unsampleable_nominal_mode_names_every_parameter_in_it() {
        let cfg = ControllerConfig {
            nominal: NominalPlant {
                length: 1e9,
                ..Default::default()
            },
            ..Default::default()
        };
        let err = Controller::new(cfg).expect_err("Lhat = 1e9");
        for name in ["Ihat", "Jhat", "khat", "Mhat", "ghat", "Lhat"] {
            assert!(err.contains(name), "{err} should name {name}");
        }
    }
}
