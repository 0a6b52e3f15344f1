"""Closed-loop acceptance tests of FlexibleJointMrac (plant + TS-fuzzy MRAC + trajectory).

Run through ``fmpy.simulate_fmu`` as a user would: the paper's plant (k = 31,
M(t) = 0.2687 + 0.15 sin 3πt) under the original working formulation (backward-difference
estimator, ω0 = 20, γ̄ = 100, σ = 0.1, unnormalised; set explicitly below, since the FMU's default
is now the faster ESO design tested in test_sensors.py), exact sensors, controller sampled at
controlPeriod = 1 ms.

Acceptance criteria (product spec):
* tracking 0.5 sin t for 30 s from rest at q = 0: RMS(x1 − qd) ≤ 0.02 rad for EFM and LFM,
  and at least 5× lower than the fixed nominal-gain PDC (adaptive = false);
* the same from the default rest at π/6: RMS over 5–30 s ≤ 0.02 rad (0–30 s only recorded);
* regulation from rest at π/6: max |x1| over t ≥ 5 s ≤ 1e-3 rad;
* peak |u| ≤ 5 N·m in all of these;
* 300 s tracking: every gain component's max |θ| over [150, 300] ≤ 1.1 × its max over [0, 150],
  and the gains averaged over one period of qd drift by ≤ 10 % between t = 150 s and t = 300 s;
* the controller runs on its own 1 ms grid: fmpy's default (coarse) output step gives the same
  x1 at the common time points to ≤ 1e-6 rad;
* the adaptive gains move away from K(0); e1 and V stay finite.

Measured figures are printed (``pytest -s``) and attached with ``record_property``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
import cosim  # noqa: E402  (the reusable master module in python/)

STATE = ["x[1]", "x[2]", "x[3]", "x[4]"]
OUTPUTS = STATE + ["M", "u", "xm[1]", "e1", "V", "qd"] + list(cosim.GAIN_NAMES)

FROM_ZERO = {"x0[1]": 0.0, "x0[3]": 0.0}  # rest at q = 0 (the tracking set-up of docs/formulation.md)
SINE = {"trajectory": 2, "qdAmp": 0.5, "qdFreq": 1.0}
REGULATION = {"trajectory": 1}
MODELS = {"EFM": 1, "LFM": 2}
#: The original working formulation (docs/formulation.md): what this module's bars were set for.
ORIGINAL = {"estimator": 2, "omega0": 20.0, "gammaBar": 100.0, "normalized": False}

RMS_MAX = 0.02  # rad
ADAPTIVE_GAIN = 5.0  # adaptive must be at least this many times better than fixed gains
REG_MAX = 1e-3  # rad, max |x1| over t >= 5 s
U_MAX = 5.0  # N·m
GAIN_GROWTH_MAX = 1.1
GRID_TOL = 1e-6  # rad


@pytest.fixture(scope="module")
def mrac_fmu(require_fmu) -> str:
    return str(require_fmu("FlexibleJointMrac"))


class Runs:
    """simulate_fmu results cached by their arguments, shared by all tests of the module."""

    def __init__(self, path: str):
        self.path = path
        self._cache: dict = {}

    def get(self, stop_time=30.0, output_interval=1e-3, **start):
        start = {**ORIGINAL, **start}
        key = (stop_time, output_interval, tuple(sorted(start.items())))
        if key not in self._cache:
            kwargs = dict(stop_time=stop_time, start_values=dict(start), output=OUTPUTS)
            if output_interval is not None:
                kwargs["output_interval"] = output_interval
            self._cache[key] = fmpy.simulate_fmu(self.path, **kwargs)
        return self._cache[key]


@pytest.fixture(scope="module")
def runs(mrac_fmu) -> Runs:
    return Runs(mrac_fmu)


def tracking(runs: Runs, model: str, adaptive=True, from_zero=True, **kw):
    sv = dict(SINE, fuzzyModel=MODELS[model], adaptive=adaptive)
    if from_zero:
        sv.update(FROM_ZERO)
    return runs.get(**kw, **sv)


def err_rms(r, t_from=0.0) -> float:
    m = r["time"] >= t_from - 1e-12
    return cosim.rms(r["x[1]"][m] - r["qd"][m])


def report(record_property, name, value):
    record_property(name, value)
    print(f"[closed-loop] {name} = {value}")


# --------------------------------------------------------------------------------------------
# Tracking 0.5 sin t from rest at 0


@pytest.mark.parametrize("model", MODELS)
def test_tracking_from_zero_meets_rms_and_beats_fixed_gains(runs, model, record_property):
    ad = tracking(runs, model, adaptive=True)
    fx = tracking(runs, model, adaptive=False)
    assert ad["time"][-1] == pytest.approx(30.0) and len(ad) == 30001
    assert np.allclose(ad["qd"], 0.5 * np.sin(ad["time"]), atol=1e-12, rtol=0)
    rms_ad, rms_fx = err_rms(ad), err_rms(fx)
    report(record_property, f"rms_track0_{model}_adaptive", rms_ad)
    report(record_property, f"rms_track0_{model}_fixed", rms_fx)
    report(record_property, f"improvement_{model}", rms_fx / rms_ad)
    report(record_property, f"peak_u_track0_{model}_adaptive", float(np.abs(ad["u"]).max()))
    report(record_property, f"peak_u_track0_{model}_fixed", float(np.abs(fx["u"]).max()))
    assert rms_ad <= RMS_MAX, f"{model}: RMS(x1-qd) = {rms_ad:.5f} rad > {RMS_MAX}"
    assert rms_fx >= ADAPTIVE_GAIN * rms_ad, (
        f"{model}: fixed-gain RMS {rms_fx:.5f} is only {rms_fx / rms_ad:.2f}x the adaptive "
        f"RMS {rms_ad:.5f} (need >= {ADAPTIVE_GAIN}x)"
    )
    for r in (ad, fx):
        assert np.abs(r["u"]).max() <= U_MAX


@pytest.mark.parametrize("model", MODELS)
def test_tracking_from_default_rest_at_pi_over_6(runs, model, record_property):
    r = tracking(runs, model, from_zero=False)
    assert r["x[1]"][0] == pytest.approx(np.pi / 6, abs=1e-15)
    full, late = err_rms(r), err_rms(r, 5.0)
    report(record_property, f"rms_track_pi6_{model}_0_30", full)  # recorded, not asserted
    report(record_property, f"rms_track_pi6_{model}_5_30", late)
    report(record_property, f"peak_u_track_pi6_{model}", float(np.abs(r["u"]).max()))
    assert late <= RMS_MAX, f"{model}: RMS over 5-30 s = {late:.5f} rad > {RMS_MAX}"
    assert np.abs(r["u"]).max() <= U_MAX


# --------------------------------------------------------------------------------------------
# Regulation from the default rest at π/6


@pytest.mark.parametrize("model", MODELS)
def test_regulation_from_pi_over_6(runs, model, record_property):
    r = runs.get(stop_time=10.0, **REGULATION, fuzzyModel=MODELS[model])
    assert r["x[1]"][0] == pytest.approx(np.pi / 6, abs=1e-15)
    assert np.all(r["qd"] == 0.0)
    late = r["time"] >= 5.0 - 1e-12
    max_late = float(np.abs(r["x[1]"][late]).max())
    report(record_property, f"reg_max_abs_x1_after_5s_{model}", max_late)
    report(record_property, f"reg_rms_0_10_{model}", cosim.rms(r["x[1]"]))
    report(record_property, f"reg_peak_u_{model}", float(np.abs(r["u"]).max()))
    assert max_late <= REG_MAX, f"{model}: max |x1| over t >= 5 s = {max_late:.3g} rad"
    assert np.abs(r["u"]).max() <= U_MAX


# --------------------------------------------------------------------------------------------
# Long run: bounded gains


def test_gains_bounded_over_300_s(runs, record_property):
    r = tracking(runs, "EFM", stop_time=300.0, output_interval=1e-2)
    t = r["time"]
    assert t[-1] == pytest.approx(300.0)
    first, second = t <= 150.0 + 1e-9, t >= 150.0 - 1e-9
    i150 = int(np.argmin(np.abs(t - 150.0)))
    scale = max(abs(r[g][i150]) for g in cosim.GAIN_NAMES)
    bad = []
    for g in cosim.GAIN_NAMES:
        th = r[g]
        assert np.all(np.isfinite(th)), g
        m0, m1 = float(np.abs(th[first]).max()), float(np.abs(th[second]).max())
        if m0 == 0.0:  # unused rule (row 3 in EFM) must stay at 0
            assert m1 == 0.0, f"{g}: was 0 over [0,150] but reaches {m1}"
            continue
        ratio = m1 / m0
        report(record_property, f"gain_maxratio_{g}", ratio)
        if abs(th[i150]) >= 1e-2 * scale:  # the large components
            drift = abs(th[-1] - th[i150]) / abs(th[i150])
            report(record_property, f"gain_drift_150_300_{g}", drift)
        if ratio > GAIN_GROWTH_MAX:
            bad.append(f"{g}: {ratio:.4f}")
    report(record_property, "rms_track0_EFM_150_300", err_rms(r, 150.0))
    report(record_property, "peak_u_300s", float(np.abs(r["u"]).max()))
    assert not bad, "gains grow in the second half: " + ", ".join(bad)
    # Secular drift, free of the ripple M(t) and the sine impose: gains averaged over one period of
    # qd (2 pi s) at the start and at the end of the second half; relative change per component
    # and of the whole gain vector <= 10 %.
    period = 2.0 * np.pi
    early, late = (t >= 150.0) & (t < 150.0 + period), t > 300.0 - period
    theta = np.array([r[g] for g in cosim.GAIN_NAMES])
    used = np.abs(theta).max(axis=1) > 0.0
    m_early, m_late = theta[used][:, early].mean(axis=1), theta[used][:, late].mean(axis=1)
    per_component = np.abs(m_late - m_early) / np.abs(m_early)
    vector = float(np.linalg.norm(m_late - m_early) / np.linalg.norm(m_early))
    report(record_property, "gain_mean_drift_max_component", float(per_component.max()))
    report(record_property, "gain_mean_drift_vector", vector)
    assert per_component.max() <= 0.10, f"period-mean gain drift {per_component.max():.3f} > 10 %"
    assert vector <= 0.10
    assert np.abs(r["u"]).max() <= U_MAX


# --------------------------------------------------------------------------------------------
# The controller's own grid, adaptation actually happens


def test_coarse_output_step_gives_same_trajectory(runs, record_property):
    fine = tracking(runs, "EFM")
    coarse = tracking(runs, "EFM", output_interval=None)
    tc = coarse["time"]
    step = float(np.median(np.diff(tc)))
    report(record_property, "fmpy_default_output_interval", step)
    assert step > 1e-3 * 1.5, "fmpy did not pick a coarse step; the test would be vacuous"
    idx = np.rint(tc / 1e-3).astype(int)
    on_grid = np.abs(tc - idx * 1e-3) <= 1e-9
    assert on_grid.sum() >= 0.9 * len(tc)
    diff = float(np.abs(coarse["x[1]"][on_grid] - fine["x[1]"][idx[on_grid]]).max())
    report(record_property, "coarse_vs_fine_max_abs_dx1", diff)
    assert diff <= GRID_TOL, f"x1 depends on the output step: {diff:.3g} rad"


@pytest.mark.parametrize("model", MODELS)
def test_gains_adapt_and_signals_finite(runs, model, record_property):
    ad = tracking(runs, model)
    fx = tracking(runs, model, adaptive=False)
    rows = 2 if model == "EFM" else 3
    used = [f"K[{j},{i}]" for j in range(1, rows + 1) for i in range(1, 5)]
    moved = max(float(np.abs(ad[g] - ad[g][0]).max() / max(abs(ad[g][0]), 1e-12)) for g in used)
    report(record_property, f"max_relative_gain_change_{model}", moved)
    assert moved > 1e-3, f"{model}: adaptive gains did not move"
    for g in cosim.GAIN_NAMES:  # fixed gains must stay at K(0)
        assert np.all(fx[g] == fx[g][0]), f"{model}: {g} moved with adaptive = false"
        assert ad[g][0] == fx[g][0], f"{model}: K(0) of {g} differs between adaptive and fixed"
    for r in (ad, fx):
        for name in ("e1", "V", "u") + tuple(STATE):
            assert np.all(np.isfinite(r[name])), f"{model}: {name} not finite"
        assert np.all(r["V"] >= 0.0)
    # Output row k holds x(t_k) and the controller outputs of the sample at t_{k-1}: its
    # reference state xm(t_{k-1}) and its error e1 = x1(t_{k-1}) - xm1(t_{k-1}).
    assert np.allclose(ad["e1"][1:], ad["x[1]"][:-1] - ad["xm[1]"][1:], atol=1e-12, rtol=0)
