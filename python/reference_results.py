"""Put reference results into each FMU: documentation/reference/ of the FMI 2.0 archive.

For every FMU in fmu/ this runs its DefaultExperiment (startTime, stopTime, communication step
= stepSize) with fmpy and stores, in the style of the Modelica Reference-FMUs and the FMI
cross-check rules:

    documentation/reference/README.md        what the files are, how to compare, the tolerance
    documentation/reference/<id>_ref.csv     time + every output, one row per 10 ms
    documentation/reference/<id>_ref.opt     StartTime, StopTime, StepSize, RelTol
    documentation/reference/<id>_in.csv      inputs (FMUs with inputs only), linearly interpolated

Inputs: the closed loop FlexibleJointMrac has none. The plant FlexibleJoint gets the torque `u`
and the controller TsFuzzyMrac the state `x[1..4]` and `qd` of the closed loop's own reference
run (the qd derivatives stay at their start value 0), so each reference shows the model doing
its job, not sitting at rest. The pendulums get the open-loop inputs of OWN_INPUTS, sampled on
the same 10 ms grid: a torque (voltage) that swings them out to about 0.5 rad and back. Values are written with repr() (shortest exact round trip); names
are quoted as in RFC 4180 (`K[1,1]` contains a comma).

`cargo fmu` runs this after packing the FMUs (needs fmpy: the venv of scripts/venv.sh):

    python python/reference_results.py [--fmu-dir fmu]
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import zipfile
from pathlib import Path

import numpy as np

PREFIX = "documentation/reference/"
CLOSED_LOOP = "FlexibleJointMrac"
# the closed loop first: it feeds the others
MODELS = (CLOSED_LOOP, "FlexibleJoint", "TsFuzzyMrac", "Pendulum", "MotorPendulum")
# Models whose reference inputs are their own functions of time, not the closed loop's signals.
OWN_INPUTS = {
    "Pendulum": {"u": lambda t: 0.15 * np.sin(2.0 * t)},
    "MotorPendulum": {"v": lambda t: 1.2 * np.sin(2.0 * t)},
}
ROW_INTERVAL = 0.01  # s between the rows of <id>_ref.csv
REL_TOL = 1e-6  # |y - y_ref| <= REL_TOL * (1 + max|y_ref|), per column
# A fixed date keeps the re-written archive independent of when it was built.
ZIP_DATE = (2026, 1, 1, 0, 0, 0)

README = """# Reference results of {id}

Produced by `python/reference_results.py` (run by `cargo fmu`) with FMPy {fmpy_version} as the
master: {id}'s DefaultExperiment, t = {start!r} .. {stop!r} s, communication step {step!r} s
(fixed), all other start values at their defaults.

| file | content |
|---|---|
| `{id}_ref.csv` | `time` and every output, one row every {row!r} s (the run itself steps at {step!r} s) |
| `{id}_ref.opt` | StartTime, StopTime, StepSize, RelTol (FMI cross-check format) |
{input_row}
How to check an importing tool: run the FMU from {start!r} to {stop!r} s with a fixed
communication step of {step!r} s{input_how}, record the outputs at the times of `{id}_ref.csv`, and
compare column by column. The import is correct if every value satisfies

    |y - y_ref| <= RelTol * (1 + max |y_ref|)      with RelTol = {rtol:g}

