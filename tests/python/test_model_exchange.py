"""FlexibleJoint as an FMI 2.0 Model Exchange FMU (same archive as its Co-Simulation interface).

fmpy's CVode (rtol 1e-10) integrates the FMU's derivatives; the reference is scipy's DOP853 of
Eq. (27) written out independently here (docs/formulation.md D1: k/J in row 4), with the torque constant, so
a master's input handling cannot differ from the reference's."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fmpy
from conftest import PLANT, PLANT_X0

T_END = 5.0
DT = 0.01
TORQUES = [0.0, 0.05]


def rhs(t, x, u, p=PLANT):
    x1, x2, x3, x4 = x
    spring = p["k"] * (x1 - x3)
    m = p["M0"] + p["Mamp"] * math.sin(p["Mfreq"] * t)
    return [x2, (-m * p["g"] * p["L"] * math.sin(x1) - spring) / p["I"], x4, (spring + u) / p["J"]]


def reference(u: float, times: np.ndarray) -> np.ndarray:
    sol = solve_ivp(rhs, (0.0, T_END), PLANT_X0, method="DOP853", rtol=1e-12, atol=1e-14,
                    t_eval=times, args=(u,))
    assert sol.success, sol.message
    return sol.y.T


@pytest.fixture(scope="module")
def plant(require_fmu):
    path = require_fmu("FlexibleJoint")
    md = fmpy.read_model_description(str(path))
    if md.modelExchange is None:
        pytest.fail("FlexibleJoint.fmu has no ModelExchange interface")
    return path, md


def test_model_description_declares_four_states(plant):
    _, md = plant
    assert md.coSimulation is not None and md.modelExchange is not None
    states = [d.variable.name for d in md.derivatives]
    assert states == ["der(x[1])", "der(x[2])", "der(x[3])", "der(x[4])"]
    assert [d.variable.derivative.name for d in md.derivatives] == ["x[1]", "x[2]", "x[3]", "x[4]"]
    assert md.numberOfEventIndicators == 0
    u = next(v for v in md.modelVariables if v.name == "u")
    assert (u.causality, u.variability) == ("input", "continuous")


@pytest.mark.parametrize("torque", TORQUES)
def test_cvode_matches_dop853(plant, torque):
    path, _ = plant
    res = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode",
                            relative_tolerance=1e-10, stop_time=T_END, output_interval=DT,
                            start_values={"u": torque},
                            output=["x[1]", "x[2]", "x[3]", "x[4]", "M", "der(x[2])"])
    assert res["time"][-1] == pytest.approx(T_END)
    ref = reference(torque, res["time"])
    err = np.max(np.abs(res["x[1]"] - ref[:, 0]))
    assert np.ptp(ref[:, 0]) > 1e-3  # the motion is non-trivial
    assert err <= 1e-7, f"max |x1_ME - x1_ref| = {err:.3e} rad"
    np.testing.assert_allclose(res["M"], [PLANT["M0"] + PLANT["Mamp"] * math.sin(PLANT["Mfreq"] * t)
                                          for t in res["time"]], rtol=0, atol=1e-12)
    # der(x[2]) is the FMU's own derivative at the recorded state: check it against the formula
    x = np.stack([res[f"x[{i}]"] for i in range(1, 5)], axis=1)
    want = [rhs(t, xi, torque)[1] for t, xi in zip(res["time"], x)]
    np.testing.assert_allclose(res["der(x[2])"], want, rtol=1e-12, atol=1e-9)


def test_co_simulation_still_works_from_the_same_archive(plant):
    path, _ = plant
    res = fmpy.simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=1.0,
                            output_interval=1e-3, output=["x[1]"])
    ref = reference(0.0, res["time"])
    assert np.max(np.abs(res["x[1]"] - ref[:, 0])) <= 1e-6


def test_controller_with_the_me_plant_tracks_like_the_cs_plant(require_fmu, tmp_path):
    """The controller FMU (CS, 1 ms) with the plant as Model Exchange, integrated over each
    communication interval by scipy's DOP853 through fmi2SetTime/SetContinuousStates/
    GetDerivatives (torque held), against the same loop with the CS plant (RK4, 0.5 ms): the
    tracking agrees to the integrators' tolerance."""
    import ctypes
    import sys
    from fmpy.fmi2 import FMU2Model, FMU2Slave

    sys.path.insert(0, str(require_fmu("FlexibleJoint").parents[1] / "python"))
    import cosim

    plant_path, ctrl_path = require_fmu("FlexibleJoint"), require_fmu("TsFuzzyMrac")
    t_end, h = 2.0, 1e-3
    cs = cosim.run_two_fmu(plant_path, ctrl_path, t_end, step=h, trajectory=("sine", 0.5, 1.0),
                           record_gains=False)

    def open_fmu(path, cls, name):
        md = fmpy.read_model_description(str(path))
        d = fmpy.extract(str(path), unzipdir=str(tmp_path / name))
        ident = (md.modelExchange if cls is FMU2Model else md.coSimulation).modelIdentifier
        f = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=ident, instanceName=name)
        return f, {v.name: v.valueReference for v in md.modelVariables}

    plant, pv = open_fmu(plant_path, FMU2Model, "me_plant")
    ctrl, cv = open_fmu(ctrl_path, FMU2Slave, "ctrl")
    n = int(round(t_end / h))
    times = np.arange(n + 1) * h
    qd = cosim.trajectory_derivs(cosim.normalize_trajectory(("sine", 0.5, 1.0)), times)
    vr_cin = [cv[s] for s in cosim.PLANT_STATE] + [cv[s] for s in cosim.TRAJECTORY_INPUTS]
    x = (ctypes.c_double * 4)()
    dx = (ctypes.c_double * 4)()
    for f in (plant, ctrl):
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
    plant.exitInitializationMode()
    plant.newDiscreteStates()
    plant.enterContinuousTimeMode()
    plant.getContinuousStates(x, 4)
    ctrl.setReal(vr_cin, list(x) + qd[:, 0].tolist())
    ctrl.exitInitializationMode()

    def rhs(t, state):
        plant.setTime(t)
        x[:] = state
        plant.setContinuousStates(x, 4)
        plant.getDerivatives(dx, 4)
        return list(dx)

    xs = np.empty((n + 1, 4))
    xs[0] = list(x)
    for k in range(n):
        ctrl.setReal(vr_cin, xs[k].tolist() + qd[:, k].tolist())
        ctrl.doStep(currentCommunicationPoint=times[k], communicationStepSize=h)
        plant.setReal([pv["u"]], ctrl.getReal([cv["u"]]))
        sol = solve_ivp(rhs, (times[k], times[k + 1]), xs[k], method="DOP853", rtol=1e-10,
                        atol=1e-12)
        assert sol.success, sol.message
        xs[k + 1] = sol.y[:, -1]
    for f in (plant, ctrl):
        f.terminate()
        f.freeInstance()
    err = np.max(np.abs(xs[:, 0] - cs["x1"]))
    print(f"ME plant vs CS plant in the loop: max |dx1| = {err:.3e} rad over {t_end} s")
    assert np.ptp(cs["x1"]) > 0.1
    assert err <= 1e-8, f"max |x1(ME plant) - x1(CS plant)| = {err:.3e} rad"
