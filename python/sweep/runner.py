"""Worker side: run one spec run through the FMUs' public FMI 2.0 CS interface (fmpy FMU2Slave).

Each worker process extracts every FMU once (keyed by the SHA-256 of its bytes) and keeps one
instantiated FMU2Slave per FMU, reused from run to run through fmi2Reset; the hot loop calls
fmpy's loaded ctypes functions with preallocated arrays. Only the metrics leave the worker.

This module reaches a cluster by value (sweep/shipping.py): with every sweep (and in the
serializations of its plugins) its functions arrive as a fresh copy, so what a worker keeps
between tasks and sweeps (extracted FMUs, their instances, the recording buffers, the FMU files
and the task code the client sent) lives in one process-wide object, `_state()`, not in this
module's globals; its lock makes the warm-up thread (`warm`) and the first task load each FMU
once. A worker that cannot load an FMU returns a `failure` dict instead
of rows: that is the cluster's fault, not the run's, and the client stops the sweep on it."""

from __future__ import annotations

import ctypes
import hashlib
import math
import os
import shutil
import socket
import sys
import tempfile
import threading
import time
import types
from dataclasses import dataclass

import numpy as np
from cosim import TRAJECTORY_INPUTS, trajectory_derivs  # python/cosim.py

from . import metrics

_STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}


@dataclass(frozen=True)
class FmuRef:
    """An FMU as a task sees it: its identity and where its bytes are (a path the worker can
    read, or the bytes themselves, scattered by the client to clusters without a shared disk)."""

    ident: str
    guid: str
    sha256: str
    path: str
    data: bytes | None = None


@dataclass(frozen=True)
class Plan:
    """Everything a worker needs besides the runs: picklable, small."""

    model: str
    fmus: tuple  # FmuRef, controller first for the two-FMU loop
    stop_time: float
    step: float
    late_from: float
    time_limit: float
    diverged_above: float
    trajectory: tuple
    #: (fmu ident, type, value reference, value) set before initialization in every run
    fixed: tuple
    #: name -> (fmu ident, type, value reference) of the swept variables
    swept: tuple
    #: value references of the closed-loop FMU's own run metrics, in FMU_METRICS order (empty:
    #: the FMU has none, the metrics come from the record)
    fmu_metrics: tuple = ()
    #: (value reference, start value) of its controlPeriod: a run whose period is `step` takes
    #: the FMU's metrics after a few long steps
    control_period: tuple = ()
    #: (value reference, start value) of its maxInternalStep (bounds the samples per long step)
    max_internal_step: tuple = ()


#: the closed-loop FMU's metric variables (src/models/run_metrics.rs): lateFrom, then the
#: outputs of the metric columns rms, rms_late, peak_u, chatter, max_abs_err
FMU_METRICS = ("lateFrom", "rmsError", "rmsErrorLate", "peakTorque", "torqueChangeStd", "maxAbsError")
#: communication step of the fast path, in controller samples (the time limit is checked
#: between steps), and its bound in plant steps (the FMU refuses a step of more than 1e6)
FAST_SAMPLES = 1000
FAST_PLANT_STEPS = 1e5


