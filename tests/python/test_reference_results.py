"""Reference results inside each FMU (documentation/reference/, python/reference_results.py).

A packaging test, not a model test (the models are tested against scipy and analytic facts
elsewhere): every FMU carries README.md, <id>_ref.csv, <id>_ref.opt (and <id>_in.csv if it has
inputs); the CSV has `time` and every output of the model description; and an importer that
follows the README — fmpy's FMU2Slave-based simulate_fmu here, at the StepSize of the .opt file,
inputs read with fmpy's own cross-check CSV reader — reproduces the CSV within its tolerance.
"""

from __future__ import annotations

import csv
import io
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.util import read_csv  # noqa: E402

MODELS = ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac", "Pendulum", "MotorPendulum")
PREFIX = "documentation/reference/"


def read_reference(path, name):
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        if PREFIX + f"{name}_ref.csv" not in names:
            pytest.fail(f"{path.name} carries no reference results (`cargo fmu` writes them)")
        files = {n[len(PREFIX):]: z.read(n).decode() for n in names if n.startswith(PREFIX)}
    return files


@pytest.mark.parametrize("name", MODELS)
def test_reference_results_reproduce(require_fmu, tmp_path, name, record_property):
    path = require_fmu(name)
    files = read_reference(path, name)
    md = fmpy.read_model_description(str(path))
    ins = [v.name for v in md.modelVariables if v.causality == "input"]
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    expected = {"README.md", f"{name}_ref.csv", f"{name}_ref.opt"} | (
        {f"{name}_in.csv"} if ins else set())
    assert set(files) == expected
    opt = dict(line.split(", ") for line in files[f"{name}_ref.opt"].splitlines())
    start, stop, step, rtol = (float(opt[k]) for k in ("StartTime", "StopTime", "StepSize", "RelTol"))
    de = md.defaultExperiment
    assert (start, stop, step) == (float(de.startTime or 0), float(de.stopTime), float(de.stepSize))
    assert "RelTol" in files["README.md"] and f"{step!r} s" in files["README.md"]

    rows = list(csv.reader(io.StringIO(files[f"{name}_ref.csv"])))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header == ["time"] + outs
    assert data[0, 0] == start and abs(data[-1, 0] - stop) <= 1e-9

    table = None
    if ins:
        (tmp_path / "in.csv").write_text(files[f"{name}_in.csv"])
        table = read_csv(str(tmp_path / "in.csv"))
        assert list(table.dtype.names) == ["time"] + ins
    r = fmpy.simulate_fmu(str(path), start_time=start, stop_time=stop, output_interval=step,
                          input=table, output=outs)
    idx = np.rint((data[:, 0] - start) / step).astype(int)
    assert np.allclose(r["time"][idx], data[:, 0], rtol=0, atol=1e-9)
    worst = 0.0
    for j, n in enumerate(outs, start=1):
        ref = data[:, j]
        dev = float(np.abs(r[n][idx] - ref).max())
        worst = max(worst, dev / (1.0 + np.abs(ref).max()))
        assert dev <= rtol * (1.0 + np.abs(ref).max()), f"{name}.{n}: {dev:.3g}"
    record_property(f"reference_replay_worst_relative_{name}", worst)
    print(f"[reference] {name}: worst |y - y_ref| / (1 + max|y_ref|) = {worst:.3g}")
