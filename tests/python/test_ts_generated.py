"""Controller FMUs generated from TS model files (`cargo fmu --ts-model FILE.toml`, issue 21).

- examples/ts/flexible_joint_lfm.toml generates FlexibleJointLfm, which reproduces TsFuzzyMrac
  (LFM, the ESO estimator fed by the link encoder only) bit for bit in closed loop with the arm
  FMU, through FMI 2.0 and FMI 3.0;
- a second-order generated controller on a linear plant (exact discretisation with scipy):
  its reference-model output against scipy's simulation of the reference model, tracking, and
  adaptation beating the fixed gains when the plant is 30 % off the model;
- a bad model file: one error naming the key, nothing written.

The generated FMUs are built by scripts/test (`cargo fmu --ts-model ...`); missing ones are
built here (the library is already built by `cargo fmu`, so that is packaging only)."""

from __future__ import annotations

import math
import shutil
import subprocess
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import fmpy
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]
FMU_DIR = REPO / "fmu"
LFM_FILE = REPO / "examples" / "ts" / "flexible_joint_lfm.toml"
H = 1e-3

SECOND_ORDER = """\
name = "MassSpringTs"
order = 2
premise = "q"
u_max = 50.0
period = 0.001
estimator_bandwidth = 200.0

[reference]
omega0 = 10.0
pattern = "butterworth"

[adaptation]
gamma_bar = {gamma_bar}
sigma = 0.0

[[rule]]
a = [-4.0, -0.4]
b = 2.0
membership = {{ type = "triangular", parameters = [-inf, 0.0, inf] }}
"""


def cargo_fmu(model_file: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["cargo", "fmu", "--ts-model", str(model_file)], cwd=REPO,
                          capture_output=True, text=True, timeout=1800)


def generated(name: str, model_file: Path, fmi3: bool = False) -> Path:
    path = FMU_DIR / ("fmi3" if fmi3 else "") / f"{name}.fmu"
    if not path.is_file() or _packed_file(path) != model_file.read_text():
        if shutil.which("cargo") is None:
            pytest.skip("cargo is not available to generate the FMU")
        p = cargo_fmu(model_file)
        assert p.returncode == 0, p.stderr
    return path


def _packed_file(path: Path) -> str | None:
    try:
        with zipfile.ZipFile(path) as z:
            return z.read("resources/ts-model.toml").decode()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None


