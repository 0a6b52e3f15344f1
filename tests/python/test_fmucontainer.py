"""The documented fmucontainer recipe (docs/masters.md, docs/fmucontainer/FlexibleJointLoop.json).

fmu-manipulation-toolbox's ``fmucontainer`` builds one container FMU of TsFuzzyMrac + FlexibleJoint:
sequential (controller first, then plant: Gauss-Seidel), internal step 1 ms, the trajectory
inputs qd, qd_d1..qd_d4 and the parameters of both FMUs exposed. fmpy then simulates the
container, and the result is compared with the run of ``cosim.run_two_fmu`` (Gauss-Seidel, the
controller's inputs set inside initialization mode):

- regulation from rest at pi/6, referenceFromPlant off: bit for bit;
- regulation, referenceFromPlant on: bit for bit, because the controller takes its first sample
  at the first fmi2DoStep (the container sets the looped inputs only after initialization);
- tracking 0.5 sin t from rest at 0 (qd and derivatives fed as container inputs): bit for bit,
  RMS(x1 - qd) <= 0.02 rad, and the closed-loop FMU FlexibleJointMrac to <= 1e-9 rad.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
import containers  # noqa: E402
import cosim  # noqa: E402

RECIPE = containers.RECIPES / "FlexibleJointLoop.json"
STEP = 1e-3
T_END = 10.0
SINE = ("sine", 0.5, 1.0)
RMS_MAX = 0.02
MATCH_CLOSED_LOOP = 1e-9


@pytest.fixture(scope="module")
def fmus(require_fmu) -> dict:
    return {n: str(require_fmu(n)) for n in ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac")}


@pytest.fixture(scope="module")
def container(fmus, tmp_path_factory) -> str:
    if containers.executable() is None:
        pytest.skip("fmucontainer (fmu-manipulation-toolbox) is not installed")
    d = tmp_path_factory.mktemp("fmucontainer")
    return str(containers.build(RECIPE, [fmus["FlexibleJoint"], fmus["TsFuzzyMrac"]], "2", d))


def run_container(path, fmus, plant=None, controller=None, trajectory=None):
    """The container under fmpy; parameters by the embedded FMUs' own names."""
    return containers.simulate(path, T_END, {fmus["FlexibleJoint"]: plant or {},
                                             fmus["TsFuzzyMrac"]: controller or {}}, trajectory, STEP)


def two_fmu(fmus, trajectory=("regulation",), plant_start=None, controller_start=None):
    return cosim.run_two_fmu(fmus["FlexibleJoint"], fmus["TsFuzzyMrac"], T_END, step=STEP,
                             trajectory=trajectory, plant_start=plant_start or {},
                             controller_start=controller_start or {}, record_gains=False)


@pytest.mark.parametrize("reference_from_plant", [False, True])
def test_container_regulation_is_the_two_fmu_loop_bit_for_bit(fmus, container,
                                                               reference_from_plant):
    r = run_container(container, fmus, controller={"referenceFromPlant": reference_from_plant})
    ref = two_fmu(fmus, controller_start={"referenceFromPlant": reference_from_plant})
    d = float(np.abs(r["x[1]"] - ref["x1"]).max())
    print(f"[fmucontainer] referenceFromPlant={reference_from_plant}: max |dx1| = {d:.3g}")
    assert np.array_equal(r["time"], ref["time"])
    assert np.array_equal(r["x[1]"], ref["x1"]), f"container differs by {d:.3g} rad"
    assert np.array_equal(r["u"], ref["u"])


def test_container_tracking_matches_the_closed_loop(fmus, container, record_property):
    r = run_container(container, fmus, plant={"x0[1]": 0.0, "x0[3]": 0.0}, trajectory=SINE)
    ref = two_fmu(fmus, SINE, plant_start={"x0[1]": 0.0, "x0[3]": 0.0})
    cl = fmpy.simulate_fmu(fmus["FlexibleJointMrac"], stop_time=T_END, output_interval=STEP,
                           start_values={"x0[1]": 0.0, "x0[3]": 0.0}, output=["x[1]"])
    rms = cosim.rms(r["x[1]"] - ref["qd"])
    d_cl = float(np.abs(r["x[1]"] - cl["x[1]"]).max())
    record_property("fmucontainer_track_rms", rms)
    record_property("fmucontainer_vs_closed_loop_max_dx1", d_cl)
    print(f"[fmucontainer] tracking RMS = {rms:.4g} rad, vs closed loop {d_cl:.3g} rad")
    assert np.array_equal(r["x[1]"], ref["x1"])
    assert rms <= RMS_MAX
    assert d_cl <= MATCH_CLOSED_LOOP
