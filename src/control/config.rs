//! Controller parameters, their defaults and their validation. Defaults and ranges are the
//! constants of [`super::defaults`], each written once (the FMU declarations publish the same
//! constants); the messages name the parameter by its FMU variable name so the FMI layer can pass
//! them on.

use super::defaults as d;
use crate::param::Param;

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
            link_inertia: d::IHAT.default,
            rotor_inertia: d::JHAT.default,
            length: d::LHAT.default,
            gravity: d::GHAT.default,
            mass: d::MHAT.default,
            stiffness: d::KHAT.default,
        }
    }
}

impl NominalPlant {
    /// Nominal input gain b̂ = k̂/(ÎĴ) of the link-side Brunovsky form, q⁗1 = a·z + b·u.
    pub fn input_gain(&self) -> f64 {
        self.stiffness / (self.link_inertia * self.rotor_inertia)
    }

    /// Nominal spring mode √(k̂/Î + k̂/Ĵ) of the arm held at zero gravity (rad/s).
    pub fn spring_mode(&self) -> f64 {
        (self.stiffness / self.link_inertia + self.stiffness / self.rotor_inertia).sqrt()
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
    /// Upper end of that interval.
    pub k_max: f64,
    /// Bandwidth λ (rad/s) of the identifier's regressor filter λ²/(s + λ)².
    pub identification_bandwidth: f64,
    /// Forgetting time constant (s) of the identifier.
    pub identification_memory: f64,
    /// Identify the link and rotor inertias in the spring band (with `identify_stiffness`).
    pub identify_inertias: bool,
    /// Lower physical bound of the link inertia (kg·m²): its estimate is projected onto
    /// [i_min, i_max].
    pub i_min: f64,
    /// Upper physical bound of the link inertia (kg·m²).
    pub i_max: f64,
    /// Lower physical bound of the rotor inertia (kg·m²).
    pub j_min: f64,
    /// Upper physical bound of the rotor inertia (kg·m²).
    pub j_max: f64,
    /// Time (s) over which the reference starts from the measured link angle and blends into
    /// the trajectory (0 = start on the trajectory).
    pub startup_time: f64,
    /// Distance of the reference from rest at the hanging position below which the fast
    /// link-side lumped terms fade out of the torque (0 = never; docs/formulation.md §7h).
    pub standstill_band: f64,
    /// Identify the motor's Coulomb friction with k, and compensate it.
    pub identify_friction: bool,
    /// Upper bound of the identified Coulomb motor friction (N·m).
    pub tau_coulomb_max: f64,
    /// Velocity scale (rad/s) of the controller's Coulomb model tanh(q̇2/v̂c).
    pub coulomb_velocity_hat: f64,
}

impl Default for ControllerConfig {
    /// The default design of docs/formulation.md (ESO, ω0 = 40, normalised law).
    fn default() -> Self {
        Self {
            fuzzy_model: FuzzyModel::from_item(d::FUZZY_MODEL.default).unwrap_or(FuzzyModel::Efm),
            adaptive: d::ADAPTIVE.default,
            omega0: d::OMEGA0.default,
            gamma_bar: d::GAMMA_BAR.default,
            sigma: d::SIGMA.default,
            normalized: d::NORMALIZED.default,
            q1_diag: d::Q1.map(|p| p.default),
            nominal: NominalPlant::default(),
            omega_sector: d::OMEGA_SECTOR.default,
            u_max: d::U_MAX.default,
            estimator: Estimator::from_item(d::ESTIMATOR.default).unwrap_or(Estimator::Eso),
            eso_bandwidth: d::ESO_BANDWIDTH.default,
            eso_stiffness: d::ESO_STIFFNESS.default,
            disturbance_compensation: d::DISTURBANCE_COMPENSATION.default,
            sample_period: d::CONTROL_PERIOD.default,
            reference_from_plant: d::REFERENCE_FROM_PLANT.default,
            observer_bandwidth: d::OBSERVER_BANDWIDTH.default,
            use_tachometers: d::USE_TACHOMETERS.default,
            tachometer_noise: d::TACHOMETER_NOISE.default,
            angle_noise: d::ANGLE_NOISE.default,
            identify_stiffness: d::IDENTIFY_STIFFNESS.default,
            k_min: d::K_MIN.default,
            k_max: d::K_MAX.default,
            identification_bandwidth: d::IDENTIFICATION_BANDWIDTH.default,
            identification_memory: d::IDENTIFICATION_MEMORY.default,
            identify_inertias: d::IDENTIFY_INERTIAS.default,
            i_min: d::I_MIN.default,
            i_max: d::I_MAX.default,
            j_min: d::J_MIN.default,
            j_max: d::J_MAX.default,
            identify_friction: d::IDENTIFY_FRICTION.default,
            tau_coulomb_max: d::TAU_COULOMB_MAX.default,
            coulomb_velocity_hat: d::COULOMB_VELOCITY_HAT.default,
            startup_time: d::STARTUP_TIME.default,
            standstill_band: d::STANDSTILL_BAND.default,
        }
    }
}

impl ControllerConfig {
    /// Refuse parameters the design cannot use: each value against its declared range. Each
    /// message starts with the FMU parameter name.
    pub fn validate(&self) -> Result<(), String> {
        let (n, q) = (&self.nominal, &self.q1_diag);
        Param::check_all(&[
            (d::OMEGA0, self.omega0),
            (d::GAMMA_BAR, self.gamma_bar),
            (d::SIGMA, self.sigma),
            (d::OMEGA_SECTOR, self.omega_sector),
            (d::U_MAX, self.u_max),
            (d::IHAT, n.link_inertia),
            (d::JHAT, n.rotor_inertia),
            (d::LHAT, n.length),
            (d::GHAT, n.gravity),
            (d::MHAT, n.mass),
            (d::KHAT, n.stiffness),
            (d::Q1[0], q[0]),
            (d::Q1[1], q[1]),
            (d::Q1[2], q[2]),
            (d::Q1[3], q[3]),
            (d::ESO_BANDWIDTH, self.eso_bandwidth),
            (d::ESO_STIFFNESS, self.eso_stiffness),
            (d::CONTROL_PERIOD, self.sample_period),
            (d::OBSERVER_BANDWIDTH, self.observer_bandwidth),
            (d::TACHOMETER_NOISE, self.tachometer_noise),
            (d::ANGLE_NOISE, self.angle_noise),
            (d::K_MIN, self.k_min),
            (d::K_MAX, self.k_max),
            (d::IDENTIFICATION_BANDWIDTH, self.identification_bandwidth),
            (d::IDENTIFICATION_MEMORY, self.identification_memory),
            (d::STARTUP_TIME, self.startup_time),
            (d::STANDSTILL_BAND, self.standstill_band),
            (d::I_MIN, self.i_min),
            (d::I_MAX, self.i_max),
            (d::J_MIN, self.j_min),
            (d::J_MAX, self.j_max),
            (d::TAU_COULOMB_MAX, self.tau_coulomb_max),
            (d::COULOMB_VELOCITY_HAT, self.coulomb_velocity_hat),
        ])?;
        for (lo, hi, what) in [
            (
                self.k_min,
                self.k_max,
                "kMin = {lo} must be below kMax = {hi}: they bound the identified stiffness",
            ),
            (
                self.i_min,
                self.i_max,
                "IMin = {lo} must be below IMax = {hi}: they bound the identified link inertia",
            ),
            (
                self.j_min,
                self.j_max,
                "JMin = {lo} must be below JMax = {hi}: they bound the identified rotor inertia",
            ),
        ] {
            if lo >= hi {
                return Err(what
                    .replace("{lo}", &lo.to_string())
                    .replace("{hi}", &hi.to_string()));
            }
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
/// Largest ωo·h of the observers (estimators 1 and 3).
pub const MAX_BANDWIDTH_PERIOD_ESO: f64 = 0.6;
/// Largest ω0·h with the backward differences (estimator 2).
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
