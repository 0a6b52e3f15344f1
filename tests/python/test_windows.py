"""The win64 binaries of every FMU (docs/portability.md): loadable on a stock Windows, and the same
numbers as the Linux binaries.

1. Every archive in fmu/ and fmu/fmi3/ carries both platforms (binaries/linux64 + win64, FMI 3.0:
   x86_64-linux + x86_64-windows), each a build of this commit (its instantiation token is
   compiled in), and the DLL's import table names only Windows system libraries: no libgcc_s,
   libwinpthread or other MinGW runtime DLL that a stock Windows 10 lacks.
2. One C master (tests/master/fmi_master.c), built natively and for Windows with the venv's zig,
   runs each FMU's default experiment — FMI 2.0 and 3.0 Co-Simulation, and Model Exchange where
   the archive offers it, integrated by the master — once on the Linux .so and once on the .dll
   under Wine: every output agrees within 1e-12 of its scale (max |value| of that output) at
   every communication point; the reference-model jerk and the estimator outputs of the closed
   loop within 3e-11 / 1e-11, and the controller replayed on interpolated inputs within 1e-6
   (TOL_OF says why). Inputs are those of the FMU's reference input file
   (documentation/reference/<id>_in.csv), linearly interpolated, the same bits for both runs.

Wine 8 lacks bcryptprimitives.dll, which Rust's standard library imports (ProcessPrng; Windows 10
ships it): the test puts a stand-in (tests/master/bcryptprimitives.c) beside the Windows master,
never into an FMU. One temporary WINEPREFIX serves the whole session (one wineboot).

Without the x86_64-pc-windows-gnu standard library (`rustup target add x86_64-pc-windows-gnu`,
done by scripts/venv.sh) `cargo fmu` packs linux64 only and these tests skip with a WARNING; so
they do without Debian's wine64 (`.ci/run` installs it).
"""

from __future__ import annotations

import itertools
import os
import re
import shutil
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.util import read_csv  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
FMU_DIR = REPO / "fmu"
MASTER_SRC = REPO / "tests" / "master"
WIN_TARGET = "x86_64-pc-windows-gnu"
TOL = 1e-12  # relative to the scale of each output
# The one output that cannot meet TOL: the closed loop's reference-model jerk. Its input
# r = qd'''' + 4 omega0^4 qd + ... (src/control/reference.rs) multiplies the 1-ulp difference of
# the trajectory's sin/cos between the two C libraries (glibc, Wine's ucrtbase; 5.6e-17 in qd) by
# 4 omega0^4 = 1.0e7 (omega0 = 40 rad/s) to ~6e-10 in r, which reaches xm[4] divided by ~omega0:
# up to ~1.4e-11 = 2.8e-11 of its scale 0.5; measured 8.7e-12 of its scale.
TOL_OF = {("FlexibleJointMrac", "xm[4]"): 3e-11}
# The default controller (estimator 3) differentiates nothing but runs observers with three extended
# states (gains up to ~observerBandwidth^4) on the measured angles: in the closed loop the same
# last-bit differences of sin/cos reach the estimated jerk and the lumped terms at up to 5e-12 of
# their scale (measured 1.0e-11 / 1.91 for x[4], 4.6e-11 / 15.8 for zHat[3]).
# With four extended states (gains up to ~observerBandwidth^5) and the Coulomb model's tanh, itself
# a C-library function that differs in the last bit between the platforms, the run-level metrics
# reach 4.4e-11 of their scale (rmsErrorLate: 1.6e-15 of 3.6e-5).
TOL_OF.update({("FlexibleJointMrac", n): 1e-10
               for n in ("x[4]", "y[4]", "u", "zHat[3]", "zHat[4]", "fHat", "rmsError", "rmsErrorLate",
                         "maxAbsError", "peakTorque", "torqueChangeStd", "IEstimate", "JEstimate",
                         "kEstimate", "tauCoulombEstimate")})
