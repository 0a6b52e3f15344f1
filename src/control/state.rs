//! The controller's mutable state and its flat f64 layout, so the FMI layer can snapshot and
//! serialise it without knowing the fields.

use super::inertia_id::{InertiaIdState, STATE_LEN as INERTIA_LEN};
use super::joint_observer::N as SIDE;
use super::stiffness_id::{StiffnessIdState, STATE_LEN as ID_LEN};
use super::MAX_RULES;

/// Everything `Controller::step` changes: adaptive gains, reference-model state and the memory
/// of the velocity differentiator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState {
    /// Feedback gains K_j (row j acts on z); rows beyond the rule count stay 0.
    pub k: [[f64; 4]; MAX_RULES],
    /// Feed-forward gains L_j.
    pub l: [f64; MAX_RULES],
    /// Reference-model state x_m.
    pub xm: [f64; 4],
    /// Link velocity at the previous sample.
    pub x2_prev: f64,
    /// Link acceleration estimate at the previous sample.
    pub z3_prev: f64,
    /// ESO state [z1, z2, z3, z4, f, ḟ].
    pub xi: [f64; 6],
    /// Torque applied since the previous sample (after the clamp).
    pub u_prev: f64,
    /// Reference input r at the previous sample (first-order hold of the reference model).
    pub r_prev: f64,
    /// Link-side observer [q1, q̇1, d1, ḋ1, d̈1] of the encoder estimator.
    pub link: [f64; SIDE],
    /// Motor-side observer [q2, q̇2, d2, ḋ2, d̈2] of the encoder estimator.
    pub motor: [f64; SIDE],
    /// Stiffness identifier: filters, k̂ and its covariance.
    pub id: StiffnessIdState,
    /// Known link acceleration β at the previous sample (interval mean of the observer input).
    pub beta_prev: f64,
    /// Measured deflection q2 − q1 at the previous sample.
    pub delta_prev: f64,
    /// Measured motor angle at the previous sample.
    pub q2_prev: f64,
    /// Spring-band identifier of κ = k/I and J: filters, sums, estimates.
    pub inertia: InertiaIdState,
    /// Low-passed motor-side lumped term d2 (rad/s²), compensated in the torque.
    pub motor_compensation: f64,
    /// Slow part of the link-side lumped term d1 (rad/s²): what reaches the torque of it at
    /// standstill (docs/formulation.md §7h).
    pub link_static: f64,
    /// Offset y1(0) − qd(0) that the start-up blend removes smoothly.
    pub blend_offset: f64,
    /// Time since the first sample of the run (s).
    pub run_time: f64,
    /// Whether the first sample has been taken (it primes the estimator and the reference model).
    pub started: bool,
}

impl ControllerState {
    /// The state before the first sample of a run: gains at their initial values, the rest
    /// primed by that first sample.
    pub fn initial(k: [[f64; 4]; MAX_RULES], l: [f64; MAX_RULES]) -> Self {
        Self {
            k,
            l,
            xm: [0.0; 4],
            x2_prev: 0.0,
            z3_prev: 0.0,
            xi: [0.0; 6],
            u_prev: 0.0,
            r_prev: 0.0,
            link: [0.0; SIDE],
            motor: [0.0; SIDE],
            id: StiffnessIdState::default(),
            beta_prev: 0.0,
            delta_prev: 0.0,
            q2_prev: 0.0,
            inertia: InertiaIdState::default(),
            motor_compensation: 0.0,
            link_static: 0.0,
            blend_offset: 0.0,
            run_time: 0.0,
            started: false,
        }
    }

    /// Number of f64 in the flat layout: k (row-major), l, xm, x2_prev, z3_prev, xi, u_prev,
    /// r_prev, link, motor, identifier filters, k̂, its covariance, beta_prev, delta_prev,
    /// q2_prev, the inertia identifier's filters, sums and estimates, the motor-side compensation, the slow link-side term, blend_offset, run_time,
    /// started (0 or 1).
    pub const LEN: usize =
        4 * MAX_RULES + MAX_RULES + 4 + 2 + 6 + 2 + 2 * SIDE + ID_LEN + 5 + INERTIA_LEN + 1 + 1 + 1;