over the column (the same binary under another master gives 0 at these times; the tolerance
leaves room for a different C library `sin`). CSV: comma-separated, header names quoted as in
RFC 4180 (some names, e.g. `K[1,1]`, contain a comma), values with 17 significant digits or
fewer, exactly round-tripping IEEE doubles. The step must stay at {step!r} s: the controller
samples once per communication step.
"""


def default_experiment(md) -> tuple[float, float, float]:
    de = md.defaultExperiment
    return float(de.startTime or 0.0), float(de.stopTime), float(de.stepSize)


def outputs(md) -> list[str]:
    return [v.name for v in md.modelVariables if v.causality == "output"]


def inputs(md) -> list[str]:
    return [v.name for v in md.modelVariables if v.causality == "input"]


def csv_text(names: list[str], columns: list[np.ndarray]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, quoting=csv.QUOTE_NONNUMERIC, lineterminator="\n")
    w.writerow(names)
    for row in zip(*columns):
        buf.write(",".join(repr(float(v)) for v in row) + "\n")
    return buf.getvalue()


def simulate(fmpy, path: Path, md, input_table=None):
    start, stop, step = default_experiment(md)
    return fmpy.simulate_fmu(str(path), start_time=start, stop_time=stop, output_interval=step,
                             input=input_table, output=outputs(md))


def input_table(names: list[str], closed: np.ndarray, stop: float, own=None) -> np.ndarray:
    """The closed loop's result on a 10 ms grid as an fmpy input table for `names`, or the
    functions of time `own` (name -> f(t)) on that grid."""
    every = round(ROW_INTERVAL / (closed["time"][1] - closed["time"][0]))
    rows = closed[::every]
    rows = rows[rows["time"] <= stop + 1e-12]
    table = np.zeros(len(rows), dtype=[("time", float)] + [(n, float) for n in names])
    table["time"] = rows["time"]
    for n in names:
        if own is not None:
            table[n] = own[n](rows["time"])
        else:
            table[n] = rows[n] if n in rows.dtype.names else 0.0
    return table


def rewrite(path: Path, files: dict[str, bytes]) -> None:
    """Replace documentation/reference/* of the archive by `files`, keep every other entry."""
    with zipfile.ZipFile(path) as z:
        keep = [(i, z.read(i)) for i in z.infolist() if not i.filename.startswith(PREFIX)]
    tmp = path.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for info, data in keep:
            z.writestr(zipfile.ZipInfo(info.filename, info.date_time), data, zipfile.ZIP_DEFLATED)
        for name, data in files.items():
            z.writestr(zipfile.ZipInfo(PREFIX + name, ZIP_DATE), data, zipfile.ZIP_DEFLATED)
    tmp.replace(path)


def reference_files(fmpy, path: Path, closed_result) -> tuple[dict[str, bytes], np.ndarray]:
    md = fmpy.read_model_description(str(path))
    ident = md.coSimulation.modelIdentifier
    start, stop, step = default_experiment(md)
    ins = inputs(md)
    table = input_table(ins, closed_result, stop, OWN_INPUTS.get(ident)) if ins else None
    result = simulate(fmpy, path, md, table)
    every = round(ROW_INTERVAL / step)
    rows = result[::every]
    names = ["time"] + outputs(md)
    files = {
        f"{ident}_ref.csv": csv_text(names, [rows[n] for n in names]),
        f"{ident}_ref.opt": f"StartTime, {start!r}\nStopTime, {stop!r}\nStepSize, {step!r}\n"
                            f"RelTol, {REL_TOL!r}\n",
    }
    input_row = input_how = ""
    if table is not None:
        files[f"{ident}_in.csv"] = csv_text(["time"] + ins, [table[n] for n in ["time"] + ins])
        source = ("an open-loop test signal" if ident in OWN_INPUTS
                  else "taken from FlexibleJointMrac's reference run")
        input_row = (f"| `{ident}_in.csv` | the inputs, one row every {ROW_INTERVAL!r} s, linearly "
                     f"interpolated in between (FMI cross-check rule); {source} |\n")
        input_how = f", setting the inputs of `{ident}_in.csv` (linearly interpolated) before each step"
    files["README.md"] = README.format(
        id=ident, fmpy_version=fmpy.__version__, start=start, stop=stop, step=step,
        row=ROW_INTERVAL, rtol=REL_TOL, input_row=input_row, input_how=input_how)
    return {k: v.encode() for k, v in files.items()}, result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", type=Path, default=Path(__file__).resolve().parents[1] / "fmu")
    a = ap.parse_args(argv)
    try:
        import fmpy
    except ImportError:
        print("reference_results.py: fmpy is missing (source scripts/venv.sh)", file=sys.stderr)
        return 1
    paths = [a.fmu_dir / f"{m}.fmu" for m in MODELS]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        print(f"reference_results.py: not found: {', '.join(missing)}", file=sys.stderr)
        return 1
    closed = None
    for path in paths:
        files, result = reference_files(fmpy, path, closed)
        if closed is None:
            closed = result
        rewrite(path, files)
        print(f"reference results -> {path.name}:{PREFIX} ({', '.join(files)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
