"""A Takagi–Sugeno model from a plant FMU, and the checker of the model file (docs/ts-model.md).

``linearize`` opens an FMI 2.0 Model Exchange FMU with fmpy, puts the premise state at each
operating point (by default on an equilibrium: the other states and the input solve f(x, u) = 0),
differentiates the derivatives and the output by central finite differences with Richardson
extrapolation (fmi2SetContinuousStates / fmi2SetReal / fmi2GetDerivatives / fmi2GetReal), brings
each linearisation into controllable canonical form in the output coordinates
z = [y, y', ..., y^(n-1)] (z = O x, O the observability matrix of (A, C)), checks the matching
conditions and returns the model as a dict; ``to_toml`` writes it. ``check`` validates a model
file against the format and raises ``ModelFileError`` naming the key.

Command line (``scripts/ts-model``)::

    scripts/ts-model PLANT.fmu --premise NAME --points P1,P2,... --input NAME --output NAME
                     [--states NAME=V,...] [--set NAME=V,...] [--at equilibrium|given]
                     [--membership triangular|gaussian|sector] [--name ID] [--out FILE.toml]
    scripts/ts-model check FILE.toml [--plant-only]

Only numpy and fmpy are needed.
"""

from __future__ import annotations

import argparse
import ast
import ctypes
import math
import operator
import re
import shutil
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MAX_ORDER = 8
MAX_RULES = 16
MEMBERSHIP_TYPES = ("triangular", "trapezoidal", "gaussian", "sector")
REFERENCE_PATTERNS = ("paper", "binomial", "butterworth")
PLANT_KEYS = ("name", "order", "premise", "premise_range", "rule", "source")
DESIGN_KEYS = ("reference", "u_max", "period", "estimator_bandwidth", "adaptation")
# Optional design keys (defaults in docs/ts-model.md).
OPTIONAL_KEYS = ("estimator_input_gain", "measurements")
MEASUREMENT_KEYS = ("y_noise", "derivatives")
ADAPTATION_KEYS = ("gamma_bar", "sigma", "input_gain_range", "input_gain_band",
                   "input_gain_memory")
DERIVATIVE_KEYS = ("order", "noise")
TOP_KEYS = PLANT_KEYS + DESIGN_KEYS + OPTIONAL_KEYS
RULE_KEYS = ("a", "b", "point", "membership")
IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

# Finite differences: central differences with steps h, h/2, h/4 (h = FD_STEP * scale of the
# variable), Richardson-extrapolated twice (error O(h^4)); the difference of the two
# extrapolations is the error estimate reported per rule.
FD_STEP = 1e-3
# Relative tolerance of the structural tests (ranks, zero Markov parameters, time dependence).
STRUCT_TOL = 1e-7
# Times at which the derivatives are compared with those at the linearisation time.
TIME_PROBES = (0.1234567, 0.7654321)


class ModelRefused(Exception):
    """The plant cannot be written as a matched TS model; the message says why and where."""


