"""FMI 2.0 scalar names on FMI 3.0 variables.

The FMI 2.0 archives declare every array element as a scalar of its own (``x[1]``, ``K[2,3]``,
``der(x[1])``). An FMI 3.0 archive may declare the same family as one array variable with
``<Dimension>`` (``x`` of shape (4,), ``K`` of shape (3, 4), stored row-major) or keep the
scalars. This module maps each FMI 2.0 name onto (FMI 3.0 variable, flat row-major index) from
the FMI 3.0 model description as fmpy reads it (``ModelVariable.shape``), so one description of
a scenario (start values and outputs by FMI 2.0 name) drives both standards, whichever layout
the FMI 3.0 XML uses.

Public API
----------
``elements(md)``                 FMI 2.0 name -> ``Element(variable, index)``.
``start_values(md, values)``     FMI 2.0 start values -> ``fmpy.simulate_fmu`` start values
                                 (arrays as full lists, the elements not given at their start).
``output_names(md, names)``      FMI 3.0 variables to record for these FMI 2.0 names.
``scalar_columns(result, md)``   an FMI 3.0 ``simulate_fmu`` result as FMI 2.0 scalar columns.
``array_start(variable)``        the start values of a variable as a flat list.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from typing import Iterable, Mapping

import numpy as np

__all__ = ["Element", "elements", "start_values", "output_names", "scalar_columns", "array_start",
           "size", "python_type"]

_DER = re.compile(r"der\((.+)\)")


@dataclass(frozen=True)
class Element:
    """One FMI 2.0 scalar inside an FMI 3.0 variable: ``index`` is None for a scalar variable,
    else the row-major position in the array."""

    variable: object  # fmpy.model_description.ModelVariable
    index: int | None


def size(variable) -> int:
    """Number of scalar values of a variable (1 for a scalar)."""
    return int(np.prod(variable.shape)) if variable.shape else 1


def element_names(variable) -> list[str]:
    """FMI 2.0 names of a variable's elements in row-major order: ``x`` of shape (4,) gives
    ``x[1]`` .. ``x[4]``, ``K`` of shape (3, 4) gives ``K[1,1]``, ``K[1,2]``, .., and the
    derivative ``der(x)`` gives ``der(x[1])`` .. as FMI 2.0 names a derivative's elements."""
    if not variable.shape:
        return [variable.name]
    der = _DER.fullmatch(variable.name)
    names = []
    for idx in itertools.product(*(range(1, n + 1) for n in variable.shape)):
        sub = "[" + ",".join(map(str, idx)) + "]"
        names.append(f"der({der.group(1)}{sub})" if der else variable.name + sub)
    return names


def elements(md) -> dict[str, Element]:
    """Every FMI 2.0 scalar name of a model description (FMI 2.0 or 3.0) -> its Element."""
    out: dict[str, Element] = {}
    for v in md.modelVariables:
        if not v.shape:
            out[v.name] = Element(v, None)
            continue
        for i, name in enumerate(element_names(v)):
            out[name] = Element(v, i)
    return out


def python_type(variable):
    """float, int, bool or str: the Python type of a variable's values."""
    t = variable.type
    if t == "Boolean":
        return bool
    if t.startswith("Float") or t == "Real":
        return float
    if t.startswith(("Int", "UInt")) or t in ("Integer", "Enumeration"):
        return int
    return str


def _parse(variable, token: str):
    kind = python_type(variable)
    return token in ("true", "1") if kind is bool else kind(token)


def array_start(variable) -> list:
    """The declared start values of a variable as a flat list (one value repeated if the XML
    gives one for an array). Raises ValueError if it has no start value."""
    if variable.start is None:
        raise ValueError(f"{variable.name} has no start value")
    tokens = str(variable.start).split() if variable.shape else [variable.start]
    n = size(variable)
    if len(tokens) == 1 and n > 1:
        tokens = tokens * n
    if len(tokens) != n:
        raise ValueError(f"{variable.name}: {len(tokens)} start values for {n} elements")
    return [_parse(variable, tok) if isinstance(tok, str) else tok for tok in tokens]


def start_values(md, values: Mapping[str, object]) -> dict:
    """Start values by FMI 2.0 name -> start values for ``fmpy.simulate_fmu`` of the FMU of
    ``md``: a scalar keeps its value; the elements of an array variable are gathered into one
    full list, those not given at their declared start (what the FMU holds if they are not
    set, so the FMI 2.0 run that sets only the given scalars starts from the same values)."""
    el = elements(md)
    out: dict[str, object] = {}
    arrays: dict[str, list] = {}
    for name, value in values.items():
        e = el.get(name)
        if e is None:
            raise KeyError(f"{md.modelName} has no variable {name!r}")
        if e.index is None:
            out[e.variable.name] = value
        else:
            if e.variable.name not in arrays:
                arrays[e.variable.name] = array_start(e.variable)
            arrays[e.variable.name][e.index] = value
    out.update(arrays)
    return out


def output_names(md, names: Iterable[str]) -> list[str]:
    """The FMI 3.0 variables holding these FMI 2.0 names, each once, in order of first use."""
    el = elements(md)
    out: list[str] = []
    for name in names:
        e = el.get(name)
        if e is None:
            raise KeyError(f"{md.modelName} has no variable {name!r}")
        if e.variable.name not in out:
            out.append(e.variable.name)
    return out


def scalar_columns(result, md) -> dict[str, np.ndarray]:
    """A ``fmpy.simulate_fmu`` result (structured array; an array variable is one field of shape
    (n, *shape)) -> one 1-D column per FMI 2.0 scalar name, plus ``time``."""
    cols = {"time": np.asarray(result["time"])}
    fields = set(result.dtype.names)
    for name, e in elements(md).items():
        if e.variable.name not in fields or name == "time":
            continue
        col = np.asarray(result[e.variable.name])
        cols[name] = col if e.index is None else col.reshape(len(col), -1)[:, e.index]
    return cols
