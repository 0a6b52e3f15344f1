"""The plant and controller FMUs under independent co-simulation masters.

1. ``cosim.run_two_fmu`` (fmpy FMU2Slave, Gauss-Seidel, 1 ms): FlexibleJoint + TsFuzzyMrac must
   reproduce the closed-loop FMU FlexibleJointMrac (same parameters) to <= 1e-9 rad in x1 at
   every point and meet RMS(x1 - qd) <= 0.02 rad tracking 0.5 sin t from rest at 0.
2. A third-party plant FMU built here with pythonfmu 0.7.0 (Eq. (27), M(t), RK4, torque held,
   internal step 5e-4, FlexibleJoint's names and defaults) co-simulated with TsFuzzyMrac:
   RMS <= 0.02 and x1 within 1e-6 rad of the Rust-plant run.
3. libcosim (DNV, via libcosimpy 0.0.6), in a subprocess: plant + controller connected u -> u,
   x[i] -> x[i], 1 ms. libcosim's fixed-step algorithm is Jacobi-like (the torque reaches the
   plant one step late). Regulation from rest at pi/6 runs libcosim's own loop (simulate_until):
   max |x1| over t >= 5 s <= 1e-3. Tracking steps the execution from Python and overrides qd and
   its derivatives before every step with the override manipulator: RMS <= 0.02. Both must
   agree with ``cosim.run_two_fmu(..., scheme="jacobi")`` to <= 1e-9 rad (an independent check
   of the delay model), and are compared with the fmpy closed-loop results.

Every run uses the conservative design (ESO, ω0 = 20, γ̄ = 100, unnormalised: ``CONSERVATIVE``),
whose torque stays below 5 N·m from rest at π/6; the faster default design saturates the first few
samples there (test_sensors.py tests it). libcosim can set its Real and Boolean parameters.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
import cosim  # noqa: E402

FROM_ZERO = {"x0[1]": 0.0, "x0[3]": 0.0}
SINE = ("sine", 0.5, 1.0)
MODELS = {"EFM": 1, "LFM": 2}
T_TRACK = 30.0
T_REG = 10.0
STEP = 1e-3

RMS_MAX = 0.02
MATCH_CLOSED_LOOP = 1e-9  # rad
MATCH_PY_PLANT = 1e-6  # rad
REG_MAX = 1e-3  # rad
U_MAX = 5.0
# Regulation from pi/6 with the torque one step late (libcosim, Jacobi): the start-up torque of the
# default design peaks at 5.2 N.m there (3.4 N.m in the closed loop, where the 5 N.m bar is
# asserted: tests/python/test_robust.py).
U_MAX_JACOBI_REGULATION = 5.5
CONSERVATIVE = {"omega0": 20.0, "gammaBar": 100.0, "normalized": False}
SUBPROCESS_TIMEOUT = 180  # s


def report(record_property, name, value):
    record_property(name, value)
    print(f"[cosim] {name} = {value}")


@pytest.fixture(scope="module")
def fmus(require_fmu) -> dict:
    return {n: str(require_fmu(n)) for n in ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac")}


class Cache(dict):
    def get_or(self, key, make):
        if key not in self:
            self[key] = make()
        return self[key]


@pytest.fixture(scope="module")
def cache() -> Cache:
    return Cache()


def closed_loop(fmus, cache, model="EFM", stop_time=T_TRACK, **start):
    sv = {**CONSERVATIVE, "fuzzyModel": MODELS[model], **start}
    key = ("closed", stop_time, tuple(sorted(sv.items())))
    return cache.get_or(key, lambda: fmpy.simulate_fmu(
        fmus["FlexibleJointMrac"], stop_time=stop_time, output_interval=STEP, start_values=sv))


def two_fmu(fmus, cache, model="EFM", trajectory=SINE, stop_time=T_TRACK, plant_start=FROM_ZERO,
            scheme="gauss-seidel", plant=None):
    plant = plant or fmus["FlexibleJoint"]
    key = ("two", plant, model, trajectory, stop_time, tuple(sorted(plant_start.items())), scheme)
    return cache.get_or(key, lambda: cosim.run_two_fmu(
        plant, fmus["TsFuzzyMrac"], stop_time, step=STEP, trajectory=trajectory,
        plant_start=plant_start, controller_start={**CONSERVATIVE, "fuzzyModel": MODELS[model]},
        scheme=scheme))


# --------------------------------------------------------------------------------------------
# cosim.py itself


def test_trajectory_derivs_match_the_closed_loop_generator(fmus):
    t = np.linspace(0.0, 3.0, 3001)
    # sine: each derivative is the central difference of the one below
    d = cosim.trajectory_derivs(SINE, t)
    assert d.shape == (5, t.size)
    for i in range(1, 5):
        assert np.allclose(d[i][1:-1], np.gradient(d[i - 1], t)[1:-1], rtol=0, atol=1e-6)
    # smooth step: the derivatives of amp*s(t/T), s = tau^5 (126 - 420 tau + ... + 70 tau^4)
    s = np.polynomial.Polynomial([0, 0, 0, 0, 0, 126, -420, 540, -315, 70])
    d = cosim.trajectory_derivs(("smoothstep", 0.7, 2.0), t)
    rising = (t > 0) & (t < 2.0)
    for i in range(5):
        exact = np.where(rising, 0.7 * s.deriv(i)(t / 2.0) / 2.0**i if i else 0.7 * s(t / 2.0),
                         0.7 * (t >= 2.0) if i == 0 else 0.0)
        assert np.abs(d[i] - exact).max() <= 1e-10 * max(1.0, np.abs(exact).max()), i
    assert np.all(cosim.trajectory_derivs("regulation", t) == 0.0)
    assert cosim.trajectory_derivs(("smoothstep", 0.7, 2.0), 5.0).tolist() == [0.7, 0, 0, 0, 0]
    with pytest.raises(ValueError):
        cosim.trajectory_derivs(("sine", 1.0), 0.0)
    # the closed-loop FMU's qd output (trajectory 1 / 2 / 3) equals trajectory_derivs()[0]
    for traj, spec in ((1, ("regulation",)), (2, ("sine", 0.3, 2.0)), (3, ("smoothstep", 0.7, 2.0))):
        r = fmpy.simulate_fmu(fmus["FlexibleJointMrac"], stop_time=3.0, output_interval=STEP,
                              start_values={"trajectory": traj, "qdAmp": spec[1] if traj > 1 else 0.5,
                                            "qdFreq": 2.0, "qdRiseTime": 2.0},
                              output=["qd"])
        q = cosim.trajectory_derivs(spec, r["time"])[0]
        assert np.abs(r["qd"] - q).max() <= 1e-12, traj


# --------------------------------------------------------------------------------------------
# 1. fmpy two-FMU master == closed-loop FMU


@pytest.mark.parametrize("model", MODELS)
def test_two_fmu_cosim_matches_closed_loop_fmu(fmus, cache, model, record_property):
    two = two_fmu(fmus, cache, model)
    cl = closed_loop(fmus, cache, model, **FROM_ZERO)
    assert len(two["time"]) == len(cl) == round(T_TRACK / STEP) + 1
    assert np.abs(two["time"] - cl["time"]).max() <= 1e-9
    dx1 = float(np.abs(two["x1"] - cl["x[1]"]).max())
    du = float(np.abs(two["u"] - cl["u"]).max())
    dk = max(float(np.abs(two[g] - cl[g]).max()) for g in cosim.GAIN_NAMES)
    rms = cosim.rms(two["x1"] - two["qd"])
    report(record_property, f"two_fmu_vs_closed_max_dx1_{model}", dx1)
    report(record_property, f"two_fmu_vs_closed_max_du_{model}", du)
    report(record_property, f"two_fmu_vs_closed_max_dgain_{model}", dk)
    report(record_property, f"two_fmu_rms_{model}", rms)
    assert dx1 <= MATCH_CLOSED_LOOP, f"{model}: two-FMU x1 differs from closed loop by {dx1:.3g}"
    assert du <= 1e-8, f"{model}: torque differs by {du:.3g}"
    assert np.allclose(two["qd"], cl["qd"], rtol=0, atol=1e-12)
    assert rms <= RMS_MAX, f"{model}: RMS = {rms:.5f}"
    assert np.abs(two["u"]).max() <= U_MAX


def test_run_two_fmu_rejects_bad_arguments(fmus):
    with pytest.raises(ValueError):
        cosim.run_two_fmu(fmus["FlexibleJoint"], fmus["TsFuzzyMrac"], 0.0105, step=1e-3)
    with pytest.raises(ValueError):
        cosim.run_two_fmu(fmus["FlexibleJoint"], fmus["TsFuzzyMrac"], 1.0, scheme="parallel")


# --------------------------------------------------------------------------------------------
# 2. third-party plant FMU built with pythonfmu

PY_PLANT_SOURCE = textwrap.dedent('''
    """FlexibleJoint re-implemented as a pythonfmu slave: Eq. (27) with M(t), RK4, torque held."""
    import math

    from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real

    DEFAULTS = dict(I=0.03, J=0.004, L=1.0, g=9.8, k=31.0, M0=0.2687, Mamp=0.15,
                    Mfreq=3.0 * math.pi)


    class PyFlexibleJoint(Fmi2Slave):
        description = "flexible-joint arm (pythonfmu re-implementation of FlexibleJoint)"

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.p = dict(DEFAULTS)
            q0 = math.pi / 6
            self.x0 = [q0, 0.0, q0 + self.p["M0"] * self.p["g"] * self.p["L"] * math.sin(q0)
                       / self.p["k"], 0.0]
            self.maxInternalStep = 5e-4
            self.x = list(self.x0)
            self.u = 0.0
            self.M = self.p["M0"]
            self.t0 = 0.0
            cont, fixed = Fmi2Variability.continuous, Fmi2Variability.fixed
            self.register_variable(Real("u", causality=Fmi2Causality.input, variability=cont))
            for i in range(4):
                self.register_variable(Real(f"x[{i + 1}]", causality=Fmi2Causality.output,
                                            variability=cont, initial=Fmi2Initial.calculated,
                                            getter=lambda i=i: self.x[i]))
            self.register_variable(Real("M", causality=Fmi2Causality.output, variability=cont,
                                        initial=Fmi2Initial.calculated))

            def par(name, getter, setter, variability=fixed):
                self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                            variability=variability, initial=Fmi2Initial.exact,
                                            getter=getter, setter=setter))

            # The physical parameters are tunable, as in FlexibleJoint (read at every step).
            for n in DEFAULTS:
                par(n, lambda n=n: self.p[n], lambda v, n=n: self.p.__setitem__(n, v),
                    Fmi2Variability.tunable)
            for i in range(4):
                par(f"x0[{i + 1}]", lambda i=i: self.x0[i],
                    lambda v, i=i: self.x0.__setitem__(i, v))
            self.register_variable(Real("maxInternalStep", causality=Fmi2Causality.parameter,
                                        variability=fixed, initial=Fmi2Initial.exact))

        def setup_experiment(self, start_time, stop_time, tolerance):
            self.t0 = start_time

        def exit_initialization_mode(self):
            self.x = list(self.x0)
            self.M = self.mass(self.t0)

        def mass(self, t):
            return self.p["M0"] + self.p["Mamp"] * math.sin(self.p["Mfreq"] * t)

        def f(self, t, x, u):
            p = self.p
            gravity = self.mass(t) * p["g"] * p["L"] * math.sin(x[0])
            spring = p["k"] * (x[0] - x[2])
            return (x[1], (-gravity - spring) / p["I"], x[3], (spring + u) / p["J"])

        def do_step(self, t, h):
            n = max(1, math.ceil(h / self.maxInternalStep * (1.0 - 1e-12)))
            dt = h / n
            x, u, f = self.x, self.u, self.f
            for i in range(n):
                ti = t + i * dt
                k1 = f(ti, x, u)
                k2 = f(ti + 0.5 * dt, [a + 0.5 * dt * b for a, b in zip(x, k1)], u)
                k3 = f(ti + 0.5 * dt, [a + 0.5 * dt * b for a, b in zip(x, k2)], u)
                k4 = f(ti + dt, [a + dt * b for a, b in zip(x, k3)], u)
                x = [a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                     for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
            self.x = x
            self.M = self.mass(t + h)
            return all(math.isfinite(c) for c in x)
''')


@pytest.fixture(scope="module")
def py_plant_fmu(tmp_path_factory) -> str:
    try:
        import pythonfmu  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"pythonfmu is not installed: {exc}")
    d = tmp_path_factory.mktemp("pythonfmu_plant")
    src = d / "pyfj_plant.py"
    src.write_text(PY_PLANT_SOURCE)
    out = d / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(src), "-d", str(out)],
        capture_output=True, text=True, timeout=SUBPROCESS_TIMEOUT, cwd=d,
    )
    built = sorted(out.glob("*.fmu"))
    if proc.returncode != 0 or not built:
        pytest.skip(f"pythonfmu cannot build on this machine (rc {proc.returncode}): "
                    f"{proc.stderr.strip()[-800:]}")
    md = fmpy.read_model_description(str(built[0]))
    if md.coSimulation is None or "linux64" not in fmpy.supported_platforms(str(built[0])):
        pytest.skip("pythonfmu built no linux64 Co-Simulation binary")
    return str(built[0])


def test_python_plant_has_flexible_joint_interface(py_plant_fmu, fmus):
    ours = {v.name: v for v in fmpy.read_model_description(fmus["FlexibleJoint"]).modelVariables}
    theirs = {v.name: v for v in fmpy.read_model_description(py_plant_fmu).modelVariables}
    # the third-party plant has no sensor model: ours adds exactly that, the rest is the same
    sensor_model = {"y[1]", "y[2]", "y[3]", "y[4]", "linkEncoderCounts", "motorEncoderCounts",
                    "velocitySensor", "velocityNoise", "noiseSeed"}
    # ... and the state derivatives of its Model Exchange interface
    derivatives = {f"der(x[{i}])" for i in range(1, 5)}
    # ... and friction (default 0, so the frictionless third-party plant is the same arm)
    friction = {"bLink", "bMotor", "tauCoulomb", "coulombVelocity"}
    assert set(ours) - set(theirs) == sensor_model | derivatives | friction
    assert set(theirs) <= set(ours)
    for name, w in theirs.items():
        v = ours[name]
        assert (w.causality, w.variability) == (v.causality, v.variability), name
        # the integrator step is each plant's own choice (ours: exponential RK4 at 1e-3 s, theirs:
        # classical RK4 at 5e-4 s); every other default must agree
        if v.start is not None and name != "maxInternalStep":
            assert float(w.start) == pytest.approx(float(v.start), rel=1e-12, abs=1e-15), name


@pytest.mark.parametrize("model", MODELS)
def test_python_plant_with_our_controller(py_plant_fmu, fmus, cache, model, record_property):
    py = two_fmu(fmus, cache, model, plant=py_plant_fmu)
    rust = two_fmu(fmus, cache, model)
    rms = cosim.rms(py["x1"] - py["qd"])
    dx1 = float(np.abs(py["x1"] - rust["x1"]).max())
    report(record_property, f"pythonfmu_plant_rms_{model}", rms)
    report(record_property, f"pythonfmu_vs_rust_plant_max_dx1_{model}", dx1)
    assert rms <= RMS_MAX, f"RMS with the pythonfmu plant = {rms:.5f}"
    assert dx1 <= MATCH_PY_PLANT, f"pythonfmu plant differs from the Rust plant by {dx1:.3g} rad"
    assert np.abs(py["u"]).max() <= U_MAX


# --------------------------------------------------------------------------------------------
# 3. libcosim (libcosimpy 0.0.6) in a subprocess

LIBCOSIM_SCRIPT = textwrap.dedent('''
    """Run plant + controller under libcosim; argv[1] = JSON config; writes <out>.npz/.json."""
    import json, math, sys
    import numpy as np
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    cfg = json.loads(sys.argv[1])
    log_output_level(CosimLogLevel.ERROR)
    NS = cfg["step_ns"]
    h = NS * 1e-9
    QD = ("qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4")
    info = {}

    def build(plant_initial, controller_initial):
        ex = CosimExecution.from_step_size(step_size=NS)
        p = ex.add_local_slave(CosimLocalSlave(fmu_path=cfg["plant"], instance_name="plant"))
        c = ex.add_local_slave(CosimLocalSlave(fmu_path=cfg["controller"],
                                               instance_name="controller"))
        assert p >= 0 and c >= 0, "add_local_slave failed"
        pv = {v.name.decode(): v.reference for v in ex.slave_variables(p)}
        cv = {v.name.decode(): v.reference for v in ex.slave_variables(c)}
        info["controller_variables"] = sorted(cv)
        assert ex.connect_real_variables(c, cv["u"], p, pv["u"]) == 0
        for i in range(1, 5):
            assert ex.connect_real_variables(p, pv[f"x[{i}]"], c, cv[f"x[{i}]"]) == 0
        for n, v in plant_initial.items():
            assert ex.real_initial_value(p, pv[n], float(v)), n
        for n, v in {**cfg["controller_design"], **controller_initial}.items():
            if isinstance(v, bool):
                assert ex.boolean_initial_value(c, cv[n], v), n
            else:
                assert ex.real_initial_value(c, cv[n], float(v)), n
        return ex, p, c, pv, cv

    out = {}
    # Regulation (qd = 0 everywhere): libcosim's own loop, time-series observer.
    n_reg = cfg["reg_steps"]
    ex, p, c, pv, cv = build({}, {})
    ts = CosimObserver.create_time_series(buffer_size=n_reg + 10)
    ex.add_observer(ts)
    assert ts.start_time_series(p, pv["x[1]"], CosimVariableType.REAL)
    assert ts.start_time_series(c, cv["u"], CosimVariableType.REAL)
    assert ex.simulate_until(target_time=n_reg * NS), "simulate_until failed"
    info["reg_end_ns"] = ex.status().current_time
    tp, sn, x1 = ts.time_series_real_samples(p, pv["x[1]"], from_step=1, sample_count=n_reg)
    _, sn_u, u = ts.time_series_real_samples(c, cv["u"], from_step=1, sample_count=n_reg)
    assert list(sn) == list(sn_u)
    out.update(reg_step=np.array(sn), reg_time=np.array(tp) * 1e-9, reg_x1=np.array(x1),
               reg_u=np.array(u))
    del ts, ex

    # Tracking: Python steps the execution and overrides qd and its derivatives each step.
    a, w = cfg["amp"], cfg["freq"]

    def q(t):
        s, co = math.sin(w * t), math.cos(w * t)
        return [a * s, a * w * co, -a * w ** 2 * s, -a * w ** 3 * co, a * w ** 4 * s]

    n = cfg["track_steps"]
    ex, p, c, pv, cv = build(cfg["track_plant_initial"], dict(zip(QD, q(0.0))))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    qvr = [cv[v] for v in QD]
    x1, u, qd = np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1)
    x1[0] = cfg["track_plant_initial"]["x0[1]"]
    for k in range(n):
        t = k * h
        vals = q(t)
        qd[k] = vals[0]
        assert man.slave_real_values(c, qvr, vals), "override failed"
        assert ex.step(), f"step {k} failed: {ex.status()}"
        x1[k + 1] = obs.last_real_values(p, [pv["x[1]"]])[0]
        u[k + 1] = obs.last_real_values(c, [cv["u"]])[0]
    qd[n] = q(n * h)[0]
    info["track_end_ns"] = ex.status().current_time
    out.update(track_x1=x1, track_u=u, track_qd=qd)
    np.savez(cfg["out"] + ".npz", **out)
    with open(cfg["out"] + ".json", "w") as f:
        json.dump(info, f)
''')


@pytest.fixture(scope="module")
def libcosim_run(fmus, tmp_path_factory):
    try:
        import libcosimpy  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"libcosimpy is not installed: {exc}")
    d = tmp_path_factory.mktemp("libcosim")
    script = d / "run_libcosim.py"
    script.write_text(LIBCOSIM_SCRIPT)
    cfg = dict(plant=fmus["FlexibleJoint"], controller=fmus["TsFuzzyMrac"], out=str(d / "result"),
               controller_design=CONSERVATIVE,
               step_ns=1_000_000, reg_steps=round(T_REG / STEP), track_steps=round(T_TRACK / STEP),
               amp=SINE[1], freq=SINE[2], track_plant_initial=FROM_ZERO)
    proc = subprocess.run([sys.executable, str(script), json.dumps(cfg)], capture_output=True,
                          text=True, timeout=SUBPROCESS_TIMEOUT, cwd=d)
    tail = (proc.stdout[-1500:] + "\n" + proc.stderr[-1500:]).strip()
    if proc.returncode < 0:
        pytest.fail(f"libcosim subprocess died with signal {-proc.returncode}:\n{tail}")
    assert proc.returncode == 0, f"libcosim subprocess failed (rc {proc.returncode}):\n{tail}"
    data = dict(np.load(cfg["out"] + ".npz"))
    data["info"] = json.loads(Path(cfg["out"] + ".json").read_text())
    return data


def test_libcosim_regulation(libcosim_run, fmus, cache, record_property):
    r = libcosim_run
    assert r["info"]["reg_end_ns"] == round(T_REG / STEP) * 1_000_000
    t, x1, u = r["reg_time"], r["reg_x1"], r["reg_u"]
    assert len(t) == round(T_REG / STEP) and np.allclose(t, np.arange(1, len(t) + 1) * STEP)
    late = t >= 5.0 - 1e-9
    max_late = float(np.abs(x1[late]).max())
    # libcosim exposes no Enumeration variables: fuzzyModel (EFM/LFM) cannot be set through it
    fuzzy_settable = "fuzzyModel" in r["info"]["controller_variables"]
    report(record_property, "libcosim_fuzzyModel_settable", fuzzy_settable)
    report(record_property, "libcosim_reg_max_abs_x1_after_5s", max_late)
    report(record_property, "libcosim_reg_peak_u", float(np.abs(u).max()))
    report(record_property, "libcosim_reg_rms_0_10", cosim.rms(np.r_[np.pi / 6, x1]))
    # the same targets through fmpy and the closed-loop FMU (default EFM)
    cl = closed_loop(fmus, cache, "EFM", stop_time=T_REG, trajectory=1)
    cl_late = float(np.abs(cl["x[1]"][cl["time"] >= 5.0 - 1e-9]).max())
    report(record_property, "closed_loop_reg_max_abs_x1_after_5s", cl_late)
    report(record_property, "libcosim_vs_closed_loop_reg_max_dx1",
           float(np.abs(x1 - cl["x[1]"][1:]).max()))
    # libcosim == the Jacobi scheme of cosim.py (torque one step late)
    jac = two_fmu(fmus, cache, "EFM", trajectory=("regulation",), stop_time=T_REG,
                  plant_start={}, scheme="jacobi")
    d_jac = float(np.abs(x1 - jac["x1"][1:]).max())
    report(record_property, "libcosim_vs_cosim_jacobi_reg_max_dx1", d_jac)
    assert max_late <= REG_MAX, f"libcosim regulation: max |x1| over t >= 5 s = {max_late:.3g}"
    assert cl_late <= REG_MAX
    assert np.abs(u).max() <= U_MAX_JACOBI_REGULATION
    assert d_jac <= MATCH_CLOSED_LOOP, f"libcosim differs from the Jacobi master by {d_jac:.3g}"


def test_libcosim_tracking_with_override(libcosim_run, fmus, cache, record_property):
    r = libcosim_run
    assert r["info"]["track_end_ns"] == round(T_TRACK / STEP) * 1_000_000
    x1, u, qd = r["track_x1"], r["track_u"], r["track_qd"]
    t = np.arange(len(x1)) * STEP
    assert np.allclose(qd, 0.5 * np.sin(t), rtol=0, atol=1e-12)
    rms = cosim.rms(x1 - qd)
    cl = closed_loop(fmus, cache, "EFM", **FROM_ZERO)
    jac = two_fmu(fmus, cache, "EFM", scheme="jacobi")
    d_cl = float(np.abs(x1 - cl["x[1]"]).max())
    d_jac = float(np.abs(x1 - jac["x1"]).max())
    report(record_property, "libcosim_track_rms", rms)
    report(record_property, "closed_loop_track_rms", cosim.rms(cl["x[1]"] - cl["qd"]))
    report(record_property, "libcosim_track_peak_u", float(np.abs(u).max()))
    report(record_property, "libcosim_vs_closed_loop_track_max_dx1", d_cl)
    report(record_property, "libcosim_vs_cosim_jacobi_track_max_dx1", d_jac)
    assert rms <= RMS_MAX, f"libcosim tracking RMS = {rms:.5f}"
    assert np.abs(u).max() <= U_MAX
    assert d_jac <= MATCH_CLOSED_LOOP, f"libcosim differs from the Jacobi master by {d_jac:.3g}"
    # the one-step torque delay is real: libcosim is not the Gauss-Seidel closed loop
    assert d_cl > 1e-6