class ModelFileError(ValueError):
    """A model file breaks the format; ``key`` names the offending key (e.g. ``rule[2].a``)."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key = key


# --------------------------------------------------------------------------------------------
# The plant FMU
# --------------------------------------------------------------------------------------------

class PlantFmu:
    """An instantiated, initialised FMI 2.0 Model Exchange FMU in continuous-time mode."""

    def __init__(self, path: str | Path, set_values: dict[str, float] | None = None):
        import fmpy
        from fmpy.fmi2 import FMU2Model

        self.path = Path(path)
        if not self.path.is_file():
            raise ModelRefused(f"{self.path}: no such FMU")
        md = fmpy.read_model_description(str(self.path))
        if md.fmiVersion != "2.0" or md.modelExchange is None:
            raise ModelRefused(f"{self.path}: not an FMI 2.0 Model Exchange FMU")
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.states = [d.variable.derivative.name for d in md.derivatives]
        self.nx = len(self.states)
        if self.nx == 0:
            raise ModelRefused(f"{self.path}: the FMU has no continuous states")
        self.set_values = dict(set_values or {})
        for name in self.set_values:
            if self.real(name, "--set").causality != "parameter":
                raise ModelRefused(f"--set {name}: not a parameter (causality "
                                   f"{self.vars[name].causality}); states go in --states")
        self._dir = fmpy.extract(str(self.path))
        try:
            self.fmu = FMU2Model(guid=md.guid, unzipDirectory=self._dir,
                                 modelIdentifier=md.modelExchange.modelIdentifier,
                                 instanceName="ts_model")
            self.fmu.instantiate()
        except Exception:
            shutil.rmtree(self._dir, ignore_errors=True)
            raise
        self.fmu.setupExperiment(startTime=0.0)
        if self.set_values:
            self.fmu.setReal([self.vars[n].valueReference for n in self.set_values],
                             list(self.set_values.values()))
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        # fmpy returns (newDiscreteStatesNeeded, terminateSimulation, ...)
        for _ in range(100):
            if not self.fmu.newDiscreteStates()[0]:
                break
        self.fmu.enterContinuousTimeMode()
        self._x = (ctypes.c_double * self.nx)()
        self._dx = (ctypes.c_double * self.nx)()
        self.fmu.getContinuousStates(self._x, self.nx)
        self.x_start = np.array(self._x[:])
        self.nominals = np.ones(self.nx)
        for i, s in enumerate(self.states):
            nom = self.vars[s].nominal
            if nom is not None and float(nom) > 0:
                self.nominals[i] = float(nom)

    def real(self, name: str, role: str):
        """The Real variable `name`, or ModelRefused naming the option it was given to."""
        v = self.vars.get(name)
        if v is None:
            raise ModelRefused(f"{role} {name}: no variable of that name in {self.path.name}")
        if v.type != "Real":
            raise ModelRefused(f"{role} {name}: not a Real variable ({v.type})")
        return v

    def get(self, name: str) -> float:
        return self.fmu.getReal([self.vars[name].valueReference])[0]

    def set_input(self, vr: int, u: float):
        self.fmu.setReal([vr], [u])

    def derivatives(self, x, u: float, vr_u: int, t: float = 0.0) -> np.ndarray:
        self.fmu.setTime(t)
        self._x[:] = list(x)
        self.fmu.setContinuousStates(self._x, self.nx)
        self.set_input(vr_u, u)
        self.fmu.getDerivatives(self._dx, self.nx)
        return np.array(self._dx[:])

    def output(self, x, u: float, vr_u: int, vr_y: int, t: float = 0.0) -> float:
        self.fmu.setTime(t)
        self._x[:] = list(x)
        self.fmu.setContinuousStates(self._x, self.nx)
        self.set_input(vr_u, u)
        return self.fmu.getReal([vr_y])[0]

    def close(self):
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self._dir, ignore_errors=True)


def _richardson(g, v: np.ndarray, scales: np.ndarray):
    """Jacobian of g at v (columns per component of v) and an estimate of its error.

    Central differences D(h) with h, h/2, h/4, h_i = FD_STEP * scales[i]; R(h) = (4 D(h/2) - D(h))/3
    has error O(h^4); the result is R(h/2), the error estimate |R(h/2) - R(h)|."""
    g0 = np.atleast_1d(g(v))
    jac = np.empty((g0.size, v.size))
    err = np.empty_like(jac)
    for i in range(v.size):
        d = []
        for h in (FD_STEP * scales[i] * f for f in (1.0, 0.5, 0.25)):
            vp, vm = v.copy(), v.copy()
            vp[i] += h
            vm[i] -= h
            d.append((np.atleast_1d(g(vp)) - np.atleast_1d(g(vm))) / (2.0 * h))
        r1 = (4.0 * d[1] - d[0]) / 3.0
        r2 = (4.0 * d[2] - d[1]) / 3.0
        jac[:, i] = r2
        err[:, i] = np.abs(r2 - r1)
    return jac, err


@dataclass
class Linearisation:
    """One operating point: the state and input, the Jacobians and their error estimates."""

    point: float
    x: np.ndarray
    u: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float
    fd_error: float  # largest |R(h/2) - R(h)| relative to the largest entry of [A B]
    residual: float  # |f(x, u)|, 0 at an equilibrium


def _equilibrium(plant: PlantFmu, ip: int, p: float, x_guess, u_guess, vr_u, t, label):
    """Newton on f(x, u) = 0 over the non-premise states and u, with x[ip] = p held."""
    free = [i for i in range(plant.nx) if i != ip]

    def unpack(w):
        x = np.array(x_guess, dtype=float)
        x[ip] = p
        x[free] = w[:-1]
        return x, w[-1]

    def resid(w):
        x, u = unpack(w)
        return plant.derivatives(x, u, vr_u, t)

    w = np.append(np.array(x_guess, dtype=float)[free], u_guess)
    scales = np.append(np.maximum(np.abs(w[:-1]), plant.nominals[free]), max(abs(u_guess), 1.0))
    r = resid(w)
    for _ in range(50):
        if np.max(np.abs(r)) <= 1e-11:
            break
        jac, _ = _richardson(resid, w, scales)
        if np.linalg.cond(jac) > 1e12:
            raise ModelRefused(f"{label}: no isolated equilibrium (the Jacobian of f over the "
                               "other states and the input is singular); use --at given")
        step = np.linalg.solve(jac, -r)
        lam = 1.0
        while lam > 1e-4:
            r_new = resid(w + lam * step)
            if np.max(np.abs(r_new)) < np.max(np.abs(r)):
                break
            lam *= 0.5
        w = w + lam * step
        r = resid(w)
    if np.max(np.abs(r)) > 1e-8 * (1.0 + np.max(np.abs(scales))):
        raise ModelRefused(f"{label}: Newton found no equilibrium (|f| = {np.max(np.abs(r)):.3e}); "
                           "use --at given with --states")
    return unpack(w)


def _linearise_at(plant, ip, p, x_guess, u_guess, vr_u, vr_y, at, t, label) -> Linearisation:
    if at == "equilibrium":
        x, u = _equilibrium(plant, ip, p, x_guess, u_guess, vr_u, t, label)
    else:
        x = np.array(x_guess, dtype=float)
        x[ip] = p
        u = float(u_guess)
    v = np.append(x, u)
    scales = np.append(np.maximum(np.abs(x), plant.nominals), max(abs(u), 1.0))

    def jacobians(tt):
        fx = lambda w: plant.derivatives(w[:-1], w[-1], vr_u, tt)  # noqa: E731
        return _richardson(fx, v, scales), plant.derivatives(x, u, vr_u, tt)

    (jf, ef), f0 = jacobians(t)
    big = max(np.max(np.abs(jf)), 1e-300)
    for dt in TIME_PROBES:
        (jf1, _), f1 = jacobians(t + dt)
        change = max(np.max(np.abs(jf1 - jf)) / big,
                     np.max(np.abs(f1 - f0)) / (1.0 + np.max(np.abs(f0))))
        if change > 1e-8:
            raise ModelRefused(
                f"{label}: the plant is not autonomous: its derivatives or their Jacobian change "
                f"by {change:.3e} (relative) between t = {t!r} and t = {t + dt!r}; hold its "
                "time-varying parameters constant with --set NAME=VALUE")
    gy = lambda w: plant.output(w[:-1], w[-1], vr_u, vr_y, t)  # noqa: E731
    jy, _ = _richardson(gy, v, scales)
    return Linearisation(point=p, x=x, u=u, A=jf[:, :-1], B=jf[:, -1], C=jy[0, :-1], D=jy[0, -1],
                         fd_error=float(np.max(ef) / big),
                         residual=float(np.max(np.abs(f0))))


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def canonical_row(lin: Linearisation, label: str, input_name: str, output_name: str):
    """(a, b, O) of z_n' = a·z + b u in z = O x, O = [C; CA; ...; CA^(n-1)], or ModelRefused."""
    A, B, C = lin.A, lin.B, lin.C
    n = A.shape[0]
    scale_a = max(np.linalg.norm(A, 2), 1e-300)
    ctrb = np.column_stack([np.linalg.matrix_power(A, k) @ B for k in range(n)])
    # rank test on the column-normalised matrices (columns of different powers of A)
    sv = np.linalg.svd(ctrb / np.maximum(np.linalg.norm(ctrb, axis=0), 1e-300), compute_uv=False)
    if sv[-1] <= STRUCT_TOL * sv[0]:
        raise ModelRefused(f"{label}: not controllable from {input_name} "
                           f"(smallest singular value of the normalised controllability matrix "
                           f"{sv[-1]:.3e})")
    if abs(lin.D) > STRUCT_TOL * np.linalg.norm(C) * scale_a:
        raise ModelRefused(f"{label}: relative degree 0 below n = {n}: {output_name} depends "
                           f"directly on {input_name} (dy/du = {_fmt(lin.D)})")
    markov = [C @ np.linalg.matrix_power(A, k) @ B for k in range(n)]
    for k, m in enumerate(markov):
        # zero relative to the vectors it is the product of: |C A^k · B| vs |C A^k| |B|
        ref = np.linalg.norm(C @ np.linalg.matrix_power(A, k)) * np.linalg.norm(B)
        if abs(m) > STRUCT_TOL * ref:
            if k < n - 1:
                raise ModelRefused(
                    f"{label}: relative degree {k + 1} below n = {n}: C A^{k} B = {_fmt(m)} "
                    f"is not zero, so {input_name} reaches the derivative {k + 1} of "
                    f"{output_name} (choose an output farther from the input)")
            break
    else:
        raise ModelRefused(f"{label}: C A^{n - 1} B = 0: {output_name} is not reached by "
                           f"{input_name} within n = {n} derivatives")
    O = np.vstack([C @ np.linalg.matrix_power(A, k) for k in range(n)])
    so = np.linalg.svd(O / np.maximum(np.linalg.norm(O, axis=1, keepdims=True), 1e-300),
                       compute_uv=False)
    if so[-1] <= STRUCT_TOL * so[0]:
        raise ModelRefused(f"{label}: not observable from {output_name} (smallest singular value "
                           f"of the normalised observability matrix {so[-1]:.3e})")
    a = np.linalg.solve(O.T, C @ np.linalg.matrix_power(A, n))
    b = float(markov[n - 1])
    return a, b, O


