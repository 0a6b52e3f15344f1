"""python/paired_report.py --against: two runs of one seeded study paired plant by plant, counted by
hand below; runs of different plants refused."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from conftest import REPO_ROOT

INF = float("inf")
# Per plant: (new adaptive, old adaptive, old fixed) rms_late; inf = diverged.
#   better than old adaptive by > 10 % (old > 1.1 new): p0, p4, p5        -> 3
#   worse than old adaptive by > 10 % (new > 1.1 old):  p1, p2            -> 2
#   worse than old fixed by > 10 % (new > 1.1 old fixed): p0, p1, p6, p7  -> 4
#   ratio new/old without p3 (both diverged): 0.4 0.5 0.5 1.05 1.0526 1.25 1.5 -> median 1.05
PLANTS = [
    (1.0, 2.0, 0.5),
    (2.5, 2.0, 2.0),
    (3.0, 2.0, 4.0),
    (INF, INF, INF),
    (0.5, 1.0, 1.0),
    (0.4, 1.0, 1.0),
    (1.0, 0.95, 0.1),
    (1.05, 1.0, 0.5),
]
SPEC = """model = "FlexibleJointMrac"
stop_time = 30.0
[grid]
adaptive = [true, false]
[random]
samples = 8
seed = 1
k = { uniform_rel = 0.3 }
noiseSeed = { integers = [1, 1000000] }
"""


def _write(d: Path, plants, adaptive_col, fixed_col, k_of=lambda i: 20.0 + i, drop_last=False):
    d.mkdir()
    (d / "spec.toml").write_text(SPEC)
    rows = []
    for i, p in enumerate(plants):
        for j, adaptive in enumerate((True, False)):
            late = p[adaptive_col] if adaptive else p[fixed_col]
            rows.append({
                "run": 2 * i + j, "adaptive": adaptive, "k": k_of(i), "noiseSeed": 100 + i,
                "diverged": late == INF, "rms_late": None if late == INF else late,
            })
    if drop_last:
        rows.pop()
    pq.write_table(pa.Table.from_pylist(rows), d / "results.parquet")


def _report(new: Path, old: Path):
    return subprocess.run([sys.executable, str(REPO_ROOT / "python" / "paired_report.py"), str(new),
                           "--against", str(old)], capture_output=True, text=True, cwd=REPO_ROOT)


def test_against_counts_plant_by_plant(tmp_path):
    new, old = tmp_path / "new", tmp_path / "old"
    # new: its own adaptive and (unused here) fixed runs; old: the old adaptive and fixed runs
    _write(new, [(a, 1.0) for a, _, _ in PLANTS], 0, 1)
    _write(old, [(ao, fo) for _, ao, fo in PLANTS], 0, 1)
    r = _report(new, old)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "8 plants, the same in both row by row" in out, out
    assert "diverged adaptive: new 1, old 1; old fixed 1" in out, out
    assert "new adaptive worse than old fixed by more than 10 %: 4 plants" in out, out
    assert "better by more than 10 % on 3, worse by more than 10 % on 2 plants" in out, out
    assert "median ratio new/old adaptive: 1.05 (1 plants where both diverged left out)" in out, out
    assert "rms_late old adaptive: median 1.5, p95 inf, max inf rad" in out, out


def test_against_refuses_other_plants(tmp_path):
    new, old = tmp_path / "new", tmp_path / "old"
    _write(new, [(a, 1.0) for a, _, _ in PLANTS], 0, 1)
    _write(old, [(ao, fo) for _, ao, fo in PLANTS], 0, 1, k_of=lambda i: 20.0 + i + (i == 5) * 1e-9)
    r = _report(new, old)
    assert r.returncode == 2
    assert "are not runs of the same study: run 10: k = 25.0 against 25.000000001" in r.stderr, r.stderr


def test_against_refuses_a_different_run_count(tmp_path):
    new, old = tmp_path / "new", tmp_path / "old"
    _write(new, [(a, 1.0) for a, _, _ in PLANTS], 0, 1)
    _write(old, [(ao, fo) for _, ao, fo in PLANTS], 0, 1, drop_last=True)
    r = _report(new, old)
    assert r.returncode == 2
    assert "16 runs against 15" in r.stderr, r.stderr
