"""Per-run metrics from the run's own trajectory (computed in the worker; only numbers travel)."""

from __future__ import annotations

import math

import numpy as np

#: metric columns, in the order they appear in results.parquet
METRICS = ("rms", "rms_late", "peak_u", "chatter", "max_abs_err", "diverged")


def compute(t: np.ndarray, x1: np.ndarray, qd: np.ndarray, u: np.ndarray, *, late_from: float,
            diverged_above: float, completed: bool) -> dict:
    """Metrics of the samples recorded so far (all of them if the run completed).

    rms: RMS of x1 - qd over every communication point from t = 0; rms_late: over t >= late_from;
    peak_u: max |u|; chatter: standard deviation of the per-sample change of u; max_abs_err:
    max |x1 - qd|; diverged: the run did not complete (fmi2Discard / error / time limit) or
    |x1 - qd| exceeded diverged_above, or a value is not finite."""
    e = x1 - qd
    finite = bool(np.all(np.isfinite(e)) and np.all(np.isfinite(u)))
    late = t >= late_from - 1e-9
    out = {
        "rms": _rms(e),
        "rms_late": _rms(e[late]) if late.any() else math.nan,
        "peak_u": float(np.max(np.abs(u))) if u.size else math.nan,
        "chatter": float(np.std(np.diff(u))) if u.size > 1 else math.nan,
        "max_abs_err": float(np.max(np.abs(e))) if e.size else math.nan,
    }
    out["diverged"] = bool((not completed) or (not finite) or not (out["max_abs_err"] <= diverged_above))
    return out


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a * a))) if a.size else math.nan


def from_fmu(values, samples: int, *, diverged_above: float, completed: bool) -> dict:
    """The same columns from the closed-loop FMU's own metrics (rmsError, rmsErrorLate,
    peakTorque, torqueChangeStd, maxAbsError: src/models/run_metrics.rs, the definitions of
    compute() over a record at the control period)."""
    rms, rms_late, peak_u, chatter, max_abs = (float(v) for v in values)
    out = {"rms": rms, "rms_late": rms_late, "peak_u": peak_u,
           "chatter": chatter if samples > 1 else math.nan, "max_abs_err": max_abs}
    finite = all(math.isfinite(v) and v < 1.7e308 for v in values)
    out["diverged"] = bool((not completed) or (not finite) or not (max_abs <= diverged_above))
    return out
