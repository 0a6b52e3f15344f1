"""Issue 13: every scenario of the main job (``run_scenarios.scenarios()``) on the FMI 3.0
archives ``fmu/fmi3/`` reproduces the FMI 2.0 runs of ``fmu/`` bit for bit (same model code), over
the first ``T_END`` seconds of each scenario (the main job compares the full 30 s):

1. the closed loop FlexibleJointMrac under ``fmpy.simulate_fmu``: every output;
2. controller + plant coupled by ``cosim.run_two_fmu`` (fmpy.fmi3.FMU3Slave against
   fmpy.fmi2.FMU2Slave, the same call order): every recorded column;
3. a second FMI 3.0 master, ``fmucontainer -fmi 3`` (fmu-manipulation-toolbox), run by fmpy:
   a. around the FMI 3.0 closed loop alone (``docs/fmucontainer/FlexibleJointMracContainer.json``,
      parameters exposed): every output equals the FMI 2.0 closed loop stepped as the container
      steps it (t_k = k h with the constant h = 1 ms, ``cosim.run_one_fmu``) and the FMI 2.0
      container of the same recipe. It does not equal fmpy.simulate_fmu's run of the FMI 2.0
      closed loop: simulate_fmu passes the steps t_{k+1} - t_k, which differ from 1 ms in the last
      bits, and ``cosim.run_one_fmu(steps="grid")`` reproduces that run bit for bit, so the
      difference (printed, recorded) comes from the step sizes, not from the standard;
   b. around the FMI 3.0 controller and plant (``FlexibleJointLoop3.json``: the array link
      x -> x): every output equals the FMI 2.0 container of ``FlexibleJointLoop.json`` and
      ``cosim.run_two_fmu`` on the FMI 2.0 FMUs, except the controller's initial e1 (row 0), which
      a container computes before it sets the looped inputs.

The expected values always come from the FMI 2.0 FMUs under another master, never from the FMI
3.0 run itself. Variables are matched by FMI 2.0 name: ``python/fmi3_names.py`` maps them onto
the FMI 3.0 arrays declared with ``<Dimension>`` (``x`` of shape (4,), ``K`` 3x4 row-major, ...).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

from conftest import FMU_DIR, KNOWN_FMUS, REPO_ROOT  # noqa: E402

sys.path.insert(0, str(REPO_ROOT / "python"))
import containers  # noqa: E402
import cosim  # noqa: E402
import fmi3_names  # noqa: E402
import run_scenarios  # noqa: E402

T_END = 5.0
STEP = run_scenarios.STEP
SCENARIOS = run_scenarios.scenarios()
IDS = [s.name for s in SCENARIOS]


def path(fmi: str, name: str) -> Path:
    p = (FMU_DIR if fmi == "2" else FMU_DIR / "fmi3") / f"{name}.fmu"
    if not p.is_file():
        pytest.skip(f"{p} has not been built (run `cargo fmu`)")
    return p


def same(a: dict, b: dict, what: str, skip_rows: dict | None = None) -> int:
    """Assert that runs a and b have the same columns and are equal bit for bit (max |diff| ==
    0.0 exactly) in every one; ``skip_rows``: {column: rows left out}. Returns the number of
    columns compared."""
    assert set(a) == set(b), f"{what}: columns differ: {sorted(set(a) ^ set(b))}"
    for k in a:
        x, y = np.asarray(a[k], dtype=float), np.asarray(b[k], dtype=float)
        assert x.shape == y.shape, f"{what}: {k} has {x.shape} and {y.shape} rows"
        keep = np.ones(x.shape, bool)
        keep[list((skip_rows or {}).get(k, []))] = False
        d = float(np.max(np.abs(x[keep] - y[keep])))
        assert np.array_equal(x[keep], y[keep]), f"{what}: {k} differs, max |diff| = {d:.3g}"
    return len(a)


def max_diff(a: dict, b: dict, col: str) -> float:
    return float(np.max(np.abs(np.asarray(a[col]) - np.asarray(b[col]))))


def max_relative_diff(a: dict, b: dict) -> tuple[float, str]:
    """max over the columns of max|a - b| / max|b|, and that column."""
    rel = {k: max_diff(a, b, k) / max(float(np.max(np.abs(b[k]))), 1e-300) for k in a if k != "time"}
    k = max(rel, key=rel.get)
    return rel[k], k


_CACHE: dict = {}


def closed_loop(s, fmi: str) -> dict:
    """fmpy.simulate_fmu of the closed loop of one standard, every output (cached per module)."""
    key = ("cl", s.name, fmi)
    if key not in _CACHE:
        path(fmi, "FlexibleJointMrac")
        r = run_scenarios.closed_loop(s, fmi, output=None, stop=T_END)
        assert r.pop("diverged") is None
        _CACHE[key] = r
    return _CACHE[key]


def scalar_outputs(md) -> set[str]:
    return {n for n, e in fmi3_names.elements(md).items() if e.variable.causality == "output"}


# -- the name mapping ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", KNOWN_FMUS)
def test_fmi2_names_map_onto_the_fmi3_variables(name):
    """Every FMI 2.0 scalar is one element of an FMI 3.0 variable of the same causality and
    variability; a Float64 element sits at the array's value reference + its row-major index,
    the FMI 2.0 value reference (so K[j,i] is K[(j-1)*4 + i-1], row-major)."""
    md2 = fmpy.read_model_description(str(path("2", name)))
    md3 = fmpy.read_model_description(str(path("3", name)))
    el2, el3 = fmi3_names.elements(md2), fmi3_names.elements(md3)
    assert all(e.index is None and e.variable.name == n for n, e in el2.items())
    assert set(el3) - {"time"} == set(el2)
    for n, e in el3.items():
        if n == "time":
            continue
        v2 = el2[n].variable
        assert (e.variable.causality, e.variable.variability) == (v2.causality, v2.variability), n
        if e.variable.type == "Float64":
            assert e.variable.valueReference + (e.index or 0) == v2.valueReference, n
    if name == "FlexibleJointMrac" and any(v.shape for v in md3.modelVariables):
        k = {v.name: v for v in md3.modelVariables}["K"]
        assert k.shape == (3, 4) and el3["K[2,3]"].index == 6


# -- 1. closed loop under fmpy ------------------------------------------------------------------


@pytest.mark.parametrize("s", SCENARIOS, ids=IDS)
def test_closed_loop_fmi3_is_fmi2_bit_for_bit(s):
    r2, r3 = closed_loop(s, "2"), closed_loop(s, "3")
    md2 = fmpy.read_model_description(str(path("2", "FlexibleJointMrac")))
    assert set(r2) == scalar_outputs(md2) | {"time"} and len(r2["time"]) == round(T_END / STEP) + 1
    n = same(r2, r3, f"closed loop, {s.name}")
    print(f"[fmi3 closed loop] {s.name}: {n} columns, max |FMI 3.0 - FMI 2.0| = 0.0")


def test_the_scenarios_are_distinct_runs():
    """The start values reach the FMI 3.0 FMU: no two scenarios give the same run."""
    runs = [closed_loop(s, "3") for s in SCENARIOS]
    for i in range(len(runs)):
        for j in range(i):
            assert not all(np.array_equal(runs[i][k], runs[j][k]) for k in ("x[1]", "u", "K[1,1]")), \
                (IDS[i], IDS[j])


# -- 2. two-FMU loop of cosim.py ----------------------------------------------------------------


@pytest.mark.parametrize("s", SCENARIOS, ids=IDS)
def test_two_fmu_loop_fmi3_is_fmi2_bit_for_bit(s):
    for n in ("FlexibleJoint", "TsFuzzyMrac"):
        path("3", n)
    r2 = run_scenarios.two_fmu(s, "2", stop=T_END)
    r3 = run_scenarios.two_fmu(s, "3", stop=T_END)
    assert r2.pop("diverged") is None and r3.pop("diverged") is None
    n = same(r2, r3, f"two-FMU loop, {s.name}")
    assert n == 2 + 4 + 7 + len(cosim.GAIN_NAMES)
    _CACHE[("two", s.name)] = r2
    print(f"[fmi3 two-FMU loop] {s.name}: {n} columns, max |FMI 3.0 - FMI 2.0| = 0.0")


# -- 3. fmucontainer -fmi 3 ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict:
    """The containers: closed loop alone and controller + plant, each around the FMI 3.0 FMUs
    (-fmi 3) and around the FMI 2.0 FMUs (-fmi 2)."""
    if containers.executable() is None:
        pytest.skip("fmucontainer (fmu-manipulation-toolbox) is not installed")
    d = tmp_path_factory.mktemp("fmi3_containers")
    r = containers.RECIPES
    loop = ("TsFuzzyMrac", "FlexibleJoint")
    return {
        "cl3": containers.build(r / "FlexibleJointMracContainer.json", [path("3", "FlexibleJointMrac")], "3", d / "cl3"),
        "cl2": containers.build(r / "FlexibleJointMracContainer.json", [path("2", "FlexibleJointMrac")], "2", d / "cl2"),
        "loop3": containers.build(r / "FlexibleJointLoop3.json", [path("3", n) for n in loop], "3", d / "loop3"),
        "loop2": containers.build(r / "FlexibleJointLoop.json", [path("2", n) for n in loop], "2", d / "loop2"),
    }


def test_containers_are_fmi3_with_arrays_where_the_fmus_have_them(built):
    for key in ("cl3", "loop3"):
        md, _ = containers._read(str(built[key]))
        assert md.fmiVersion == "3.0"
    md3 = fmpy.read_model_description(str(path("3", "FlexibleJoint")))
    if any(v.shape for v in md3.modelVariables):
        md, _ = containers._read(str(built["loop3"]))
        assert {v.name: v.shape for v in md.modelVariables}["x"] == (4,)


def test_fmpy_grid_steps_are_not_the_constant_step():
    """Why a container around the closed loop differs from fmpy.simulate_fmu: simulate_fmu steps
    from t_k = k h to t_{k+1} with the step t_{k+1} - t_k, not h (h = 1 ms here)."""
    t = np.arange(round(T_END / STEP) + 1) * STEP
    h = np.diff(t)
    n, worst = int(np.count_nonzero(h != STEP)), float(np.max(np.abs(h - STEP)))
    print(f"[fmpy steps] {n} of {h.size} steps t_(k+1) - t_k differ from {STEP} s, by up to {worst:.2g} s")
    assert n > h.size // 2 and 0.0 < worst < 1e-15


@pytest.mark.parametrize("s", SCENARIOS, ids=IDS)
def test_closed_loop_container_fmi3_reproduces_fmi2(s, built, record_property):
    start = s.closed_loop_start()
    c3 = containers.simulate(built["cl3"], T_END, {path("3", "FlexibleJointMrac"): start})
    c2 = containers.simulate(built["cl2"], T_END, {path("2", "FlexibleJointMrac"): start})
    fmu2 = str(path("2", "FlexibleJointMrac"))
    fixed = cosim.run_one_fmu(fmu2, T_END, STEP, start=start)
    n = same(fixed, c3, f"closed-loop container (FMI 3.0) vs FMI 2.0 at a constant 1 ms, {s.name}")
    same(c2, c3, f"closed-loop container FMI 3.0 vs FMI 2.0, {s.name}")
    # fmpy.simulate_fmu's run differs from the container's by its step sizes only
    sim = closed_loop(s, "2")
    assert set(sim) == set(fixed)
    same(cosim.run_one_fmu(fmu2, T_END, STEP, start=start, steps="grid"), sim,
         f"fmpy.simulate_fmu vs cosim.run_one_fmu(steps='grid'), {s.name}")
    d_x1, (rel, col) = max_diff(c3, sim, "x[1]"), max_relative_diff(c3, sim)
    record_property("container_vs_simulate_fmu_max_abs_dx1", d_x1)
    record_property("container_vs_simulate_fmu_max_relative_diff", rel)
    print(f"[fmucontainer -fmi 3, closed loop] {s.name}: {n} columns = FMI 2.0 at constant 1 ms "
          f"(max |diff| 0.0); vs fmpy.simulate_fmu: max |dx1| = {d_x1:.3g} rad, largest relative "
          f"difference {rel:.3g} ({col}: {max_diff(c3, sim, col):.3g})")


@pytest.mark.parametrize("s", SCENARIOS, ids=IDS)
def test_loop_container_fmi3_reproduces_fmi2(s, built):
    params3 = {path("3", "FlexibleJoint"): s.plant, path("3", "TsFuzzyMrac"): s.controller_start()}
    params2 = {path("2", "FlexibleJoint"): s.plant, path("2", "TsFuzzyMrac"): s.controller_start()}
    traj = None if s.task == "regulation" else s.trajectory()
    c3 = containers.simulate(built["loop3"], T_END, params3, traj)
    c2 = containers.simulate(built["loop2"], T_END, params2, traj)
    n = same(c2, c3, f"controller + plant container FMI 3.0 vs FMI 2.0, {s.name}")
    ref = _CACHE.get(("two", s.name)) or run_scenarios.two_fmu(s, "2", stop=T_END)
    ref = {"time": ref["time"], "u": ref["u"], "e1": ref["e1"],
           **{f"x[{i}]": ref[f"x{i}"] for i in range(1, 5)}}
    same(ref, c3, f"controller + plant container FMI 3.0 vs cosim.run_two_fmu FMI 2.0, {s.name}",
         skip_rows={"e1": [0]})
    # the container computes the controller's initial outputs before it sets the looped inputs
    e1_0 = abs(float(ref["e1"][0] - c3["e1"][0]))
    assert c3["e1"][0] == 0.0 or e1_0 == 0.0
    print(f"[fmucontainer -fmi 3, controller + plant] {s.name}: {n} columns = FMI 2.0 container "
          f"and cosim FMI 2.0 (e1 from row 1), max |diff| 0.0; initial e1: |diff| = {e1_0:.3g}")
