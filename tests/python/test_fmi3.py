"""The FMI 3.0 archives fmu/fmi3/<Id>.fmu (same library, same model code as the FMI 2.0 ones):
fmpy validates them, every fmi3* function is exported, the default Co-Simulation experiment
reproduces the FMI 2.0 run bit for bit, the FMI 3.0 calls refuse what they should, and the
plant's FMI 3.0 Model Exchange interface integrated by CVode matches scipy's DOP853."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

import ctypes

import re

import fmpy
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu
from conftest import FMU_DIR, KNOWN_FMUS

FMI3_CS_FUNCTIONS = """
GetVersion SetDebugLogging InstantiateModelExchange InstantiateCoSimulation
InstantiateScheduledExecution FreeInstance EnterInitializationMode ExitInitializationMode
EnterEventMode Terminate Reset GetFloat32 GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16
GetInt32 GetUInt32 GetInt64 GetUInt64 GetBoolean GetString GetBinary GetClock SetFloat32
SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32 SetInt64 SetUInt64
SetBoolean SetString SetBinary SetClock GetNumberOfVariableDependencies GetVariableDependencies
GetFMUState SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState
DeserializeFMUState GetDirectionalDerivative GetAdjointDerivative EnterConfigurationMode
ExitConfigurationMode GetIntervalDecimal GetIntervalFraction GetShiftDecimal GetShiftFraction
SetIntervalDecimal SetIntervalFraction SetShiftDecimal SetShiftFraction EvaluateDiscreteStates
UpdateDiscreteStates EnterStepMode GetOutputDerivatives DoStep
EnterContinuousTimeMode CompletedIntegratorStep SetTime SetContinuousStates
GetContinuousStateDerivatives GetEventIndicators GetContinuousStates
GetNominalsOfContinuousStates GetNumberOfEventIndicators GetNumberOfContinuousStates
ActivateModelPartition
""".split()


def fmi3_path(name: str) -> Path:
    p = FMU_DIR / "fmi3" / f"{name}.fmu"
    if not p.is_file():
        pytest.skip(f"{p} has not been built (run `cargo fmu`)")
    return p


@pytest.fixture(params=KNOWN_FMUS)
def name(request):
    return request.param


def test_fmpy_validate_is_clean(name):
    assert validate_fmu(str(fmi3_path(name))) == []


def test_model_description_is_fmi3_with_the_fmi2_guid_as_token(name):
    md3 = fmpy.read_model_description(str(fmi3_path(name)))
    md2 = fmpy.read_model_description(str(FMU_DIR / f"{name}.fmu"))
    assert md3.fmiVersion == "3.0" and md3.coSimulation is not None
    assert md3.guid == md2.guid
    with zipfile.ZipFile(fmi3_path(name)) as z:
        assert f"binaries/x86_64-linux/{name}.so" in z.namelist()
    # FMI 3.0 arrays: each FMI 2.0 family name[i] / name[j,i] / der(name[i]) is one variable.
    v3 = {v.name: v for v in md3.modelVariables}
    families: dict[str, list] = {}
    for v in md2.modelVariables:
        m = re.fullmatch(r"(der\()?(\w+)\[([\d,]+)\](\))?", v.name)
        stem = f"{m[1] or ''}{m[2]}{m[4] or ''}" if m else v.name
        families.setdefault(stem, []).append(v)
    assert set(v3) == set(families) | {"time"}
    for stem, elements in families.items():
        a = v3[stem]
        assert int(np.prod(a.shape)) == len(elements), stem
        # the array's value reference is its first element's; starts row-major
        e0 = elements[0]
        if e0.type == "Real":
            assert a.valueReference == e0.valueReference, stem
        if e0.start is not None and a.shape:
            starts = [float(x) for x in str(a.start).split()]
            assert starts == [float(e.start) for e in elements], stem
    assert v3["x"].shape == ({"Pendulum": 2, "MotorPendulum": 3}.get(name, 4),)
    if name == "TsFuzzyMrac":
        assert v3["K"].shape == (3, 4) and v3["Lg"].shape == (3,)


def columns(r) -> dict[str, np.ndarray]:
    """A result's columns with FMI 3.0 arrays split into FMI 2.0 element names (row-major)."""
    out = {}
    for col in r.dtype.names:
        a = np.asarray(r[col])
        if a.ndim == 1:
            out[col] = a
            continue
        flat = a.reshape(len(a), -1)
        shape = a.shape[1:]
        for k in range(flat.shape[1]):
            idx = np.unravel_index(k, shape)
            m = re.fullmatch(r"der\((\w+)\)", col)
            inner = f"{m[1] if m else col}[{','.join(str(i + 1) for i in idx)}]"
            out[f"der({inner})" if m else inner] = flat[:, k]
    return out


