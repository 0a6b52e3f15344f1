//! Desired link trajectories with their first four derivatives, exact (no numerical
//! differentiation), because the reference input r needs qd⁗.

/// A desired link-angle trajectory qd(t).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trajectory {
    /// qd ≡ 0.
    Regulation,
    /// qd = amp·sin(freq·t).
    Sine {
        /// Amplitude (rad).
        amp: f64,
        /// Angular frequency (rad/s).
        freq: f64,
    },
    /// Rise from 0 at t ≤ 0 to amp at t ≥ duration along amp·s(t/duration), where
    /// s(τ) = τ⁵(126 − 420τ + 540τ² − 315τ³ + 70τ⁴) is the degree-9 polynomial with s(0) = 0,
    /// s(1) = 1 and derivatives 1–4 zero at both ends, so qd is C⁴ and r is continuous.
    SmoothStep {
        /// Height of the step (rad).
        amp: f64,
        /// Duration of the rise (s).
        duration: f64,
    },
}

/// Coefficients of τ⁵ … τ⁹ in s(τ).
const SMOOTH: [f64; 5] = [126.0, -420.0, 540.0, -315.0, 70.0];

impl Trajectory {
    /// [qd, qd', qd'', qd''', qd''''] at time t.
    #[inline]
    pub fn sample(&self, t: f64) -> [f64; 5] {
        match *self {
            Trajectory::Regulation => [0.0; 5],
            Trajectory::Sine { amp, freq } => {
                let (s, c) = (freq * t).sin_cos();
                let (w, w2) = (freq, freq * freq);
                [
                    amp * s,
                    amp * w * c,
                    -amp * w2 * s,
                    -amp * w2 * w * c,
                    amp * w2 * w2 * s,
                ]
            }
            Trajectory::SmoothStep { amp, duration } => smooth_step(amp, duration, t),
        }
    }
}

/// The ends inline (the controller's start-up blend is past its rise at almost every sample).
#[inline]
fn smooth_step(amp: f64, duration: f64, t: f64) -> [f64; 5] {
    if duration.is_nan() || duration <= 0.0 || t >= duration {
        return [amp, 0.0, 0.0, 0.0, 0.0];
    }
    if t <= 0.0 {
        return [0.0; 5];
    }
    rise(amp, duration, t)
}

/// The rise itself, 0 < t < duration.
#[inline(never)]
fn rise(amp: f64, duration: f64, t: f64) -> [f64; 5] {
    let tau = t / duration;
    let mut out = [0.0; 5];
    let mut scale = amp;
    for (d, o) in out.iter_mut().enumerate() {
        // d-th derivative of Σ a_n τⁿ (n = 5..9) is Σ a_n n!/(n−d)! τ^(n−d).
        let mut sum = 0.0;
        for (i, &a) in SMOOTH.iter().enumerate() {
            let n = 5 + i;
            let falling: f64 = (0..d).map(|q| (n - q) as f64).product();
            sum += a * falling * tau.powi((n - d) as i32);
        }
        *o = scale * sum;
        scale /= duration;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each derivative against a central difference of the one below it.
    fn check_derivatives(tr: &Trajectory, ts: &[f64], tol: f64) {
        let h = 1e-5;
        for &t in ts {
            let (a, b, c) = (tr.sample(t - h), tr.sample(t), tr.sample(t + h));
            for d in 0..4 {
                let fd = (c[d] - a[d]) / (2.0 * h);
                let size = b[d + 1].abs().max(1.0);
                assert!(
                    (fd - b[d + 1]).abs() < tol * size,
                    "{tr:?} t={t} d={d}: {fd} vs {}",
                    b[d + 1]
                );
            }
        }
    }

    #[test]
    fn sine_derivatives_match_finite_differences() {
        let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.37).collect();
        check_derivatives(
            &Trajectory::Sine {
                amp: 0.5,
                freq: 1.3,
            },
            &ts,
            1e-6,
        );
    }

    #[test]
    fn smooth_step_derivatives_match_finite_differences() {
        let tr = Trajectory::SmoothStep {
            amp: 0.8,
            duration: 2.0,
        };
        let ts: Vec<f64> = (1..40).map(|i| i as f64 * 0.05).collect();
        check_derivatives(&tr, &ts, 1e-6);
    }

    #[test]
    fn smooth_step_is_flat_at_both_ends() {
        let tr = Trajectory::SmoothStep {
            amp: 0.8,
            duration: 2.0,
        };
        let start = tr.sample(1e-9);
        let end = tr.sample(2.0 - 1e-9);
        // Near τ = 0 the d-th derivative grows like τ^(5−d): tiny, but the 4th is only O(τ).
        assert!(start.iter().all(|v| v.abs() < 1e-6), "{start:?}");
        assert!((end[0] - 0.8).abs() < 1e-12);
        assert!(end[1..].iter().all(|v| v.abs() < 1e-6), "{end:?}");
        assert_eq!(tr.sample(3.0), [0.8, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(Trajectory::Regulation.sample(1.0), [0.0; 5]);
    }
}
