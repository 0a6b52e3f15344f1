//! Controller parameters, their defaults and their validation. Defaults and ranges come from the
//! FMU's variable declarations (`crate::models::declarations`), so each is written once; the
//! messages name the parameter by its FMU variable name so the FMI layer can pass them on.

use crate::fmi::declaration::Decl;
use crate::models::declarations::CONTROLLER_PARAMETERS as P;

/// Which Takagi–Sugeno rule base approximates the gravity term sin(x1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FuzzyModel {
    /// Exact fuzzy model (sector nonlinearity, 2 rules), Eq. 33–36 with ERRATA #3–#5.
    Efm,
    /// Linearised fuzzy model (3 rules at −π, 0, π), Eq. 38 with ERRATA #7.
    Lfm,
}

/// The designer's nominal arm: the only plant knowledge the controller has (ERRATA #13).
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
}

impl Default for ControllerConfig {
    /// The tuned working point of ERRATA "A formulation that works".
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
        ])
    }
}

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