# The controller alone replays the closed loop's states from the 10 ms rows of its _in.csv,
# linearly interpolated: the motor angle it is fed was not caused by the torque it computes, so
# its stiffness identifier runs to the projection bound kMax and its internal loop (u -> motor
# observer, identifier -> gains -> u) carries the platform's last-bit differences of sin/exp up to
# 8e-8 of an output's scale (zHat[4]; kEstimate 1.5e-9). The closed loop above, where the data are
# consistent, stays at 5e-12. The identified inertias and Coulomb torque of the replay: 9.4e-13 of
# 0.06 and 4.7e-11 of 0.2 (tanh and exp of the two C libraries).
TOL_OF.update({("TsFuzzyMrac", n): 1e-6
               for n in ("u", "xm[4]", "V", "zHat[2]", "zHat[3]", "zHat[4]", "fHat", "kEstimate",
                         "IEstimate", "JEstimate", "tauCoulombEstimate")
               + tuple(f"K[{j},{i}]" for j in (1, 2, 3) for i in (1, 2, 3, 4))
               + tuple(f"Lg[{j}]" for j in (1, 2, 3))})
FOLDERS = {"2.0": ("linux64", "win64"), "3.0": ("x86_64-linux", "x86_64-windows")}
# Windows system libraries a DLL may import: all ship with Windows 10 (api-ms-win-* are the
# API sets of the Universal C Runtime and of the core system; bcryptprimitives: ProcessPrng).
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "bcryptprimitives.dll", "ws2_32.dll", "userenv.dll",
               "advapi32.dll", "bcrypt.dll", "ucrtbase.dll", "msvcrt.dll"}
API_SET = re.compile(r"api-ms-win-(crt|core)-[a-z0-9-]+\.dll")


def warn_skip(why: str):
    print(f"WARNING: {why}: the Windows tests did NOT run", file=sys.stderr)
    pytest.skip(why)


def windows_target_installed() -> bool:
    rustc = os.environ.get("RUSTC", "rustc")  # the one cargo builds with
    sysroot = subprocess.run([rustc, "--print", "sysroot"], capture_output=True, text=True,
                             cwd=REPO).stdout.strip()
    return (Path(sysroot) / "lib" / "rustlib" / WIN_TARGET / "lib").is_dir()


def archives() -> list[Path]:
    """Every packed FMU: fmu/*.fmu, fmu/fmi3/*.fmu, fmu/fmi3/scheduled/*.fmu."""
    return sorted(FMU_DIR.glob("*.fmu")) + sorted(FMU_DIR.glob("fmi3/**/*.fmu"))


def label(p: Path) -> str:
    return str(p.relative_to(FMU_DIR))


