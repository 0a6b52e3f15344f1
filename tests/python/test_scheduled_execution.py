"""The controller as an FMI 3.0 Scheduled Execution FMU (fmu/fmi3/scheduled/TsFuzzyMrac.fmu):
its sample period is in the FMU (the periodic input clock `sampleClock`, interval =
controlPeriod), fmpy and fmutool accept it, and a scheduler that activates the controller's
partition at each tick, with the FMI 3.0 plant stepped in between, reproduces the FMI 2.0
two-FMU Co-Simulation (python/cosim.py) bit for bit. The scheduler here is written against the
FMI 3.0 functions directly (fmpy's FMU3ScheduledExecution.activateModelPartition also calls
fmi3ExitConfigurationMode, which is not part of that call sequence)."""

from __future__ import annotations

import ctypes
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmpy
from fmpy.fmi3 import FMU3ScheduledExecution, FMU3Slave
from fmpy.validation import validate_fmu

from conftest import FMU_DIR

sys.path.insert(0, str(FMU_DIR.parent / "python"))
import cosim  # noqa: E402

SE = FMU_DIR / "fmi3" / "scheduled" / "TsFuzzyMrac.fmu"
CLOCK = 4000


def se_path() -> Path:
    if not SE.is_file():
        pytest.skip(f"{SE} has not been built (run `cargo fmu`)")
    return SE


def test_validates_and_declares_its_sample_clock():
    path = se_path()
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    assert md.scheduledExecution is not None and md.coSimulation is None
    assert md.modelExchange is None
    v = {x.name: x for x in md.modelVariables}
    clock = v["sampleClock"]
    assert clock.type == "Clock" and clock.valueReference == CLOCK
    assert clock.causality == "input" and clock.intervalVariability == "fixed"
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    xml_clock = root.find("ModelVariables/Clock")
    assert xml_clock.get("name") == "sampleClock"
    assert float(xml_clock.get("intervalDecimal")) == float(v["controlPeriod"].start) == 1e-3
    # every input and output ticks with the clock
    for x in md.modelVariables:
        if x.causality in ("input", "output") and x.type != "Clock":
            assert x.clocks is not None and [c.valueReference for c in x.clocks] == [CLOCK], x.name
            assert x.variability == "discrete", x.name
    fmutool = FMU_DIR.parent / ".venv" / "bin" / "fmutool"
    if fmutool.exists():
        p = subprocess.run([str(fmutool), "-input", str(path), "-check"], capture_output=True,
                           text=True, timeout=60)
        out = p.stdout + p.stderr
        assert p.returncode == 0 and "No semantic error" in out, out


class Controller:
    """The Scheduled Execution controller with its log lines."""

    def __init__(self, tmp_path, start: dict | None = None):
        md = fmpy.read_model_description(str(se_path()))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        d = fmpy.extract(str(se_path()), unzipdir=str(tmp_path / "se"))
        self.lines: list[str] = []
        self.f = FMU3ScheduledExecution(guid=md.guid, unzipDirectory=d,
                                        modelIdentifier="TsFuzzyMrac", instanceName="ctrl")
        self.f.instantiate(logMessage=lambda env, st, cat, msg: self.lines.append(msg.decode()))
        for name, value in (start or {}).items():
            if isinstance(value, bool):
                self.f.setBoolean([self.vr[name]], [value])
            elif name in ("fuzzyModel", "estimator"):
                self.f.setInt64([self.vr[name]], [int(value)])
            else:
                self.f.setFloat64([self.vr[name]], [float(value)])

    def activate(self, t: float) -> int:
        fn = self.f.dll.fmi3ActivateModelPartition
        fn.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_double]
        fn.restype = ctypes.c_int
        return fn(self.f.component, CLOCK, t)

    def interval(self) -> tuple[float, int]:
        iv, q = (ctypes.c_double * 1)(), (ctypes.c_int * 1)()
        vr = (ctypes.c_uint32 * 1)(CLOCK)
        fn = self.f.dll.fmi3GetIntervalDecimal
        fn.restype = ctypes.c_int
        assert fn(self.f.component, vr, ctypes.c_size_t(1), iv, q) == 0
        return iv[0], q[0]


