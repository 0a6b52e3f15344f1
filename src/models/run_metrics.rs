//! The closed loop's run metrics, accumulated at every controller sample inside the FMU, so a
//! master that steps in a few long communication steps (a sweep worker: python/sweep/runner.py)
//! reads them at the end instead of recording every sample through the FMI interface.
//!
//! Definitions, over the controller's sample instants t_n = t0 + n·controlPeriod (n = 0 at
//! initialization, up to the latest instant the plant has reached), with the true link angle:
//!
//! - e_n = x1(t_n) − qd(t_n);
//! - `rmsError` = sqrt(Σ e_n² / (number of samples)); `rmsErrorLate` the same over the t_n ≥
//!   `lateFrom` (within a 1e-9 fraction of the period; 0 before the first such sample);
//! - `maxAbsError` = max |e_n|;
//! - `peakTorque` = max |u| over the initial torque u_0 and the torque of every sample taken;
//! - `torqueChangeStd` = population standard deviation of the per-sample torque change
//!   u_n − u_(n−1), from the first sample's change from u_0 on (0 before the first sample).
//!
//! These are `python/sweep/metrics.py`'s definitions over a record at communication step
//! controlPeriod (row k: x1, qd at t_k and the torque applied over [t_(k−1), t_k]), so both give
//! the same numbers (tests/python/test_run_metrics.py). The sums are compensated (Neumaier) and
//! the variance is Welford's, so 30,000 samples lose no more than a few ulps. Accumulating only
//! reads the loop's values: the closed loop's trajectory is the same bit for bit.

use super::declarations::RunMetricVars;
use crate::engine::values::Values;

/// A compensated running sum (Neumaier): the rounding error of each addition is kept apart.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sum {
    sum: f64,
    carry: f64,
}

impl Sum {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.carry += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }

    fn value(&self) -> f64 {
        self.sum + self.carry
    }
}

/// The accumulated metrics of one run (definitions above).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunMetrics {
    late_from: f64,
    /// Samples of the error, all and those at or after lateFrom.
    n: f64,
    n_late: f64,
    e2: Sum,
    e2_late: Sum,
    max_abs_e: f64,
    peak_u: f64,
    u_prev: f64,
    /// Welford's running mean and sum of squared deviations of the torque change.
    n_du: f64,
    mean_du: f64,
    m2_du: f64,
}

/// The largest finite value: an overflowing sum saturates here, so no output is ever non-finite
/// (a non-finite output would flag the step as diverged: this only records).
fn finite(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        f64::MAX
    }
}

impl RunMetrics {
    /// Words in the FMU state (get/set FMU state, serialization).
    pub const LEN: usize = 13;

    /// No sample yet.
    pub fn new(late_from: f64) -> Self {
        RunMetrics {
            late_from,
            ..Default::default()
        }
    }

    /// At initialization: the error at t0 and the initial torque.
    pub fn start(&mut self, t0: f64, e0: f64, u0: f64, tol: f64) {
        *self = RunMetrics {
            peak_u: finite(u0.abs()),
            u_prev: u0,
            ..Self::new(self.late_from)
        };
        self.error(t0, e0, tol);
    }

    /// The plant reached the sample instant t with error e.
    pub fn error(&mut self, t: f64, e: f64, tol: f64) {
        let e2 = finite(e * e);
        self.n += 1.0;
        self.e2.add(e2);
        self.e2.sum = finite(self.e2.sum);
        if t >= self.late_from - tol {
            self.n_late += 1.0;
            self.e2_late.add(e2);
            self.e2_late.sum = finite(self.e2_late.sum);
        }
        self.max_abs_e = finite(self.max_abs_e.max(e.abs()));
    }

    /// A sample produced the torque u.
    pub fn torque(&mut self, u: f64) {
        let du = finite(u - self.u_prev);
        self.n_du += 1.0;
        let delta = du - self.mean_du;
        self.mean_du += delta / self.n_du;
        self.m2_du = finite(self.m2_du + delta * (du - self.mean_du));
        self.peak_u = finite(self.peak_u.max(u.abs()));
        self.u_prev = u;
    }

    fn rms(sum: &Sum, n: f64) -> f64 {
        if n > 0.0 {
            finite((sum.value() / n).sqrt())
        } else {
            0.0
        }
    }