    /// Write the flat layout into `out[..LEN]`. Panics if `out.len() < LEN` (a caller bug).
    pub fn write_to(&self, out: &mut [f64]) {
        let out = &mut out[..Self::LEN];
        let mut i = 0;
        let mut put = |v: f64| {
            out[i] = v;
            i += 1;
        };
        self.k.iter().flatten().for_each(|&v| put(v));
        self.l.iter().for_each(|&v| put(v));
        self.xm.iter().for_each(|&v| put(v));
        put(self.x2_prev);
        put(self.z3_prev);
        self.xi.iter().for_each(|&v| put(v));
        put(self.u_prev);
        put(self.r_prev);
        self.link.iter().for_each(|&v| put(v));
        self.motor.iter().for_each(|&v| put(v));
        self.id.write(&mut put);

        put(self.beta_prev);
        put(self.delta_prev);
        put(self.q2_prev);
        self.inertia.q1.iter().for_each(|&v| put(v));
        self.inertia.delta.iter().for_each(|&v| put(v));
        self.inertia.q2.iter().for_each(|&v| put(v));
        self.inertia.q2dd.iter().for_each(|&v| put(v));
        self.inertia.u.iter().for_each(|&v| put(v));
        put(self.inertia.s_ua);
        put(self.inertia.s_da);
        put(self.inertia.s_aa);
        put(self.inertia.j_hat);
        put(self.inertia.s_yz);
        put(self.inertia.s_pz);
        put(self.inertia.kappa);
        put(self.motor_compensation);
        put(self.link_static);
        put(self.blend_offset);
        put(self.run_time);
        put(if self.started { 1.0 } else { 0.0 });
    }

    /// Inverse of [`write_to`](Self::write_to); refuses a `started` word other than 0 or 1 and
    /// any non-finite word. Panics if `buf.len() < LEN` (a caller bug).
    pub fn read_from(buf: &[f64]) -> Result<Self, String> {
        let buf = &buf[..Self::LEN];
        if let Some(i) = buf.iter().position(|v| !v.is_finite()) {
            return Err(format!("controller state word {i} is not finite"));
        }
        let flag = buf[Self::LEN - 1];
        if flag != 0.0 && flag != 1.0 {
            return Err(format!(
                "controller state: started flag {flag} is not 0 or 1"
            ));
        }
        Ok(Self::read_unchecked(buf))
    }

    /// [`read_from`](Self::read_from) without its checks: for the tests of the divergence check,
    /// which need states with a non-finite word.
    pub(crate) fn read_unchecked(buf: &[f64]) -> Self {
        let buf = &buf[..Self::LEN];
        let mut it = buf.iter().copied();
        let mut next = || it.next().unwrap_or(f64::NAN);
        let mut k = [[0.0; 4]; MAX_RULES];
        k.iter_mut().flatten().for_each(|v| *v = next());
        let mut l = [0.0; MAX_RULES];
        l.iter_mut().for_each(|v| *v = next());
        let mut xm = [0.0; 4];
        xm.iter_mut().for_each(|v| *v = next());
        let x2_prev = next();
        let z3_prev = next();
        let mut xi = [0.0; 6];
        xi.iter_mut().for_each(|v| *v = next());
        let u_prev = next();
        let r_prev = next();
        let mut link = [0.0; SIDE];
        link.iter_mut().for_each(|v| *v = next());
        let mut motor = [0.0; SIDE];
        motor.iter_mut().for_each(|v| *v = next());
        let id = StiffnessIdState::read(&mut next);

        let beta_prev = next();
        let delta_prev = next();
        let q2_prev = next();
        let mut inertia = InertiaIdState::default();
        inertia.q1.iter_mut().for_each(|v| *v = next());
        inertia.delta.iter_mut().for_each(|v| *v = next());
        inertia.q2.iter_mut().for_each(|v| *v = next());
        inertia.q2dd.iter_mut().for_each(|v| *v = next());
        inertia.u.iter_mut().for_each(|v| *v = next());
        inertia.s_ua = next();
        inertia.s_da = next();
        inertia.s_aa = next();
        inertia.j_hat = next();
        inertia.s_yz = next();
        inertia.s_pz = next();
        inertia.kappa = next();
        let motor_compensation = next();
        let link_static = next();
        let blend_offset = next();
        let run_time = next();
        let started = next() == 1.0;
        Self {
            k,
            l,
            xm,
            x2_prev,
            z3_prev,
            xi,
            u_prev,
            r_prev,
            link,
            motor,
            id,
            beta_prev,
            delta_prev,
            q2_prev,
            inertia,
            motor_compensation,
            link_static,
            blend_offset,
            run_time,
            started,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_preserves_every_field() {
        let mut buf = [0.0; ControllerState::LEN + 1];
        for (i, v) in buf.iter_mut().enumerate() {
            *v = i as f64 + 0.5;
        }
        buf[ControllerState::LEN - 1] = 1.0;
        let s = ControllerState::read_from(&buf).unwrap();
        assert_eq!(s.k[2][3], 11.5);
        assert_eq!(s.l, [12.5, 13.5, 14.5]);
        assert_eq!(s.z3_prev, 20.5);
        assert_eq!(s.xi[5], 26.5);
        assert!(s.started);
        let mut out = [f64::NAN; ControllerState::LEN];
        s.write_to(&mut out);
        assert_eq!(out[..], buf[..ControllerState::LEN]);
        assert_eq!(ControllerState::read_from(&out), Ok(s));
        out[ControllerState::LEN - 1] = 0.5;
        assert!(ControllerState::read_from(&out).is_err());
        out[ControllerState::LEN - 1] = 0.0;
        out[3] = f64::NAN;
        assert!(ControllerState::read_from(&out).is_err());
    }
}
