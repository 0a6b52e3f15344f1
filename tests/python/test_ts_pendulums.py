"""The TS model files of the pendulum plants (docs/ts-model.md "The pendulum plants", issue 21
item 4): the documented extraction commands, run as written, give the analytic canonical-form rows
written out here from the plants' equations (docs/plants.md), not from python/ts_model.py; the
committed files examples/ts/pendulum.toml and motor_pendulum.toml carry those rows and pass the
checker; the sector memberships reproduce sin on |q| <= 1; the 30 %-off fixture is 30 % off.

    Pendulum       J q'' = u - b q' - m g l sin q
    MotorPendulum  La i' = v - Ra i - Kt q',   J q'' = Kt i - b q' - m g l sin q
"""

from __future__ import annotations

import math
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))
import ts_model  # noqa: E402

DOC = REPO / "docs" / "ts-model.md"
EXAMPLES = REPO / "examples" / "ts"
FILES = {"Pendulum": "pendulum.toml", "MotorPendulum": "motor_pendulum.toml"}
POINTS = (0.0, math.pi / 2 - 1.0)


def defaults(fmu: Path) -> dict[str, float]:
    md = fmpy.read_model_description(str(fmu))
    return {v.name: float(v.start) for v in md.modelVariables
            if v.type == "Real" and v.causality == "parameter"}


def analytic_row(plant: str, p: dict, q0: float):
    """(a, b) of the last canonical row at the equilibrium q = q0, from the equations above."""
    c = p["m"] * p["g"] * p["l"] * math.cos(q0) / p["J"]
    beta = p["b"] / p["J"]
    if plant == "Pendulum":
        return np.array([-c, -beta]), 1.0 / p["J"]
    rho, kappa, lam = p["Ra"] / p["La"], p["Kt"] / p["J"], p["Kt"] / p["La"]
    return (np.array([-rho * c, -(beta * rho + kappa * lam + c), -(beta + rho)]),
            p["Kt"] / (p["J"] * p["La"]))


def assert_rows(plant: str, model: dict, p: dict, rtol=1e-6) -> float:
    assert model["order"] == (2 if plant == "Pendulum" else 3)
    assert [r["point"] for r in model["rule"]] == pytest.approx(list(POINTS), abs=1e-15)
    worst = 0.0
    for rule, q0 in zip(model["rule"], POINTS):
        a_ref, b_ref = analytic_row(plant, p, q0)
        a = np.array(rule["a"])
        np.testing.assert_allclose(a, a_ref, rtol=rtol, err_msg=f"{plant} at q0 = {q0}")
        assert rule["b"] == pytest.approx(b_ref, rel=rtol), f"{plant} at q0 = {q0}"
        worst = max(worst, float(np.max(np.abs(a / a_ref - 1))), abs(rule["b"] / b_ref - 1))
    return worst


