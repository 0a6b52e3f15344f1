//! Dynamics of the flexible-joint arm. State x = [q1, q̇1, q2, q̇2] (link angle and velocity, motor
//! angle and velocity); the link mass varies in time as M(t) = M0 + Mamp·sin(Mfreq·t).
//! Defaults and ranges are the constants of [`super::defaults`] (the FMU declarations publish
//! the same constants).

use super::defaults as d;
use crate::param::Param;

/// Largest friction rate (1/s) accepted: the RK4 path then needs sub-steps of at least 0.5 µs.
pub const MAX_FRICTION_RATE: f64 = 1e5;

/// Physical parameters of the arm. Units: kg·m², m, m/s², N·m/rad, kg, rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlexibleJointParams {
    /// Link inertia I.
    pub link_inertia: f64,
    /// Rotor inertia J.
    pub rotor_inertia: f64,
    /// Distance L from the joint axis to the link centre of mass.
    pub length: f64,
    /// Gravitational acceleration g.
    pub gravity: f64,
    /// Joint stiffness k.
    pub stiffness: f64,
    /// Mean link mass M0.
    pub mass_mean: f64,
    /// Amplitude of the link-mass variation.
    pub mass_amplitude: f64,
    /// Angular frequency of the link-mass variation.
    pub mass_frequency: f64,
    /// Viscous friction on the link b1 (N·m·s/rad).
    pub link_damping: f64,
    /// Viscous friction on the motor b2 (N·m·s/rad).
    pub motor_damping: f64,
    /// Smooth Coulomb friction on the motor τc (N·m): −τc·tanh(q̇2/vc).
    pub coulomb_torque: f64,
    /// Velocity scale vc of the smooth Coulomb friction (rad/s).
    pub coulomb_velocity: f64,
}

impl Default for FlexibleJointParams {
    /// The paper's Eq. (42) with the time-varying mass of Section 4.
    fn default() -> Self {
        Self {
            link_inertia: d::LINK_INERTIA.default,
            rotor_inertia: d::ROTOR_INERTIA.default,
            length: d::LENGTH.default,
            gravity: d::GRAVITY.default,
            stiffness: d::STIFFNESS.default,
            mass_mean: d::MASS_MEAN.default,
            mass_amplitude: d::MASS_AMPLITUDE.default,
            mass_frequency: d::MASS_FREQUENCY.default,
            link_damping: d::LINK_DAMPING.default,
            motor_damping: d::MOTOR_DAMPING.default,
            coulomb_torque: d::COULOMB_TORQUE.default,
            coulomb_velocity: d::COULOMB_VELOCITY.default,
        }
    }
}

impl FlexibleJointParams {
    /// Refuse parameters for which Eq. (27) is meaningless (division by a non-positive inertia,
    /// negative stiffness or mass) or not a number: each against its declared range, then the
    /// one condition that couples two parameters.
    pub fn validate(&self) -> Result<(), String> {
        Param::check_all(&[
            (d::LINK_INERTIA, self.link_inertia),
            (d::ROTOR_INERTIA, self.rotor_inertia),
            (d::LENGTH, self.length),
            (d::GRAVITY, self.gravity),
            (d::STIFFNESS, self.stiffness),
            (d::MASS_MEAN, self.mass_mean),
            (d::MASS_AMPLITUDE, self.mass_amplitude),
            (d::MASS_FREQUENCY, self.mass_frequency),
            (d::LINK_DAMPING, self.link_damping),
            (d::MOTOR_DAMPING, self.motor_damping),
            (d::COULOMB_TORQUE, self.coulomb_torque),
            (d::COULOMB_VELOCITY, self.coulomb_velocity),
        ])?;
        if self.friction_rate() > MAX_FRICTION_RATE {
            return Err(format!(
                "bLink = {}, I = {}, bMotor = {}, tauCoulomb = {}, coulombVelocity = {}, J = {} make the friction act at {:.3e} 1/s, faster than {MAX_FRICTION_RATE:e} 1/s the integrator accepts",
                self.link_damping, self.link_inertia, self.motor_damping, self.coulomb_torque,
                self.coulomb_velocity, self.rotor_inertia, self.friction_rate()
            ));
        }
        if self.mass_amplitude.abs() > self.mass_mean {
            return Err(format!(
                "|Mamp| = {} exceeds M0 = {}: the link mass would become negative",
                self.mass_amplitude.abs(),
                self.mass_mean
            ));
        }
        Ok(())
    }

    /// Link mass at time t.
    #[inline]
    pub fn mass(&self, t: f64) -> f64 {
        self.mass_mean + self.mass_amplitude * (self.mass_frequency * t).sin()
    }

    /// Right-hand side of Eq. (27) with torque u.
    #[inline]
    pub fn derivatives(&self, t: f64, x: &[f64; 4], u: f64) -> [f64; 4] {
        self.derivatives_with_mass(self.mass(t), x, u)
    }

    /// Right-hand side of Eq. (27) for a given current link mass (the integrator evaluates
    /// M(t) itself, more cheaply than one `sin` per stage).
    #[inline]
    pub fn derivatives_with_mass(&self, mass: f64, x: &[f64; 4], u: f64) -> [f64; 4] {
        let gravity_torque = mass * self.gravity * self.length * x[0].sin();
        let spring_torque = self.stiffness * (x[0] - x[2]);
        if !self.has_friction() {
            return [
                x[1],
                (-gravity_torque - spring_torque) / self.link_inertia,
                x[3],
                (spring_torque + u) / self.rotor_inertia,
            ];
        }
        let link_friction = self.link_damping * x[1];
        let motor_friction =
            self.motor_damping * x[3] + self.coulomb_torque * (x[3] / self.coulomb_velocity).tanh();
        [
            x[1],
            (-gravity_torque - spring_torque - link_friction) / self.link_inertia,
            x[3],
            (spring_torque + u - motor_friction) / self.rotor_inertia,
        ]
    }

    /// Fastest rate (1/s) the friction adds to the velocity equations: b1/I, (b2 + τc/vc)/J.
    #[inline]
    pub fn friction_rate(&self) -> f64 {
        let motor =
            (self.motor_damping + self.coulomb_torque / self.coulomb_velocity) / self.rotor_inertia;
        (self.link_damping / self.link_inertia).max(motor)
    }

    /// Whether any friction parameter is non-zero (the frictionless arm keeps its exact-flow
    /// integrator and its results bit for bit).
    #[inline]
    pub fn has_friction(&self) -> bool {
        self.link_damping != 0.0 || self.motor_damping != 0.0 || self.coulomb_torque != 0.0
    }

    /// Total mechanical energy (link and rotor kinetic, spring, gravity with zero at the hanging
    /// position). Conserved when the mass is constant and u = 0.
    pub fn energy(&self, t: f64, x: &[f64; 4]) -> f64 {
        let twist = x[0] - x[2];
        0.5 * self.link_inertia * x[1] * x[1]
            + 0.5 * self.rotor_inertia * x[3] * x[3]
            + 0.5 * self.stiffness * twist * twist
            + self.mass(t) * self.gravity * self.length * (1.0 - x[0].cos())
    }

    /// Motor angle that makes the arm rest at link angle q: the spring holds gravity (docs/formulation.md D10).
    pub fn rest_motor_angle(&self, q: f64) -> f64 {
        q + self.mass_mean * self.gravity * self.length * q.sin() / self.stiffness
    }
}
