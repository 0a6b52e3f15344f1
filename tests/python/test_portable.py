"""Portable binaries (docs/portability.md): glibc >= 2.17 suffices, and zig changes no number.

1. `objdump -T` of every binary in every packaged .fmu names no GLIBC_ symbol version newer
   than 2.17 (cargo fmu links with cargo-zigbuild against glibc 2.17).
2. The packaged binary and a native `cargo build --release --lib` of the same source give
   bit-identical outputs for each FMU's default experiment (inputs from its reference input file
   when it has inputs).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.util import read_csv  # noqa: E402

MODELS = ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac", "Pendulum", "MotorPendulum")
GLIBC_MAX = (2, 17)


def glibc_versions(so: Path) -> set[tuple[int, ...]]:
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True)
    return {tuple(int(p) for p in m.split(".")) for m in re.findall(r"GLIBC_([0-9.]+)", out.stdout)}


@pytest.fixture(scope="module")
def objdump():
    if shutil.which("objdump") is None:
        pytest.skip("objdump (binutils) is not installed")


@pytest.mark.parametrize("name", MODELS)
def test_packaged_binaries_need_at_most_glibc_2_17(objdump, extracted, name, record_property):
    e = extracted(name)
    sos = sorted((e.unzipdir / "binaries").glob("linux64/*.so"))
    assert sos, f"{name}.fmu has no linux64 binary"
    for so in sos:
        versions = glibc_versions(so)
        newest = max(versions)
        record_property(f"newest_glibc_{name}", ".".join(map(str, newest)))
        print(f"[portable] {name}: newest GLIBC symbol version {'.'.join(map(str, newest))}")
        assert newest <= GLIBC_MAX, f"{so.name} needs GLIBC_{'.'.join(map(str, newest))}"


@pytest.fixture(scope="module")
def native_library(repo_root) -> Path:
    """A native (system-glibc) release build of the same source: a no-op when up to date."""
    subprocess.run(["cargo", "build", "--release", "--lib", "--quiet"], cwd=repo_root, check=True)
    lib = repo_root / "target" / "release" / "libtsfuzzy_fmu.so"
    assert lib.is_file()
    return lib


def default_run(path: Path, md, tmp: Path):
    de = md.defaultExperiment
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    table = None
    with zipfile.ZipFile(path) as z:
        name = f"documentation/reference/{md.coSimulation.modelIdentifier}_in.csv"
        if name in z.namelist():
            (tmp / "in.csv").write_bytes(z.read(name))
            table = read_csv(str(tmp / "in.csv"))
    return fmpy.simulate_fmu(str(path), start_time=float(de.startTime or 0),
                             stop_time=float(de.stopTime), output_interval=float(de.stepSize),
                             input=table, output=outs), outs


@pytest.mark.parametrize("name", MODELS)
def test_zig_and_native_builds_give_identical_results(objdump, require_fmu, native_library,
                                                     tmp_path, name):
    packaged = require_fmu(name)
    md = fmpy.read_model_description(str(packaged))
    ident = md.coSimulation.modelIdentifier
    native = tmp_path / f"{name}.fmu"
    so = f"binaries/linux64/{ident}.so"
    with zipfile.ZipFile(packaged) as zin, zipfile.ZipFile(native, "w") as zout:
        for item in zin.infolist():
            data = native_library.read_bytes() if item.filename == so else zin.read(item)
            zout.writestr(zipfile.ZipInfo(item.filename, item.date_time), data,
                          zipfile.ZIP_DEFLATED)
        assert zin.read(so) != native_library.read_bytes(), "the packaged binary is the native one"
    a, outs = default_run(packaged, md, tmp_path)
    b, _ = default_run(native, md, tmp_path)
    assert len(a) == len(b) > 1
    for n in ["time"] + outs:
        assert np.array_equal(a[n], b[n]), f"{name}.{n}: zig and native builds differ"