def doc_command(plant: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)```", text, re.S)
    lines = [ln for b in blocks for ln in b.splitlines()
             if ln.startswith(f"scripts/ts-model fmu/{plant}.fmu ")]
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize("plant", ["Pendulum", "MotorPendulum"])
def test_documented_command_gives_the_analytic_rows(plant, require_fmu, tmp_path,
                                                    record_property):
    fmu = require_fmu(plant)
    argv = shlex.split(doc_command(plant))
    out = argv.index("--out")
    assert argv[out + 1] == f"examples/ts/{FILES[plant]}"
    argv[out + 1] = str(tmp_path / FILES[plant])  # as written, but not over the committed file
    p = subprocess.run(argv, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    model = tomllib.loads((tmp_path / FILES[plant]).read_text())
    worst = assert_rows(plant, model, defaults(fmu))
    record_property(f"ts_rows_worst_relative_{plant}", worst)
    print(f"[ts] {plant}: rows vs analytic, largest relative deviation {worst:.1e}")
    for rule, side in zip(model["rule"], ("upper", "lower")):
        m = rule["membership"]
        assert (m["type"], m["function"], m["side"]) == ("sector", "sin", side)
        assert m["parameters"][0] == pytest.approx(1.0, abs=1e-12)
    # the committed file: the same plant part, plus design keys the checker accepts
    committed = tomllib.loads((EXAMPLES / FILES[plant]).read_text())
    assert committed["name"] == model["name"] == f"{plant}Ts"
    for mine, theirs in zip(committed["rule"], model["rule"]):
        np.testing.assert_allclose(mine["a"], theirs["a"], rtol=1e-9)
        assert mine["b"] == pytest.approx(theirs["b"], rel=1e-9)
        assert mine["membership"] == theirs["membership"]
    ts_model.check(EXAMPLES / FILES[plant])


@pytest.mark.parametrize("plant", ["Pendulum", "MotorPendulum"])
def test_scripts_check_accepts_the_committed_files(plant):
    p = subprocess.run([str(REPO / "scripts" / "ts-model"), "check",
                        f"examples/ts/{FILES[plant]}"], cwd=REPO, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    n = 2 if plant == "Pendulum" else 3
    assert f": ok ({plant}Ts, order {n}, 2 rules)" in p.stdout


def test_sector_pair_reproduces_sin_on_the_sector():
    """sum m_j s_j q = sin q on |q| <= 1, with s_upper = 1 and s_lower = cos(pi/2 - 1) = sin 1
    (the slopes of the two linearisations), using the committed file's memberships."""
    model = tomllib.loads((EXAMPLES / "pendulum.toml").read_text())
    upper, lower = (r["membership"] for r in model["rule"])
    slope = (1.0, math.sin(1.0))
    for q in np.linspace(-1.0, 1.0, 201):
        mu = (ts_model.membership_value(upper, q), ts_model.membership_value(lower, q))
        assert sum(mu) == pytest.approx(1.0, abs=1e-12)
        assert (mu[0] * slope[0] + mu[1] * slope[1]) * q == pytest.approx(math.sin(q), abs=1e-12)


def test_sector_needs_zero_and_one_other_point():
    for pts in ([0.0], [0.0, 0.2, 0.4], [0.2, 0.4], [0.0, 1.6]):
        with pytest.raises(ts_model.ModelRefused, match="--membership sector"):
            ts_model.sector_memberships(pts)
    m = ts_model.sector_memberships([-0.3, 0.0])
    assert [x["side"] for x in m] == ["lower", "upper"]
    w = m[0]["parameters"][0]
    assert math.sin(w) / w == pytest.approx(math.cos(0.3), abs=1e-14)


def off_cases():
    return tomllib.loads((EXAMPLES / "parameters_30_percent_off.toml").read_text())["case"]


@pytest.mark.parametrize("case", off_cases(), ids=lambda c: f"{c['plant']}-{c['name']}")
def test_parameters_30_percent_off(case, require_fmu):
    """Each value is its default x 0.7 or x 1.3; the plant with it, linearised by the command,
    has the analytic rows of the changed parameters, at least 20 % away from the model file's."""
    plant = case["plant"]
    assert FILES[plant] == case["model"]
    fmu = require_fmu(plant)
    p0 = defaults(fmu)
    for k, v in case["set"].items():
        assert v / p0[k] == pytest.approx(0.7, abs=1e-12) or v / p0[k] == pytest.approx(
            1.3, abs=1e-12), (k, v, p0[k])
    p = dict(p0, **case["set"])
    model = ts_model.linearize(fmu, "x[1]", list(POINTS), "v" if plant == "MotorPendulum" else "u",
                               "x[1]", set_values=case["set"], membership="sector")
    assert_rows(plant, model, p)
    nominal = tomllib.loads((EXAMPLES / case["model"]).read_text())["rule"]
    off = max(max(np.max(np.abs(np.array(r["a"]) / np.array(n["a"]) - 1)), abs(r["b"] / n["b"] - 1))
              for r, n in zip(model["rule"], nominal))
    assert off >= 0.2, f"{case['name']}: the rows move by only {off:.2f}"
