"""Accuracy of FlexibleJoint's integrator against scipy DOP853 (rtol 1e-12, atol 1e-14), by
maxInternalStep, next to classical RK4 (the previous integrator, re-implemented here in Python
with the same zero-order hold) — the measurements behind docs/plant-integrator.md.

    .venv/bin/python benches/plant_integrator_accuracy.py [--fmu fmu/FlexibleJoint.fmu]

Cases, FMU stepped at 1 ms: "held" = the 30 s held torque profile of
tests/python/test_plant_accuracy_30s.py (torque changes every 10 ms, default parameters, from
rest at pi/6); "free" = 10 s, u = 0, constant mass, x0[2] = 1 rad/s (the energy test's case).
Prints the max abs error of each state over the run."""

from __future__ import annotations

import argparse
import math
import shutil
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import fmpy
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[1]
P = dict(I=0.03, J=0.004, L=1.0, g=9.8, k=31.0, M0=0.2687, Mamp=0.15, Mfreq=3.0 * math.pi)
X0 = (math.pi / 6, 0.0, math.pi / 6 + P["M0"] * P["g"] * P["L"] * math.sin(math.pi / 6) / P["k"], 0.0)
H = 1e-3


def held_torque(t):
    square = 1.0 if math.sin(2.0 * math.pi * 0.7 * t + 0.3) >= 0.0 else -1.0  # edges off the grid
    return 0.8 + 0.3 * math.sin(1.3 * t) + 0.1 * square + 0.05 * math.sin(17.0 * t)


CASES = {
    "held": dict(t_end=30.0, hold=10, torque=held_torque, mamp=P["Mamp"], x0=X0),
    "free": dict(t_end=10.0, hold=1, torque=lambda t: 0.0, mamp=0.0, x0=(X0[0], 1.0, X0[2], X0[3])),
}


def rhs(t, x, u, mamp):
    spring = P["k"] * (x[0] - x[2])
    m = P["M0"] + mamp * math.sin(P["Mfreq"] * t)
    return [x[1], (-m * P["g"] * P["L"] * math.sin(x[0]) - spring) / P["I"], x[3], (spring + u) / P["J"]]


def reference(c):
    x = np.array(c["x0"], dtype=float)
    out = [x.copy()]
    hold = c["hold"] * H
    for i in range(int(round(c["t_end"] / hold))):
        t0 = i * hold
        s = solve_ivp(rhs, (t0, t0 + hold), x, method="DOP853", rtol=1e-12, atol=1e-14,
                      args=(c["torque"](t0), c["mamp"]))
        x = s.y[:, -1]
        out.append(x.copy())
    return np.array(out)


def classical_rk4(c, max_step):
    n = max(1, math.ceil(H / max_step * (1 - 1e-12)))
    dt = H / n
    x = list(c["x0"])
    out = [x[:]]
    for k in range(int(round(c["t_end"] / H))):
        t = k * H
        if k % c["hold"] == 0:
            u = c["torque"](t)
        for i in range(n):
            ti = t + i * dt
            k1 = rhs(ti, x, u, c["mamp"])
            k2 = rhs(ti + dt / 2, [a + dt / 2 * b for a, b in zip(x, k1)], u, c["mamp"])
            k3 = rhs(ti + dt / 2, [a + dt / 2 * b for a, b in zip(x, k2)], u, c["mamp"])
            k4 = rhs(ti + dt, [a + dt * b for a, b in zip(x, k3)], u, c["mamp"])
            x = [a + dt / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(x, k1, k2, k3, k4)]
        if (k + 1) % c["hold"] == 0:
            out.append(x[:])
    return np.array(out)


def fmu_run(fmu, unzip, c, max_step):
    md = fmpy.read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="acc")
    s.instantiate()
    s.setupExperiment(startTime=0.0, stopTime=c["t_end"])
    s.setReal([vr["maxInternalStep"], vr["Mamp"], vr["x0[2]"]], [max_step, c["mamp"], c["x0"][1]])
    s.enterInitializationMode()
    s.exitInitializationMode()
    xs = [vr[f"x[{i}]"] for i in range(1, 5)]
    out = [s.getReal(xs)]
    for k in range(int(round(c["t_end"] / H))):
        t = k * H
        if k % c["hold"] == 0:
            s.setReal([vr["u"]], [c["torque"](t)])
        s.doStep(t, H)
        if (k + 1) % c["hold"] == 0:
            out.append(s.getReal(xs))
    s.terminate()
    s.freeInstance()
    return np.array(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(ROOT / "fmu" / "FlexibleJoint.fmu"))
    a = ap.parse_args()
    unzip = fmpy.extract(a.fmu)
    try:
        print("| case | integrator | maxInternalStep [s] | x1 [rad] | x2 [rad/s] | x3 [rad] | x4 [rad/s] |")
        print("|---|---|---|---|---|---|---|")
        for name, c in CASES.items():
            ref = reference(c)
            rows = [("FMU (exponential RK4)", m, fmu_run(a.fmu, unzip, c, m)) for m in (1e-3, 5e-4, 2.5e-4, 1e-4)]
            rows += [("classical RK4 (previous)", m, classical_rk4(c, m)) for m in (5e-4, 1e-4)]
            for label, m, x in rows:
                e = np.abs(x - ref).max(axis=0)
                print(f"| {name} | {label} | {m:g} | " + " | ".join(f"{v:.2e}" for v in e) + " |")
            sys.stdout.flush()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)


if __name__ == "__main__":
    main()
