"""The plant FMUs Pendulum and MotorPendulum (docs/plants.md) against references written here.

- Model Exchange, FMI 2.0 and 3.0: the derivatives at random states, inputs and parameter values
  are the right-hand sides of the equations below, written out in this file.
- Co-Simulation, FMI 2.0 and 3.0: a 3 s run with a held input that changes every step, against
  scipy's DOP853 (rtol 1e-12) integrating each communication interval with the input of its start
  (zero-order hold, the FMUs' documented input semantics), parameters away from the defaults.
- Model Exchange integrated by fmpy's CVode against the same DOP853 solution.
- The sensors: y[1] is x[1] rounded to the 16-bit encoder's 2 pi / 65536, y[2] the exact velocity.

    Pendulum       J q'' = u - b q' - m g l sin q
    MotorPendulum  La i' = v - Ra i - Kt q',   J q'' = Kt i - b q' - m g l sin q
"""

from __future__ import annotations

import ctypes
import math
import shutil

import numpy as np
import pytest
from scipy.integrate import solve_ivp

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi2 import FMU2Model, FMU2Slave  # noqa: E402
from fmpy.fmi3 import FMU3Model, FMU3Slave  # noqa: E402

from conftest import FMU_DIR  # noqa: E402

# Independent copies of the defaults (docs/plants.md).
PENDULUM = dict(J=0.006, b=0.002, m=0.2, g=9.81, l=0.15)
MOTOR = dict(PENDULUM, Ra=2.0, La=0.002, Kt=0.25)
INPUT = {"Pendulum": "u", "MotorPendulum": "v"}
NX = {"Pendulum": 2, "MotorPendulum": 3}
# Parameters away from the defaults, so a default hard-wired anywhere shows.
OFF = {"Pendulum": dict(J=0.0081, b=0.011, m=0.26, g=9.78, l=0.13),
       "MotorPendulum": dict(J=0.0052, b=0.004, m=0.17, g=9.79, l=0.16, Ra=2.6, La=0.0015,
                             Kt=0.21)}
H = 1e-3


def rhs(name: str, p: dict, x, w_in: float):
    if name == "Pendulum":
        q, w = x
        return [w, (w_in - p["b"] * w - p["m"] * p["g"] * p["l"] * math.sin(q)) / p["J"]]
    q, w, i = x
    return [w,
            (p["Kt"] * i - p["b"] * w - p["m"] * p["g"] * p["l"] * math.sin(q)) / p["J"],
            (w_in - p["Ra"] * i - p["Kt"] * w) / p["La"]]


def signal(name: str, t: float) -> float:
    """A held input that swings the pendulum to about 0.5 rad (and a step at t = 1.5 s)."""
    scale = 0.15 if name == "Pendulum" else 1.2
    return scale * (math.sin(2.0 * t) + (0.5 if t >= 1.5 else 0.0))


def fmu_path(name: str, version: str):
    p = FMU_DIR / (f"fmi3/{name}.fmu" if version == "3" else f"{name}.fmu")
    if not p.is_file():
        pytest.skip(f"{p} has not been built (run `cargo fmu`)")
    return p


class Opened:
    """An extracted FMU instantiated as `kind` ('ME' or 'CS') of FMI `version`."""

    def __init__(self, name: str, version: str, kind: str):
        path = fmu_path(name, version)
        self.md = fmpy.read_model_description(str(path))
        self.dir = fmpy.extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        cls = {("2", "ME"): FMU2Model, ("2", "CS"): FMU2Slave,
               ("3", "ME"): FMU3Model, ("3", "CS"): FMU3Slave}[(version, kind)]
        ident = (self.md.modelExchange if kind == "ME" else self.md.coSimulation).modelIdentifier
        self.fmu = cls(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=ident,
                       instanceName="plant")
        self.version = version
        self.fmu.instantiate()

    def set(self, values: dict):
        vrs = [self.vr[k] for k in values]
        if self.version == "2":
            self.fmu.setReal(vrs, list(values.values()))
        else:
            self.fmu.setFloat64(vrs, list(values.values()))

    def get(self, names) -> list[float]:
        vrs = [self.vr[k] for k in names]
        return self.fmu.getReal(vrs) if self.version == "2" else self.fmu.getFloat64(vrs)

    def init(self, values: dict):
        if self.version == "2":
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        self.set(values)
        self.fmu.exitInitializationMode()

    def close(self):
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


def state_names(name: str) -> list[str]:
    return [f"x[{k}]" for k in range(1, NX[name] + 1)]


@pytest.mark.parametrize("version", ["2", "3"])
@pytest.mark.parametrize("name", ["Pendulum", "MotorPendulum"])
def test_model_exchange_derivatives_are_the_equations(name, version):
    f = Opened(name, version, "ME")
    try:
        if version == "2":
            assert [d.variable.name for d in f.md.derivatives] == [
                f"der({s})" for s in state_names(name)]
        p = OFF[name]
        f.init(p)
        if version == "2":
            f.fmu.newDiscreteStates()
        else:
            f.fmu.updateDiscreteStates()
        f.fmu.enterContinuousTimeMode()
        n = NX[name]
        rng = np.random.default_rng(21)
        x, dx = (ctypes.c_double * n)(), (ctypes.c_double * n)()
        for _ in range(50):
            state = rng.uniform(-4.0, 4.0, n)
            w_in = float(rng.uniform(-3.0, 3.0))
            f.fmu.setTime(float(rng.uniform(0.0, 10.0)))
            x[:] = list(state)
            f.fmu.setContinuousStates(x, n)
            f.set({INPUT[name]: w_in})
            if version == "2":
                f.fmu.getDerivatives(dx, n)
            else:
                f.fmu.getContinuousStateDerivatives(dx, n)
            want = rhs(name, p, state, w_in)
            np.testing.assert_allclose(list(dx), want, rtol=1e-13, atol=1e-13)
    finally:
        f.close()


