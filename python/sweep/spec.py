"""The sweep spec (TOML): parse, validate against the FMUs' model descriptions, expand into runs.

Every error is raised before any run, as SpecError with a message that names the field
(``grid.k``, ``random.Mfreq.normal``, ``fixed."x0[1]"``, ``stop_time`` …)."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .fmu_vars import SETTABLE, Var, read_variables
from .fmu_vars import coerce as _coerce_value

#: the two-FMU loop: controller first, then plant (python/cosim.py's Gauss-Seidel master)
TWO_FMU = "TsFuzzyMrac+FlexibleJoint"
#: controller inputs the two-FMU master connects itself (never set by a spec)
CONNECTED = ("x[1]", "x[2]", "x[3]", "x[4]", "qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4", "u")

#: FMU parameters the sweep sets itself, from a top-level key of the spec
SET_BY_SPEC = {"lateFrom": "late_from"}

TOP_KEYS = {"model", "stop_time", "step", "late_from", "time_limit", "diverged_above",
            "trajectory", "fmu_dir", "title", "fixed", "grid", "random"}
DISTRIBUTIONS = ("uniform", "normal", "uniform_rel", "integers")


class SpecError(ValueError):
    """A spec that cannot run; the message names the field."""


@dataclass
class Spec:
    model: str
    stop_time: float
    step: float
    late_from: float
    time_limit: float
    diverged_above: float
    trajectory: tuple
    fmus: dict  # model identifier -> Path of the .fmu
    variables: dict  # name -> Var (resolved across the FMUs)
    fixed: dict  # name -> value
    grid: dict  # name -> list of values
    random: dict  # name -> (distribution, params)
    samples: int
    seed: int | None
    title: str = ""
    runs: list = field(default_factory=list)  # list of {name: value}, index = position
    #: the spec as given (parsed TOML or the dict), and its TOML text when it came as TOML
    source: dict = field(default_factory=dict)
    source_text: str | None = None

    @property
    def swept(self) -> list[str]:
        return list(self.grid) + list(self.random)

    def run_key(self, values: dict) -> str:
        """Identity of one run: changes when anything that determines its result changes."""
        blob = json.dumps({"model": self.model, "stop_time": self.stop_time, "step": self.step,
                           "late_from": self.late_from, "diverged_above": self.diverged_above,
                           "trajectory": list(self.trajectory), "fixed": self.fixed,
                           "run": values}, sort_keys=True, default=float)
        return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _err(msg):
    raise SpecError(msg)


def coerce(var: Var, value, field_name: str):
    try:
        return _coerce_value(var, value, field_name)
    except ValueError as e:
        raise SpecError(str(e)) from None


def _positive(d, key, default):
    v = d.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        _err(f"{key}: must be a positive number, got {v!r}")
    return float(v)


def _resolve(name: str, section: str, variables: dict) -> Var:
    field_name = f'{section}."{name}"' if any(c in name for c in "[].") else f"{section}.{name}"
    var = variables.get(name)
    if var is None:
        close = [n for n in variables if n.lower() == name.lower()]
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        _err(f"{field_name}: unknown variable {name!r}{hint}")
    if name in SET_BY_SPEC:
        _err(f"{field_name}: {name} is set from the spec's {SET_BY_SPEC[name]}")
    if var.causality not in SETTABLE or var.variability == "constant":
        _err(f"{field_name}: {name} is {var.causality}/{var.variability}, not a settable "
             f"parameter or input")
    return var


def load(source, fmu_dir: Path | None = None) -> Spec:
    """A validated, expanded Spec from a TOML file path, TOML text or a dict."""
    text = None
    if isinstance(source, dict):
        d = source
        base = Path.cwd()
    else:
        p = Path(source)
        if p.suffix == ".toml" and not p.is_file():
            _err(f"{p}: no such spec file")
        if p.suffix == ".toml" or p.is_file():
            text = p.read_text()
            try:
                d = tomllib.loads(text)
            except tomllib.TOMLDecodeError as e:
                _err(f"{p}: not valid TOML: {e}")
            base = p.resolve().parent
        else:
            text = str(source)
            d = tomllib.loads(text)
            base = Path.cwd()
    unknown = set(d) - TOP_KEYS
    if unknown:
        _err(f"{sorted(unknown)[0]}: unknown top-level key (known: {', '.join(sorted(TOP_KEYS))})")
    model = d.get("model")
    if not isinstance(model, str) or not model:
        _err("model: missing (an FMU name of fmu/, or \"TsFuzzyMrac+FlexibleJoint\")")
    fdir = Path(fmu_dir) if fmu_dir else _default_fmu_dir(d, base)
    names = model.split("+") if model == TWO_FMU else [model]
    fmus, variables = {}, {}
    for n in names:
        path = fdir / f"{n}.fmu"
        if not path.is_file():
            _err(f"model: {path} does not exist (build the FMUs with `cargo fmu`)")
        _, vs = read_variables(path)
        fmus[n] = path
        for vname, var in vs.items():
            if model == TWO_FMU and vname in CONNECTED:
                continue  # connected by the master
            if vname in variables and variables[vname].causality in SETTABLE:
                continue  # first FMU wins; the other is reachable by its prefix
            variables[vname] = var
            variables[f"{n}.{vname}"] = var
    stop_time = _positive(d, "stop_time", None) if "stop_time" in d else _err("stop_time: missing")
    step = _positive(d, "step", 1e-3)
    if step > stop_time:
        _err(f"step: {step} is longer than stop_time = {stop_time}")
    late_from = d.get("late_from", min(5.0, 0.5 * stop_time))
    if isinstance(late_from, bool) or not isinstance(late_from, (int, float)) or not 0 <= late_from < stop_time:
        _err(f"late_from: must be in [0, stop_time), got {late_from!r}")
    time_limit = _positive(d, "time_limit", 120.0)
    diverged_above = _positive(d, "diverged_above", math.pi)
    traj = d.get("trajectory", ["sine", 0.5, 1.0])
    if model == TWO_FMU:
        import cosim  # python/cosim.py

        try:
            traj = cosim.normalize_trajectory(traj)
        except Exception as e:  # noqa: BLE001 - any malformed spec
            _err(f"trajectory: {e}")
    elif "trajectory" in d:
        _err("trajectory: only for the two-FMU loop; the closed-loop FMU takes its "
             "trajectory parameters (trajectory, qdAmp, qdFreq) in [fixed] or [grid]")

    sections = {s: d.get(s, {}) for s in ("fixed", "grid", "random")}
    for s, v in sections.items():
        if not isinstance(v, dict):
            _err(f"{s}: must be a table")
    seen = {}
    fixed = {}
    for name, value in sections["fixed"].items():
        var = _resolve(name, "fixed", variables)
        fixed[name] = coerce(var, value, f"fixed.{name}")
        seen[name] = "fixed"
    grid = {}
    for name, values in sections["grid"].items():
        var = _resolve(name, "grid", variables)
        if name in seen:
            _err(f"grid.{name}: also set in [{seen[name]}]")
        if not isinstance(values, list):
            _err(f"grid.{name}: must be a list of values, got {values!r}")
        if not values:
            _err(f"grid.{name}: empty axis")
        grid[name] = [coerce(var, v, f"grid.{name}[{i}]") for i, v in enumerate(values)]
        if len(set(map(repr, grid[name]))) != len(grid[name]):
            _err(f"grid.{name}: repeated values")
        seen[name] = "grid"
    rnd = dict(sections["random"])
    samples = rnd.pop("samples", None)
    seed = rnd.pop("seed", None)
    random = {}
    if rnd or samples is not None:
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            _err(f"random.samples: must be a positive integer, got {samples!r}")
        if isinstance(seed, bool) or not isinstance(seed, int):
            _err(f"random.seed: must be an integer (samples are drawn once from it), got {seed!r}")
        if not rnd:
            _err("random: samples given but no random axis")
    for name, dist in rnd.items():
        var = _resolve(name, "random", variables)
        if name in seen:
            _err(f"random.{name}: also set in [{seen[name]}]")
        if not isinstance(dist, dict) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
            _err(f"random.{name}: must be one of {{ uniform = [lo, hi] }}, {{ normal = [mean, std] }}, "
                 f"{{ uniform_rel = spread }} (nominal x (1 +- spread)), {{ integers = [lo, hi] }}, "
                 f"got {dist!r}")
        kind, params = next(iter(dist.items()))
        fname = f"random.{name}.{kind}"
        if (kind == "integers") != (var.type == "Integer") or var.type not in ("Real", "Integer"):
            _err(f"random.{name}: {var.name} is {var.type}; random axes are Real "
                 f"(uniform, normal, uniform_rel) or Integer (integers)")
        if kind == "integers":
            if (not isinstance(params, list) or len(params) != 2
                    or any(isinstance(x, bool) or not isinstance(x, int) for x in params)
                    or not params[0] <= params[1]):
                _err(f"{fname}: must be [lo, hi], two integers with lo <= hi, got {params!r}")
            random[name] = (kind, tuple(params))
            seen[name] = "random"
            continue
        if kind == "uniform_rel":
            nominal = fixed.get(name, var.start)
            if nominal is None:
                _err(f"{fname}: {var.name} has no start value to spread around")
            if isinstance(params, bool) or not isinstance(params, (int, float)) or not 0 < params < 1:
                _err(f"{fname}: spread must be in (0, 1), got {params!r}")
            lo, hi = sorted((nominal * (1 - params), nominal * (1 + params)))
            kind, params = "uniform", [lo, hi]
        if (not isinstance(params, list) or len(params) != 2
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in params)):
            _err(f"{fname}: must be a list of two numbers, got {params!r}")
        a, b = map(float, params)
        if kind == "uniform" and not a < b:
            _err(f"{fname}: needs lo < hi, got [{a}, {b}]")
        if kind == "normal" and not b > 0:
            _err(f"{fname}: standard deviation must be > 0, got {b}")
        random[name] = (kind, (a, b))
        seen[name] = "random"

    spec = Spec(model, stop_time, step, float(late_from), time_limit, diverged_above, tuple(traj),
                fmus, variables, fixed, grid, random, int(samples or 0), seed,
                str(d.get("title", "")), source=d, source_text=text)
    spec.runs = _expand(spec)
    return spec


def _default_fmu_dir(d, base: Path) -> Path:
    if "fmu_dir" in d:
        return (base / d["fmu_dir"]).resolve()
    # studies/*.toml live one level below the repository root, whose fmu/ holds the FMUs
    for cand in (Path.cwd() / "fmu", base / "fmu", base.parent / "fmu"):
        if cand.is_dir():
            return cand
    return Path.cwd() / "fmu"


def _expand(spec: Spec) -> list[dict]:
    """Grid points (full factorial, axes in spec order) x random samples (drawn once)."""
    draws = []
    if spec.random:
        rng = np.random.default_rng(spec.seed)
        cols = {}
        for name, (kind, (a, b)) in spec.random.items():
            if kind == "integers":
                x = [int(v) for v in rng.integers(a, b, spec.samples, endpoint=True)]
            elif kind == "uniform":
                x = [float(v) for v in rng.uniform(a, b, spec.samples)]
            else:
                x = [float(v) for v in rng.normal(a, b, spec.samples)]
            var = spec.variables[name]
            for i, v in enumerate(x):
                try:
                    _coerce_value(var, v, f"random.{name}")
                except ValueError as e:
                    raise SpecError(f"{e} (sample {i}; narrow the distribution)") from None
            cols[name] = x
        draws = [{n: cols[n][i] for n in cols} for i in range(spec.samples)]
    axes = list(spec.grid.items())
    points = [dict(zip([a for a, _ in axes], combo))
              for combo in itertools.product(*[v for _, v in axes])] if axes else [{}]
    if not draws:
        return points
    return [{**p, **s} for p in points for s in draws]
