"""Divergence is always flagged: no fmi2DoStep returns fmi2OK while exposing a non-finite output.

Issue 11, item 5: FlexibleJointMrac with controlPeriod = 0.1 s (a sampled loop far too slow
for the arm) used to report V = inf, then NaN, from t ~ 22 s with every step fmi2OK. Now any
non-finite value about to be exposed turns the step into fmi2Discard, the outputs keep their
last finite values, and fmi2GetRealStatus(fmi2LastSuccessfulTime) says where. Every output of
every FMU is read after every step here; the random call-sequence fuzzer (tests/misuse.rs)
checks the same after every fmi2OK step it makes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

FMI2_DISCARD = 2
FMI2_LAST_SUCCESSFUL_TIME = 2
STEP = 1e-3
T_END = 30.0


def outputs(e):
    return [v.valueReference for v in e.md.modelVariables
            if v.causality == "output" and v.type == "Real"]


def step_until_refused(s, vrs, t_end=T_END, h=STEP):
    """Steps until a refusal; every output after every fmi2OK step must be finite.
    Returns (time of the refused step or None, status, outputs before it)."""
    last = np.array(s.getReal(vrs))
    assert np.all(np.isfinite(last)), "non-finite output after initialization"
    for k in range(round(t_end / h)):
        t = k * h
        try:
            s.doStep(t, h)
        except FMICallException as exc:
            return t, exc.status, last
        y = np.array(s.getReal(vrs))
        bad = [vr for vr, v in zip(vrs, y) if not math.isfinite(v)]
        assert not bad, f"fmi2DoStep({t:g}) returned fmi2OK with non-finite outputs (vr {bad})"
        last = y
    return None, 0, last


def test_slow_control_period_is_refused_at_initialization(extracted, slaves, log_capture):
    """controlPeriod = 0.1 s is far beyond what the sampled design tolerates: refused up front."""
    e = extracted("FlexibleJointMrac")
    with pytest.raises(FMICallException):
        slaves.new(e, log=log_capture, init=True, start_values={e.vr["controlPeriod"]: 0.1})
    assert "controlPeriod = 0.1" in log_capture.text(), log_capture.text()


def test_diverging_loop_is_discarded_before_any_non_finite_output(extracted, slaves, log_capture):
    """An absurd adaptation gain with no torque limit blows the loop up within milliseconds."""
    e = extracted("FlexibleJointMrac")
    s = slaves.new(e, log=log_capture, instantiate=True)
    s.setupExperiment(startTime=0.0)
    s.setReal([e.vr["gammaBar"], e.vr["uMax"]], [1e9, 1e300])
    s.setBoolean([e.vr["normalized"]], [False])
    s.enterInitializationMode()
    s.exitInitializationMode()
    vrs = outputs(e)
    t_fail, status, before = step_until_refused(s, vrs)
    assert t_fail is not None, "gammaBar = 1e9 without a torque limit no longer diverges within 30 s"
    assert status == FMI2_DISCARD
    print(f"[divergence] gammaBar = 1e9, uMax = 1e300: fmi2Discard at t = {t_fail:.3f} s")
    assert s.getRealStatus(FMI2_LAST_SUCCESSFUL_TIME) == pytest.approx(t_fail, abs=1e-12)
    after = np.array(s.getReal(vrs))
    assert np.array_equal(after, before), "a discarded step must keep the last finite outputs"
    assert any("non-finite" in m or "diverged" in m for _, _, m in log_capture.messages), (
        log_capture.text())