class _Loaded:
    """One extracted FMU and its reusable instance in this process."""

    def __init__(self, ref: FmuRef):
        import fmpy
        from fmpy.fmi2 import FMU2Slave

        self.tmp = tempfile.mkdtemp(prefix=f"sweep_{ref.ident}_")
        src = _state().files.get(ref.sha256, ref.path)
        if ref.data is not None or not os.path.isfile(src):
            if ref.data is None:
                raise FileNotFoundError(f"{src} is not readable on this worker and no bytes were sent")
            src = os.path.join(self.tmp, f"{ref.ident}.fmu")
            with open(src, "wb") as f:
                f.write(ref.data)
        with open(src, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        if digest != ref.sha256:
            raise RuntimeError(f"{src}: the FMU changed since the sweep started (sha256 differs)")
        self.md = fmpy.read_model_description(src)
        self.unzipdir = fmpy.extract(src, unzipdir=os.path.join(self.tmp, "x"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=f"sweep_{ref.ident}")
        self.slave.instantiate(loggingOn=False)
        self.fresh = True
        self._bind()

    def _bind(self):
        f = self.slave._functions
        self.do_step, self.get_real, self.set_real = f["fmi2DoStep"], f["fmi2GetReal"], f["fmi2SetReal"]
        self.get_state, self.set_state = f["fmi2GetFMUstate"], f["fmi2SetFMUstate"]

    def restart(self, stop_time: float):
        """Back to a just-instantiated instance (fmi2Reset), then fmi2SetupExperiment."""
        if not self.fresh:
            try:
                self.slave.reset()
            except Exception:  # an FMU that cannot reset: a new instance
                try:
                    self.slave.freeInstance()
                except Exception:
                    pass
                self.slave.instantiate(loggingOn=False)
                self._bind()
        self.fresh = False
        self.slave.setupExperiment(startTime=0.0, stopTime=stop_time)

    def set(self, typ: str, vr: int, value):
        s = self.slave
        if typ == "Real":
            s.setReal([vr], [float(value)])
        elif typ in ("Integer", "Enumeration"):
            s.setInteger([vr], [int(value)])
        elif typ == "Boolean":
            s.setBoolean([vr], [bool(value)])
        else:
            s.setString([vr], [str(value)])


#: the name in sys.modules of this process's worker state (see the module doc)
_STATE = "_tsfuzzy_sweep_worker_state"
#: this code's identity: a long-lived worker keeps FMUs loaded by another version's code apart
_CODE = hashlib.sha256(open(__file__, "rb").read()).hexdigest()[:16]


def _state() -> types.ModuleType:
    """This process's extracted FMUs (by sha256), recording buffers and FMU files sent by the
    client (sha256 -> path): one object per process, whichever copy of this code asks."""
    st = sys.modules.get(_STATE)
    if st is None:  # the same object as shipping.worker_state()'s, whichever comes first
        st = sys.modules[_STATE] = types.ModuleType(_STATE, "sweep worker state (python/sweep/runner.py)")
    for attr in ("fmus", "buffers", "files"):
        st.__dict__.setdefault(attr, {})
    st.__dict__.setdefault("lock", threading.RLock())
    return st


def loaded(ref: FmuRef) -> _Loaded:
    st = _state()
    key = (ref.sha256, _CODE)
    fmu = st.fmus.get(key)
    if fmu is None:
        with st.lock:  # the warm-up thread may be loading it: wait for it, load it once
            fmu = st.fmus.get(key)
            if fmu is None:
                fmu = st.fmus[key] = _Loaded(ref)
    return fmu


def warm(plan: Plan):
    """Import fmpy, extract and instantiate the plan's FMUs ahead of the first task (a worker
    does it in a thread as it takes the task code, shipping.TaskCode, while the client is still
    submitting). Errors are left to the first task, which reports them."""
    try:
        for r in plan.fmus:
            loaded(r)
    except Exception:  # noqa: BLE001 - run_batch meets the same error and reports it
        pass


def clear_cache():
    """Free every instance and remove the extracted files (tests; worker shutdown)."""
    cache = _state().fmus
    for fmu in cache.values():
        try:
            fmu.slave.freeInstance()
        except Exception:
            pass
        shutil.rmtree(fmu.tmp, ignore_errors=True)
    cache.clear()


def run_batch(plan: Plan, runs: list):
    """Rows for [(index, values, run_key), ...]; never raises for a failing run. If this process
    cannot load the FMUs (a package missing, a binary it cannot load, the file not there), no
    run is the cause: a dict {"failure": ..., "host": ..., ...} instead of rows."""
    try:
        for r in plan.fmus:
            loaded(r)
    except Exception as e:  # noqa: BLE001 - reported to the client, which stops the sweep
        return {"failure": "import" if isinstance(e, ImportError) else "fmu",
                "fmu": r.ident, "error": f"{type(e).__name__}: {e}",
                "host": socket.gethostname(), "pid": os.getpid()}
    return [run_one(plan, index, values, key) for index, values, key in runs]


def run_one(plan: Plan, index: int, values: dict, key: str) -> dict:
    row = {"run": index, "run_key": key}
    row.update(values)
    t0 = time.perf_counter()
    n = int(round(plan.stop_time / plan.step))
    fast = _fast_path(plan, values)
    try:
        fmus = [loaded(r) for r in plan.fmus]
        if plan.model.count("+") == 1:
            rec = _two_fmu(plan, fmus, values)
        elif fast:
            rec = _single_fast(plan, fmus[0], values)
        else:
            rec = _single(plan, fmus[0], values)
    except Exception as e:  # noqa: BLE001 - a run's failure is a row, never a stopped sweep
        rec = None, "error", f"{type(e).__name__}: {e}"
    wall = time.perf_counter() - t0
    arrays, status, message = rec
    if fast and arrays is not None:
        values_m, samples = arrays
        m = metrics.from_fmu(values_m, samples, diverged_above=plan.diverged_above,
                             completed=status == "ok" and samples == n + 1)
    else:
        if arrays is None:
            t = x1 = qd = u = np.empty(0)
        else:
            t, x1, qd, u = arrays
        samples = int(t.size)
        m = metrics.compute(t, x1, qd, u, late_from=plan.late_from, diverged_above=plan.diverged_above,
                            completed=status == "ok" and t.size == n + 1)
    row.update(m)
    row.update(status=status, message=message, wall_s=wall, samples=samples,
               guid="+".join(r.guid for r in plan.fmus), worker_pid=os.getpid(),
               metrics_from="fmu" if fast else "record")
    return row


def _fast_path(plan: Plan, values: dict) -> bool:
    """The FMU computes the metrics and this run's controlPeriod is the spec's step (the
    metrics are then those of the 1 ms record, docs/sweeps.md)."""
    if not plan.fmu_metrics or not plan.control_period or plan.model.count("+"):
        return False
    return float(_value_of(plan, values, *plan.control_period)) == plan.step


def _value_of(plan: Plan, values: dict, vr: int, start):
    """This run's value of the Real with this value reference (swept, fixed, or its start)."""
    swept = dict(plan.swept)
    for name, value in values.items():
        if swept[name][2] == vr and swept[name][1] == "Real":
            return value
    for _ident, typ, fvr, value in plan.fixed:
        if fvr == vr and typ == "Real":
            return value
    return start


def _step_to(t: float, target: float) -> float:
    """h with t + h == target exactly (the FMU's step then ends where a master stepping at the
    period would be)."""
    h = target - t
    while t + h != target:
        h = math.nextafter(h, math.inf if t + h < target else -math.inf)
    return h


def _single_fast(plan: Plan, fmu: _Loaded, values: dict):
    """The closed loop in steps of FAST_SAMPLES controller samples (t_k = k * step, each step
    ending where steps of one period would: the same run bit for bit), then its own metrics.
    A step that fails is redone from the state saved before it, one period at a time, so the
    metrics stop at the last good sample exactly as the record's do."""
    n = int(round(plan.stop_time / plan.step))
    p = plan.step
    fmu.restart(plan.stop_time)
    _apply(plan, {plan.fmus[0].ident: fmu}, values)
    late_vr = plan.fmu_metrics[0]
    fmu.set("Real", late_vr, plan.late_from)
    fmu.slave.enterInitializationMode()
    fmu.slave.exitInitializationMode()
    comp, do_step = fmu.slave.component, fmu.do_step
    state = ctypes.c_void_p()
    status, message, done = "ok", "", n
    per_step = FAST_SAMPLES
    if plan.max_internal_step:
        mis = float(_value_of(plan, values, *plan.max_internal_step))
        per_step = max(1, min(FAST_SAMPLES, int(FAST_PLANT_STEPS * mis / p)))
    limit = time.perf_counter() + plan.time_limit
    try:
        for k0 in range(0, n, per_step):
            k1 = min(n, k0 + per_step)
            t = k0 * p
            if fmu.get_state(comp, ctypes.byref(state)) > 1:
                raise RuntimeError("fmi2GetFMUstate failed")
            code = do_step(comp, t, _step_to(t, (k1 - 1) * p + p), 1)
            if code > 1:
                if fmu.set_state(comp, state) > 1:
                    raise RuntimeError("fmi2SetFMUstate failed")
                for k in range(k0, k1):
                    code = do_step(comp, k * p, p, 1)
                    if code > 1:
                        status, message = _status_of(code, fmu, k * p)
                        done = k
                        break
                if status != "ok":
                    break
            if time.perf_counter() > limit:
                status, message, done = "timeout", f"time limit {plan.time_limit:g} s reached at t = {k1 * p:.6g} s", k1
                break
    finally:
        if state:
            fmu.slave.freeFMUstate(state)
    out = (ctypes.c_double * 5)()
    vrs = (ctypes.c_uint * 5)(*plan.fmu_metrics[1:])
    fmu.get_real(comp, vrs, 5, out)
    return (list(out), done + 1), status, message


def _apply(plan: Plan, fmus_by_ident: dict, values: dict):
    for ident, typ, vr, value in plan.fixed:
        fmus_by_ident[ident].set(typ, vr, value)
    swept = dict(plan.swept)
    for name, value in values.items():
        ident, typ, vr = swept[name]
        fmus_by_ident[ident].set(typ, vr, value)


def _status_of(code: int, fmu: _Loaded, t: float) -> tuple[str, str]:
    s = _STATUS.get(code, str(code))
    if s == "discard":
        return "discard", f"fmi2DoStep returned fmi2Discard at t = {t:.6g} s"
    return "error", f"fmi2DoStep returned fmi2{s.capitalize()} at t = {t:.6g} s"


def _single(plan: Plan, fmu: _Loaded, values: dict):
    """One FMU without inputs (the closed loop): step at plan.step, record x[1], qd, u."""
    n = int(round(plan.stop_time / plan.step))
    fmu.restart(plan.stop_time)
    _apply(plan, {plan.fmus[0].ident: fmu}, values)
    fmu.slave.enterInitializationMode()
    fmu.slave.exitInitializationMode()
    names = [nm for nm in ("x[1]", "qd", "u") if nm in fmu.vr]
    if "x[1]" not in fmu.vr:
        raise KeyError(f"{plan.fmus[0].ident} has no output x[1] to measure")
    vrs = (ctypes.c_uint * len(names))(*[fmu.vr[nm] for nm in names])
    buf, rows = _buffer((n + 1, len(names)))
    h = plan.step
    do_step, get_real, comp = fmu.do_step, fmu.get_real, fmu.slave.component
    nv = len(names)
    get_real(comp, vrs, nv, rows[0])
    status, message, done = "ok", "", n
    limit = time.perf_counter() + plan.time_limit
    for k in range(n):
        code = do_step(comp, k * h, h, 1)
        if code > 1:
            status, message = _status_of(code, fmu, k * h)
            done = k
            break
        get_real(comp, vrs, nv, rows[k + 1])
        if not k & 63 and time.perf_counter() > limit:
            status, message, done = "timeout", f"time limit {plan.time_limit:g} s reached at t = {k * h:.6g} s", k + 1
            break
    rec = buf[: done + 1]
    t = np.arange(done + 1) * h
    col = {nm: rec[:, i] for i, nm in enumerate(names)}
    qd = col.get("qd", np.zeros(done + 1))
    u = col.get("u", np.zeros(done + 1))
    return (t, col["x[1]"], qd, u), status, message


def _buffer(shape: tuple):
    """A recording array and ctypes views of its rows, built once per shape in a worker (the
    views cost more to make than a run's whole FMI loop)."""
    cache = _state().buffers
    got = cache.get(shape)
    if got is None:
        cache.clear()
        buf = np.zeros(shape)
        row_t = ctypes.c_double * shape[1]
        views = [row_t.from_address(buf.ctypes.data + i * buf.strides[0]) for i in range(shape[0])]
        got = cache[shape] = (buf, views)
    got[0].fill(np.nan)
    return got


def _two_fmu(plan: Plan, fmus: list, values: dict):
    """Controller + plant, python/cosim.py's Gauss-Seidel master: row k holds the plant's x1 at
    t_k, qd(t_k) and the torque applied over [t_{k-1}, t_k] (row 0: the controller's initial u)."""
    ctrl, plant = fmus
    n = int(round(plan.stop_time / plan.step))
    h = plan.step
    times = np.arange(n + 1) * h
    qd_all = trajectory_derivs(plan.trajectory, times)
    by_ident = {plan.fmus[0].ident: ctrl, plan.fmus[1].ident: plant}
    for f in fmus:
        f.restart(plan.stop_time)
    fixed_plant = Plan(**{**plan.__dict__, "fixed": tuple(x for x in plan.fixed if x[0] == plan.fmus[1].ident)})
    fixed_ctrl = Plan(**{**plan.__dict__, "fixed": tuple(x for x in plan.fixed if x[0] == plan.fmus[0].ident)})
    sw = dict(plan.swept)
    _apply(fixed_plant, by_ident, {k: v for k, v in values.items() if sw[k][0] == plan.fmus[1].ident})
    plant.slave.enterInitializationMode()
    plant.slave.exitInitializationMode()
    state = ["x[1]", "x[2]", "x[3]", "x[4]"]
    measured = ["y[1]", "y[2]", "y[3]", "y[4]"]
    meas = measured if all(m in plant.vr for m in measured) else state
    c_in = (ctypes.c_uint * 9)(*[ctrl.vr[nm] for nm in state + list(TRAJECTORY_INPUTS)])
    a_in = (ctypes.c_double * 9)()
    c_u = (ctypes.c_uint * 1)(ctrl.vr["u"])
    a_u = (ctypes.c_double * 1)()
    p_u = (ctypes.c_uint * 1)(plant.vr["u"])
    p_y = (ctypes.c_uint * 4)(*[plant.vr[nm] for nm in meas])
    p_x1 = (ctypes.c_uint * 1)(plant.vr["x[1]"])
    a_y = (ctypes.c_double * 4)()
    a_x1 = (ctypes.c_double * 1)()
    plant.get_real(plant.slave.component, p_y, 4, a_y)
    _apply(fixed_ctrl, by_ident, {k: v for k, v in values.items() if sw[k][0] == plan.fmus[0].ident})
    ctrl.slave.enterInitializationMode()
    a_in[:] = list(a_y) + qd_all[:, 0].tolist()
    ctrl.set_real(ctrl.slave.component, c_in, 9, a_in)
    ctrl.slave.exitInitializationMode()
    x1 = np.empty(n + 1)
    u = np.empty(n + 1)
    plant.get_real(plant.slave.component, p_x1, 1, a_x1)
    ctrl.get_real(ctrl.slave.component, c_u, 1, a_u)
    x1[0], u[0] = a_x1[0], a_u[0]
    cc, pc = ctrl.slave.component, plant.slave.component
    qd_rows = qd_all.T.tolist()
    status, message, done = "ok", "", n
    limit = time.perf_counter() + plan.time_limit
    for k in range(n):
        t = k * h
        a_in[:] = list(a_y) + qd_rows[k]
        code = ctrl.set_real(cc, c_in, 9, a_in) | ctrl.do_step(cc, t, h, 1)
        if code > 1:
            status, message = _status_of(code, ctrl, t)
            done = k
            break
        ctrl.get_real(cc, c_u, 1, a_u)
        plant.set_real(pc, p_u, 1, a_u)
        code = plant.do_step(pc, t, h, 1)
        if code > 1:
            status, message = _status_of(code, plant, t)
            done = k
            break
        plant.get_real(pc, p_y, 4, a_y)
        plant.get_real(pc, p_x1, 1, a_x1)
        x1[k + 1], u[k + 1] = a_x1[0], a_u[0]
        if not k & 63 and time.perf_counter() > limit:
            status, message, done = "timeout", f"time limit {plan.time_limit:g} s reached at t = {t:.6g} s", k + 1
            break
    d = done + 1
    return (times[:d], x1[:d], qd_all[0, :d], u[:d]), status, message

