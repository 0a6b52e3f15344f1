"""fmucontainer (fmu-manipulation-toolbox) as a second master: build a container FMU from a
recipe of docs/fmucontainer/ and simulate it with fmpy, addressing the embedded FMUs' parameters
and the outputs by FMI 2.0 names.

The container names an embedded parameter ``<fmu stem, lower case>.<name>``
(``flexiblejoint.x0``, ``tsfuzzymrac.fuzzyModel``); with ``-fmi 3`` and FMI 3.0 FMUs an array
parameter stays one array (``flexiblejoint.x0`` of 4 values), so the start values are built from
the embedded FMU's model description (``fmi3_names.start_values``: elements not given keep the
embedded FMU's declared start).

fmu-manipulation-toolbox 2.0 writes the start of an exposed FMI 3.0 array parameter as a
``<Start value="..."/>`` child element, which the FMI 3.0 schema allows only for String and
Binary variables (a Float64 array carries a ``start`` attribute), so fmpy's schema validation
refuses such a container. ``simulate`` then reads it without validation, but only if the
``<Start>`` element is the sole problem; the container runs correctly (the start values are
set by the master, and the embedded FMU has its own).

Public API
----------
``executable()``                                    path of fmucontainer, or None
``build(recipe, fmus, fmi, workdir)``               the container FMU (raises on failure)
``simulate(container, stop_time, parameters, trajectory=None, step=1e-3)``
                                                    columns by FMI 2.0 name
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

import cosim
import fmi3_names

__all__ = ["RECIPES", "executable", "build", "simulate", "TRAJECTORY_INPUTS"]

RECIPES = Path(__file__).resolve().parents[1] / "docs" / "fmucontainer"
#: The container inputs of the controller + plant recipes: qd and its derivatives.
TRAJECTORY_INPUTS = cosim.TRAJECTORY_INPUTS


def executable() -> str | None:
    """fmucontainer on PATH or beside the running Python, or None."""
    exe = shutil.which("fmucontainer") or str(Path(sys.executable).with_name("fmucontainer"))
    return exe if Path(exe).exists() else None


def build(recipe, fmus: Iterable, fmi: str, workdir) -> Path:
    """Copy ``fmus`` into ``workdir`` and run ``fmucontainer -fmi <fmi> -container <recipe>``
    there; the container FMU named by the recipe. RuntimeError with the tool's output if it
    fails."""
    exe = executable()
    if exe is None:
        raise RuntimeError("fmucontainer (fmu-manipulation-toolbox) is not installed")
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    for f in fmus:
        shutil.copy(f, workdir)
    name = json.loads(Path(recipe).read_text())["name"]
    p = subprocess.run([exe, "-fmi", str(fmi), "-container", str(recipe), "-fmu-directory", str(workdir)],
                       capture_output=True, text=True, timeout=300, cwd=workdir)
    out = workdir / name
    if p.returncode != 0 or not out.is_file():
        raise RuntimeError(f"fmucontainer failed: {(p.stdout + p.stderr)[-2000:]}")
    return out


def _read(container: str):
    """The container's model description; tolerates only the toolbox's <Start> element on
    FMI 3.0 array parameters (see the module docstring)."""
    import fmpy
    from fmpy.model_description import ValidationError

    try:
        return fmpy.read_model_description(container), True
    except ValidationError as exc:
        if all("Element 'Start'" in p for p in exc.problems):
            return fmpy.read_model_description(container, validate=False), False
        raise


def simulate(container, stop_time: float, parameters: Mapping[object, Mapping[str, object]] | None = None,
             trajectory=None, step: float = 1e-3) -> dict:
    """Simulate a container with fmpy at communication step = output interval = ``step``.

    ``parameters``: {path of an embedded FMU: {FMI 2.0 name: value}}. ``trajectory``: feed the
    container inputs qd, qd_d1..qd_d4 from ``cosim.trajectory_derivs`` (None: leave them at 0).
    Returns ``time`` and every output as columns by FMI 2.0 name."""
    import fmpy

    container = str(container)
    md, valid = _read(container)
    start: dict = {}
    for fmu, values in (parameters or {}).items():
        inner = fmpy.read_model_description(str(fmu))
        prefix = Path(fmu).stem.lower() + "."
        start |= {prefix + k: v for k, v in fmi3_names.start_values(inner, values).items()}
    inp = None
    if trajectory is not None:
        t = np.arange(round(stop_time / step) + 1) * step
        d = cosim.trajectory_derivs(trajectory, t)
        inp = np.zeros(t.size, dtype=[("time", float)] + [(n, float) for n in TRAJECTORY_INPUTS])
        inp["time"] = t
        for i, n in enumerate(TRAJECTORY_INPUTS):
            inp[n] = d[i]
    r = fmpy.simulate_fmu(container, stop_time=stop_time, step_size=step, output_interval=step,
                          input=inp, start_values=start, validate=valid)
    return fmi3_names.scalar_columns(r, md)
