"""TsFuzzyMrac's timing contract, tried the way generic masters drive it.

* The controller is designed for its `controlPeriod`: at 1, 2, 5 and 10 ms master steps it either
  tracks (RMS(x1 − qd) ≤ 0.02 rad over 10 s) or refuses the first step with fmi2Error and a message
  naming the step and the period — never fmi2OK while diverging. With `controlPeriod` set to the
  master step, the design's own limit (refused at fmi2ExitInitializationMode, message naming it)
  decides instead.
* Steps shorter than the period keep working (the torque is held between samples).
* The first sample is taken at the first fmi2DoStep: a master that sets the inputs only after
  fmi2ExitInitializationMode gets the same run, bit for bit, as one that sets them during
  initialization mode (referenceFromPlant on and off).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402

STATE = ["x[1]", "x[2]", "x[3]", "x[4]"]
TRAJ = ["qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4"]


def qd_of(t: float) -> list[float]:
    s, c = math.sin(t), math.cos(t)
    return [0.5 * s, 0.5 * c, -0.5 * s, -0.5 * c, 0.5 * s]


def set_start(slave, e, values: dict):
    for name, v in values.items():
        if isinstance(v, bool):
            slave.setBoolean([e.vr[name]], [v])
        elif isinstance(v, int):
            slave.setInteger([e.vr[name]], [v])
        else:
            slave.setReal([e.vr[name]], [float(v)])


def loop(extracted, slaves, log, step, stop, plant_start=None, ctrl_start=None, inputs_in_init=True):
    """Gauss-Seidel master: controller first, then plant. Returns (times, x1, qd)."""
    pe, ce = extracted("FlexibleJoint"), extracted("TsFuzzyMrac")
    plant = slaves.new(pe, "plant")
    ctrl = slaves.new(ce, "ctrl", log=log)
    for s in (plant, ctrl):
        s.setupExperiment(startTime=0.0)
    set_start(plant, pe, plant_start or {})
    plant.enterInitializationMode()
    plant.exitInitializationMode()
    vx = [pe.vr[n] for n in STATE]
    vin = [ce.vr[n] for n in STATE + TRAJ]
    x = plant.getReal(vx)
    set_start(ctrl, ce, ctrl_start or {})
    ctrl.enterInitializationMode()
    if inputs_in_init:
        ctrl.setReal(vin, list(x) + qd_of(0.0))
    ctrl.exitInitializationMode()
    n = int(round(stop / step))
    x1, qd = [x[0]], [qd_of(0.0)[0]]
    for k in range(n):
        t = k * step
        ctrl.setReal(vin, list(x) + qd_of(t))
        ctrl.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        plant.setReal([pe.vr["u"]], ctrl.getReal([ce.vr["u"]]))
        plant.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        x = plant.getReal(vx)
        x1.append(x[0])
        qd.append(qd_of(t + step)[0])
        assert all(math.isfinite(v) for v in x)
    return np.arange(n + 1) * step, np.array(x1), np.array(qd)


FROM_ZERO = {"x0[1]": 0.0, "x0[3]": 0.0}


@pytest.mark.parametrize("step", [1e-3, 2e-3, 5e-3, 1e-2])
def test_default_period_tracks_or_refuses_the_first_step(extracted, slaves, log_capture, step, record_property):
    try:
        t, x1, qd = loop(extracted, slaves, log_capture, step, 10.0, plant_start=FROM_ZERO)
    except FMICallException:
        text = log_capture.text()
        record_property(f"refusal_{step}", text)
        assert "controlPeriod" in text and f"{step:g}" in text and "0.001" in text, text
        assert step > 1e-3
        return
    rms = float(np.sqrt(np.mean((x1 - qd) ** 2)))
    record_property(f"rms_{step}", rms)
    assert step <= 1e-3 * (1 + 1e-9), "a step longer than the period must be refused"
    assert rms <= 0.02


@pytest.mark.parametrize("step", [2e-3, 5e-3, 1e-2])
def test_period_matched_to_the_step_tracks_or_is_refused_at_initialization(extracted, slaves, log_capture, step,
                                                                           record_property):
    try:
        t, x1, qd = loop(extracted, slaves, log_capture, step, 10.0, plant_start=FROM_ZERO,
                         ctrl_start={"controlPeriod": step})
    except FMICallException:
        text = log_capture.text()
        record_property(f"refusal_{step}", text)
        assert "controlPeriod" in text, text
        return
    rms = float(np.sqrt(np.mean((x1 - qd) ** 2)))
    record_property(f"rms_{step}", rms)
    assert rms <= 0.02


def test_shorter_steps_hold_the_torque_between_samples(extracted, slaves, log_capture, record_property):
    t, x1, qd = loop(extracted, slaves, log_capture, 2.5e-4, 10.0, plant_start=FROM_ZERO)
    rms = float(np.sqrt(np.mean((x1 - qd) ** 2)))
    record_property("rms_0.25ms", rms)
    assert rms <= 0.02


@pytest.mark.parametrize("from_plant", [False, True])
def test_inputs_set_after_initialization_give_the_same_run(extracted, slaves, log_capture, from_plant):
    start = {"referenceFromPlant": from_plant}
    _, a, _ = loop(extracted, slaves, log_capture, 1e-3, 3.0, ctrl_start=start, inputs_in_init=True)
    _, b, _ = loop(extracted, slaves, log_capture, 1e-3, 3.0, ctrl_start=start, inputs_in_init=False)
    assert np.array_equal(a, b)