def reference(name: str, p: dict, x0, n: int) -> np.ndarray:
    xs = np.empty((n + 1, len(x0)))
    xs[0] = x = np.array(x0, dtype=float)
    for k in range(n):
        t0 = k * H
        sol = solve_ivp(lambda t, y: rhs(name, p, y, signal(name, t0)), (t0, t0 + H), x,
                        method="DOP853", rtol=1e-12, atol=1e-14)
        assert sol.success, sol.message
        xs[k + 1] = x = sol.y[:, -1]
    return xs


# Largest |x - x_ref| over the run allowed per state, against the DOP853 solution: RK4's error at
# the FMUs' sub-steps (1 ms for Pendulum, 50 us for MotorPendulum: 0.05 / (Ra/La)), about 10 times
# what was measured (Pendulum 2.5e-11 rad, 1.6e-10 rad/s; MotorPendulum 5.5e-14 rad, 8.6e-11 rad/s,
# 3.7e-9 A).
CS_TOL = {"Pendulum": (3e-10, 2e-9), "MotorPendulum": (1e-12, 1e-9, 4e-8)}


@pytest.fixture(scope="module")
def references():
    out = {}
    for name in ("Pendulum", "MotorPendulum"):
        x0 = [0.3, -0.5] + ([0.2] if name == "MotorPendulum" else [])
        out[name] = x0, reference(name, OFF[name], x0, 3000)
    return out


@pytest.mark.parametrize("version", ["2", "3"])
@pytest.mark.parametrize("name", ["Pendulum", "MotorPendulum"])
def test_co_simulation_matches_dop853(name, version, references, record_property):
    x0, ref = references[name]
    f = Opened(name, version, "CS")
    try:
        starts = dict(OFF[name], **{f"x0[{k + 1}]": v for k, v in enumerate(x0)})
        if version == "3":
            # FMI 3.0 arrays: x0 is one variable of shape (n,)
            starts = dict(OFF[name])
            f.fmu.enterInitializationMode(startTime=0.0)
            f.set(starts)
            f.fmu.setFloat64([f.vr["x0"]], list(x0))
            f.fmu.exitInitializationMode()
            read = lambda: list(f.fmu.getFloat64([f.vr["x"]], nValues=len(x0)))  # noqa: E731
        else:
            f.init(starts)
            read = lambda: f.get(state_names(name))  # noqa: E731
        got = np.empty_like(ref)
        got[0] = read()
        for k in range(len(ref) - 1):
            f.set({INPUT[name]: signal(name, k * H)})
            f.fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            got[k + 1] = read()
    finally:
        f.close()
    assert np.ptp(ref[:, 0]) > 0.5, "the motion should reach the 0.5 rad scale"
    err = np.max(np.abs(got - ref), axis=0)
    record_property(f"cs_error_{name}_fmi{version}", err.tolist())
    print(f"[plants] {name} FMI {version} CS: max |x - x_DOP853| = {err}")
    assert np.all(err <= CS_TOL[name]), err


@pytest.mark.parametrize("version", ["2", "3"])
@pytest.mark.parametrize("name", ["Pendulum", "MotorPendulum"])
def test_model_exchange_by_cvode_matches_dop853(name, version):
    w_in = 0.1 if name == "Pendulum" else 0.8
    x0 = [0.0] * NX[name]  # the default: at rest, hanging (a step of the input from there)
    starts = {INPUT[name]: w_in}
    res = fmpy.simulate_fmu(str(fmu_path(name, version)), fmi_type="ModelExchange",
                            solver="CVode", relative_tolerance=1e-10, stop_time=3.0,
                            output_interval=0.01, start_values=starts)
    sol = solve_ivp(lambda t, y: rhs(name, MOTOR if name == "MotorPendulum" else PENDULUM, y,
                                     w_in),
                    (0.0, 3.0), x0, method="DOP853", rtol=1e-12, atol=1e-14,
                    t_eval=res["time"])
    q = res["x[1]"] if version == "2" else res["x"][:, 0]
    assert np.ptp(sol.y[0]) > 0.1
    assert np.max(np.abs(q - sol.y[0])) <= 1e-7


@pytest.mark.parametrize("name", ["Pendulum", "MotorPendulum"])
def test_sensors_quantise_the_angle_to_16_bits(name):
    f = Opened(name, "2", "CS")
    try:
        f.init({"x0[1]": 0.3})
        step = 2.0 * math.pi / 65536
        rounded = 0
        for k in range(400):
            f.set({INPUT[name]: signal(name, k * H)})
            f.fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            q, w, y1, y2 = f.get(["x[1]", "x[2]", "y[1]", "y[2]"])
            assert y1 == round(q / step) * step
            assert abs(y1 - q) <= 0.5 * step
            assert y2 == w
            rounded += y1 != q
        assert rounded > 390
    finally:
        f.close()
