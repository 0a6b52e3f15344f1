"""scripts/ts-model and the TS model file format (docs/ts-model.md, issue 21 item 2).

The references are independent of python/ts_model.py: the analytic linearised fourth-derivative
rows of the flexible-joint arm (written out here from I q1'' + M g L sin q1 + k (q1 - q2) = 0,
J q2'' - k (q1 - q2) = u), the LFM weights of docs/formulation.md D7 written out here, sin x for
the sector memberships, and hand-written model files for the checker."""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import fmpy

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))
import ts_model  # noqa: E402
from ts_model import ModelFileError, ModelRefused  # noqa: E402

DOC = REPO / "docs" / "ts-model.md"
LFM_POINTS = [-math.pi, 0.0, math.pi]


@pytest.fixture(scope="module")
def plant(require_fmu):
    return require_fmu("FlexibleJoint")


@pytest.fixture(scope="module")
def params(plant):
    """The FMU's own parameter values, read from its model description's start values."""
    md = fmpy.read_model_description(str(plant))
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None
             and v.type == "Real"}
    return {k: start[k] for k in ("I", "J", "k", "M0", "g", "L")}


def analytic_row(p, q0):
    """(a, b) of q1'''' = a·[q1, q1', q1'', q1'''] + b u at q1 = q0, mass M0 (Mamp = 0)."""
    gamma = p["M0"] * p["g"] * p["L"] * math.cos(q0) / p["I"]
    k, i_, j_ = p["k"], p["I"], p["J"]
    return np.array([-gamma * k / j_, 0.0, -(gamma + k / i_ + k / j_), 0.0]), k / (i_ * j_)


def assert_rows(model, p, points=LFM_POINTS, rtol=1e-6):
    """Each rule's a and b against the analytic rows, to rtol relative (zeros: rtol x |a|)."""
    assert model["order"] == 4 and len(model["rule"]) == len(points)
    worst = 0.0
    for rule, q0 in zip(model["rule"], points):
        a_ref, b_ref = analytic_row(p, q0)
        a = np.array(rule["a"])
        scale = np.max(np.abs(a_ref))
        np.testing.assert_allclose(a, a_ref, rtol=rtol, atol=rtol * scale, err_msg=f"q0 = {q0}")
        assert rule["b"] == pytest.approx(b_ref, rel=rtol), f"q0 = {q0}"
        worst = max(worst, np.max(np.abs(a - a_ref)) / scale, abs(rule["b"] - b_ref) / b_ref)
    return worst


def test_lfm_rows_reproduce_the_analytic_linearisation(plant, params):
    model = ts_model.linearize(plant, "x[1]", LFM_POINTS, "u", "x[1]", set_values={"Mamp": 0.0})
    worst = assert_rows(model, params)
    print(f"LFM rows vs analytic: largest relative deviation {worst:.2e}; "
          f"FD error estimate {model['source']['fd_error']:.1e}")
    # the rows do not depend on the finite-difference step (two-step check of the Richardson values)
    for step in (1e-2, 1e-4):
        old = ts_model.FD_STEP
        ts_model.FD_STEP = step
        try:
            other = ts_model.linearize(plant, "x[1]", LFM_POINTS, "u", "x[1]",
                                       set_values={"Mamp": 0.0})
        finally:
            ts_model.FD_STEP = old
        assert assert_rows(other, params, rtol=1e-8) < 1e-8
    # the equilibria: q2 = q1 (sin q1 = 0 at the LFM points), velocities and torque 0
    for x, q0 in zip(model["source"]["operating_states"], LFM_POINTS):
        np.testing.assert_allclose(x, [q0, 0.0, q0, 0.0], atol=1e-12)


def test_rows_off_the_lfm_points_and_nominal_stiffness(plant, params):
    """Any equilibrium, and --set of a second parameter (the controller's nominal k = 28)."""
    points = [-1.0, 0.4, 2.0]
    model = ts_model.linearize(plant, "x[1]", points, "u", "x[1]",
                               set_values={"Mamp": 0.0, "k": 28.0})
    assert_rows(model, dict(params, k=28.0), points=points)
    # equilibrium: the spring holds gravity, k (q1 - q2) = -M g L sin q1, u = M g L sin q1
    p = params
    for x, u, q0 in zip(model["source"]["operating_states"], model["source"]["operating_inputs"],
                        points):
        mgl = p["M0"] * p["g"] * p["L"] * math.sin(q0)
        np.testing.assert_allclose(x, [q0, 0.0, q0 + mgl / 28.0, 0.0], rtol=0, atol=1e-9)
        assert u == pytest.approx(mgl, abs=1e-9)