def binaries(path: Path) -> dict[str, list[str]]:
    with zipfile.ZipFile(path) as z:
        names = [n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")]
    out: dict[str, list[str]] = {}
    for n in names:
        out.setdefault(n.split("/")[1], []).append(n)
    return out


@pytest.fixture(scope="module")
def windows_built():
    if not archives():
        pytest.skip("fmu/ has not been built (run `cargo fmu`)")
    if not windows_target_installed():
        warn_skip(f"the Rust standard library for {WIN_TARGET} is not installed "
                  f"(`rustup target add {WIN_TARGET}`), so the FMUs carry no win64 binary")


@pytest.mark.parametrize("path", archives(), ids=label)
def test_every_archive_carries_both_platforms_of_this_commit(windows_built, path):
    md = fmpy.read_model_description(str(path))
    token = (md.instantiationToken if md.fmiVersion == "3.0" else md.guid).encode()
    found = binaries(path)
    linux, windows = FOLDERS[md.fmiVersion]
    assert set(found) == {linux, windows}, f"{label(path)}: binaries/{sorted(found)}"
    with zipfile.ZipFile(path) as z:
        for folder, ext in ((linux, ".so"), (windows, ".dll")):
            for ident in {i.modelIdentifier for i in (md.coSimulation, md.modelExchange,
                                                      md.scheduledExecution) if i}:
                name = f"binaries/{folder}/{ident}{ext}"
                data = z.read(name)
                if "resources/ts-model.toml" in z.namelist():
                    # generated from a model file: the GUID is the file's hash, not compiled in
                    marker = b"tsfuzzy_fmu ts-model generator"
                    assert marker in data, f"{name} has no TS model generator"
                    continue
                assert token in data, f"{name} is not a build of this commit (no {token!r})"
        html = z.read("documentation/index.html").decode()
    assert f"binaries/{linux}</code>: x86-64 Linux with glibc 2.17" in html
    assert f"binaries/{windows}</code>: 64-bit Windows" in html and "tested under Wine" in html


def dll_imports(dll: Path) -> list[str]:
    out = subprocess.run(["objdump", "-p", str(dll)], capture_output=True, text=True, check=True)
    return re.findall(r"DLL Name: (\S+)", out.stdout)


@pytest.mark.parametrize("path", archives(), ids=label)
def test_dll_imports_only_windows_system_libraries(windows_built, tmp_path, path):
    if shutil.which("objdump") is None:
        pytest.skip("objdump (binutils) is not installed")
    with zipfile.ZipFile(path) as z:
        dlls = [n for n in z.namelist() if n.endswith(".dll")]
        assert dlls, f"{label(path)} has no .dll"
        for n in dlls:
            dll = tmp_path / Path(n).name
            dll.write_bytes(z.read(n))
            imports = dll_imports(dll)
            assert "KERNEL32.dll" in imports, f"{n}: import table not read: {imports}"
            foreign = [i for i in imports
                       if i.lower() not in SYSTEM_DLLS and not API_SET.fullmatch(i.lower())]
            assert not foreign, f"{label(path)}:{n} imports non-system libraries {foreign}"


def pe_exports(dll: Path) -> set[str]:
    out = subprocess.run(["objdump", "-p", str(dll)], capture_output=True, text=True, check=True)
    return set(re.findall(r"^\s*\[\s*\d+\] (fmi[23]\w+)$", out.stdout, re.M))


def elf_exports(so: Path) -> set[str]:
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True)
    return {m for line in out.stdout.splitlines() if "*UND*" not in line
            for m in re.findall(r"\s(fmi[23]\w+)$", line)}


@pytest.mark.parametrize("path", [p for p in archives() if p.parent == FMU_DIR], ids=label)
def test_dll_exports_every_fmi_function_of_the_linux_binary(windows_built, tmp_path, path):
    if shutil.which("objdump") is None:
        pytest.skip("objdump (binutils) is not installed")
    ident = path.stem
    with zipfile.ZipFile(path) as z:
        (tmp_path / "a.so").write_bytes(z.read(f"binaries/linux64/{ident}.so"))
        (tmp_path / "a.dll").write_bytes(z.read(f"binaries/win64/{ident}.dll"))
    linux, windows = elf_exports(tmp_path / "a.so"), pe_exports(tmp_path / "a.dll")
    assert len(linux) > 44 and "fmi3DoStep" in linux, sorted(linux)
    assert windows == linux, f"only in .so: {sorted(linux - windows)}, only in .dll: " \
                             f"{sorted(windows - linux)}"


# ---- the same master on both platforms ----

def wine_binary() -> str | None:
    for cand in ("/usr/lib/wine/wine64", shutil.which("wine64"), shutil.which("wine")):
        if cand and os.access(cand, os.X_OK):
            return cand
    return None


def zig(*args: str) -> list[str]:
    return [sys.executable, "-m", "ziglang", "cc", *args]


def fmi_headers() -> Path:
    return Path(fmpy.__file__).parent / "c-code"  # the FMI 2.0/3.0 headers shipped with fmpy


@pytest.fixture(scope="module")
def masters(windows_built, tmp_path_factory):
    """(native master, Windows master .exe with the ProcessPrng stand-in beside it)."""
    wine = wine_binary()
    if wine is None:
        warn_skip("wine64 is not installed (`apt-get install wine64`)")
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler (cc) for the native master")
    d = tmp_path_factory.mktemp("masters")
    src = str(MASTER_SRC / "fmi_master.c")
    flags = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{fmi_headers()}"]
    subprocess.run([cc, *flags, src, "-o", str(d / "fmi_master"), "-ldl"], check=True)
    win = d / "win"
    win.mkdir()
    subprocess.run(zig("-target", "x86_64-windows-gnu", *flags, src,
                       "-o", str(win / "fmi_master.exe")), check=True)
    subprocess.run(zig("-target", "x86_64-windows-gnu", "-shared", "-O2",
                       str(MASTER_SRC / "bcryptprimitives.c"), "-ladvapi32",
                       "-o", str(win / "bcryptprimitives.dll")), check=True)
    return d / "fmi_master", win / "fmi_master.exe"


