"""Every declared range is the range the FMU enforces.

For every parameter of every FMU whose XML declares ``min`` and/or ``max``: a value outside is refused
(by fmi2SetXXX or at fmi2ExitInitializationMode, with a log message naming the parameter) and a value
inside is accepted. The ranges are read from the model description, not from our code. FMI's min/max
are inclusive; a bound our runtime excludes (e.g. omega0 > 0) is declared as its closed hull, so the
"inside" values tested here are interior points.
"""

from __future__ import annotations

import math

import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402

from conftest import KNOWN_FMUS  # noqa: E402


def ranged(md):
    for v in md.modelVariables:
        if v.causality == "parameter" and (v.min is not None or v.max is not None):
            yield v


def cases():
    for name in KNOWN_FMUS:
        yield name


def as_type(v, x):
    return int(x) if v.type in ("Integer", "Enumeration") else float(x)


def outside_values(v):
    out = []
    integer = v.type in ("Integer", "Enumeration")
    if v.min is not None:
        lo = float(v.min)
        out.append(lo - 1 if integer else lo - max(1.0, abs(lo)) * 1e-3)
    if v.max is not None:
        hi = float(v.max)
        out.append(hi + 1 if integer else hi + max(1.0, abs(hi)) * 1e-3)
    return out


def inside_value(v):
    """An interior point on the far side of the start value from the lower bound: other parameters
    keep their defaults, so coupled rules (|Mamp| <= M0, omega0·controlPeriod) stay satisfied."""
    start = float(v.start)
    integer = v.type in ("Integer", "Enumeration")
    if v.max is not None:
        hi = float(v.max)
        x = start + 0.5 * (hi - start)
        return math.floor(x) if integer else x
    if integer:
        return int(start) + 1
    return 1.5 * start if start > 0 else start + 1.0


def attempt(extracted, slaves, log, name, v, value):
    e = extracted(name)
    s = slaves.new(e, name="ranges", log=log)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    try:
        if v.type == "Real":
            s.setReal([v.valueReference], [float(value)])
        else:
            s.setInteger([v.valueReference], [int(value)])
        s.exitInitializationMode()
        return True
    except FMICallException:
        return False


@pytest.mark.parametrize("name", list(cases()))
def test_outside_refused_inside_accepted(extracted, slaves, log_capture, name, record_property):
    md = extracted(name).md
    checked = 0
    for v in ranged(md):
        for x in outside_values(v):
            log_capture.clear()
            ok = attempt(extracted, slaves, log_capture, name, v, as_type(v, x))
            assert not ok, f"{name}.{v.name} = {x} is outside [{v.min}, {v.max}] but was accepted"
            assert v.name in log_capture.text(), log_capture.text()
        x = inside_value(v)
        log_capture.clear()
        ok = attempt(extracted, slaves, log_capture, name, v, as_type(v, x))
        assert ok, f"{name}.{v.name} = {x} is inside [{v.min}, {v.max}] but was refused: {log_capture.text()}"
        checked += 1
    record_property(f"{name}_ranged_parameters", checked)
    assert checked >= 3
