//! A motor-driven rigid pendulum and the same pendulum driven through a DC motor with armature
//! inductance: the second- and third-order plants of issue 21 (docs/plants.md).
//!
//! Pendulum, state x = [q, q̇], input torque u:
//!
//! ```text
//! J q̈ = u − b q̇ − m g l sin q
//! ```
//!
//! Motor-driven pendulum, state x = [q, q̇, i], input armature voltage v:
//!
//! ```text
//! La di/dt = v − Ra i − Kt q̇
//! J q̈      = Kt i − b q̇ − m g l sin q
//! ```
//!
//! Both are advanced over a communication step by classical RK4 with the input held, in equal
//! sub-steps no longer than `maxInternalStep` and no longer than [`STEP_RATE`] / (fastest rate
//! of the linear part), so the electrical pole Ra/La (1000 rad/s by default) never limits the
//! accuracy whatever `maxInternalStep` allows. Defaults and ranges: [`super::defaults`].

use super::defaults as d;
use super::integrator::substep_count;
use crate::param::Param;

/// Largest (sub-step)·(fastest rate) of the RK4 sub-steps.
pub const STEP_RATE: f64 = 0.05;

/// Largest fastest rate (1/s) accepted: the sub-steps are then at least 0.5 µs long.
pub const MAX_RATE: f64 = 1e5;

/// The larger of two rates, NaN if either is NaN: `f64::max` would return the other one and hide
/// an overflowed term (m g = inf with l = 0 makes m g l NaN) from the check against [`MAX_RATE`].
#[inline]
fn max_rate(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Physical parameters of the rigid pendulum. Units: kg·m², N·m·s/rad, kg, m/s², m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PendulumParams {
    /// Inertia J about the axis.
    pub inertia: f64,
    /// Viscous friction b at the axis.
    pub damping: f64,
    /// Mass m.
    pub mass: f64,
    /// Gravitational acceleration g.
    pub gravity: f64,
    /// Distance l from the axis to the centre of mass.
    pub length: f64,
}

impl Default for PendulumParams {
    fn default() -> Self {
        Self {
            inertia: d::PENDULUM_INERTIA.default,
            damping: d::PENDULUM_DAMPING.default,
            mass: d::PENDULUM_MASS.default,
            gravity: d::PENDULUM_GRAVITY.default,
            length: d::PENDULUM_LENGTH.default,
        }
    }
}

impl PendulumParams {
    /// Refuse parameters outside their declared ranges, or so fast that the step would need
    /// sub-steps shorter than 1/[`MAX_RATE`], or whose rate is NaN (an overflowed m g l).
    pub fn validate(&self) -> Result<(), String> {
        self.check_ranges()?;
        let rate = self.fastest_rate();
        if rate.is_nan() || rate > MAX_RATE {
            return Err(format!(
                "J = {}, b = {}, m = {}, g = {}, l = {} make the pendulum move at {rate:.3e} 1/s, faster than the {MAX_RATE:e} 1/s the integrator accepts",
                self.inertia, self.damping, self.mass, self.gravity, self.length
            ));
        }
        Ok(())
    }

    fn check_ranges(&self) -> Result<(), String> {
        Param::check_all(&[
            (d::PENDULUM_INERTIA, self.inertia),
            (d::PENDULUM_DAMPING, self.damping),
            (d::PENDULUM_MASS, self.mass),
            (d::PENDULUM_GRAVITY, self.gravity),
            (d::PENDULUM_LENGTH, self.length),
        ])
    }

    /// m g l (N·m): the gravity torque is −m g l sin q.
    #[inline]
    pub fn gravity_torque_scale(&self) -> f64 {
        self.mass * self.gravity * self.length
    }

    /// q̈ for the angle q, velocity w and the torque `torque` on the axis.
    #[inline]
    fn acceleration(&self, q: f64, w: f64, torque: f64) -> f64 {
        (torque - self.damping * w - self.gravity_torque_scale() * q.sin()) / self.inertia
    }

    /// Right-hand side with torque u.
    #[inline]
    pub fn derivatives(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
        [x[1], self.acceleration(x[0], x[1], u)]
    }

    /// Fastest rate (1/s) of the linear part: b/J and the small-swing frequency √|m g l / J|
    /// (NaN if m g l is).
    pub fn fastest_rate(&self) -> f64 {
        let k = (self.gravity_torque_scale() / self.inertia).abs();
        max_rate(self.damping / self.inertia, k.sqrt())
    }

    /// Kinetic plus potential energy (zero hanging at rest): conserved when b = 0 and u = 0.
    pub fn energy(&self, x: &[f64; 2]) -> f64 {
        0.5 * self.inertia * x[1] * x[1] + self.gravity_torque_scale() * (1.0 - x[0].cos())
    }
}

/// Physical parameters of the pendulum driven through a DC motor. Units: Ω, H, N·m/A.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorPendulumParams {
    /// The mechanical part (its J includes the motor's rotor).
    pub pendulum: PendulumParams,
    /// Armature resistance Ra.
    pub resistance: f64,
    /// Armature inductance La.
    pub inductance: f64,
    /// Torque constant Kt (equal to the back-EMF constant in SI units).
    pub torque_constant: f64,
}

