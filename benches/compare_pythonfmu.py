"""Co-simulation cost of our TsFuzzyMrac FMU against the same controller written in Python/numpy
(benches/controller_numpy.py, packaged with pythonfmu 0.7.0), both driving our FlexibleJoint FMU
under fmpy's FMU2Slave in a Python master loop.

Run from the repository root after `cargo fmu`:

    .venv/bin/python benches/compare_pythonfmu.py [--reps 3] [--duration 30]

Experiment: plant from rest at 0 (x0 = 0), qd = 0.5 sin t, h = 1 ms, 30 s; per step the master
sets the controller's 9 inputs, steps it, reads u, sets the plant's u, steps it and reads x.
The two controllers run alternately, >= 3 repetitions each. Reported per controller: the median
wall time of the whole loop and the median time spent inside the controller's own calls
(fmi2SetReal of the inputs, fmi2DoStep, fmi2GetReal of u, each timed with perf_counter and summed),
the ratios python/ours, and the largest |x1(ours) - x1(python)| over the run (must be <= 1e-6 rad).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = ROOT / "fmu"
CONTROLLER_PY = ROOT / "benches" / "controller_numpy.py"
H = 1e-3
TOLERANCE = 1e-6  # rad, required agreement of the x1 trajectories
TARGET_RATIO = 50.0

CTRL_INPUTS = ["x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4"]
X_NAMES = ["x[1]", "x[2]", "x[3]", "x[4]"]


class Unpacked:
    """An extracted FMU: model description, value references by name, unzip directory."""

    def __init__(self, fmu: Path, workdir: Path):
        self.path = fmu
        self.md = read_model_description(str(fmu))
        self.dir = extract(str(fmu), unzipdir=str(workdir / fmu.stem))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def instantiate(self, name: str) -> FMU2Slave:
        s = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        s.instantiate()
        return s


def build_python_fmu(dest: Path) -> Path:
    """pythonfmu build -f benches/controller_numpy.py -d <dest>."""
    cmd = [sys.executable, "-m", "pythonfmu", "build", "-f", str(CONTROLLER_PY), "-d", str(dest)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    fmus = sorted(dest.glob("*.fmu"))
    if len(fmus) != 1:
        raise RuntimeError(f"pythonfmu build produced {fmus}")
    return fmus[0]


def desired(t: float) -> list[float]:
    """qd = 0.5 sin t and its first four derivatives."""
    s, c = math.sin(t), math.cos(t)
    return [0.5 * s, 0.5 * c, -0.5 * s, -0.5 * c, 0.5 * s]


def run(plant_fmu: Unpacked, ctrl_fmu: Unpacked, duration: float, raw: bool = False) -> dict:
    """One 30 s co-simulation; returns timings and the x1 trajectory."""
    plant = plant_fmu.instantiate("plant")
    ctrl = ctrl_fmu.instantiate("controller")
    steps = int(round(duration / H))
    pvr, cvr = plant_fmu.vr, ctrl_fmu.vr
    x0_vrs = [pvr[f"x0[{i}]"] for i in range(1, 5)]
    x_vrs = [pvr[n] for n in X_NAMES]
    pu = [pvr["u"]]
    c_in = [cvr[n] for n in CTRL_INPUTS]
    c_u = [cvr["u"]]

    for s in (plant, ctrl):
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    plant.setReal(x0_vrs, [0.0, 0.0, 0.0, 0.0])  # from rest at 0
    x = [0.0, 0.0, 0.0, 0.0]
    ctrl.setReal(c_in, x + desired(0.0))
    plant.exitInitializationMode()
    ctrl.exitInitializationMode()
    x = plant.getReal(x_vrs)

    x1 = np.empty(steps)
    xs = np.empty((steps, 4))  # plant state fed to the controller at each step
    u_trace = np.empty(steps)
    pc = time.perf_counter
    t_ctrl = 0.0
    if not raw:
        t_start = pc()
        for n in range(steps):
            t = n * H
            xs[n] = x
            inputs = list(x) + desired(t)
            a = pc()
            ctrl.setReal(c_in, inputs)
            ctrl.doStep(t, H)
            u = ctrl.getReal(c_u)
            b = pc()
            t_ctrl += b - a
            plant.setReal(pu, u)
            plant.doStep(t, H)
            x = plant.getReal(x_vrs)
            x1[n] = x[0]
            u_trace[n] = u[0]
    else:
        # The same calls on fmpy's loaded ctypes functions with preallocated arrays: the
        # cheapest a Python master can call an FMU (shows the floor of the per-call overhead).
        cf, pf = ctrl._functions, plant._functions
        c_set, c_step, c_get = cf["fmi2SetReal"], cf["fmi2DoStep"], cf["fmi2GetReal"]
        p_set, p_step, p_get = pf["fmi2SetReal"], pf["fmi2DoStep"], pf["fmi2GetReal"]
        cc, pcmp = ctrl.component, plant.component
        a_cin = (fmi2ValueReference * 9)(*c_in)
        a_in = (fmi2Real * 9)()
        a_cu = (fmi2ValueReference * 1)(*c_u)
        a_u = (fmi2Real * 1)()
        a_pu = (fmi2ValueReference * 1)(*pu)
        a_px = (fmi2ValueReference * 4)(*x_vrs)
        a_x = (fmi2Real * 4)(*x)
        t_start = pc()
        for n in range(steps):
            t = n * H
            xs[n] = a_x
            a_in[:] = list(a_x) + desired(t)
            a = pc()
            st = c_set(cc, a_cin, 9, a_in) | c_step(cc, t, H, 1) | c_get(cc, a_cu, 1, a_u)
            b = pc()
            t_ctrl += b - a
            st |= p_set(pcmp, a_pu, 1, a_u) | p_step(pcmp, t, H, 1) | p_get(pcmp, a_px, 4, a_x)
            if st:
                raise RuntimeError(f"fmi2 call failed at t = {t} (status bits {st})")
            x1[n] = a_x[0]
            u_trace[n] = a_u[0]
    t_loop = pc() - t_start

    for s in (ctrl, plant):
        s.terminate()
        s.freeInstance()
    tt = (np.arange(steps) + 1) * H
    rms = float(np.sqrt(np.mean((x1 - 0.5 * np.sin(tt)) ** 2)))
    return dict(loop=t_loop, ctrl=t_ctrl, x1=x1, xs=xs, u=u_trace, rms=rms, steps=steps)


def direct_python_step_time(xs: np.ndarray, u_ref: np.ndarray) -> tuple[float, float]:
    """The numpy controller's do_step alone, called from Python without FMI, fed the recorded
    plant states; returns (seconds summed over do_step calls, max |u - u_ref|)."""
    sys.path.insert(0, str(CONTROLLER_PY.parent))
    try:
        import controller_numpy
    finally:
        sys.path.pop(0)
    c = controller_numpy.TsFuzzyMracNumpy(instance_name="direct")
    c.x[:] = xs[0]
    c.qd[:] = desired(0.0)
    c.exit_initialization_mode()
    pc = time.perf_counter
    total, du = 0.0, 0.0
    for n in range(len(xs)):
        c.x[:] = xs[n]
        c.qd[:] = desired(n * H)
        a = pc()
        c.do_step(n * H, H)
        total += pc() - a
        du = max(du, abs(c.u - u_ref[n]))
    return total, du


def fmt(t: float) -> str:
    return f"{t * 1e3:9.1f} ms" if t < 10 else f"{t:9.2f} s "


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=3, help="repetitions per controller (>= 3)")
    ap.add_argument("--duration", type=float, default=30.0, help="simulated seconds")
    ap.add_argument("--no-raw", action="store_true",
                    help="skip the extra runs through fmpy's raw ctypes functions")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    args = ap.parse_args()
    reps = max(args.reps, 3)

    for name in ("FlexibleJoint", "TsFuzzyMrac"):
        if not (FMU_DIR / f"{name}.fmu").is_file():
            print(f"fmu/{name}.fmu not found: run `cargo fmu` first", file=sys.stderr)
            return 2

    work = Path(tempfile.mkdtemp(prefix="compare_pythonfmu_"))
    try:
        t0 = time.perf_counter()
        py_fmu_path = build_python_fmu(work / "build")
        t_build = time.perf_counter() - t0
        plant = Unpacked(FMU_DIR / "FlexibleJoint.fmu", work)
        ours = Unpacked(FMU_DIR / "TsFuzzyMrac.fmu", work)
        pyc = Unpacked(py_fmu_path, work)

        print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
              f"Python {platform.python_version()}, numpy {np.__version__}")
        print(f"built {py_fmu_path.name} with pythonfmu in {t_build:.1f} s; "
              f"{args.duration:g} s at h = {H * 1e3:g} ms, {reps} alternating repetitions each")

        kinds = [("ours", ours, False), ("python", pyc, False)]
        if not args.no_raw:
            kinds += [("ours_raw", ours, True), ("python_raw", pyc, True)]
        results = {k: [] for k, _, _ in kinds}
        for rep in range(reps):
            for kind, fmu, raw in kinds:
                r = run(plant, fmu, args.duration, raw)
                results[kind].append(r)
                print(f"  rep {rep + 1} {kind:<6}: loop {fmt(r['loop'])}, controller calls {fmt(r['ctrl'])}, "
                      f"RMS(x1 - qd) {r['rms']:.5f} rad")

        med = {k: (statistics.median(r["loop"] for r in v), statistics.median(r["ctrl"] for r in v))
               for k, v in results.items()}
        steps = results["ours"][0]["steps"]
        print()
        print(f"{'controller':<10} {'loop median':>14} {'per step':>10} {'ctrl calls median':>18} "
              f"{'per step':>10} {'RT factor (loop)':>17}")
        for k in results:
            loop, ctrl = med[k]
            print(f"{k:<10} {fmt(loop):>14} {loop / steps * 1e6:8.2f} µs {fmt(ctrl):>18} "
                  f"{ctrl / steps * 1e6:8.2f} µs {args.duration / loop:16.2f}×")
        loop_ratio = med["python"][0] / med["ours"][0]
        ctrl_ratio = med["python"][1] / med["ours"][1]
        plant_share = (med["ours"][0] - med["ours"][1]) / steps * 1e6
        print(f"ratio python/ours: whole loop {loop_ratio:.1f}×, controller calls {ctrl_ratio:.1f}× "
              f"(target >= {TARGET_RATIO:g}×: {'met' if ctrl_ratio >= TARGET_RATIO else 'MISSED'})")
        if "ours_raw" in med:
            print(f"ratio python/ours through raw ctypes calls: whole loop {med['python_raw'][0] / med['ours_raw'][0]:.1f}×, "
                  f"controller calls {med['python_raw'][1] / med['ours_raw'][1]:.1f}×  (supplementary)")
        print(f"(the rest of the loop, plant calls + master bookkeeping, costs {plant_share:.2f} µs per step)")

        t_direct, du_direct = direct_python_step_time(results["ours"][0]["xs"], results["ours"][0]["u"])
        print(f"numpy controller do_step alone (plain Python call, no FMI): {t_direct / steps * 1e6:.2f} µs per step "
              f"(max |u - u(ours)| = {du_direct:.1e}); fmi2 call overhead of the pythonfmu path "
              f"≈ {(med['python'][1] - t_direct) / steps * 1e6:.2f} µs per step")

        # Same trajectory? All runs of one controller must agree exactly; across controllers <= 1e-6.
        ref = results["ours"][0]["x1"]
        spread_ours = max(float(np.max(np.abs(r["x1"] - ref))) for k in results if k.startswith("ours")
                          for r in results[k])
        spread_py = max(float(np.max(np.abs(r["x1"] - results["python"][0]["x1"]))) for k in results
                        if k.startswith("python") for r in results[k])
        diff = float(np.max(np.abs(results["python"][0]["x1"] - ref)))
        du = float(np.max(np.abs(results["python"][0]["u"] - results["ours"][0]["u"])))
        ok = diff <= TOLERANCE
        print(f"max |x1(python) - x1(ours)| = {diff:.3e} rad (tolerance {TOLERANCE:g}: "
              f"{'ok' if ok else 'FAILED'}); max |u(python) - u(ours)| = {du:.3e} N.m; "
              f"run-to-run spread: ours {spread_ours:.1e}, python {spread_py:.1e}")
        return 0 if ok else 1
    finally:
        if args.keep:
            print(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
