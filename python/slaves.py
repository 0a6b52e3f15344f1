"""One Co-Simulation slave, FMI 2.0 or FMI 3.0, addressed by FMI 2.0 scalar names.

``open_slave(path, name)`` reads the model description and returns a ``Slave2``
(``fmpy.fmi2.FMU2Slave``) or a ``Slave3`` (``fmpy.fmi3.FMU3Slave``) with the same small
interface, so a master (``cosim.run_two_fmu``) makes the same calls in the same order under
either standard:

    instantiate(start_time, stop_time)   FMI 2.0: fmi2Instantiate + fmi2SetupExperiment;
                                         FMI 3.0: fmi3InstantiateCoSimulation (the times are
                                         passed on at enter_initialization)
    set_values({name: value})            start values by name, dispatched on the type
    enter_initialization(), exit_initialization()
    real_getter(names) -> f()            bound reader of these Real/Float64 scalars -> list
    real_setter(names) -> f(values)      bound writer
    do_step(t, h)
    close()

Names are FMI 2.0 names (``x[1]``, ``K[2,3]``); on an FMI 3.0 slave they are resolved by
``fmi3_names`` to (variable, flat index), so array variables declared with ``<Dimension>`` are
read and written whole (``nValues`` = their size) and scattered or gathered here. A write must
cover whole arrays except for start values, where the elements not given keep their declared
start (as on the FMI 2.0 slave, where they are simply not set).
"""

from __future__ import annotations

import shutil
from functools import partial
from pathlib import Path
from typing import Callable, Mapping, Sequence

import fmi3_names

__all__ = ["open_slave", "Slave2", "Slave3"]


def open_slave(path, instance_name: str):
    """An extracted FMU as ``Slave2`` or ``Slave3``, by its fmiVersion."""
    import fmpy

    md = fmpy.read_model_description(str(path))
    cls = Slave3 if md.fmiVersion.startswith("3") else Slave2
    return cls(path, md, instance_name)


class _Base:
    def __init__(self, path, md, instance_name: str):
        import fmpy

        self.path = str(path)
        self.md = md
        if md.coSimulation is None:
            raise ValueError(f"{self.path} has no Co-Simulation interface")
        self.unzipdir = fmpy.extract(self.path)
        self.names = fmi3_names.elements(md)
        self.instance_name = instance_name
        self.slave = self._slave_class()(
            guid=md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.instantiated = False
        self.start_time = 0.0
        self.stop_time = None

    def has(self, name: str) -> bool:
        return name in self.names

    def element(self, name: str) -> fmi3_names.Element:
        try:
            return self.names[name]
        except KeyError:
            raise KeyError(f"{Path(self.path).name} has no variable {name!r}") from None

    def close(self):
        if self.instantiated:
            try:
                self.slave.terminate()
            except Exception:
                pass
            try:
                self.slave.freeInstance()
            except Exception:
                pass
            self.instantiated = False
        # the shared library stays loaded; only the extracted files go
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class Slave2(_Base):
    """FMI 2.0: every name is a scalar with its own value reference."""

    def _slave_class(self):
        from fmpy.fmi2 import FMU2Slave

        return FMU2Slave

    def instantiate(self, start_time: float, stop_time: float | None):
        self.slave.instantiate()
        self.instantiated = True
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)

    def set_values(self, values: Mapping[str, object]):
        for name, value in values.items():
            v = self.element(name).variable
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.slave.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            elif v.type == "String":
                self.slave.setString([v.valueReference], [str(value)])
            else:  # pragma: no cover
                raise TypeError(f"unsupported type {v.type} of {name}")

    def enter_initialization(self):
        self.slave.enterInitializationMode()

    def exit_initialization(self):
        self.slave.exitInitializationMode()

    def real_getter(self, names: Sequence[str]) -> Callable[[], list]:
        return partial(self.slave.getReal, [self.element(n).variable.valueReference for n in names])

    def real_setter(self, names: Sequence[str]) -> Callable[[Sequence[float]], None]:
        return partial(self.slave.setReal, [self.element(n).variable.valueReference for n in names])

    def do_step(self, t: float, h: float):
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)


class _Plan:
    """Where the scalars of a list of FMI 2.0 names sit in one fmi3Get/SetFloat64 call: the
    value references of the variables involved (each once), the number of values, and the
    position of each name in the flat buffer."""

    def __init__(self, elements: Sequence[fmi3_names.Element]):
        self.variables, offsets, self.n_values = [], {}, 0
        for e in elements:
            if e.variable.name not in offsets:
                offsets[e.variable.name] = self.n_values
                self.variables.append(e.variable)
                self.n_values += fmi3_names.size(e.variable)
        self.vrs = [v.valueReference for v in self.variables]
        self.positions = [offsets[e.variable.name] + (e.index or 0) for e in elements]
        self.identity = self.positions == list(range(self.n_values))


class Slave3(_Base):
    """FMI 3.0: names resolved to (variable, flat index); arrays move whole."""

    def _slave_class(self):
        from fmpy.fmi3 import FMU3Slave

        return FMU3Slave

    def instantiate(self, start_time: float, stop_time: float | None):
        self.slave.instantiate()
        self.instantiated = True
        self.start_time, self.stop_time = start_time, stop_time

    def _setter(self, variable):
        t = "Int64" if variable.type == "Enumeration" else variable.type
        return getattr(self.slave, "set" + t)

    def set_values(self, values: Mapping[str, object]):
        # one call per variable, in the order the names come; array elements not given keep
        # their declared start
        pending: dict[str, list] = {}
        order: list = []
        for name, value in values.items():
            e = self.element(name)
            v = e.variable
            if e.index is None:
                order.append((v, [value]))
            else:
                if v.name not in pending:
                    pending[v.name] = fmi3_names.array_start(v)
                    order.append((v, pending[v.name]))
                pending[v.name][e.index] = value
        for v, vals in order:
            kind = fmi3_names.python_type(v)
            self._setter(v)([v.valueReference], [kind(x) for x in vals])

    def enter_initialization(self):
        self.slave.enterInitializationMode(startTime=self.start_time, stopTime=self.stop_time)

    def exit_initialization(self):
        self.slave.exitInitializationMode()

    def _plan(self, names: Sequence[str]) -> _Plan:
        plan = _Plan([self.element(n) for n in names])
        bad = [v.name for v in plan.variables if not v.type.startswith("Float")]
        if bad:
            raise TypeError(f"not Float variables: {bad}")
        return plan

    def real_getter(self, names: Sequence[str]) -> Callable[[], list]:
        plan = self._plan(names)
        get = partial(self.slave.getFloat64, plan.vrs, plan.n_values)
        if plan.identity:
            return get
        pos = plan.positions

        def getter():
            vals = get()
            return [vals[i] for i in pos]

        return getter

    def real_setter(self, names: Sequence[str]) -> Callable[[Sequence[float]], None]:
        plan = self._plan(names)
        if sorted(plan.positions) != list(range(plan.n_values)):
            raise ValueError(f"{Path(self.path).name}: {list(names)} do not cover whole arrays "
                             "exactly once (an FMI 3.0 array is written whole)")
        put = partial(self.slave.setFloat64, plan.vrs)
        if plan.identity:
            return put
        pos, n = plan.positions, plan.n_values

        def setter(values):
            buf = [0.0] * n
            for i, x in zip(pos, values):
                buf[i] = x
            put(buf)

        return setter

    def do_step(self, t: float, h: float):
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
