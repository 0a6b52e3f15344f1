"""Tunable parameters: changed between steps they take effect from the next step; a refused value
changes nothing.

Independent check for the plant: stiffness k changed at t = 1 s must give exactly the run of a
fresh instance started at t = 1 s from the state reached there with that k as its start value.
"""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import FJ_OUTPUTS, FJ_VR, initialize, run_steps

H = 1e-3


def sine(t):
    return 0.05 * np.sin(2.0 * t)


def test_plant_stiffness_retuned_mid_run_equals_a_fresh_start(fj, slaves):
    s = slaves.new(fj, init=True)
    first = run_steps(s, 0.0, H, 1000, u_of_t=sine)
    s.setReal([FJ_VR["k"]], [20.0])
    retuned = run_steps(s, 1.0, H, 1000, u_of_t=sine)

    fresh = slaves.new(fj, name="fresh")
    x_at_1 = first[-1, :4]
    initialize(fresh, {FJ_VR["k"]: 20.0, **{FJ_VR[f"x0[{i + 1}]"]: x_at_1[i] for i in range(4)}}, start_time=1.0)
    expected = run_steps(fresh, 1.0, H, 1000, u_of_t=sine)
    np.testing.assert_allclose(retuned[:, :4], expected[:, :4], rtol=0, atol=1e-12)

    baseline = slaves.new(fj, name="baseline", init=True)
    untouched = run_steps(baseline, 0.0, H, 2000, u_of_t=sine)
    assert np.array_equal(untouched[:1001], first)
    assert np.abs(untouched[1000:, 0] - retuned[:, 0]).max() > 1e-3  # the change took effect


def test_refused_tunable_value_changes_nothing(fj, slaves):
    s = slaves.new(fj, init=True)
    run_steps(s, 0.0, H, 10)
    before = s.getReal([FJ_VR["k"], FJ_VR["Mamp"]])
    with pytest.raises(FMICallException) as exc:
        s.setReal([FJ_VR["k"], FJ_VR["Mamp"]], [25.0, 1.0])  # Mamp > M0: the mass would go negative
    assert exc.value.status == 3
    assert s.getReal([FJ_VR["k"], FJ_VR["Mamp"]]) == before


def test_adaptation_switched_off_mid_run_freezes_the_gains(extracted, slaves):
    e = extracted("FlexibleJointMrac")
    s = slaves.new(e, init=True, start_values={e.vr["x0[1]"]: 0.0, e.vr["x0[3]"]: 0.0})
    gains = [e.vr[f"K[1,{i}]"] for i in range(1, 5)] + [e.vr["Lg[1]"]]
    for k in range(5000):
        s.doStep(k * H, H)
    t = 5000 * H
    s.setBoolean([e.vr["adaptive"]], [False])
    s.setReal([e.vr["sigma"]], [0.0])  # no leakage either: the gains must stay exactly put
    frozen = []
    for k in range(1000):
        s.doStep(t + k * H, H)
        frozen.append(s.getReal(gains))
    frozen = np.array(frozen)
    assert np.all(frozen == frozen[0]), "gains changed with adaptive = false and sigma = 0"
    s.setBoolean([e.vr["adaptive"]], [True])  # and they move again once adaptation is back on
    s.doStep(t + 1000 * H, H)
    assert np.any(np.array(s.getReal(gains)) != frozen[-1])
    assert s.getBoolean([e.vr["adaptive"]]) == [True]


def test_fixed_design_parameter_refused_mid_run(extracted, slaves):
    e = extracted("TsFuzzyMrac")
    s = slaves.new(e, init=True)
    s.doStep(0.0, H)
    with pytest.raises(FMICallException):
        s.setReal([e.vr["omega0"]], [10.0])