impl Default for MotorPendulumParams {
    fn default() -> Self {
        Self {
            pendulum: PendulumParams::default(),
            resistance: d::ARMATURE_RESISTANCE.default,
            inductance: d::ARMATURE_INDUCTANCE.default,
            torque_constant: d::TORQUE_CONSTANT.default,
        }
    }
}

impl MotorPendulumParams {
    /// Refuse parameters outside their declared ranges, or too fast for the integrator, or
    /// whose rate is NaN.
    pub fn validate(&self) -> Result<(), String> {
        self.pendulum.check_ranges()?;
        Param::check_all(&[
            (d::ARMATURE_RESISTANCE, self.resistance),
            (d::ARMATURE_INDUCTANCE, self.inductance),
            (d::TORQUE_CONSTANT, self.torque_constant),
        ])?;
        let rate = self.fastest_rate();
        if rate.is_nan() || rate > MAX_RATE {
            let p = &self.pendulum;
            return Err(format!(
                "J = {}, b = {}, m = {}, g = {}, l = {}, Ra = {}, La = {}, Kt = {} make the motor and pendulum move at {rate:.3e} 1/s, faster than the {MAX_RATE:e} 1/s the integrator accepts",
                p.inertia, p.damping, p.mass, p.gravity, p.length, self.resistance,
                self.inductance, self.torque_constant
            ));
        }
        Ok(())
    }

    /// Right-hand side with armature voltage v.
    #[inline]
    pub fn derivatives(&self, x: &[f64; 3], v: f64) -> [f64; 3] {
        let kt = self.torque_constant;
        [
            x[1],
            self.pendulum.acceleration(x[0], x[1], kt * x[2]),
            (v - self.resistance * x[2] - kt * x[1]) / self.inductance,
        ]
    }

    /// Fastest rate (1/s) of the linear part: the pendulum's, the electrical pole Ra/La and the
    /// electromechanical coupling Kt/√(J La) (NaN if the pendulum's is).
    pub fn fastest_rate(&self) -> f64 {
        // Kt/√J/√La, not Kt/√(J La): J La can underflow to 0, and 0/0 is NaN for Kt = 0.
        let coupling = self.torque_constant / self.pendulum.inertia.sqrt() / self.inductance.sqrt();
        max_rate(
            max_rate(
                self.pendulum.fastest_rate(),
                self.resistance / self.inductance,
            ),
            coupling,
        )
    }

    /// Mechanical energy plus the magnetic energy La i²/2.
    pub fn energy(&self, x: &[f64; 3]) -> f64 {
        self.pendulum.energy(&[x[0], x[1]]) + 0.5 * self.inductance * x[2] * x[2]
    }
}

/// The longest sub-step for a plant whose fastest rate is `rate`: `max_step`, or shorter so that
/// sub-step · rate ≤ [`STEP_RATE`].
#[inline]
pub fn effective_max_step(rate: f64, max_step: f64) -> f64 {
    if rate > 0.0 {
        max_step.min(STEP_RATE / rate)
    } else {
        max_step
    }
}

