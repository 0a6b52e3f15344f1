"""FlexibleJoint over 30 s against a tight independent reference: scipy's DOP853 at rtol = 1e-12,
atol = 1e-14 (Eq. (27), docs/formulation.md D1), each hold interval integrated on its own with the torque
held (zero-order hold, the FMU's input semantics).

The FMU steps at 1 ms (the closed loop's controller period) with its default maxInternalStep;
the torque changes every 10 ms (a held profile: offset, slow sine, square wave that kicks the
94 rad/s spring mode at every edge, 17 rad/s sine) and swings the arm over about 2.8 rad with
M(t) varying. The link and motor angles must stay within 1e-8 rad of the reference at every
hold point over the whole 30 s (docs/plant-integrator.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from conftest import FJ_VR, PLANT, PLANT_X0

H = 1e-3
HOLD = 10  # FMU steps per torque value
T_END = 30.0
N = int(round(T_END / H))


def torque(t: float) -> float:
    square = 1.0 if math.sin(2.0 * math.pi * 0.7 * t + 0.3) >= 0.0 else -1.0  # edges off the grid
    return 0.8 + 0.3 * math.sin(1.3 * t) + 0.1 * square + 0.05 * math.sin(17.0 * t)


@pytest.fixture(scope="module")
def reference():
    p = PLANT
    I, J, L, g, k = p["I"], p["J"], p["L"], p["g"], p["k"]
    M0, Mamp, Mfreq = p["M0"], p["Mamp"], p["Mfreq"]

    def rhs(t, x, u):
        spring = k * (x[0] - x[2])
        m = M0 + Mamp * math.sin(Mfreq * t)
        return [x[1], (-m * g * L * math.sin(x[0]) - spring) / I, x[3], (spring + u) / J]

    x = np.array(PLANT_X0, dtype=float)
    out = [x.copy()]
    hold = HOLD * H
    for i in range(N // HOLD):
        t0 = i * hold
        sol = solve_ivp(rhs, (t0, t0 + hold), x, method="DOP853", rtol=1e-12, atol=1e-14,
                        args=(torque(t0),))
        assert sol.success, sol.message
        x = sol.y[:, -1]
        out.append(x.copy())
    return np.array(out)


def run_fmu(fj, slaves, max_step=None):
    start = {} if max_step is None else {FJ_VR["maxInternalStep"]: max_step}
    s = slaves.new(fj, name=f"acc30_{max_step}", init=True, start_values=start, stop_time=T_END)
    vrs = [FJ_VR[f"x[{i}]"] for i in range(1, 5)]
    out = [s.getReal(vrs)]
    for k in range(N):
        t = k * H
        if k % HOLD == 0:
            s.setReal([FJ_VR["u"]], [torque(t)])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        if (k + 1) % HOLD == 0:
            out.append(s.getReal(vrs))
    return np.array(out)


def test_default_step_stays_within_1e8_rad_over_30s(fj, slaves_module, reference):
    assert np.ptp(reference[:, 0]) > 1.0, "the profile must swing the arm"
    x = run_fmu(fj, slaves_module)
    err = np.abs(x - reference).max(axis=0)
    assert err[0] <= 1e-8, f"link angle: max error {err[0]:.3e} rad"
    assert err[2] <= 1e-8, f"motor angle: max error {err[2]:.3e} rad"
    # velocities carry the fast mode (observed ~1e-9 and ~3e-9 rad/s)
    assert err[1] <= 1e-7 and err[3] <= 1e-7, f"velocity errors {err[1]:.3e}, {err[3]:.3e}"


def test_error_converges_at_fourth_order(fj, slaves_module, reference):
    """Halving the internal step cuts the error by about 2^4: the error measured above is the
    integrator's, resolved by the reference, not the reference's own."""
    e1 = np.abs(run_fmu(fj, slaves_module, 5e-4)[:, 0] - reference[:, 0]).max()
    e2 = np.abs(run_fmu(fj, slaves_module, 2.5e-4)[:, 0] - reference[:, 0]).max()
    assert e2 < e1 / 6.0, f"{e1:.3e} -> {e2:.3e}"
