"""The closed-loop FMU's own run metrics (rmsError, rmsErrorLate, peakTorque, torqueChangeStd,
maxAbsError; src/models/run_metrics.rs) against python/sweep/metrics.py over the 1 ms record
(an independent computation: numpy over the recorded x[1], qd, u), and the properties the sweep's
fast path relies on: a long communication step is the same run bit for bit as steps of one
controlPeriod; the metrics survive get/set and serialize/deserialize of the FMU state; FMI 3.0
gives the same bits as FMI 2.0."""

from __future__ import annotations

import math
import sys

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave

from conftest import FMU_DIR, REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "python"))
import sweep  # noqa: E402
from sweep import metrics, runner  # noqa: E402

METRICS = ("rmsError", "rmsErrorLate", "peakTorque", "torqueChangeStd", "maxAbsError")
COLUMNS = ("rms", "rms_late", "peak_u", "chatter", "max_abs_err")
P = 1e-3  # controlPeriod (default) = the record's step

#: stable and diverging runs (omega0 = 1 and k = 20 with Mamp = 0.25 run away: a chaotic run
#: agrees only if the trajectory is the same bit for bit), EFM/LFM, sensor noise, a late window
#: that does not start on the default
CASES = [
    {},
    {"x0[1]": 0.0, "x0[3]": 0.0, "fuzzyModel": 2},
    {"k": 20.0, "Mamp": 0.25},
    {"omega0": 1.0, "adaptive": False},
    {"linkEncoderCounts": 4096, "velocityNoise": 0.01, "noiseSeed": 7, "lateFrom": 12.345},
]


@pytest.fixture(scope="module")
def closed_loop(require_fmu):
    path = require_fmu("FlexibleJointMrac")
    md = fmpy.read_model_description(str(path))
    names = {v.name for v in md.modelVariables}
    if not set(METRICS) <= names:
        pytest.skip("this FMU build has no run metrics")
    return path


@pytest.fixture(scope="module")
def slave(closed_loop, tmp_path_factory):
    md = fmpy.read_model_description(str(closed_loop))
    ud = fmpy.extract(str(closed_loop), unzipdir=str(tmp_path_factory.mktemp("mrac")))
    s = FMU2Slave(guid=md.guid, unzipDirectory=ud, modelIdentifier="FlexibleJointMrac",
                  instanceName="metrics")
    s.instantiate()
    s.vr = {v.name: v.valueReference for v in md.modelVariables}
    s.types = {v.name: v.type for v in md.modelVariables}
    yield s
    s.freeInstance()


def start(s, params: dict, stop: float):
    s.reset()
    s.setupExperiment(startTime=0.0, stopTime=stop)
    for k, v in params.items():
        setter = {"Integer": s.setInteger, "Enumeration": s.setInteger, "Boolean": s.setBoolean}
        setter.get(s.types[k], s.setReal)([s.vr[k]], [v])
    s.enterInitializationMode()
    s.exitInitializationMode()


def read(s, names):
    return s.getReal([s.vr[n] for n in names])


def run_1ms(s, params, stop):
    """The record: x[1], qd, u after initialization and after every 1 ms step (t_k = k * 1 ms)."""
    start(s, params, stop)
    rec = [read(s, ["x[1]", "qd", "u"])]
    for k in range(int(round(stop / P))):
        s.doStep(k * P, P)
        rec.append(read(s, ["x[1]", "qd", "u"]))
    return np.array(rec)


def long_steps(s, stop, samples):
    """Steps of `samples` periods, each ending where 1 ms steps end (runner._step_to)."""
    n = int(round(stop / P))
    for k0 in range(0, n, samples):
        k1 = min(n, k0 + samples)
        t = k0 * P
        s.doStep(t, runner._step_to(t, (k1 - 1) * P + P))


@pytest.mark.parametrize("params", CASES, ids=["default", "lfm-from-rest", "k20-mamp025",
                                               "omega0-1-fixed", "sensors-late12"])
def test_metrics_equal_those_of_the_1ms_record(slave, params):
    stop = 30.0
    late = params.get("lateFrom", 5.0)
    rec = run_1ms(slave, params, stop)
    fmu_1ms = read(slave, METRICS + ("x[1]", "u"))
    t = np.arange(rec.shape[0]) * P
    ref = metrics.compute(t, rec[:, 0], rec[:, 1], rec[:, 2], late_from=late, diverged_above=math.pi,
                          completed=True)
    for name, col, got in zip(METRICS, COLUMNS, fmu_1ms):
        assert abs(got - ref[col]) <= 1e-12 * abs(ref[col]), (name, got, ref[col])
    # one long step of 1,000 periods (and of 7,777: not a divisor of the run) is the same run
    for samples in (1000, 7777):
        start(slave, params, stop)
        long_steps(slave, stop, samples)
        assert read(slave, METRICS + ("x[1]", "u")) == fmu_1ms, samples