class Slave:
    """An initialised Co-Simulation instance of an FMU (FMI 2.0 or 3.0) with named access."""

    def __init__(self, path: Path, tmp: Path, name: str, real=None, integer=None):
        self.md = fmpy.read_model_description(str(path))
        d = fmpy.extract(str(path), unzipdir=str(tmp / name))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmi3 = self.md.fmiVersion.startswith("3")
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=self.md.guid, unzipDirectory=d,
                       modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        for k, v in (real or {}).items():
            self.set(k, v)
        for k, v in (integer or {}).items():
            if self.fmi3:
                self.fmu.setInt32([self.vr[k]], [v])
            else:
                self.fmu.setInteger([self.vr[k]], [v])
        self.fmu.exitInitializationMode()

    def set(self, name, value):
        if self.fmi3:
            self.fmu.setFloat64([self.vr[name]], [float(value)])
        else:
            self.fmu.setReal([self.vr[name]], [float(value)])

    def get(self, names):
        if not self.fmi3:
            return self.fmu.getReal([self.vr[n] for n in names])
        # FMI 3.0: arrays are one variable with dimensions; "K[2,3]" is element (2, 3), row-major
        out = []
        for name in names:
            base, _, idx = name.partition("[")
            var = next(v for v in self.md.modelVariables if v.name == base)
            if not idx:
                out.append(self.fmu.getFloat64([var.valueReference])[0])
                continue
            dims = [int(d.start) for d in var.dimensions]
            flat = 0
            for d, i in zip(dims, idx.rstrip("]").split(",")):
                flat = flat * d + int(i) - 1
            values = self.fmu.getFloat64([var.valueReference], nValues=int(np.prod(dims)))
            out.append(values[flat])
        return out

    def step(self, t, h):
        self.fmu.doStep(t, h) if self.fmi3 else self.fmu.doStep(currentCommunicationPoint=t,
                                                                 communicationStepSize=h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def test_lfm_file_passes_the_python_checker():
    import sys
    sys.path.insert(0, str(REPO / "python"))
    import ts_model
    m = ts_model.check(LFM_FILE)
    assert (m["name"], m["order"], len(m["rule"])) == ("FlexibleJointLfm", 4, 3)


@pytest.mark.parametrize("fmi3", [False, True], ids=["fmi2", "fmi3"])
def test_generated_lfm_controller_reproduces_ts_fuzzy_mrac_bit_for_bit(require_fmu, tmp_path,
                                                                     fmi3):
    gen_path = generated("FlexibleJointLfm", LFM_FILE, fmi3)
    assert validate_fmu(str(gen_path)) == []
    ref = Slave(require_fmu("TsFuzzyMrac"), tmp_path, "ref",
                real={"startupTime": 0.0},
                integer={"fuzzyModel": 2, "estimator": 1})
    gen = Slave(gen_path, tmp_path, "gen")
    plant = Slave(require_fmu("FlexibleJoint"), tmp_path, "plant")
    n = 4
    pairs = ([("u", "u"), ("e1", "e1"), ("V", "V"), ("fHat", "fHat")]
             + [(f"zHat[{i}]", f"zHat[{i}]") for i in range(1, n + 1)]
             + [(f"xm[{i}]", f"xm[{i}]") for i in range(1, n + 1)]
             + [(f"K[{j},{i}]", f"K[{j},{i}]") for j in range(1, 4) for i in range(1, n + 1)]
             + [(f"Lg[{j}]", f"Lg[{j}]") for j in range(1, 4)])
    worst = 0.0
    steps = 3000
    for k in range(steps):
        t = k * H
        y = plant.get(["x[1]"])[0]
        qd = [0.5 * math.sin(t), 0.5 * math.cos(t), -0.5 * math.sin(t), -0.5 * math.cos(t),
              0.5 * math.sin(t)]
        for i, x in enumerate([y, 0.0, 0.0, 0.0], start=1):
            ref.set(f"x[{i}]", x)  # the ESO reads the link angle; velocity 0 primes it at rest
        gen.set("y", y)
        for i, q in enumerate(qd):
            ref.set("qd" if i == 0 else f"qd_d{i}", q)
            gen.set("yd" if i == 0 else f"yd_d{i}", q)
        ref.step(t, H)
        gen.step(t, H)
        a = ref.get([p[0] for p in pairs])
        b = gen.get([p[1] for p in pairs])
        assert a == b, f"t = {t}: " + ", ".join(
            f"{p[0]} {x!r} vs {z!r}" for p, x, z in zip(pairs, a, b) if x != z)
        plant.set("u", a[0])
        plant.step(t, H)
        worst = max(worst, abs(y - qd[0])) if t > 2.0 else worst
    print(f"{steps} samples equal bit for bit ({'FMI 3.0' if fmi3 else 'FMI 2.0'}); "
          f"|e1| after 2 s <= {worst:.2e} rad")
    assert worst < 0.05
    for s in (ref, gen, plant):
        s.close()


SHIPPED_MODEL_FILES = {"FlexibleJointLfm": "flexible_joint_lfm.toml", "PendulumTs": "pendulum.toml",
                       "MotorPendulumTs": "motor_pendulum.toml",
                       "MotorPendulumTachoTs": "motor_pendulum_tachometer.toml"}


@pytest.mark.parametrize("fmi3", [False, True], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("name", list(SHIPPED_MODEL_FILES))
def test_every_shipped_model_file_generates_a_clean_fmu(name, fmi3):
    """Issue 21: fmpy validate and fmutool -check are clean for every generated FMU, FMI 2.0 and
    3.0, the shipped model files' (with their [measurements] and input-gain identification) too."""
    model_file = REPO / "examples" / "ts" / SHIPPED_MODEL_FILES[name]
    assert tomllib.loads(model_file.read_text())["name"] == name
    path = generated(name, model_file, fmi3)
    assert validate_fmu(str(path)) == [], name
    fmutool = REPO / ".venv" / "bin" / "fmutool"
    if not fmutool.exists():
        pytest.skip("fmutool (fmu-manipulation-toolbox) is not installed in .venv")
    r = subprocess.run([str(fmutool), "-input", str(path), "-check"], capture_output=True,
                       text=True, timeout=60)
    out = r.stdout + r.stderr
    assert r.returncode == 0 and "ERROR" not in out and "compliant" in out, out


def test_fmi3_archive_is_clean_and_carries_the_model(tmp_path):
    path = generated("FlexibleJointLfm", LFM_FILE, fmi3=True)
    fmutool = REPO / ".venv" / "bin" / "fmutool"
    if fmutool.exists():
        for p in (path, FMU_DIR / "FlexibleJointLfm.fmu"):
            r = subprocess.run([str(fmutool), "-input", str(p), "-check"], capture_output=True,
                               text=True, timeout=60)
            out = r.stdout + r.stderr
            assert r.returncode == 0 and "ERROR" not in out and "compliant" in out, out
    with zipfile.ZipFile(path) as z:
        html = z.read("documentation/index.html").decode()
        assert "The model it was generated from" in html
        assert "614427.3333333334" in html  # the rule rows
    md2 = fmpy.read_model_description(str(FMU_DIR / "FlexibleJointLfm.fmu"))
    md3 = fmpy.read_model_description(str(path))
    assert md3.instantiationToken == md2.guid
    # the GUID is the FNV-1a 128 hash of the generator version and the packed file
    h = 0x6c62272e07bb014262b821756295c58d
    for byte in b"tsfuzzy_fmu ts-model generator 1\n" + LFM_FILE.read_bytes():
        h = ((h ^ byte) * 0x0000000001000000000000000000013B) % (1 << 128)
    s = f"{h:032x}"
    assert md2.guid == f"{{{s[:8]}-{s[8:12]}-{s[12:16]}-{s[16:20]}-{s[20:]}}}"


def linear_plant(a, b, h):
    """Exact zero-order-hold discretisation of z' = [z2, a·z + b u] (scipy.linalg.expm)."""
    n = len(a)
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = a
    B = np.zeros((n, 1))
    B[-1, 0] = b
    M = scipy.linalg.expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * h)
    return M[:n, :n], M[:n, n]


def run_second_order(tmp_path, gamma_bar, a_true, b_true, tag, t_end=6.0):
    f = tmp_path / f"mass_spring_{tag}.toml"
    f.write_text(SECOND_ORDER.format(gamma_bar=gamma_bar))
    # each variant its own file and archive name so they do not overwrite each other
    text = f.read_text().replace('name = "MassSpringTs"', f'name = "MassSpringTs{tag}"')
    f.write_text(text)
    p = cargo_fmu(f)
    assert p.returncode == 0, p.stderr
    path = FMU_DIR / f"MassSpringTs{tag}.fmu"
    try:
        gen = Slave(path, tmp_path, f"gen{tag}")
        phi, gam = linear_plant(a_true, b_true, H)
        z = np.array([0.0, 0.0])
        steps = int(round(t_end / H))
        ys, xm, errs = [], [], []
        for k in range(steps):
            t = k * H
            yd = [0.5 * math.sin(2 * t), math.cos(2 * t), -2.0 * math.sin(2 * t)]
            gen.set("y", z[0])
            for i, v in enumerate(yd):
                gen.set("yd" if i == 0 else f"yd_d{i}", v)
            gen.step(t, H)
            u, xm1 = gen.get(["u", "xm[1]"])
            xm.append(xm1)
            errs.append(z[0] - yd[0])
            z = phi @ z + gam * u
            ys.append(z[0])
        gen.close()
    finally:
        path.unlink(missing_ok=True)
        (FMU_DIR / "fmi3" / path.name).unlink(missing_ok=True)
    return np.array(xm), np.array(errs)


def test_second_order_controller_on_a_linear_plant(tmp_path):
    a, b = [-4.0, -0.4], 2.0
    xm, err = run_second_order(tmp_path, 0.0, a, b, "Fixed")
    # the reference model: Butterworth poles of omega0 = 10, r = yd'' + c·[yd, yd'], started on
    # the trajectory: its output stays on yd = 0.5 sin 2t (scipy simulates the same model)
    w = 10.0
    c = [w * w, math.sqrt(2.0) * w]
    t = np.arange(len(xm)) * H
    yd = 0.5 * np.sin(2 * t)
    r = -2.0 * np.sin(2 * t) + c[0] * yd + c[1] * np.cos(2 * t)
    sys_m = scipy.signal.StateSpace([[0, 1], [-c[0], -c[1]]], [[0], [1]], [[1, 0]], [[0]])
    _, y_ref, _ = scipy.signal.lsim(sys_m, r, t, X0=[0.0, 1.0], interp=True)
    assert np.max(np.abs(xm - y_ref)) < 1e-6, np.max(np.abs(xm - y_ref))
    # the matched nominal plant follows the model: tracking error small after the transient
    late = t > 2.0
    assert np.max(np.abs(err[late])) < 2e-3, np.max(np.abs(err[late]))


def test_adaptation_beats_the_fixed_gains_when_the_plant_is_30_percent_off(tmp_path):
    a_true, b_true = [-4.0 * 1.3, -0.4], 2.0 * 0.7
    _, e_fixed = run_second_order(tmp_path, 0.0, a_true, b_true, "Off")
    _, e_adapt = run_second_order(tmp_path, 50.0, a_true, b_true, "Adapt")
    late = np.arange(len(e_fixed)) * H > 3.0
    rms_f = math.sqrt(np.mean(e_fixed[late] ** 2))
    rms_a = math.sqrt(np.mean(e_adapt[late] ** 2))
    print(f"RMS error after 3 s: fixed gains {rms_f:.3e}, adaptive {rms_a:.3e}")
    assert rms_a < 0.5 * rms_f


def test_a_bad_model_file_names_the_key_and_writes_nothing(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(SECOND_ORDER.format(gamma_bar=1.0).replace("a = [-4.0, -0.4]", "a = [-4.0]")
                 .replace('"MassSpringTs"', '"BadTs"'))
    p = cargo_fmu(f)
    assert p.returncode == 1
    assert "rule[1].a: expected 2 numbers (order = 2), got 1" in p.stderr, p.stderr
    assert not (FMU_DIR / "BadTs.fmu").exists() and not (FMU_DIR / "fmi3" / "BadTs.fmu").exists()
    # a period the design cannot sample: the reference model's poles are too fast for it
    f.write_text(SECOND_ORDER.format(gamma_bar=1.0).replace("period = 0.001", "period = 0.05")
                 .replace('"MassSpringTs"', '"BadTs"'))
    p = cargo_fmu(f)
    assert p.returncode == 1 and "period: " in p.stderr, p.stderr
    assert not (FMU_DIR / "BadTs.fmu").exists()