def scheduled_loop(tmp_path, stop: float, controller_start: dict, plant_start: dict):
    """Plant (FMI 3.0 CS) and controller (Scheduled Execution) in the order of cosim.py: at each
    tick t_k the controller gets the plant's outputs and qd(t_k), its partition runs, the plant
    steps over [t_k, t_k+1] with the new torque. The step is the interval the FMU reports."""
    ctrl = Controller(tmp_path, controller_start)
    pmd = fmpy.read_model_description(str(FMU_DIR / "fmi3" / "FlexibleJoint.fmu"))
    pv = {v.name: v.valueReference for v in pmd.modelVariables}
    pd = fmpy.extract(str(FMU_DIR / "fmi3" / "FlexibleJoint.fmu"), unzipdir=str(tmp_path / "p"))
    plant = FMU3Slave(guid=pmd.guid, unzipDirectory=pd, modelIdentifier="FlexibleJoint",
                      instanceName="plant")
    plant.instantiate()
    for name, value in plant_start.items():
        plant.setFloat64([pv[name]], value)
    plant.enterInitializationMode(startTime=0.0, stopTime=stop)
    plant.exitInitializationMode()
    c = ctrl.f
    c.enterInitializationMode(startTime=0.0, stopTime=stop)
    c_in = [ctrl.vr[n] for n in ("x", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4")]
    y = plant.getFloat64([pv["y"]], 4)
    spec = cosim.normalize_trajectory(("sine", 0.5, 1.0))
    assert ctrl.interval()[1] == 0  # fmi3IntervalNotYetKnown during initialization
    c.exitInitializationMode()
    h, qualifier = ctrl.interval()
    assert (h, qualifier) == (1e-3, 2)  # fmi3IntervalChanged: first report
    assert ctrl.interval()[1] == 1  # fmi3IntervalUnchanged afterwards
    n = int(round(stop / h))
    times = np.arange(n + 1) * h
    qd = cosim.trajectory_derivs(spec, times).T.tolist()
    c.setFloat64(c_in, list(y) + qd[0])
    xs, us = [plant.getFloat64([pv["x"]], 4)], [c.getFloat64([ctrl.vr["u"]])[0]]
    for k in range(n):
        t = float(times[k])
        c.setFloat64(c_in, list(y) + qd[k])
        assert ctrl.activate(t) == 0, ctrl.lines[-3:]
        assert c.getFloat64([ctrl.vr["time"]]) == [t]
        u = c.getFloat64([ctrl.vr["u"]])
        plant.setFloat64([pv["u"]], u)
        plant.doStep(t, h)
        y = plant.getFloat64([pv["y"]], 4)
        xs.append(plant.getFloat64([pv["x"]], 4))
        us.append(u[0])
    return ctrl, np.array(xs), np.array(us), plant


@pytest.mark.parametrize("model", [1, 2])
def test_scheduled_controller_reproduces_the_cosimulation(tmp_path, model):
    stop = 2.0
    plant_start = {"x0": [0.0, 0.0, 0.0, 0.0]}
    ctrl, xs, us, plant = scheduled_loop(tmp_path, stop, {"fuzzyModel": model}, plant_start)
    ref = cosim.run_two_fmu(FMU_DIR / "FlexibleJoint.fmu", FMU_DIR / "TsFuzzyMrac.fmu", stop,
                            controller_start={"fuzzyModel": model},
                            plant_start={"x0[1]": 0.0, "x0[3]": 0.0}, record_gains=False)
    assert np.ptp(ref["x1"]) > 0.45  # the arm follows 0.5 sin t over 2 s: it moves
    for i in range(4):
        assert np.array_equal(xs[:, i], ref[f"x{i + 1}"]), i
    assert np.array_equal(us, ref["u"])
    # a tick skipped or off the grid is refused, naming the next tick
    assert ctrl.activate(stop + 5e-3) == 3
    assert any("is not the next tick of sampleClock" in m and f"t = {stop:.9f} s" in m
               for m in ctrl.lines), ctrl.lines[-2:]
    ctrl.f.freeInstance()
    plant.terminate()
    plant.freeInstance()


def test_scheduled_execution_state_machine(tmp_path):
    ctrl = Controller(tmp_path)
    c = ctrl.f
    # before initialization: no activation
    assert ctrl.activate(0.0) == 3
    assert any("illegal call sequence: fmi3ActivateModelPartition in state Instantiated" in m
               for m in ctrl.lines)
    c.reset()
    c.enterInitializationMode(startTime=0.0)
    c.exitInitializationMode()
    # a Co-Simulation step is not part of Scheduled Execution
    flag, t = ctypes.c_bool(), ctypes.c_double()
    do_step = c.dll.fmi3DoStep
    do_step.restype = ctypes.c_int
    assert do_step(c.component, ctypes.c_double(0.0), ctypes.c_double(1e-3), ctypes.c_bool(True),
                   ctypes.byref(flag), ctypes.byref(flag), ctypes.byref(flag),
                   ctypes.byref(t)) == 3
    assert any("fmi3DoStep in state ClockActivationMode" in m for m in ctrl.lines)
    c.reset()
    c.enterInitializationMode(startTime=0.0)
    c.exitInitializationMode()
    fn = c.dll.fmi3ActivateModelPartition
    fn.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_double]
    fn.restype = ctypes.c_int
    assert fn(c.component, 17, 0.0) == 3
    assert any("value reference 17 is not a clock of this FMU" in m for m in ctrl.lines)
    c.reset()
    c.enterInitializationMode(startTime=0.0)
    c.exitInitializationMode()
    assert ctrl.activate(0.0) == 0 and ctrl.activate(1e-3) == 0
    # the instance state survives an FMU-state round trip
    s = c.getFMUState()
    assert ctrl.activate(2e-3) == 0
    u_a = c.getFloat64([ctrl.vr["u"]])
    c.setFMUState(s)
    assert ctrl.activate(2e-3) == 0
    assert c.getFloat64([ctrl.vr["u"]]) == u_a
    c.freeFMUState(s)
    c.terminate()
    c.freeInstance()


def test_only_the_controller_offers_scheduled_execution(tmp_path):
    for name in ("FlexibleJoint", "FlexibleJointMrac"):
        assert not (FMU_DIR / "fmi3" / "scheduled" / f"{name}.fmu").exists()
        path = FMU_DIR / "fmi3" / f"{name}.fmu"
        md = fmpy.read_model_description(str(path))
        d = fmpy.extract(str(path), unzipdir=str(tmp_path / name))
        f = FMU3ScheduledExecution(guid=md.guid, unzipDirectory=d, modelIdentifier=name,
                                   instanceName="x")
        lines = []
        with pytest.raises(Exception):
            f.instantiate(logMessage=lambda env, st, cat, msg: lines.append(msg.decode()))
        assert any("not a sampled-data model" in m for m in lines), lines
