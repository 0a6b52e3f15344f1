//! The single-link flexible-joint arm of the paper, Eq. (27) with docs/formulation.md D1 (k/J in row 4), and the
//! fixed-step integrator that advances it over a communication step with the torque held; the
//! rigid pendulum and the motor-driven pendulum of issue 21 (`pendulum`).

pub mod defaults;
pub mod flexible_joint;
pub mod integrator;
pub mod pendulum;
pub mod sensor;

pub use flexible_joint::FlexibleJointParams;
pub use integrator::{advance, effective_max_step, substep_count};
pub use pendulum::{HeldInputPlant, MotorPendulumParams, PendulumParams};
