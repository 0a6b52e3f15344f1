//! Adaptive Takagi-Sugeno fuzzy model-reference control of a flexible-joint arm, shipped as
//! FMI 2.0 and FMI 3.0 FMUs. See docs/architecture.md for the architecture.
//!
//! The controller ([`control`]) and the arm ([`plant`]) are plain Rust and know nothing of FMI,
//! so they run as a library too. Here the default controller tracks qd = 0.5 sin t on the true
//! arm (stiffness 31 N·m/rad, time-varying link mass), starting from its nominal k̂ = 28:
//!
//! ```
//! use tsfuzzy_fmu::control::{Controller, ControllerConfig, Trajectory};
//! use tsfuzzy_fmu::plant::{advance, FlexibleJointParams};
//!
//! let arm = FlexibleJointParams::default();
//! let mut controller = Controller::new(ControllerConfig::default())?;
//! let qd = Trajectory::Sine { amp: 0.5, freq: 1.0 };
//! let h = 1e-3; // the controller's design sample period
//! let mut x = [0.0; 4]; // at rest at 0: link angle, velocity, motor angle, velocity
//! let mut worst_late_error: f64 = 0.0;
//! for n in 0..3000 {
//!     let t = n as f64 * h;
//!     let u = controller.step(&x, &qd.sample(t), h).u; // sample, torque for [t, t + h]
//!     x = advance(&arm, t, &x, u, h, h); // the arm under that torque, one RK4 sub-step
//!     if t >= 1.0 {
//!         worst_late_error = worst_late_error.max((x[0] - qd.sample(t + h)[0]).abs());
//!     }
//! }
//! // After the first second the link stays within 1 mrad of the trajectory, and the stiffness
//! // identified online is within 1 % of the arm's true 31 N·m/rad.
//! assert!(worst_late_error < 1e-3, "{worst_late_error}");
//! assert!((controller.stiffness_estimate() - arm.stiffness).abs() < 0.31);
//! # Ok::<(), String>(())
//! ```

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod control;
pub mod engine;
pub mod fmi;
pub mod fmi2;
pub mod fmi3;
pub mod models;
pub mod param;
pub mod plant;

// The FMI 2.0 layer knows no model: it receives the table of shipped models here.
fmi2_instantiate!(models::registry::MODELS, models::ts_generated::resolve);
// The FMI 3.0 Co-Simulation layer, over the same models.
fmi3_instantiate!(models::registry::MODELS, models::ts_generated::resolve);
