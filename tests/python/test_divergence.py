"""A diverging loop answers fmi2Discard with a message, never NaN outputs, and tells where.

An absurd adaptation gain without torque limit (closed loop), or an absurd but finite measurement
(controller alone), makes the adaptive law overflow. The FMU must then return fmi2Discard from fmi2DoStep, keep finite outputs, report
the last successful time through fmi2GetRealStatus, refuse further steps (stepFailed), and
become usable again after fmi2Reset.
"""

import math

import pytest
from fmpy.fmi1 import FMICallException

FMI2_DISCARD = 2
FMI2_LAST_SUCCESSFUL_TIME = 2
FMI2_TERMINATED = 3


def _diverge(s, e, h=1e-3, steps=2000, inputs=None):
    """Steps until the FMU refuses; returns (the failing communication point, its status)."""
    for k in range(steps):
        t = k * h
        if inputs:
            s.setReal([e.vr[n] for n in inputs], [inputs[n](t) for n in inputs])
        try:
            s.doStep(t, h)
        except FMICallException as exc:
            return t, exc.status
    pytest.fail(f"no divergence within {steps} steps")


@pytest.mark.parametrize("model", ["FlexibleJointMrac", "TsFuzzyMrac"])
def test_divergence_is_discarded_with_last_successful_time(model, extracted, slaves, log_capture):
    e = extracted(model)
    if model == "FlexibleJointMrac":
        # In the loop an absurd gain without torque limit makes the gains overflow in a few samples.
        s = slaves.new(e, log=log_capture, init=True, start_values={e.vr["gammaBar"]: 1e12, e.vr["uMax"]: 1e300})
        inputs = None
    else:
        # The controller alone, default parameters, fed an absurd but finite measurement after
        # 0.5 s: the adaptive law's products overflow.
        s = slaves.new(e, log=log_capture, init=True)
        inputs = {"x[1]": lambda t: 0.1 if t < 0.5 else 1e200}
    t_fail, status = _diverge(s, e, inputs=inputs)
    assert status == FMI2_DISCARD
    assert any("diverged" in m for _, _, m in log_capture.messages), log_capture.text()
    last = s.getRealStatus(FMI2_LAST_SUCCESSFUL_TIME)
    assert last == pytest.approx(t_fail, abs=1e-12)
    assert s.getBooleanStatus(FMI2_TERMINATED)
    outputs = [v.valueReference for v in e.md.modelVariables if v.causality == "output"]
    assert all(math.isfinite(x) for x in s.getReal(outputs)), "a diverged step must not emit non-finite outputs"
    with pytest.raises(FMICallException) as exc:  # stepFailed: no further steps
        s.doStep(t_fail, 1e-3)
    assert exc.value.status == 3
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 1e-3)  # usable again, with default parameters