def default_memberships(points: list[float], kind: str = "triangular") -> list[dict]:
    """Memberships centred on the sorted points: triangles between neighbours whose outer sides
    are shoulders (1 beyond the first and last point), or Gaussians crossing at 0.5 halfway."""
    pts = list(points)
    m = len(pts)
    if kind == "sector":
        return sector_memberships(pts)
    out = []
    for i, p in enumerate(pts):
        left = pts[i - 1] if i > 0 else -math.inf
        right = pts[i + 1] if i < m - 1 else math.inf
        if kind == "triangular" or m == 1:
            out.append({"type": "triangular", "parameters": [left, p, right]})
        elif kind == "gaussian":
            gaps = [g for g in (p - left, right - p) if math.isfinite(g)]
            sigma = min(gaps) / (2.0 * math.sqrt(2.0 * math.log(2.0)))
            out.append({"type": "gaussian", "parameters": [p, sigma]})
        else:
            raise ModelRefused(f"--membership {kind}: the command writes triangular, gaussian or "
                               "sector memberships; edit the file for trapezoids")
    return out


def sector_omega(p: float) -> float:
    """The sector half-width omega in (0, pi) with sin(omega)/omega = cos(p), 0 < |p| < pi/2."""
    target = math.cos(p)
    lo, hi = 0.0, math.pi
    for _ in range(200):  # sin(w)/w falls monotonically from 1 to 0 on (0, pi): bisection
        mid = 0.5 * (lo + hi)
        if math.sin(mid) / mid > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def sector_memberships(points: list[float]) -> list[dict]:
    """The exact sector form of sin(premise) (docs/ts-model.md): two points, 0 (the upper rule, the
    linearisation with slope cos 0 = 1) and p (the lower rule, slope cos p = alpha = sin(omega)/omega),
    which fixes the sector |premise| <= omega on which the pair reproduces sin exactly."""
    if len(points) != 2 or 0.0 not in points:
        raise ModelRefused("--membership sector: give two points, 0 and p with 0 < |p| < pi/2 "
                           "(the lower rule is the linearisation at p, whose slope cos p is "
                           "alpha = sin(omega)/omega; for omega = 1: p = pi/2-1)")
    p = points[0] if points[1] == 0.0 else points[1]
    if not 0.0 < abs(p) < math.pi / 2:
        raise ModelRefused(f"--membership sector: the second point {p!r} must satisfy "
                           "0 < |p| < pi/2")
    omega = sector_omega(abs(p))
    side = {0.0: "upper", p: "lower"}
    return [{"type": "sector", "parameters": [omega], "function": "sin", "side": side[q]}
            for q in points]