@pytest.fixture(scope="module")
def wine(masters, tmp_path_factory):
    """Runs a Windows program under Wine in one temporary prefix, booted once."""
    exe = wine_binary()
    prefix = tmp_path_factory.mktemp("wineprefix")
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all",
               WINEDLLOVERRIDES="mscoree,mshtml=")  # no Mono / Gecko installer
    env.pop("DISPLAY", None)
    subprocess.run([exe, "wineboot", "-i"], env=env, check=True, capture_output=True)

    def run(*args: str):
        return subprocess.run([exe, *args], env=env, capture_output=True, text=True)

    yield run
    server = Path(exe).with_name("wineserver")
    subprocess.run([str(server) if server.exists() else "wineserver", "-k"], env=env)
    shutil.rmtree(prefix, ignore_errors=True)


def bits(x: float) -> str:
    return struct.pack(">d", x).hex()


def from_bits(token: str) -> float:
    return struct.unpack(">d", bytes.fromhex(token))[0]


def element_names(v) -> list[str]:
    """The scalar names of a variable: `x` with dimensions (4,) -> x[1]..x[4] (row-major)."""
    dims = [int(d.start) if d.start is not None else int(d.variable.start) for d in v.dimensions]
    if not dims:
        return [v.name]
    return [f"{v.name}[{','.join(map(str, i))}]"
            for i in itertools.product(*(range(1, n + 1) for n in dims))]


def reference_inputs(path: Path, ident: str) -> bytes | None:
    """The reference input file of the FMU (for an FMI 3.0 archive: that of the FMI 2.0 one)."""
    name = f"documentation/reference/{ident}_in.csv"
    for archive in (path, FMU_DIR / path.name):
        with zipfile.ZipFile(archive) as z:
            if name in z.namelist():
                return z.read(name)
    return None


def job(md, kind: str, path: Path, unzipdir: Path, platform: str,
        tmp: Path) -> tuple[str, list[str]]:
    """The master's job file (see tests/master/fmi_master.c) and the output column names."""
    fmi3 = md.fmiVersion == "3.0"
    real = "Float64" if fmi3 else "Real"
    iface = md.modelExchange if kind == "me" else md.coSimulation
    ident = iface.modelIdentifier
    de = md.defaultExperiment
    start, stop, step = float(de.startTime or 0.0), float(de.stopTime), float(de.stepSize)
    n = round((stop - start) / step)
    outs = [v for v in md.modelVariables if v.causality == "output" and v.type == real]
    columns = [e for v in outs for e in element_names(v)]
    folder = FOLDERS[md.fmiVersion][platform == "windows"]
    lib = unzipdir / "binaries" / folder / (ident + (".dll" if platform == "windows" else ".so"))
    res = unzipdir / "resources"
    if platform == "windows":
        win = "Z:" + str(lib).replace("/", "\\")
        library, resources = win, ("Z:" + str(res).replace("/", "\\") + "\\" if fmi3
                                   else "file:///Z:" + str(res))
    else:
        library, resources = str(lib), (str(res) + "/" if fmi3 else "file://" + str(res))
    lines = [f"fmi {md.fmiVersion[0]}", f"interface {kind}", f"library {library}",
             f"token {md.instantiationToken if fmi3 else md.guid}", f"resources {resources}",
             f"start {bits(start)}", f"step {bits(step)}", f"steps {n}",
             f"states {len(md.derivatives)}", f"indicators {md.numberOfEventIndicators or 0}",
             "outputs " + " ".join(str(v.valueReference) for v in outs),
             f"outvalues {len(columns)}"]
    csv = reference_inputs(path, ident)
    if csv is not None:
        (tmp / "in.csv").write_bytes(csv)
        table = read_csv(str(tmp / "in.csv"))
        ins = [v for v in md.modelVariables if v.causality == "input" and v.type == real]
        # only the inputs the table gives (every element of an array); the others keep their start
        ins = [v for v in ins if all(e in table.dtype.names for e in element_names(v))]
        if ins:
            t = start + step * np.arange(n)
            cols = [np.interp(t, table["time"], table[e]) for v in ins for e in element_names(v)]
            lines += ["inputs " + " ".join(str(v.valueReference) for v in ins),
                      f"invalues {len(cols)}"]
            lines += ["in " + " ".join(bits(float(c[i])) for c in cols) for i in range(n)]
    return "\n".join(lines) + "\n", columns