/// Classical RK4 of x' = f(x) from x over h in `substep_count(h, max_step)` equal sub-steps.
/// No allocation.
#[inline]
pub fn rk4<const N: usize>(
    f: impl Fn(&[f64; N]) -> [f64; N],
    x: &[f64; N],
    h: f64,
    max_step: f64,
) -> [f64; N] {
    let n = substep_count(h, max_step);
    let dt = h / n as f64;
    let axpy = |a: &[f64; N], s: f64, b: &[f64; N]| -> [f64; N] {
        std::array::from_fn(|i| a[i] + s * b[i])
    };
    let mut state = *x;
    for _ in 0..n {
        let k1 = f(&state);
        let k2 = f(&axpy(&state, 0.5 * dt, &k1));
        let k3 = f(&axpy(&state, 0.5 * dt, &k2));
        let k4 = f(&axpy(&state, dt, &k3));
        state = std::array::from_fn(|i| {
            state[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        });
    }
    state
}

/// A plant of N states driven by one input held over each step, integrated by [`rk4`] in equal
/// sub-steps no longer than its fastest rate allows: the two pendulums. The integration is
/// written once here, from the two things each plant knows about itself.
pub trait HeldInputPlant<const N: usize> {
    /// `Ok` if the parameters describe a plant, else the first bad one (named).
    fn validate(&self) -> Result<(), String>;
    /// dx/dt at state x and input u.
    fn derivatives(&self, x: &[f64; N], u: f64) -> [f64; N];
    /// The fastest rate of the linearised dynamics (1/s): it bounds the sub-step.
    fn fastest_rate(&self) -> f64;
    /// The state after h with u held.
    #[inline]
    fn advance(&self, x: &[f64; N], u: f64, h: f64, max_step: f64) -> [f64; N] {
        rk4(|s| self.derivatives(s, u), x, h, self.max_substep(max_step))
    }
    /// The longest sub-step `advance` takes for `maxInternalStep` = max_step.
    #[inline]
    fn max_substep(&self, max_step: f64) -> f64 {
        effective_max_step(self.fastest_rate(), max_step)
    }
}

impl HeldInputPlant<2> for PendulumParams {
    fn validate(&self) -> Result<(), String> {
        PendulumParams::validate(self)
    }
    fn derivatives(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
        PendulumParams::derivatives(self, x, u)
    }
    fn fastest_rate(&self) -> f64 {
        PendulumParams::fastest_rate(self)
    }
}

impl HeldInputPlant<3> for MotorPendulumParams {
    fn validate(&self) -> Result<(), String> {
        MotorPendulumParams::validate(self)
    }
    fn derivatives(&self, x: &[f64; 3], v: f64) -> [f64; 3] {
        MotorPendulumParams::derivatives(self, x, v)
    }
    fn fastest_rate(&self) -> f64 {
        MotorPendulumParams::fastest_rate(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_validation_and_bad_values_are_refused() {
        assert_eq!(PendulumParams::default().validate(), Ok(()));
        assert_eq!(MotorPendulumParams::default().validate(), Ok(()));
        let p = PendulumParams {
            inertia: 0.0,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().starts_with("J = 0"));
        let m = MotorPendulumParams {
            inductance: -1.0,
            ..Default::default()
        };
        assert!(m.validate().unwrap_err().starts_with("La = -1"));
        let fast = MotorPendulumParams {
            inductance: 1e-6,
            ..Default::default()
        };
        assert!(fast.validate().unwrap_err().contains("faster than"));
    }

    #[test]
    fn an_overflowed_gravity_torque_is_refused_naming_every_parameter() {
        // Each value in its range, but m g overflows to ±inf and (m g) l with l = 0 is NaN: the
        // pendulum's rate is NaN, and f64::max(b/J, NaN) = b/J hid it from the rate check.
        let mass = 1e300;
        for gravity in [1e300, -1e300] {
            let p = PendulumParams {
                mass,
                gravity,
                length: 0.0,
                ..Default::default()
            };
            assert_eq!(p.check_ranges(), Ok(()));
            assert!(p.gravity_torque_scale().is_nan());
            let e = p.validate().unwrap_err();
            assert!(
                e.starts_with(&format!(
                    "J = 0.006, b = 0.002, m = {mass}, g = {gravity}, l = 0 make the pendulum move at NaN 1/s"
                )),
                "{e}"
            );
            let m = MotorPendulumParams {
                pendulum: p,
                ..Default::default()
            };
            let e = m.validate().unwrap_err();
            assert!(
                e.starts_with(&format!(
                    "J = 0.006, b = 0.002, m = {mass}, g = {gravity}, l = 0, Ra = 2, La = 0.002, Kt = 0.25 make the motor and pendulum move at NaN 1/s"
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn a_motor_with_no_torque_constant_has_no_coupling_rate() {
        // J La = 1e-340 underflows to 0: Kt/√(J La) would be 0/0 = NaN for Kt = 0. With no
        // friction, gravity, resistance or coupling every term of the rate is 0.
        let m = MotorPendulumParams {
            pendulum: PendulumParams {
                inertia: 1e-170,
                damping: 0.0,
                mass: 0.0,
                ..Default::default()
            },
            resistance: 0.0,
            inductance: 1e-170,
            torque_constant: 0.0,
        };
        assert_eq!(m.fastest_rate(), 0.0);
        assert_eq!(m.validate(), Ok(()));
    }

    #[test]
    fn small_swings_match_the_damped_oscillator() {
        // Linearised: q'' + (b/J) q' + (m g l / J) q = 0, q(0) = q0 small; the nonlinear
        // correction is O(q0^3), relative 1e-9 at q0 = 1e-4.
        let p = PendulumParams::default();
        let (zeta_w, w2) = (
            0.5 * p.damping / p.inertia,
            p.gravity_torque_scale() / p.inertia,
        );
        let wd = (w2 - zeta_w * zeta_w).sqrt();
        let q0 = 1e-4;
        let mut x = [q0, 0.0];
        for _ in 0..2000 {
            x = p.advance(&x, 0.0, 1e-3, 1e-3);
        }
        let t = 2.0;
        let exact = q0 * (-zeta_w * t).exp() * ((wd * t).cos() + zeta_w / wd * (wd * t).sin());
        assert!((x[0] - exact).abs() < 1e-12, "{} vs {exact}", x[0]);
    }

    #[test]
    fn energy_is_conserved_without_friction_and_input() {
        let p = PendulumParams {
            damping: 0.0,
            ..Default::default()
        };
        let mut x = [2.5, 0.0];
        let e0 = p.energy(&x);
        for _ in 0..5000 {
            x = p.advance(&x, 0.0, 1e-3, 1e-3);
        }
        assert!(
            (p.energy(&x) - e0).abs() < 1e-9 * e0,
            "{} vs {e0}",
            p.energy(&x)
        );
    }

    #[test]
    fn the_motor_settles_at_its_stall_current() {
        // Rotor held by gravity at q* with a constant voltage: i* = v/Ra, sin q* = Kt i*/(m g l).
        let m = MotorPendulumParams::default();
        let v = 0.5;
        let i_star = v / m.resistance;
        let q_star = (m.torque_constant * i_star / m.pendulum.gravity_torque_scale()).asin();
        let mut x = [0.0, 0.0, 0.0];
        for _ in 0..20_000 {
            x = m.advance(&x, v, 1e-3, 1e-3);
        }
        assert!((x[0] - q_star).abs() < 1e-9, "{} vs {q_star}", x[0]);
        assert!((x[2] - i_star).abs() < 1e-9, "{} vs {i_star}", x[2]);
    }

    #[test]
    fn the_electrical_pole_limits_the_substep() {
        let m = MotorPendulumParams::default();
        assert_eq!(m.max_substep(1e-3), STEP_RATE / 1000.0);
        assert_eq!(PendulumParams::default().max_substep(1e-3), 1e-3);
    }
}