def linearize(fmu: str | Path, premise: str, points: list[float], input: str, output: str,
              states: dict[str, float] | None = None, set_values: dict[str, float] | None = None,
              at: str = "equilibrium", membership: str = "triangular", name: str | None = None,
              time: float = 0.0, strict_transform: bool = False) -> dict:
    """The TS plant model of `fmu` at premise = each of `points` (keys of docs/ts-model.md).

    Raises ModelRefused with the reason and the operating point when the plant is not matched."""
    if at not in ("equilibrium", "given"):
        raise ModelRefused(f"--at {at}: must be 'equilibrium' or 'given'")
    if len(points) < 1 or len(points) > MAX_RULES:
        raise ModelRefused(f"--points: give 1 to {MAX_RULES} operating points")
    if any(not math.isfinite(p) for p in points):
        raise ModelRefused("--points: every point must be a finite number")
    if len(set(points)) != len(points):
        raise ModelRefused("--points: the operating points must differ")
    points = sorted(points)
    plant = PlantFmu(fmu, set_values)
    try:
        if premise not in plant.states:
            plant.real(premise, "--premise")
            raise ModelRefused(f"--premise {premise}: not a continuous state of "
                               f"{plant.path.name} (its states: {', '.join(plant.states)})")
        vin = plant.real(input, "--input")
        if vin.causality != "input":
            raise ModelRefused(f"--input {input}: causality is {vin.causality}, not input")
        vout = plant.real(output, "--output")
        ip = plant.states.index(premise)
        x_guess = plant.x_start.copy()
        for s, val in (states or {}).items():
            if s not in plant.states:
                raise ModelRefused(f"--states {s}: not a continuous state of {plant.path.name} "
                                   f"(its states: {', '.join(plant.states)})")
            x_guess[plant.states.index(s)] = val
        u_guess = float(vin.start) if vin.start is not None else 0.0
        n = plant.nx
        rules, lins, transforms = [], [], []
        for p in points:
            label = f"at {premise} = {p!r}"
            lin = _linearise_at(plant, ip, p, x_guess, u_guess, vin.valueReference,
                                vout.valueReference, at, time, label)
            a, b, O = canonical_row(lin, label, input, output)
            rules.append((a, b))
            lins.append(lin)
            transforms.append(O)
        signs = {math.copysign(1.0, b) for _, b in rules}
        if len(signs) > 1:
            bs = ", ".join(f"{premise} = {p!r}: {_fmt(b)}" for p, (_, b) in zip(points, rules))
            raise ModelRefused(f"the rules' canonical forms differ: the input gain b changes sign "
                               f"between the points ({bs}), so no one matched model covers them")
        if signs == {-1.0}:
            raise ModelRefused(f"the input gain b = C A^(n-1) B is negative at every point "
                               f"(e.g. {_fmt(rules[0][1])}): the format wants b > 0; use an "
                               f"input or output of the opposite sign")
        o_ref = transforms[0]
        o_spread = max(float(np.max(np.abs(O - o_ref)) / np.max(np.abs(o_ref)))
                       for O in transforms)
        if strict_transform and o_spread > 1e-9:
            worst = max(range(len(points)), key=lambda j: np.max(np.abs(transforms[j] - o_ref)))
            raise ModelRefused(
                f"the rules' canonical forms differ: the transformation z = O x at "
                f"{premise} = {points[worst]!r} differs from the one at {premise} = {points[0]!r} "
                f"by {o_spread:.3e} (relative), and --strict-transform asks for one O")
    finally:
        plant.close()
    members = default_memberships(points, membership)
    model = {
        "name": name or re.sub(r"\W", "_", f"{plant.md.modelName}Ts"),
        "order": n,
        "premise": premise,
        "rule": [{"a": [float(v) for v in a], "b": b, "point": p, "membership": m}
                 for (a, b), p, m in zip(rules, points, members)],
        "source": {
            "fmu": plant.path.name,
            "guid": plant.md.guid,
            "input": input,
            "output": output,
            "states": list(plant.states),
            "at": at,
            "time": time,
            "set": dict(plant.set_values),
            "operating_states": [[float(v) for v in lin.x] for lin in lins],
            "operating_inputs": [lin.u for lin in lins],
            "fd_error": max(lin.fd_error for lin in lins),
            "transform_spread": o_spread,
        },
    }
    check(model, design=False)
    return model