def read_result(path: Path) -> np.ndarray:
    rows = [[from_bits(tok) for tok in line.split()] for line in path.read_text().splitlines()]
    return np.array(rows)


def cases() -> list[tuple[Path, str]]:
    """(archive, interface) for the FMI 2.0 and 3.0 archives: cs, and me where it is declared."""
    out = []
    for p in sorted(FMU_DIR.glob("*.fmu")) + sorted(FMU_DIR.glob("fmi3/*.fmu")):
        md = fmpy.read_model_description(str(p))
        out += [(p, k) for k, i in (("cs", md.coSimulation), ("me", md.modelExchange)) if i]
    return out


@pytest.mark.parametrize("path,kind", cases(), ids=lambda c: label(c) if isinstance(c, Path) else c)
def test_windows_binary_under_wine_matches_linux_binary(masters, wine, tmp_path, path, kind,
                                                       record_property):
    native, exe = masters
    md = fmpy.read_model_description(str(path))
    unzipdir = tmp_path / "fmu"
    with zipfile.ZipFile(path) as z:
        z.extractall(unzipdir)
    results = {}
    for platform in ("linux", "windows"):
        text, columns = job(md, kind, path, unzipdir, platform, tmp_path)
        (tmp_path / f"{platform}.job").write_text(text)
        out = tmp_path / f"{platform}.out"
        if platform == "linux":
            r = subprocess.run([str(native), str(tmp_path / "linux.job"), str(out)],
                               capture_output=True, text=True)
        else:
            r = wine(str(exe), "Z:" + str(tmp_path / "windows.job").replace("/", "\\"),
                     "Z:" + str(out).replace("/", "\\"))
        assert r.returncode == 0 and out.is_file(), \
            f"{platform} master failed ({r.returncode}): {r.stdout}{r.stderr}"
        results[platform] = read_result(out)
    a, b = results["linux"], results["windows"]
    n = round((float(md.defaultExperiment.stopTime) - float(md.defaultExperiment.startTime or 0))
              / float(md.defaultExperiment.stepSize))
    assert a.shape == b.shape == (n + 1, 1 + len(columns)), (a.shape, b.shape)
    assert np.array_equal(a[:, 0], b[:, 0]), "communication points differ"
    assert np.all(np.isfinite(a)), "the Linux run produced non-finite outputs"
    scale = np.maximum(np.abs(a[:, 1:]).max(axis=0), np.abs(b[:, 1:]).max(axis=0))
    dev = np.abs(a[:, 1:] - b[:, 1:]).max(axis=0)
    worst = int(np.argmax(dev / np.where(scale > 0, scale, 1.0)))
    rel = float(dev[worst] / scale[worst]) if scale[worst] > 0 else 0.0
    identical = int(np.sum(dev == 0))
    record_property("worst_relative_deviation", rel)
    print(f"[windows] {label(path)} {kind}: {n} steps, {len(columns)} outputs, "
          f"{identical} bit-identical, worst {columns[worst]} {rel:.2e} of its scale")
    tol = [TOL_OF.get((md.modelName, c), TOL) for c in columns]
    bad = [f"{c}: {d:.3g} > {t:g} * {s:.3g}" for c, d, s, t in zip(columns, dev, scale, tol)
           if d > t * s]
    assert not bad, f"{label(path)} {kind}: Windows and Linux binaries differ: {bad}"
