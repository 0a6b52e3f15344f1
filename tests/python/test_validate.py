"""Static conformity of every built FMU: fmpy validation, fmutool check, packaging, exports."""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu

from conftest import KNOWN_FMUS, MD_DIR, REPO_ROOT, existing_fmus, fmu_file

# The 25 common FMI 2.0 functions and the 9 Co-Simulation ones (FMI 2.0.x, fmi2Functions.h).
FMI2_FUNCTIONS = [
    # common
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging",
    "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
    "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
    "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString",
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    # co-simulation
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
]
assert len(FMI2_FUNCTIONS) == 34 and len(set(FMI2_FUNCTIONS)) == 34
# model exchange (the one library serves every model; only FlexibleJoint declares ME)
FMI2_ME_FUNCTIONS = [
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
]
assert len(set(FMI2_FUNCTIONS + FMI2_ME_FUNCTIONS)) == 44

FMUTOOL = REPO_ROOT / ".venv" / "bin" / "fmutool"


def _params():
    """One parameter per known FMU (skipped when not built) plus any other fmu/*.fmu."""
    names = list(KNOWN_FMUS) + [p.stem for p in existing_fmus() if p.stem not in KNOWN_FMUS]
    return [pytest.param(n, id=n) for n in names]


@pytest.fixture(params=_params())
def fmu_path(request, require_fmu) -> Path:
    return require_fmu(request.param)


def _identifier(path: Path) -> str:
    with zipfile.ZipFile(path) as z:
        xml = z.read("modelDescription.xml").decode("utf-8")
    m = re.search(r'<CoSimulation[^>]*\smodelIdentifier="([^"]+)"', xml)
    assert m, "no CoSimulation element with a modelIdentifier"
    return m.group(1)


def test_fmpy_validate_fmu(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "\n".join(problems)


def test_fmutool_check(fmu_path):
    if not FMUTOOL.exists():
        pytest.skip("fmutool is not installed in .venv")
    p = subprocess.run([str(FMUTOOL), "-input", str(fmu_path), "-check"],
                       capture_output=True, text=True, timeout=60)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out
    assert "ERROR" not in out, out
    assert "compliant with FMI-2.0" in out, out


def test_model_description_matches_checked_in_copy(fmu_path):
    ident = _identifier(fmu_path)
    assert ident == fmu_path.stem, "the file name should be <modelIdentifier>.fmu"
    with zipfile.ZipFile(fmu_path) as z:
        inside = z.read("modelDescription.xml")
        if "resources/ts-model.toml" in z.namelist():
            pytest.skip("generated from a TS model file (cargo fmu --ts-model): no checked-in "
                        "copy; test_ts_generated.py checks it")
    copy = MD_DIR / f"{ident}.xml"
    assert copy.is_file(), f"missing {copy}"
    assert inside == copy.read_bytes(), f"modelDescription.xml in {fmu_path.name} differs from {copy}"


def test_binary_exports_all_fmi2_functions(fmu_path, tmp_path):
    if shutil.which("nm") is None:
        pytest.skip("nm is not available")
    ident = _identifier(fmu_path)
    member = f"binaries/linux64/{ident}.so"
    with zipfile.ZipFile(fmu_path) as z:
        assert member in z.namelist(), f"{member} missing; entries: {z.namelist()}"
        so = Path(z.extract(member, tmp_path))
    p = subprocess.run(["nm", "-D", "--defined-only", str(so)],
                       capture_output=True, text=True, check=True)
    defined = {line.split()[-1] for line in p.stdout.splitlines() if line.strip()}
    # strip symbol versions (name@@VERS), if any
    defined = {d.split("@")[0] for d in defined}
    missing = [f for f in FMI2_FUNCTIONS + FMI2_ME_FUNCTIONS if f not in defined]
    assert not missing, f"{member} does not export: {missing}"
    # nothing exported under an fmi2 prefix that the standard does not define
    known = FMI2_FUNCTIONS + FMI2_ME_FUNCTIONS
    extra = sorted(d for d in defined if d.startswith("fmi2") and d not in known)
    assert not extra, f"unexpected fmi2* exports: {extra}"


def test_zip_entry_names(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        assert z.testzip() is None
    assert "modelDescription.xml" in names
    for n in names:
        assert not n.startswith("/"), n
        assert not n.startswith("."), n
        assert "\\" not in n, n
        assert ".." not in n.split("/"), n
        assert not re.match(r"^[A-Za-z]:", n), n
    assert len(names) == len(set(names)), "duplicate zip entries"