# --------------------------------------------------------------------------------------------
# The model file: writing and checking
# --------------------------------------------------------------------------------------------

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(float(v))  # numpy floats print as np.float64(...) otherwise
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _toml_key(k: str) -> str:
    return k if re.match(r"^[A-Za-z0-9_-]+$", k) else _toml_value(k)


DESIGN_TEMPLATE = """\
# The design keys are yours (docs/ts-model.md); for example:
# u_max = 10.0                  # input limit, in the unit of the input
# period = 0.001                # control period (s)
# estimator_bandwidth = 150.0   # rad/s
# [reference]
# omega0 = 40.0                 # rad/s
# pattern = "paper"
# [adaptation]
# gamma_bar = 300.0
# sigma = 0.1                   # 1/s
"""


def to_toml(model: dict) -> str:
    """The model as TOML text (scalars, then [reference], [adaptation], [[rule]], [source])."""
    lines = ["# Takagi-Sugeno model file, format of docs/ts-model.md"]
    tables = []
    for k, v in model.items():
        if isinstance(v, dict) and k != "membership":
            tables.append((k, v))
        elif k != "rule":
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    if not any(k in model for k in DESIGN_KEYS):
        lines.append("")
        lines.append(DESIGN_TEMPLATE.rstrip("\n"))
    for k, v in tables:
        if k == "source":
            continue
        lines += ["", f"[{k}]"] + [f"{_toml_key(a)} = {_toml_value(b)}" for a, b in v.items()]
    for r in model.get("rule", []):
        lines += ["", "[[rule]]"] + [f"{_toml_key(a)} = {_toml_value(b)}" for a, b in r.items()]
    if "source" in model:
        lines += ["",
                  "# How the linearizer made the rules (informational; the generator ignores it)",
                  "[source]"]
        lines += [f"{_toml_key(a)} = {_toml_value(b)}" for a, b in model["source"].items()
                  if not isinstance(b, dict)]
        for a, b in model["source"].items():
            if isinstance(b, dict):
                lines += ["", f"[source.{_toml_key(a)}]"]
                lines += [f"{_toml_key(c)} = {_toml_value(d)}" for c, d in b.items()]
    return "\n".join(lines) + "\n"


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _finite(key, v, lo=None, lo_open=False):
    if not _number(v) or not math.isfinite(v):
        raise ModelFileError(key, f"expected a finite number, got {v!r}")
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise ModelFileError(key, f"must be {'>' if lo_open else '>='} {lo}, got {v!r}")
    return float(v)


def membership_value(m: dict, x: float) -> float:
    """μ(x) of a (checked) membership table; the definitions of docs/ts-model.md."""
    t, p = m["type"], m["parameters"]
    if t in ("triangular", "trapezoidal"):
        if t == "triangular":
            rise, top_lo, top_hi, fall = p[0], p[1], p[1], p[2]
        else:
            rise, top_lo, top_hi, fall = p
        if x < top_lo:
            if rise == -math.inf:
                return 1.0
            return max(0.0, (x - rise) / (top_lo - rise)) if top_lo > rise else 0.0
        if x > top_hi:
            if fall == math.inf:
                return 1.0
            return max(0.0, (fall - x) / (fall - top_hi)) if fall > top_hi else 0.0
        return 1.0
    if t == "gaussian":
        c, s = p
        return math.exp(-0.5 * ((x - c) / s) ** 2)
    if t == "sector":
        (omega,) = p
        alpha = math.sin(omega) / omega
        s = alpha if abs(x) >= omega else 1.0 if x == 0.0 else min(max(math.sin(x) / x, alpha), 1.0)
        upper = (s - alpha) / (1.0 - alpha)
        return upper if m["side"] == "upper" else 1.0 - upper
    raise ValueError(t)


