"""Adaptive against the same design's fixed gains, plant by plant, in a sweep result (issue 17's bars).

    python python/paired_report.py results/sweeps/robust_monte_carlo

Reads DIR/results.parquet and DIR/spec.toml (written by scripts/sweep), pairs every adaptive run with
the fixed-gain run on the same plant (every swept variable but `adaptive` equal), and prints per rule
base: plants, diverged runs of each design, the median and 95th percentile of rms_late (a diverged run
counts as infinite), and on how many plants adaptation is worse than fixed by more than 10 %.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq


def main(folder: str) -> None:
    d = Path(folder)
    spec = tomllib.loads((d / "spec.toml").read_text())
    rows = pq.read_table(d / "results.parquet").to_pylist()
    swept = [*spec.get("grid", {}), *spec.get("random", {})]
    keys = [k for k in swept if k != "adaptive" and k in rows[0]]
    by = {}
    for r in rows:
        late = float("inf") if r["diverged"] or r["rms_late"] is None else r["rms_late"]
        by.setdefault(tuple(r[k] for k in keys), {})[bool(r["adaptive"])] = late
    pairs = [(v[True], v[False]) for v in by.values() if True in v and False in v]
    a, f = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    worse = int(np.sum(a > 1.1 * f))
    print(f"{folder}: {len(pairs)} plants; diverged adaptive {int(np.sum(np.isinf(a)))}, fixed {int(np.sum(np.isinf(f)))}")
    print(f"  rms_late adaptive: median {np.median(a):.3g}, p95 {np.percentile(a, 95):.3g}, max {np.max(a):.3g} rad")
    print(f"  rms_late fixed:    median {np.median(f):.3g}, p95 {np.percentile(f, 95):.3g} rad")
    print(f"  adaptation worse than fixed by more than 10 %: {worse} plants ({100 * worse / len(pairs):.1f} %)")


if __name__ == "__main__":
    main(sys.argv[1])
