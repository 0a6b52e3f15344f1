"""FlexibleJoint against an independent high-accuracy solution of Eq. (27) (docs/formulation.md D1: k/J in row 4).

The reference integrates each communication interval [t_k, t_k + h] separately with scipy's DOP853
at rtol = 1e-10, atol = 1e-12, with the torque held at u(t_k) (zero-order hold), which is the FMU's
documented input semantics (canInterpolateInputs = false)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fmpy
from conftest import FJ_VR, PLANT, PLANT_X0, SlaveFactory, run_steps

H = 1e-3
T_END = 5.0
N = int(round(T_END / H))


def zero_torque(t):
    return 0.0


def sine_torque(t):
    return 0.05 * math.sin(2.0 * t)


CASES = {"zero": zero_torque, "sine": sine_torque}


def mass(t, p=PLANT):
    return p["M0"] + p["Mamp"] * math.sin(p["Mfreq"] * t)


def reference(u_of_t, x0=PLANT_X0, p=PLANT, h=H, n=N):
    I, J, L, g, k = p["I"], p["J"], p["L"], p["g"], p["k"]
    M0, Mamp, Mfreq = p["M0"], p["Mamp"], p["Mfreq"]

    def rhs(t, x, u):
        x1, x2, x3, x4 = x
        spring = k * (x1 - x3)
        m = M0 + Mamp * math.sin(Mfreq * t)
        return [x2, (-m * g * L * math.sin(x1) - spring) / I, x4, (spring + u) / J]

    xs = np.empty((n + 1, 4))
    xs[0] = x0
    x = np.array(x0, dtype=float)
    for i in range(n):
        t0 = i * h
        u = u_of_t(t0)
        sol = solve_ivp(rhs, (t0, t0 + h), x, method="DOP853", rtol=1e-10, atol=1e-12, args=(u,))
        assert sol.success, sol.message
        x = sol.y[:, -1]
        xs[i + 1] = x
    return xs


@pytest.fixture(scope="module")
def references():
    return {name: reference(u) for name, u in CASES.items()}


@pytest.fixture(scope="module")
def fmu_runs(fj, slaves_module):
    runs = {}
    for name, u in CASES.items():
        s = slaves_module.new(fj, name=f"ref_{name}", init=True, stop_time=T_END)
        runs[name] = run_steps(s, 0.0, H, N, u_of_t=u)
    return runs


def holding_torque():
    """Motor torque that keeps the default initial state (link at pi/6, spring holding gravity)
    at rest when the mass is constant: row 4 of Eq. (27) needs u = k (x3 - x1) = M0 g L sin x1."""
    return PLANT["M0"] * PLANT["g"] * PLANT["L"] * math.sin(PLANT_X0[0])


def test_reference_self_consistency():
    """Sanity check of the reference: with constant mass and the holding torque nothing moves."""
    p = dict(PLANT, Mamp=0.0)
    u = holding_torque()
    xs = reference(lambda t: u, p=p, n=50)
    assert np.max(np.abs(xs - np.array(PLANT_X0))) < 1e-12


def test_fmu_rests_under_holding_torque(fj, slaves_module):
    s = slaves_module.new(fj, name="rest", init=True, start_values={FJ_VR["Mamp"]: 0.0})
    u = holding_torque()
    out = run_steps(s, 0.0, H, 500, u_of_t=lambda t: u)
    assert np.max(np.abs(out[:, :4] - np.array(PLANT_X0))) < 1e-12
    np.testing.assert_array_equal(out[:, 4], PLANT["M0"])


def test_initial_outputs_are_default_start(fmu_runs):
    for name, out in fmu_runs.items():
        np.testing.assert_array_equal(out[0, :4], PLANT_X0)


@pytest.mark.parametrize("case", list(CASES))
def test_link_angle_matches_reference(case, fmu_runs, references):
    out, ref = fmu_runs[case], references[case]
    err = np.max(np.abs(out[:, 0] - ref[:, 0]))
    # the motion must be non-trivial, or the comparison says little
    assert np.ptp(ref[:, 0]) > 1e-3
    assert err <= 1e-6, f"max |x1_fmu - x1_ref| = {err:.3e} rad"


@pytest.mark.parametrize("case", list(CASES))
def test_other_states_match_reference(case, fmu_runs, references):
    out, ref = fmu_runs[case], references[case]
    # observed ~1e-8, 1e-9, 1e-7; x2, x4 carry the fast 93.8 rad/s mode
    tol = {1: 1e-5, 2: 1e-6, 3: 1e-5}
    for j, t in tol.items():
        err = np.max(np.abs(out[:, j] - ref[:, j]))
        assert err <= t, f"x[{j + 1}]: max error {err:.3e} > {t}"


def test_mass_output_matches_formula(fmu_runs):
    t = np.arange(N + 1) * H
    m_ref = PLANT["M0"] + PLANT["Mamp"] * np.sin(PLANT["Mfreq"] * t)
    for name, out in fmu_runs.items():
        err = np.max(np.abs(out[:, 4] - m_ref))
        # identical formula; only the time value may differ by an ulp (t_k + h vs (k+1) h)
        assert err <= 1e-14, f"{name}: max |M - M(t)| = {err:.3e}"


def test_simulate_fmu_zero_and_sine_input(fj, fmu_runs, references):
    """fmpy.simulate_fmu with an input table sampled at the communication points: fmpy sets
    u(t_k) (its linear interpolation is exact at grid points) before each doStep."""
    t = np.arange(N + 1) * H
    for name, u in CASES.items():
        signal = np.array([(ti, u(ti)) for ti in t], dtype=[("time", np.float64), ("u", np.float64)])
        res = fmpy.simulate_fmu(str(fj.path), stop_time=T_END, output_interval=H, input=signal,
                                output=["x[1]", "x[2]", "x[3]", "x[4]", "M"])
        assert len(res) == N + 1
        np.testing.assert_allclose(res["time"], t, rtol=0, atol=1e-12)
        ref = references[name]
        err = np.max(np.abs(res["x[1]"] - ref[:, 0]))
        assert err <= 1e-6, f"{name}: simulate_fmu max |x1 - x1_ref| = {err:.3e}"
        # fmpy's loop is the same call sequence as our own loop
        np.testing.assert_allclose(res["x[1]"], fmu_runs[name][:, 0], rtol=0, atol=1e-12)


def test_variable_communication_steps(fj, slaves_module):
    """canHandleVariableCommunicationStepSize = true: irregular steps (not multiples of
    maxInternalStep) under zero torque still follow the reference."""
    rng = np.random.default_rng(1)
    steps = rng.uniform(1e-4, 2e-2, size=200)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    s = slaves_module.new(fj, name="varstep", init=True)
    x1 = [s.getReal([FJ_VR["x[1]"]])[0]]
    for tk, hk in zip(t[:-1], steps):
        s.doStep(currentCommunicationPoint=tk, communicationStepSize=hk)
        x1.append(s.getReal([FJ_VR["x[1]"]])[0])
    p = PLANT

    def rhs(tt, x):
        m = p["M0"] + p["Mamp"] * math.sin(p["Mfreq"] * tt)
        sp = p["k"] * (x[0] - x[2])
        return [x[1], (-m * p["g"] * p["L"] * math.sin(x[0]) - sp) / p["I"], x[3], sp / p["J"]]

    sol = solve_ivp(rhs, (0.0, t[-1]), PLANT_X0, method="DOP853", rtol=1e-11, atol=1e-12, t_eval=t)
    err = np.max(np.abs(np.array(x1) - sol.y[0]))
    assert err <= 1e-6, f"max |x1 - x1_ref| = {err:.3e} with irregular steps"


# ---------------------------------------------------------------------------------------------
# Friction (issue 17): viscous on both sides, smooth Coulomb on the motor, against the same scipy
# reference with the friction terms written here from their documented definition.

FRICTION = {"bLink": 0.02, "bMotor": 0.01, "tauCoulomb": 0.05, "coulombVelocity": 0.01}


def friction_reference(u_of_t, n=N, h=H, p=PLANT, f=FRICTION, x0=PLANT_X0):
    I, J, L, g, k = p["I"], p["J"], p["L"], p["g"], p["k"]
    M0, Mamp, Mfreq = p["M0"], p["Mamp"], p["Mfreq"]
    b1, b2, tc, vc = f["bLink"], f["bMotor"], f["tauCoulomb"], f["coulombVelocity"]

    def rhs(t, x, u):
        x1, x2, x3, x4 = x
        spring = k * (x1 - x3)
        m = M0 + Mamp * math.sin(Mfreq * t)
        return [x2, (-m * g * L * math.sin(x1) - spring - b1 * x2) / I, x4,
                (spring + u - b2 * x4 - tc * math.tanh(x4 / vc)) / J]

    xs = np.empty((n + 1, 4))
    xs[0] = x0
    x = np.array(x0, dtype=float)
    for i in range(n):
        t0 = i * h
        sol = solve_ivp(rhs, (t0, t0 + h), x, method="DOP853", rtol=1e-10, atol=1e-12,
                        args=(u_of_t(t0),))
        assert sol.success, sol.message
        x = sol.y[:, -1]
        xs[i + 1] = x
    return xs


def test_friction_matches_reference(fj):
    """Co-Simulation of the arm with friction (RK4 on the full right-hand side, 1 ms) against
    DOP853 at rtol 1e-10: the friction must be there (the frictionless reference differs by far
    more than the tolerance) and right."""
    n = 2000
    res = fmpy.simulate_fmu(str(fj.path), stop_time=n * H, output_interval=H,
                            start_values=FRICTION, output=["x[1]", "x[2]", "x[3]", "x[4]"])
    ref = friction_reference(zero_torque, n=n)
    free = reference(zero_torque, n=n)
    for j in range(4):
        got = res[f"x[{j + 1}]"]
        err = np.max(np.abs(got - ref[:, j]))
        assert err <= 2e-6 * max(1.0, np.max(np.abs(ref[:, j]))), f"x[{j + 1}]: {err:.3e}"
    assert np.max(np.abs(ref[:, 1] - free[:, 1])) > 1e-3, "friction changes the motion"