def _check_membership(key: str, m) -> dict:
    if not isinstance(m, dict):
        raise ModelFileError(key, "expected a table { type = ..., parameters = [...] }")
    allowed = {"type", "parameters"}
    if m.get("type") == "sector":
        allowed |= {"function", "side"}
    for k in m:
        if k not in allowed:
            raise ModelFileError(f"{key}.{k}", "unknown key")
    t = m.get("type")
    if t not in MEMBERSHIP_TYPES:
        raise ModelFileError(f"{key}.type",
                             f"must be one of {', '.join(MEMBERSHIP_TYPES)}, got {t!r}")
    p = m.get("parameters")
    want = {"triangular": 3, "trapezoidal": 4, "gaussian": 2, "sector": 1}[t]
    if not isinstance(p, list) or len(p) != want or not all(_number(v) for v in p):
        raise ModelFileError(f"{key}.parameters", f"{t} takes {want} numbers, got {p!r}")
    if any(math.isnan(v) for v in p):
        raise ModelFileError(f"{key}.parameters", "NaN")
    if t == "triangular":
        left, peak, right = p
        if not (math.isfinite(peak) and left <= peak <= right and left < right):
            raise ModelFileError(f"{key}.parameters", "triangular [left, peak, right] needs a "
                                 "finite peak, left <= peak <= right and left < right")
    elif t == "trapezoidal":
        a, b, c, d = p
        if not (a <= b <= c <= d and a < d and (math.isfinite(b) or math.isfinite(c))):
            raise ModelFileError(f"{key}.parameters", "trapezoidal [a, b, c, d] needs "
                                 "a <= b <= c <= d, a < d and a finite plateau end")
        if (math.isinf(b) and b != a) or (math.isinf(c) and c != d):
            raise ModelFileError(f"{key}.parameters", "only a = b = -inf or c = d = +inf may be "
                                 "infinite")
    elif t == "gaussian":
        if not math.isfinite(p[0]) or not (math.isfinite(p[1]) and p[1] > 0):
            raise ModelFileError(f"{key}.parameters", "gaussian [centre, sigma] needs a finite "
                                 "centre and a finite sigma > 0")
    else:
        if not (0.0 < p[0] < math.pi):
            raise ModelFileError(f"{key}.parameters", "sector [omega] needs 0 < omega < pi "
                                 "(sin(x)/x must stay positive on the sector)")
        if m.get("function") != "sin":
            raise ModelFileError(f"{key}.function",
                                 f"only \"sin\" is defined, got {m.get('function')!r}")
        if m.get("side") not in ("upper", "lower"):
            raise ModelFileError(f"{key}.side",
                                 f"must be \"upper\" or \"lower\", got {m.get('side')!r}")
    return m


def check(model: dict | str | Path, design: bool = True) -> dict:
    """Validate a model (dict, or path of a TOML file) against docs/ts-model.md.

    design=False checks only the plant keys (what the linearizer writes). Returns the dict;
    raises ModelFileError(key, message) at the first error."""
    if not isinstance(model, dict):
        text = Path(model).read_text(encoding="utf-8")
        try:
            model = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ModelFileError("(file)", f"not TOML: {e}") from None
    for k in model:
        if k not in TOP_KEYS:
            raise ModelFileError(k, f"unknown key (the keys are: {', '.join(TOP_KEYS)})")
    required = ("name", "order", "premise", "rule") + (DESIGN_KEYS if design else ())
    for k in required:
        if k not in model:
            where = ""
            if k in DESIGN_KEYS:
                where = " (a design key: yours to add, see docs/ts-model.md)"
            raise ModelFileError(k, f"missing{where}")
    name = model["name"]
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        raise ModelFileError("name", f"must be an identifier [A-Za-z_][A-Za-z0-9_]*, got {name!r}")
    n = model["order"]
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= MAX_ORDER:
        raise ModelFileError("order", f"must be an integer 1..{MAX_ORDER}, got {n!r}")
    if not isinstance(model["premise"], str) or not model["premise"]:
        raise ModelFileError("premise", "must be a non-empty string (a variable name)")
    rules = model["rule"]
    if not isinstance(rules, list) or not 1 <= len(rules) <= MAX_RULES:
        raise ModelFileError("rule", f"expected 1..{MAX_RULES} [[rule]] tables")
    for j, r in enumerate(rules, start=1):
        key = f"rule[{j}]"
        if not isinstance(r, dict):
            raise ModelFileError(key, "expected a [[rule]] table")
        for k in r:
            if k not in RULE_KEYS:
                raise ModelFileError(f"{key}.{k}",
                                     f"unknown key (a rule has {', '.join(RULE_KEYS)})")
        for k in ("a", "b", "membership"):
            if k not in r:
                raise ModelFileError(f"{key}.{k}", "missing")
        a = r["a"]
        if not isinstance(a, list) or len(a) != n:
            raise ModelFileError(f"{key}.a", f"expected {n} numbers (order = {n}), got "
                                 f"{len(a) if isinstance(a, list) else a!r}")
        for i, v in enumerate(a, start=1):
            _finite(f"{key}.a[{i}]", v)
        _finite(f"{key}.b", r["b"], lo=0.0, lo_open=True)
        if "point" in r:
            _finite(f"{key}.point", r["point"])
        _check_membership(f"{key}.membership", r["membership"])
    _check_coverage(model)
    if design:
        _check_design(model)
    if "source" in model and not isinstance(model["source"], dict):
        raise ModelFileError("source", "expected a table")
    return model


def _breakpoints(m: dict) -> list[float]:
    if m["type"] == "sector":
        w = m["parameters"][0]
        return [-w, 0.0, w]
    if m["type"] == "gaussian":
        return [m["parameters"][0]]
    return [v for v in m["parameters"] if math.isfinite(v)]


