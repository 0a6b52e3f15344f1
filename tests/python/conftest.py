"""Shared fixtures for the Python test suite of the FMI 2.0 Co-Simulation FMUs.

Run from the repository root with ``.venv/bin/pytest tests/python``; build the FMUs first with
``cargo fmu``. Tests of an FMU that has not been built are skipped, not failed.
"""

from __future__ import annotations

import ctypes
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import fmpy
from fmpy import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

REPO_ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = REPO_ROOT / "fmu"
MD_DIR = REPO_ROOT / "modelDescription"

# The FMUs this repository is meant to ship.
KNOWN_FMUS = ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac", "Pendulum", "MotorPendulum")

# Value references of FlexibleJoint, as read from modelDescription/FlexibleJoint.xml; the
# fixture `fj_vr` cross-checks them against the model description in the built FMU.
FJ_VR = {
    "u": 0, "x[1]": 1, "x[2]": 2, "x[3]": 3, "x[4]": 4, "M": 5,
    "I": 6, "J": 7, "L": 8, "g": 9, "k": 10, "M0": 11, "Mamp": 12, "Mfreq": 13,
    "x0[1]": 14, "x0[2]": 15, "x0[3]": 16, "x0[4]": 17, "maxInternalStep": 18,
}
FJ_OUTPUTS = [1, 2, 3, 4, 5]

# Independent copy of the paper's parameters (Eq. 42, Section 4, docs/formulation.md D10).
PLANT = dict(I=0.03, J=0.004, L=1.0, g=9.8, k=31.0, M0=0.2687, Mamp=0.15, Mfreq=3.0 * math.pi)
PLANT_X0 = (
    math.pi / 6,
    0.0,
    math.pi / 6 + PLANT["M0"] * PLANT["g"] * PLANT["L"] * math.sin(math.pi / 6) / PLANT["k"],
    0.0,
)


def fmu_file(name: str) -> Path:
    return FMU_DIR / f"{name}.fmu"


def existing_fmus() -> list[Path]:
    return sorted(FMU_DIR.glob("*.fmu")) if FMU_DIR.is_dir() else []


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    return FMU_DIR


@pytest.fixture(scope="session")
def require_fmu():
    """require_fmu("Name") -> path of fmu/Name.fmu, or skip the test if it has not been built."""

    def _require(name: str) -> Path:
        path = fmu_file(name)
        if not path.is_file():
            pytest.skip(f"{path.relative_to(REPO_ROOT)} has not been built (run `cargo fmu`)")
        return path

    return _require


@dataclass
class ExtractedFmu:
    path: Path
    unzipdir: Path
    md: object  # fmpy.model_description.ModelDescription
    vr: dict = field(default_factory=dict)

    @property
    def guid(self) -> str:
        return self.md.guid

    @property
    def identifier(self) -> str:
        return self.md.coSimulation.modelIdentifier


class Extractor:
    """Extracts each FMU at most once per session."""

    def __init__(self, require):
        self._require = require
        self._cache: dict[str, ExtractedFmu] = {}
        self._dirs: list[str] = []

    def __call__(self, name: str) -> ExtractedFmu:
        path = self._require(name)
        if name not in self._cache:
            md = fmpy.read_model_description(str(path))
            unzipdir = fmpy.extract(str(path))
            self._dirs.append(unzipdir)
            vr = {v.name: v.valueReference for v in md.modelVariables}
            self._cache[name] = ExtractedFmu(path, Path(unzipdir), md, vr)
        return self._cache[name]

    def cleanup(self):
        for d in self._dirs:
            shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def extracted(require_fmu):
    """extracted("Name") -> ExtractedFmu (skips if fmu/Name.fmu is missing)."""
    ex = Extractor(require_fmu)
    yield ex
    ex.cleanup()


@pytest.fixture(scope="session")
def fj(extracted) -> ExtractedFmu:
    """The extracted FlexibleJoint FMU; its value references must match the ones the tests use."""
    e = extracted("FlexibleJoint")
    for name, vr in FJ_VR.items():
        assert e.vr.get(name) == vr, f"value reference of {name} changed: {e.vr.get(name)} != {vr}"
    return e


_LOG_ROUTES: dict[int, "LogCapture"] = {}
_UNROUTED: list[tuple] = []