def test_archive_carries_the_generated_description(name):
    """build.rs writes modelDescription/fmi3/<Id>.xml; the archive holds exactly that text."""
    with zipfile.ZipFile(fmi3_path(name)) as z:
        packed = z.read("modelDescription.xml").decode()
    assert packed == (FMU_DIR.parent / "modelDescription" / "fmi3" / f"{name}.xml").read_text()


def test_binary_exports_every_fmi3_function(name, tmp_path):
    if shutil.which("nm") is None:
        pytest.skip("nm is not available")
    with zipfile.ZipFile(fmi3_path(name)) as z:
        so = Path(z.extract(f"binaries/x86_64-linux/{name}.so", tmp_path))
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True,
                         text=True, check=True).stdout
    defined = {line.split()[-1].split("@")[0] for line in out.splitlines() if line.strip()}
    missing = [f"fmi3{f}" for f in FMI3_CS_FUNCTIONS if f"fmi3{f}" not in defined]
    assert not missing


def test_default_experiment_is_bit_identical_to_fmi2(name):
    md = fmpy.read_model_description(str(FMU_DIR / f"{name}.fmu"))
    h = float(md.defaultExperiment.stepSize)
    r2 = fmpy.simulate_fmu(str(FMU_DIR / f"{name}.fmu"), output_interval=h)
    r3 = fmpy.simulate_fmu(str(fmi3_path(name)), output_interval=h)
    c2, c3 = columns(r2), columns(r3)
    assert set(c2) == set(c3) and len(r2) == len(r3) > 1000
    assert any(np.asarray(r3[col]).ndim == 2 for col in r3.dtype.names)
    for col in c2:
        assert np.array_equal(c2[col], c3[col]), col


class Slave:
    """An FMU3Slave of the plant with its log lines collected."""

    def __init__(self, tmp_path, **kwargs):
        path = fmi3_path("FlexibleJoint")
        self.md = fmpy.read_model_description(str(path))
        d = fmpy.extract(str(path), unzipdir=str(tmp_path / "fj3"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.lines = []
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=d,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName="fj3")
        self.kwargs = kwargs

    def instantiate(self, **kw):
        def log(env, status, category, message):
            self.lines.append(message.decode())
        self.fmu.instantiate(logMessage=log, **kw)


def test_step_outputs_state_and_refusals(tmp_path):
    s = Slave(tmp_path)
    s.instantiate()
    f = s.fmu
    # an illegal sequence is refused with the FMI 3.0 function named
    with pytest.raises(Exception):
        f.doStep(0.0, 1e-3)
    assert any("illegal call sequence: fmi3DoStep in state Instantiated" in m for m in s.lines)
    f.reset()
    f.enterInitializationMode(startTime=0.0, stopTime=1.0)
    f.exitInitializationMode()
    x = s.vr["x"]
    event, terminate, early, last = f.doStep(0.0, 1e-3)
    assert (event, terminate, early) == (False, False, False) and last == 1e-3
    assert f.getFloat64([s.vr["time"]]) == [1e-3]
    state = f.getFMUState()
    blob = f.serializeFMUState(state)
    a = [f.doStep(1e-3 * k, 1e-3) and f.getFloat64([x], 4) for k in range(1, 4)]
    f.setFMUState(f.deserializeFMUState(blob))
    b = [f.doStep(1e-3 * k, 1e-3) and f.getFloat64([x], 4) for k in range(1, 4)]
    assert a == b and len(a[0]) == 4
    f.freeFMUState(state)
    # an array moves all its elements: nValues must count them; an element's own value
    # reference is not a variable
    with pytest.raises(Exception):
        f.getFloat64([x], 1)
    assert any("nValues = 1, but the 1 value references hold 4 values" in m for m in s.lines)
    f.reset()
    f.enterInitializationMode(startTime=0.0, stopTime=1.0)
    f.exitInitializationMode()
    with pytest.raises(Exception):
        f.getFloat64([x + 1])
    assert any(f"unknown value reference {x + 1}" in m for m in s.lines)
    f.reset()
    f.enterInitializationMode(startTime=0.0, stopTime=1.0)
    with pytest.raises(Exception):
        f.setFloat64([s.vr["x0"]], [0.1, 0.2, float("nan"), 0.0])
    assert any("x0[3]" in m and "not finite" in m for m in s.lines)
    f.reset()
    f.enterInitializationMode(startTime=0.0, stopTime=1.0)
    f.setFloat64([s.vr["x0"]], [0.1, 0.0, 0.1, 0.0])
    f.exitInitializationMode()
    assert f.getFloat64([x, s.vr["time"]], 5) == [0.1, 0.0, 0.1, 0.0, 0.0]
    # enumerations through Int64, integers through Int32, wrong type refused
    assert f.getInt64([s.vr["velocitySensor"]]) == [1]
    assert f.getInt32([s.vr["noiseSeed"]]) == [1]
    with pytest.raises(Exception):
        f.getInt32([s.vr["velocitySensor"]])
    assert any("is velocitySensor, not a Int32 variable" in m for m in s.lines)
    # after fmi3Error only the recoveries: fmi3Terminate is refused, fmi3Reset works
    with pytest.raises(Exception):
        f.terminate()
    f.reset()
    f.enterInitializationMode()
    f.exitInitializationMode()
    f.terminate()
    f.freeInstance()


@pytest.mark.parametrize("flag", ["eventModeUsed", "earlyReturnAllowed"])
def test_unsupported_instantiation_flags_are_refused(tmp_path, flag):
    s = Slave(tmp_path)
    with pytest.raises(Exception):
        s.instantiate(**{flag: True})
    assert any(flag in m for m in s.lines)


def test_fmutool_check_is_clean(name):
    fmutool = FMU_DIR.parent / ".venv" / "bin" / "fmutool"
    if not fmutool.exists():
        pytest.skip("fmutool is not installed in .venv")
    p = subprocess.run([str(fmutool), "-input", str(fmi3_path(name)), "-check"],
                       capture_output=True, text=True, timeout=60)
    out = p.stdout + p.stderr
    assert p.returncode == 0 and "ERROR" not in out, out
    assert "compliant with FMI-3.0" in out and "No semantic error" in out, out


@pytest.mark.parametrize("torque", [0.0, 0.05])
def test_plant_model_exchange_matches_dop853(torque):
    from test_model_exchange import reference

    path = fmi3_path("FlexibleJoint")
    assert fmpy.read_model_description(str(path)).modelExchange is not None
    res = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode",
                            relative_tolerance=1e-10, stop_time=5.0, output_interval=0.01,
                            start_values={"u": torque}, output=["x"])
    ref = reference(torque, res["time"])
    err = np.max(np.abs(res["x"][:, 0] - ref[:, 0]))
    assert err <= 1e-7, f"max |x1_ME - x1_ref| = {err:.3e} rad"