def _check_coverage(model: dict):
    """Σμ > 0 on premise_range (default: from the first to the last rule's breakpoint)."""
    members = [r["membership"] for r in model["rule"]]
    bps = sorted({v for m in members for v in _breakpoints(m)})
    if "premise_range" in model:
        pr = model["premise_range"]
        if (not isinstance(pr, list) or len(pr) != 2 or not all(_number(v) for v in pr)
                or not all(math.isfinite(v) for v in pr) or not pr[0] < pr[1]):
            raise ModelFileError("premise_range",
                                 f"expected [low, high] with low < high, got {pr!r}")
        lo, hi = float(pr[0]), float(pr[1])
    else:
        lo, hi = bps[0], bps[-1]
        if lo == hi:
            lo, hi = lo - 1.0, hi + 1.0
    grid = np.linspace(lo, hi, 4001).tolist() + [v for v in bps if lo <= v <= hi]
    gap = [x for x in grid if sum(membership_value(m, x) for m in members) <= 1e-12]
    if gap:
        raise ModelFileError("rule", f"the memberships leave the premise uncovered (no rule "
                             f"active) on [{min(gap)!r}, {max(gap)!r}] within "
                             f"[{lo!r}, {hi!r}]")


def _table(model: dict, name: str, keys: tuple[str, ...]) -> dict:
    """The sub-table `name`, refused unless it is a table whose keys are among `keys`."""
    table = model[name]
    if not isinstance(table, dict):
        raise ModelFileError(name, "expected a table { " + " = ..., ".join(keys) + " = ... }")
    for k in table:
        if k not in keys:
            raise ModelFileError(f"{name}.{k}", f"unknown key ({', '.join(keys)})")
    return table


def _check_design(model: dict):
    ref = _table(model, "reference", ("omega0", "pattern"))
    if "omega0" not in ref:
        raise ModelFileError("reference.omega0", "missing")
    _finite("reference.omega0", ref["omega0"], lo=0.0, lo_open=True)
    pattern = ref.get("pattern")
    if pattern not in REFERENCE_PATTERNS:
        raise ModelFileError("reference.pattern",
                             f"must be one of {', '.join(REFERENCE_PATTERNS)}, got {pattern!r}")
    if pattern == "paper" and model["order"] != 4:
        raise ModelFileError("reference.pattern", f"\"paper\" is defined for order 4 only "
                             f"(order = {model['order']}); use binomial or butterworth")
    _finite("u_max", model["u_max"], lo=0.0, lo_open=True)
    _finite("period", model["period"], lo=0.0, lo_open=True)
    _finite("estimator_bandwidth", model["estimator_bandwidth"], lo=0.0, lo_open=True)
    if "estimator_input_gain" in model:
        _finite("estimator_input_gain", model["estimator_input_gain"], lo=0.0, lo_open=True)
    ad = _table(model, "adaptation", ADAPTATION_KEYS)
    for k in ("gamma_bar", "sigma"):
        if k not in ad:
            raise ModelFileError(f"adaptation.{k}", "missing")
        _finite(f"adaptation.{k}", ad[k], lo=0.0)
    _check_input_gain_id(ad)
    if "measurements" in model:
        _check_measurements(model)


def _pair(key, v, want, ok):
    if (isinstance(v, list) and len(v) == 2 and all(_number(x) for x in v)
            and all(math.isfinite(x) for x in v) and ok(v[0], v[1])):
        return float(v[0]), float(v[1])
    raise ModelFileError(key, f"expected [low, high] with {want}, got {v!r}")


def _check_input_gain_id(ad: dict):
    """input_gain_range turns the identification of the input gain on; input_gain_band and
    input_gain_memory are required with it and refused without it."""
    if "input_gain_range" not in ad:
        for k in ("input_gain_band", "input_gain_memory"):
            if k in ad:
                raise ModelFileError("adaptation.input_gain_range",
                                     f"missing ({k} belongs to the identification it turns on)")
        return
    _pair("adaptation.input_gain_range", ad["input_gain_range"],
          "0 < low <= 1 <= high (factors on the rules' b)", lambda lo, hi: 0 < lo <= 1 <= hi)
    if "input_gain_band" not in ad:
        raise ModelFileError("adaptation.input_gain_band", "missing (with input_gain_range)")
    _pair("adaptation.input_gain_band", ad["input_gain_band"], "0 < low < high (rad/s)",
          lambda lo, hi: 0 < lo < hi)
    if "input_gain_memory" not in ad:
        raise ModelFileError("adaptation.input_gain_memory", "missing (with input_gain_range)")
    _finite("adaptation.input_gain_memory", ad["input_gain_memory"], lo=0.0, lo_open=True)