def doc_command() -> str:
    text = DOC.read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)```", text, re.S)
    lines = [ln for b in blocks for ln in b.splitlines()
             if ln.startswith("scripts/ts-model fmu/FlexibleJoint.fmu")]
    assert len(lines) == 1, lines
    return lines[0]


def doc_toml_blocks() -> list[str]:
    return re.findall(r"```toml\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)


def test_documented_command_exactly_as_written(plant, params, tmp_path):
    cmd = doc_command()
    run = subprocess.run(["bash", "-c", cmd], cwd=REPO, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    model = tomllib.loads(run.stdout)
    assert_rows(model, params)
    assert model["name"] == "FlexibleJointTs" and model["premise"] == "x[1]"
    # the output shown on the page is the command's
    shown, design = (tomllib.loads(b) for b in doc_toml_blocks()[:2])
    for r_doc, r_run in zip(shown["rule"], model["rule"], strict=True):
        np.testing.assert_allclose(r_doc["a"], r_run["a"], rtol=1e-9, atol=1e-9)
        assert r_doc["b"] == pytest.approx(r_run["b"], rel=1e-9)
        assert r_doc["membership"] == r_run["membership"]
    # the plant part is complete, the design keys are missing until the user adds them
    out = tmp_path / "arm.toml"
    out.write_text(run.stdout)
    chk = subprocess.run([str(REPO / "scripts" / "ts-model"), "check", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert chk.returncode == 1 and "reference: missing" in chk.stderr, chk.stderr
    chk = subprocess.run([str(REPO / "scripts" / "ts-model"), "check", "--plant-only", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert chk.returncode == 0, chk.stderr
    # the page's design block, added as the page says (top-level keys before the first table)
    design_text = doc_toml_blocks()[1]
    top, tables = design_text.split("[reference]", 1)
    out.write_text(top + run.stdout + "\n[reference]" + tables)
    chk = subprocess.run([str(REPO / "scripts" / "ts-model"), "check", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert chk.returncode == 0, chk.stderr
    assert chk.stdout.strip() == f"{out}: ok (FlexibleJointTs, order 4, 3 rules)"
    assert design["reference"] == {"omega0": 40.0, "pattern": "paper"}


def test_out_file_round_trips(plant, tmp_path):
    out = tmp_path / "m.toml"
    assert ts_model.main([str(plant), "--premise", "x[1]", "--points=-pi,0,pi", "--input", "u",
                          "--output", "x[1]", "--set", "Mamp=0", "--out", str(out)]) == 0
    model = ts_model.linearize(plant, "x[1]", LFM_POINTS, "u", "x[1]", set_values={"Mamp": 0.0})
    assert tomllib.loads(out.read_text()) == tomllib.loads(ts_model.to_toml(model))
    assert tomllib.loads(ts_model.to_toml(model)) == model


@pytest.mark.parametrize("kwargs, message", [
    # motor angle as output: u reaches its second derivative
    (dict(output="x[3]"), "at x[1] = -3.141592653589793: relative degree 2 below n = 4"),
    (dict(input="tau"), "--input tau: no variable of that name"),
    (dict(premise="q1"), "--premise q1: no variable of that name"),
    (dict(premise="M"), "--premise M: not a continuous state"),
    (dict(input="k"), "--input k: causality is parameter, not input"),
    # the link mass varies in time unless Mamp = 0
    (dict(set_values={}), "the plant is not autonomous"),
    # no spring: u moves the motor only
    (dict(set_values={"Mamp": 0.0, "k": 0.0}, at="given"), "not controllable from u"),
    (dict(set_values={"Mamp": 0.0}, strict_transform=True),
     "the rules' canonical forms differ: the transformation z = O x"),
])
def test_refusals_name_the_reason(plant, kwargs, message):
    args = dict(premise="x[1]", points=LFM_POINTS, input="u", output="x[1]",
                set_values={"Mamp": 0.0})
    args.update(kwargs)
    with pytest.raises(ModelRefused, match=re.escape(message)):
        ts_model.linearize(plant, **args)


def test_refusal_on_the_command_line_writes_nothing(plant, tmp_path):
    out = tmp_path / "x3.toml"
    run = subprocess.run([str(REPO / "scripts" / "ts-model"), str(plant), "--premise", "x[1]",
                          "--points=-pi,0,pi", "--input", "u", "--output", "x[3]", "--set",
                          "Mamp=0", "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and not out.exists()
    assert "refused: at x[1] = -3.141592653589793: relative degree 2 below n = 4" in run.stderr


def lfm_weights(x):
    """docs/formulation.md D7: triangles at -pi, 0, pi, the premise clamped to [-pi, pi]."""
    x = min(max(x, -math.pi), math.pi)
    w = abs(x) / math.pi
    return [w, 1 - w, 0.0] if x <= 0 else [0.0, 1 - w, w]


def test_default_memberships_are_the_lfm_weights():
    members = ts_model.default_memberships(LFM_POINTS)
    for x in np.linspace(-10, 10, 2001).tolist() + [-math.pi, 0.0, math.pi, 1e-300]:
        mu = [ts_model.membership_value(m, x) for m in members]
        w = [v / sum(mu) for v in mu]
        np.testing.assert_allclose(w, lfm_weights(x), atol=1e-15, err_msg=f"x = {x}")


def test_sector_memberships_reproduce_sin():
    omega = 2.85
    alpha = math.sin(omega) / omega
    up = {"type": "sector", "parameters": [omega], "function": "sin", "side": "upper"}
    lo = dict(up, side="lower")
    for x in np.linspace(-omega, omega, 1001):
        blend = (ts_model.membership_value(up, x) * 1.0
                 + ts_model.membership_value(lo, x) * alpha) * x
        assert blend == pytest.approx(math.sin(x), abs=1e-12)


GOOD = {
    "name": "Pendulum",
    "order": 2,
    "premise": "q",
    "u_max": 2.0,
    "period": 1e-3,
    "estimator_bandwidth": 100.0,
    "reference": {"omega0": 20.0, "pattern": "binomial"},
    "adaptation": {"gamma_bar": 10.0, "sigma": 0.1},
    "rule": [
        {"a": [-9.8, -0.1], "b": 4.0,
         "membership": {"type": "trapezoidal", "parameters": [-math.inf, -math.inf, -1.0, 1.0]}},
        {"a": [9.8, -0.1], "b": 4.0,
         "membership": {"type": "gaussian", "parameters": [2.0, 0.8]}},
    ],
}


def bad(path, value):
    m = copy.deepcopy(GOOD)
    *head, last = path
    d = m
    for k in head:
        d = d[k]
    if value is KeyError:
        del d[last]
    else:
        d[last] = value
    return m


@pytest.mark.parametrize("model, key", [
    (bad(["rule", 0, "a"], [1.0, 2.0, 3.0]), "rule[1].a"),
    (bad(["rule", 1, "a"], [1.0, math.nan]), "rule[2].a[2]"),
    (bad(["rule", 1, "b"], 0.0), "rule[2].b"),
    (bad(["rule", 0, "b"], -4.0), "rule[1].b"),
    (bad(["order"], 9), "order"),
    (bad(["order"], 2.0), "order"),
    (bad(["name"], "my model"), "name"),
    (bad(["periode"], 1e-3), "periode"),
    (bad(["period"], KeyError), "period"),
    (bad(["period"], 0.0), "period"),
    (bad(["u_max"], -1.0), "u_max"),
    (bad(["reference", "pattern"], "paper"), "reference.pattern"),
    (bad(["reference", "omega0"], math.inf), "reference.omega0"),
    (bad(["adaptation", "sigma"], -0.1), "adaptation.sigma"),
    (bad(["rule", 0, "membership", "type"], "bell"), "rule[1].membership.type"),
    (bad(["rule", 1, "membership", "parameters"], [2.0, 0.0]), "rule[2].membership.parameters"),
    (bad(["rule", 0, "gain"], 1.0), "rule[1].gain"),
    # a gap: the trapezoid ends at 1, the Gaussian is replaced by a triangle starting at 1.5
    (bad(["rule", 1, "membership"], {"type": "triangular", "parameters": [1.5, 2.0, 3.0]}), "rule"),
    # covered on (-inf, 3], not on premise_range [-5, 4]
    (dict(bad(["rule", 1, "membership"], {"type": "triangular", "parameters": [0.5, 2.0, 3.0]}),
          premise_range=[-5.0, 4.0]), "rule"),
    (bad(["premise_range"], [3.0, -5.0]), "premise_range"),
])
def test_check_names_the_key(model, key):
    ts_model.check(GOOD)  # the base file is valid
    ts_model.check(dict(GOOD, premise_range=[-5.0, 3.0]))
    with pytest.raises(ModelFileError) as e:
        ts_model.check(model)
    assert e.value.key == key, str(e.value)
    assert str(e.value).startswith(f"{key}: ")


def test_check_reads_files_and_the_command_reports(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text(ts_model.to_toml(GOOD))
    assert ts_model.check(f) == GOOD
    f.write_text(ts_model.to_toml(bad(["rule", 0, "a"], [1.0])))
    assert ts_model.main(["check", str(f)]) == 1
    f.write_text("order = [")
    with pytest.raises(ModelFileError, match=r"^\(file\): not TOML"):
        ts_model.check(f)
