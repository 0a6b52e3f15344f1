"""What a spec may set, read from each FMU's own modelDescription.xml (never a hard-coded list):
name, type, causality, variability, start, and the declared min/max (of the variable or of its
declared type) and enumeration items, so new variables and ranges are picked up as they appear."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import fmpy

#: causalities a spec may set before initialization
SETTABLE = ("parameter", "input")


@dataclass(frozen=True)
class Var:
    name: str
    type: str  # Real, Integer, Boolean, Enumeration, String
    causality: str
    variability: str
    value_reference: int
    start: object = None
    min: float | None = None
    max: float | None = None
    #: enumeration item name -> value
    items: dict = field(default_factory=dict)
    #: FMU (model identifier) the variable belongs to
    fmu: str = ""


def _num(text):
    if text is None or text == "":
        return None
    return float(text)


def _start(v):
    if v.start is None:
        return None
    if v.type == "Real":
        return float(v.start)
    if v.type in ("Integer", "Enumeration"):
        return int(v.start)
    if v.type == "Boolean":
        return v.start in ("true", "1", True)
    return v.start


def read_variables(fmu_path: Path) -> tuple[object, dict[str, Var]]:
    """(model description, {name: Var}) of an FMU."""
    md = fmpy.read_model_description(str(fmu_path))
    ident = md.coSimulation.modelIdentifier if md.coSimulation else md.modelName
    out = {}
    for v in md.modelVariables:
        dt = v.declaredType
        lo = _num(v.min) if v.min is not None else (_num(getattr(dt, "min", None)) if dt else None)
        hi = _num(v.max) if v.max is not None else (_num(getattr(dt, "max", None)) if dt else None)
        items = {}
        if v.type == "Enumeration" and dt is not None:
            items = {i.name: int(i.value) for i in dt.items}
        out[v.name] = Var(v.name, v.type, v.causality, v.variability, v.valueReference,
                          _start(v), lo, hi, items, ident)
    return md, out


def coerce(var: Var, value, field_name: str):
    """The value converted to the variable's type, or ValueError naming the field."""
    t = var.type
    if t == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{field_name}: {var.name} is Real, got {value!r} ({type(value).__name__})")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{field_name}: {var.name} = {value} is not finite")
    elif t == "Integer":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{field_name}: {var.name} is Integer, got {value!r}")
    elif t == "Boolean":
        if not isinstance(value, bool):
            raise ValueError(f"{field_name}: {var.name} is Boolean, got {value!r} (use true/false)")
    elif t == "Enumeration":
        if isinstance(value, str):
            if value not in var.items:
                raise ValueError(f"{field_name}: {var.name} has no item {value!r} "
                                 f"(items: {', '.join(var.items)})")
            value = var.items[value]
        elif isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{field_name}: {var.name} is an Enumeration, got {value!r}")
        elif var.items and value not in var.items.values():
            raise ValueError(f"{field_name}: {var.name} = {value} is not one of its items "
                             f"{sorted(var.items.values())}")
    elif t == "String":
        if not isinstance(value, str):
            raise ValueError(f"{field_name}: {var.name} is a String, got {value!r}")
    if t in ("Real", "Integer", "Enumeration"):
        if var.min is not None and value < var.min:
            raise ValueError(f"{field_name}: {var.name} = {value} is below its declared min {var.min:g}")
        if var.max is not None and value > var.max:
            raise ValueError(f"{field_name}: {var.name} = {value} is above its declared max {var.max:g}")
    return value