def _dispatch(env, instance_name, status, category, message):
    rec = (int(status), (category or b"").decode("utf-8", "replace"),
           (message or b"").decode("utf-8", "replace"))
    target = _LOG_ROUTES.get(env or 0)
    if target is None:
        _UNROUTED.append(((instance_name or b"").decode("utf-8", "replace"),) + rec)
    else:
        target.messages.append(rec)


# fmpy's native proxy (fmpy.logging.addLoggerProxy) formats the variadic message but keeps ONE
# global Python logger for the whole process: the last one registered. So every capture uses
# this same dispatcher and is told apart by its componentEnvironment, which the FMU must hand
# back unchanged as the logger's first argument.
_DISPATCH = fmi2CallbackLoggerTYPE(_dispatch)


class LogCapture:
    """fmi2CallbackFunctions whose logger appends (status, category, message) to a list."""

    _next_id = 1

    def __init__(self):
        self.messages: list[tuple[int, str, str]] = []
        self.env_id = LogCapture._next_id
        LogCapture._next_id += 1
        _LOG_ROUTES[self.env_id] = self
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _DISPATCH
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks.componentEnvironment = self.env_id
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(ctypes.byref(self.callbacks))

    def text(self) -> str:
        return "\n".join(m for _, _, m in self.messages)

    def clear(self):
        self.messages.clear()


@pytest.fixture
def log_capture() -> LogCapture:
    return LogCapture()


class SlaveFactory:
    """Creates FMU2Slave instances (optionally instantiated and initialized) and frees them all."""

    def __init__(self):
        self._slaves: list[FMU2Slave] = []

    def new(self, e: ExtractedFmu, name: str = "inst", log: LogCapture | None = None,
            instantiate: bool = True, init: bool = False, start_values: dict | None = None,
            start_time: float = 0.0, stop_time: float | None = None) -> FMU2Slave:
        s = FMU2Slave(guid=e.guid, unzipDirectory=str(e.unzipdir),
                      modelIdentifier=e.identifier, instanceName=name)
        # keep the LogCapture alive as long as the slave
        s._test_log = log if log is not None else LogCapture()
        if instantiate:
            s.instantiate(callbacks=s._test_log.callbacks)
            self._slaves.append(s)
        if init:
            initialize(s, start_values or {}, start_time=start_time, stop_time=stop_time)
        return s

    def free_all(self):
        for s in reversed(self._slaves):
            try:
                s.freeInstance()
            except Exception:
                pass
        self._slaves.clear()


def initialize(s: FMU2Slave, start_values: dict[int, float], start_time=0.0, stop_time=None):
    s.setupExperiment(startTime=start_time, stopTime=stop_time)
    if start_values:
        s.setReal(list(start_values), list(start_values.values()))
    s.enterInitializationMode()
    s.exitInitializationMode()


@pytest.fixture
def slaves():
    f = SlaveFactory()
    yield f
    f.free_all()


@pytest.fixture(scope="module")
def slaves_module():
    f = SlaveFactory()
    yield f
    f.free_all()


def run_steps(s: FMU2Slave, t0: float, h: float, n: int, u_of_t=None, vrs=FJ_OUTPUTS):
    """Step n times from t0 with step h (t_k = t0 + k*h), setting u(t_k) before each step.

    Returns an array (n+1, len(vrs)) of the outputs at t0 .. t0 + n*h."""
    out = np.empty((n + 1, len(vrs)))
    out[0] = s.getReal(vrs)
    for k in range(n):
        t = t0 + k * h
        if u_of_t is not None:
            s.setReal([FJ_VR["u"]], [u_of_t(t)])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        out[k + 1] = s.getReal(vrs)
    return out


@pytest.fixture(scope="session")
def helpers():
    """Module-level helpers, exposed as a fixture so test modules need not import conftest."""

    class H:
        pass

    h = H()
    h.run_steps = run_steps
    h.initialize = initialize
    h.FJ_VR = FJ_VR
    h.FJ_OUTPUTS = FJ_OUTPUTS
    h.PLANT = PLANT
    h.PLANT_X0 = PLANT_X0
    h.LogCapture = LogCapture
    h.unrouted_log = _UNROUTED
    return h