def test_sweep_fast_path_equals_the_record_path(closed_loop):
    """The sweep's rows: FMU metrics after long steps (metrics_from = fmu) and numpy over the 1 ms
    record (the path of a spec whose step is not controlPeriod, forced here) within 1e-12."""
    d = {"model": "FlexibleJointMrac", "stop_time": 6.0, "late_from": 2.0,
         "grid": {"k": [20.0, 31.0], "Mamp": [0.0, 0.25], "omega0": [1.0, 40.0]}}
    spec = sweep.load(d, fmu_dir=closed_loop.parent)
    fast = sweep.run_serial(spec)
    saved = runner._fast_path
    runner._fast_path = lambda plan, values: False
    try:
        record = sweep.run_serial(spec)
    finally:
        runner._fast_path = saved
    for a, b in zip(fast, record):
        assert (a["metrics_from"], b["metrics_from"]) == ("fmu", "record")
        assert (a["status"], a["samples"], a["diverged"]) == (b["status"], b["samples"], b["diverged"])
        for c in COLUMNS:
            # relative 1e-12, and never below the rounding of the angles themselves: each error
            # sample is a difference of two ~0.5 rad numbers (1e-16 rad), which the default
            # controller's 4e-6 rad RMS on an exact plant does not dwarf
            assert abs(a[c] - b[c]) <= 1e-12 * abs(b[c]) + 1e-16, (a["run"], c, a[c], b[c])
    assert any(r["diverged"] for r in fast) and not all(r["diverged"] for r in fast)


def test_discard_at_the_first_step_gives_the_same_row(closed_loop):
    """A run refused at its first step (the fast path redoes the failed long step at 1 ms)."""
    d = {"model": "FlexibleJointMrac", "stop_time": 3.0, "late_from": 1.0, "fixed": {"x0[2]": 1e300}}
    spec = sweep.load(d, fmu_dir=closed_loop.parent)
    a = sweep.run_serial(spec)[0]
    saved = runner._fast_path
    runner._fast_path = lambda plan, values: False
    try:
        b = sweep.run_serial(spec)[0]
    finally:
        runner._fast_path = saved
    assert a["status"] == b["status"] == "discard" and a["samples"] == b["samples"] == 1
    assert a["message"] == b["message"] and a["rms"] == b["rms"] and a["diverged"]


def test_metrics_are_part_of_the_fmu_state(slave):
    """Save at 10 s (in memory and serialized), run on to 30 s; restoring either state and
    running the same steps again gives the same metrics bit for bit."""
    params = {"x0[1]": 0.0, "x0[3]": 0.0}
    start(slave, params, 30.0)
    for k in range(10):
        slave.doStep(float(k), 1.0)
    state = slave.getFMUstate()
    blob = slave.serializeFMUstate(state)
    for k in range(10, 30):
        slave.doStep(float(k), 1.0)
    want = read(slave, METRICS)
    slave.setFMUstate(state)
    for k in range(10, 30):
        slave.doStep(float(k), 1.0)
    assert read(slave, METRICS) == want
    start(slave, {}, 30.0)  # another run, then the serialized state of the first
    slave.doStep(0.0, 1.0)
    restored = slave.deSerializeFMUstate(blob)
    slave.setFMUstate(restored)
    for k in range(10, 30):
        slave.doStep(float(k), 1.0)
    assert read(slave, METRICS) == want
    slave.freeFMUstate(state)
    slave.freeFMUstate(restored)


def test_fmi3_metrics_are_the_fmi2_bits(closed_loop):
    fmi3 = FMU_DIR / "fmi3" / "FlexibleJointMrac.fmu"
    if not fmi3.is_file():
        pytest.skip("no FMI 3.0 build")
    out = ["u", *METRICS]  # (x is an array in FMI 3.0: named x[1] only in FMI 2.0)
    kw = dict(stop_time=10.0, output_interval=1.0, output=out, start_values={"lateFrom": 2.5})
    r2 = fmpy.simulate_fmu(str(closed_loop), **kw)
    r3 = fmpy.simulate_fmu(str(fmi3), **kw)
    for name in out:
        assert np.array_equal(r2[name], r3[name]), name
    assert r2["rmsErrorLate"][-1] > 0 and r2["rmsErrorLate"][1] == 0.0  # no late sample before 2.5 s