    /// The metrics so far into their output variables.
    pub fn write(&self, v: &mut Values, vars: &RunMetricVars) {
        v.set_real(vars.rms, Self::rms(&self.e2, self.n));
        v.set_real(vars.rms_late, Self::rms(&self.e2_late, self.n_late));
        v.set_real(vars.max_abs, self.max_abs_e);
        v.set_real(vars.peak_u, self.peak_u);
        let std = if self.n_du > 0.0 {
            finite((self.m2_du.max(0.0) / self.n_du).sqrt())
        } else {
            0.0
        };
        v.set_real(vars.du_std, std);
    }

    /// The accumulators as `LEN` words of an FMU state.
    pub fn save(&self, out: &mut [f64]) {
        out[..Self::LEN].copy_from_slice(&[
            self.late_from,
            self.n,
            self.n_late,
            self.e2.sum,
            self.e2.carry,
            self.e2_late.sum,
            self.e2_late.carry,
            self.max_abs_e,
            self.peak_u,
            self.u_prev,
            self.n_du,
            self.mean_du,
            self.m2_du,
        ]);
    }

    /// From saved words, refusing what no run can produce (negative or fractional counts, more
    /// late samples than samples, non-finite words).
    pub fn restore(w: &[f64]) -> Result<Self, String> {
        if w.len() < Self::LEN || w[..Self::LEN].iter().any(|x| !x.is_finite()) {
            return Err("closed-loop state has non-finite run metrics".into());
        }
        let count = |x: f64| x >= 0.0 && x.fract() == 0.0;
        if !(count(w[1]) && count(w[2]) && count(w[10]) && w[2] <= w[1]) {
            return Err(format!(
                "closed-loop state has inconsistent run-metric counts (samples {}, late {}, torque changes {})",
                w[1], w[2], w[10]
            ));
        }
        Ok(RunMetrics {
            late_from: w[0],
            n: w[1],
            n_late: w[2],
            e2: Sum {
                sum: w[3],
                carry: w[4],
            },
            e2_late: Sum {
                sum: w[5],
                carry: w[6],
            },
            max_abs_e: w[7],
            peak_u: w[8],
            u_prev: w[9],
            n_du: w[10],
            mean_du: w[11],
            m2_du: w[12],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        // e = 0.1 k over t = k (k = 0..10), late from 5; u = 0 then 1, 0, 1, ... (changes +-1)
        let mut m = RunMetrics::new(5.0);
        m.start(0.0, 0.0, 0.0, 1e-12);
        for k in 1..=10 {
            m.torque(if k % 2 == 1 { 1.0 } else { 0.0 });
            m.error(k as f64, 0.1 * k as f64, 1e-12);
        }
        let all: f64 = (0..=10).map(|k| (0.1 * k as f64).powi(2)).sum::<f64>() / 11.0;
        let late: f64 = (5..=10).map(|k| (0.1 * k as f64).powi(2)).sum::<f64>() / 6.0;
        assert!((RunMetrics::rms(&m.e2, m.n) - all.sqrt()).abs() < 1e-15);
        assert!((RunMetrics::rms(&m.e2_late, m.n_late) - late.sqrt()).abs() < 1e-15);
        assert_eq!(m.max_abs_e, 1.0);
        assert_eq!(m.peak_u, 1.0);
        assert!(((m.m2_du / m.n_du).sqrt() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn save_restore_round_trip_and_refusals() {
        let mut m = RunMetrics::new(1.0);
        m.start(0.0, 0.3, 0.0, 1e-12);
        m.torque(2.0);
        m.error(1.0, -0.2, 1e-12);
        let mut w = [0.0; RunMetrics::LEN];
        m.save(&mut w);
        assert_eq!(RunMetrics::restore(&w).unwrap(), m);
        let mut bad = w;
        bad[2] = 5.0; // more late samples than samples
        assert!(RunMetrics::restore(&bad).is_err());
        bad = w;
        bad[3] = f64::NAN;
        assert!(RunMetrics::restore(&bad).is_err());
    }

    #[test]
    fn overflow_saturates() {
        let mut m = RunMetrics::new(0.0);
        m.start(0.0, 1e200, 0.0, 1e-12);
        m.error(1.0, 1e300, 1e-12);
        assert!(m.e2.sum.is_finite() && m.max_abs_e.is_finite());
    }
}
