"""Energy conservation of FlexibleJoint with constant mass and no torque (an invariant of Eq. (27)
that is independent of any reference solution)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import FJ_VR, PLANT, run_steps

H = 1e-3
T_END = 10.0
N = int(round(T_END / H))


def energy(x, p=PLANT):
    """E = 1/2 I x2^2 + 1/2 J x4^2 + 1/2 k (x1 - x3)^2 + M0 g L (1 - cos x1)."""
    x1, x2, x3, x4 = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    return (0.5 * p["I"] * x2**2 + 0.5 * p["J"] * x4**2 + 0.5 * p["k"] * (x1 - x3) ** 2
            + p["M0"] * p["g"] * p["L"] * (1.0 - np.cos(x1)))


@pytest.fixture(scope="module")
def run(fj, slaves_module):
    start = {FJ_VR["Mamp"]: 0.0, FJ_VR["x0[2]"]: 1.0}
    s = slaves_module.new(fj, name="energy", init=True, start_values=start, stop_time=T_END)
    return run_steps(s, 0.0, H, N, u_of_t=lambda t: 0.0)


def test_start_values_were_applied(run):
    assert run[0, 1] == 1.0
    np.testing.assert_array_equal(run[:, 4], PLANT["M0"])  # Mamp = 0 -> M(t) = M0


def test_motion_is_not_trivial(run):
    # energy moves between the forms: kinetic link energy must vary substantially
    ke = 0.5 * PLANT["I"] * run[:, 1] ** 2
    assert np.ptp(ke) > 0.1 * energy(run[:1])[0]
    assert np.ptp(run[:, 0]) > 0.1


def test_energy_drift(run):
    e = energy(run)
    drift = np.max(np.abs(e - e[0])) / e[0]
    assert drift < 1e-8, f"relative energy drift {drift:.3e} over {T_END} s"


def test_energy_not_conserved_with_varying_mass(fj, slaves_module):
    """Control: with M(t) varying (Mamp = 0.15) the same measure does change, so the drift test
    above can fail."""
    start = {FJ_VR["x0[2]"]: 1.0}
    s = slaves_module.new(fj, name="energy_mt", init=True, start_values=start)
    out = run_steps(s, 0.0, H, 2000, u_of_t=lambda t: 0.0)
    e = energy(out)
    assert np.max(np.abs(e - e[0])) / e[0] > 1e-4
