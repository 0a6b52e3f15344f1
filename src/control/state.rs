//! The controller's mutable state and its flat f64 layout, so the FMI layer can snapshot and
//! serialise it without knowing the fields.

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
}

impl ControllerState {
    /// Number of f64 in the flat layout: k (row-major), l, xm, x2_prev, z3_prev.
    pub const LEN: usize = 4 * MAX_RULES + MAX_RULES + 4 + 2;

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
    }

    /// Inverse of [`write_to`](Self::write_to). Panics if `buf.len() < LEN` (a caller bug).
    pub fn read_from(buf: &[f64]) -> Self {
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
        Self {
            k,
            l,
            xm,
            x2_prev,
            z3_prev,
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
        let s = ControllerState::read_from(&buf);
        assert_eq!(s.k[2][3], 11.5);
        assert_eq!(s.l, [12.5, 13.5, 14.5]);
        assert_eq!(s.z3_prev, 20.5);
        let mut out = [f64::NAN; ControllerState::LEN];
        s.write_to(&mut out);
        assert_eq!(out[..], buf[..ControllerState::LEN]);
        assert_eq!(ControllerState::read_from(&out), s);
    }
}
