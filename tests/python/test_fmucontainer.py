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

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
import cosim  # noqa: E402

RECIPE = ROOT / "docs" / "fmucontainer" / "FlexibleJointLoop.json"
STEP = 1e-3
T_END = 10.0
SINE = ("sine", 0.5, 1.0)
QD = ("qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4")
RMS_MAX = 0.02
MATCH_CLOSED_LOOP = 1e-9


@pytest.fixture(scope="module")
def fmus(require_fmu) -> dict:
    return {n: str(require_fmu(n)) for n in ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac")}


@pytest.fixture(scope="module")
def container(fmus, tmp_path_factory) -> str:
    exe = shutil.which("fmucontainer") or str(Path(sys.executable).with_name("fmucontainer"))
    if not Path(exe).exists():
        pytest.skip("fmucontainer (fmu-manipulation-toolbox) is not installed")
    d = tmp_path_factory.mktemp("fmucontainer")
    for n in ("FlexibleJoint", "TsFuzzyMrac"):
        shutil.copy(fmus[n], d)
    proc = subprocess.run([exe, "-container", str(RECIPE), "-fmu-directory", str(d)],
                          capture_output=True, text=True, timeout=120, cwd=d)
    out = d / "FlexibleJointLoop.fmu"
    assert proc.returncode == 0 and out.is_file(), (proc.stdout + proc.stderr)[-2000:]
    return str(out)


def run_container(path, start=None, trajectory=None):
    inp = None
    if trajectory is not None:
        t = np.arange(round(T_END / STEP) + 1) * STEP
        d = cosim.trajectory_derivs(trajectory, t)
        inp = np.zeros(t.size, dtype=[("time", float)] + [(n, float) for n in QD])
        inp["time"] = t
        for i, n in enumerate(QD):
            inp[n] = d[i]
    return fmpy.simulate_fmu(path, stop_time=T_END, step_size=STEP, output_interval=STEP,
                             input=inp, start_values=start or {}, output=["x[1]", "u"])


def two_fmu(fmus, trajectory=("regulation",), plant_start=None, controller_start=None):
    return cosim.run_two_fmu(fmus["FlexibleJoint"], fmus["TsFuzzyMrac"], T_END, step=STEP,
                             trajectory=trajectory, plant_start=plant_start or {},
                             controller_start=controller_start or {}, record_gains=False)


@pytest.mark.parametrize("reference_from_plant", [False, True])
def test_container_regulation_is_the_two_fmu_loop_bit_for_bit(fmus, container,
                                                               reference_from_plant):
    r = run_container(container, {"tsfuzzymrac.referenceFromPlant": reference_from_plant})
    ref = two_fmu(fmus, controller_start={"referenceFromPlant": reference_from_plant})
    d = float(np.abs(r["x[1]"] - ref["x1"]).max())
    print(f"[fmucontainer] referenceFromPlant={reference_from_plant}: max |dx1| = {d:.3g}")
    assert np.array_equal(r["time"], ref["time"])
    assert np.array_equal(r["x[1]"], ref["x1"]), f"container differs by {d:.3g} rad"
    assert np.array_equal(r["u"], ref["u"])


def test_container_tracking_matches_the_closed_loop(fmus, container, record_property):
    r = run_container(container, {"flexiblejoint.x0[1]": 0.0, "flexiblejoint.x0[3]": 0.0},
                      trajectory=SINE)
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