def test_model_exchange_only_for_the_plant_and_its_state_machine(tmp_path):
    for name in ("TsFuzzyMrac", "FlexibleJointMrac"):
        md = fmpy.read_model_description(str(fmi3_path(name)))
        assert md.modelExchange is None
    path = fmi3_path("FlexibleJoint")
    md = fmpy.read_model_description(str(path))
    d = fmpy.extract(str(path), unzipdir=str(tmp_path / "me3"))
    lines = []
    f = FMU3Model(guid=md.guid, unzipDirectory=d, modelIdentifier="FlexibleJoint",
                  instanceName="me3")
    f.instantiate(logMessage=lambda env, status, cat, msg: lines.append(msg.decode()))
    x = (ctypes.c_double * 4)(0.1, 0.2, 0.3, 0.4)
    with pytest.raises(Exception):
        f.setContinuousStates(x, 4)
    assert any("illegal call sequence: fmi3SetContinuousStates in state Instantiated" in m
               for m in lines)
    f.reset()
    assert f.getNumberOfContinuousStates() == 4 and f.getNumberOfEventIndicators() == 0
    f.enterInitializationMode()
    f.exitInitializationMode()
    assert f.updateDiscreteStates() == (False, False, False, False, False, 0.0)
    # a Co-Simulation call on a Model Exchange instance is an illegal call sequence
    flag, t = ctypes.c_bool(), ctypes.c_double()
    do_step = getattr(f.dll, "fmi3DoStep")
    do_step.restype = ctypes.c_int
    assert do_step(f.component, ctypes.c_double(0.0), ctypes.c_double(1e-3), ctypes.c_bool(True),
                   ctypes.byref(flag), ctypes.byref(flag), ctypes.byref(flag),
                   ctypes.byref(t)) == 3
    assert any("illegal call sequence: fmi3DoStep in state EventMode" in m for m in lines)
    f.reset()
    f.enterInitializationMode()
    f.exitInitializationMode()
    f.enterContinuousTimeMode()
    f.setTime(0.25)
    f.setContinuousStates(x, 4)
    dx = (ctypes.c_double * 4)()
    f.getContinuousStateDerivatives(dx, 4)
    assert list(dx)[0] == 0.2 and list(dx)[2] == 0.4  # der(x1) = x2, der(x3) = x4
    with pytest.raises(Exception):
        f.getContinuousStateDerivatives(dx, 3)
    assert any("nx = 3, but this model has 4 continuous states" in m for m in lines)
    f.freeInstance()