def _check_measurements(model: dict):
    """[measurements]: y_noise > 0 and derivatives, a list of { order = k, noise = s } with k in
    1..n-1 (each once) and s >= 0; y_noise is required with a derivative."""
    t = _table(model, "measurements", MEASUREMENT_KEYS)
    if "y_noise" in t:
        _finite("measurements.y_noise", t["y_noise"], lo=0.0, lo_open=True)
    if "derivatives" not in t:
        return
    dk = "measurements.derivatives"
    lst = t["derivatives"]
    if not isinstance(lst, list):
        raise ModelFileError(dk, f"expected a list of {{ order = k, noise = s }} tables, got {lst!r}")
    n = model["order"]
    if lst and n == 1:
        raise ModelFileError(dk, "order = 1: z = [y] has no derivative to measure")
    seen: dict[int, int] = {}
    for i, e in enumerate(lst, start=1):
        key = f"{dk}[{i}]"
        if not isinstance(e, dict):
            raise ModelFileError(key, f"expected a table {{ order = k, noise = s }}, got {e!r}")
        for k in e:
            if k not in DERIVATIVE_KEYS:
                raise ModelFileError(f"{key}.{k}", f"unknown key ({', '.join(DERIVATIVE_KEYS)})")
        for k in DERIVATIVE_KEYS:
            if k not in e:
                raise ModelFileError(f"{key}.{k}", "missing")
        order = e["order"]
        if not isinstance(order, int) or isinstance(order, bool) or not 1 <= order < n:
            raise ModelFileError(f"{key}.order", f"must be an integer 1..{n - 1} (a derivative "
                                 f"of y below the order n = {n}), got {order!r}")
        if order in seen:
            raise ModelFileError(f"{key}.order", f"derivative {order} is declared twice "
                                 f"(also {dk}[{seen[order]}])")
        _finite(f"{key}.noise", e["noise"], lo=0.0)
        seen[order] = i
    if seen and "y_noise" not in t:
        raise ModelFileError("measurements.y_noise", "missing (the measured derivatives' noise "
                             "is weighed against the noise of y)")


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv}


def parse_number(text: str) -> float:
    """A number or a simple expression of numbers and pi: '-pi', 'pi/2', '0.5', '-2*pi/3'."""
    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and _number(node.value):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        raise ValueError(text)
    try:
        return ev(ast.parse(text.strip(), mode="eval"))
    except (SyntaxError, ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _assignments(text: str) -> dict[str, float]:
    out = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {item!r}")
        k, v = item.rsplit("=", 1)
        out[k.strip()] = parse_number(v)
    return out


def _points(text: str) -> list[float]:
    return [parse_number(s) for s in text.split(",") if s.strip()]


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["check"]:
        ap = argparse.ArgumentParser(prog="scripts/ts-model check",
                                     description="Validate a TS model file (docs/ts-model.md).")
        ap.add_argument("file")
        ap.add_argument("--plant-only", action="store_true",
                        help="check only the keys the linearizer writes (not the design keys)")
        args = ap.parse_args(argv[1:])
        try:
            m = check(args.file, design=not args.plant_only)
        except (ModelFileError, OSError) as e:
            print(f"{args.file}: {e}", file=sys.stderr)
            return 1
        print(f"{args.file}: ok ({m['name']}, order {m['order']}, {len(m['rule'])} rules)")
        return 0
    ap = argparse.ArgumentParser(
        prog="scripts/ts-model",
        description="Linearise an FMI 2.0 Model Exchange plant FMU at operating points of a "
                    "premise state and write the TS model file (docs/ts-model.md). "
                    "`scripts/ts-model check FILE.toml` validates a file.")
    ap.add_argument("fmu")
    ap.add_argument("--premise", required=True, help="the premise: a continuous state's name")
    ap.add_argument("--points", required=True, type=_points,
                    help="operating points of the premise, comma-separated (pi allowed: -pi,0,pi);"
                         " write --points=-pi,... when the first starts with '-'")
    ap.add_argument("--input", required=True, help="the input variable (causality input)")
    ap.add_argument("--output", required=True, help="the output y (z = [y, y', ...])")
    ap.add_argument("--states", type=_assignments, default={},
                    help="NAME=VALUE,...: the other states at the operating point (--at given) or "
                         "the start of the equilibrium search; default: the FMU's start values")
    ap.add_argument("--set", dest="set_values", type=_assignments, default={},
                    help="NAME=VALUE,...: parameter values set before initialisation")
    ap.add_argument("--at", choices=("equilibrium", "given"), default="equilibrium",
                    help="equilibrium: solve f(x, u) = 0 for the other states and u (default); "
                         "given: use --states / start values and the input's start value")
    ap.add_argument("--time", type=parse_number, default=0.0, help="time of the linearisation")
    ap.add_argument("--membership", choices=("triangular", "gaussian", "sector"),
                    default="triangular",
                    help="sector: two points 0 and p, the exact sector form of sin(premise) on "
                         "|premise| <= omega with sin(omega)/omega = cos(p) (docs/ts-model.md)")
    ap.add_argument("--strict-transform", action="store_true",
                    help="refuse unless z = O x is the same matrix O at every point")
    ap.add_argument("--name", help="model identifier (default: the FMU's model name + 'Ts')")
    ap.add_argument("--out", help="write the file here (default: standard output)")
    args = ap.parse_args(argv)
    try:
        model = linearize(args.fmu, args.premise, args.points, args.input, args.output,
                          states=args.states, set_values=args.set_values, at=args.at,
                          membership=args.membership, name=args.name, time=args.time,
                          strict_transform=args.strict_transform)
    except (ModelRefused, ModelFileError) as e:
        print(f"scripts/ts-model: refused: {e}", file=sys.stderr)
        return 2
    text = to_toml(model)
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")
        src = model["source"]
        print(f"wrote {args.out}: {model['name']}, order {model['order']}, "
              f"{len(model['rule'])} rules; finite-difference error estimate "
              f"{src['fd_error']:.1e} (relative), O spread {src['transform_spread']:.3e}",
              file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
