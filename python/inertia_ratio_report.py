"""Breakdown of a Monte-Carlo result by the inertia ratio rho = (I/Ihat)/(J/Jhat) (docs/formulation.md §7d, §7g).

    python python/inertia_ratio_report.py results/sweeps/robust_monte_carlo/results.parquet

Prints, for the adaptive runs, how many plants fail (rms_late > 1e-3 rad or diverged) in bands of rho,
and the statistics of the plants with I >= 0.9 Ihat and J <= 1.1 Jhat. Ihat = 0.03, Jhat = 0.004 (the
controller's defaults, which the shipped studies keep).
"""

from __future__ import annotations

import sys

import numpy as np
import pyarrow.parquet as pq

IHAT, JHAT, BAR = 0.03, 0.004, 1e-3
BANDS = [(0.0, 0.8), (0.8, 0.9), (0.9, 1.0), (1.0, 1.1), (1.1, np.inf)]


def main(path: str) -> None:
    rows = [r for r in pq.read_table(path).to_pylist() if r["adaptive"]]
    i = np.array([r["I"] for r in rows]) / IHAT
    j = np.array([r["J"] for r in rows]) / JHAT
    late = np.array([r["rms_late"] for r in rows])
    diverged = np.array([bool(r["diverged"]) for r in rows])
    bad = diverged | (late > BAR)
    rho = i / j
    print(f"{path}: {len(rows)} adaptive runs, {bad.sum()} fail (rms_late > {BAR:g} rad or diverged), "
          f"{diverged.sum()} diverged")
    for lo, hi in BANDS:
        m = (rho >= lo) & (rho < hi)
        print(f"  rho in [{lo:g}, {hi:g}): {m.sum():4d} plants, {(bad & m).sum():4d} fail")
    m = rho >= 0.9
    print(f"  rho >= 0.9: {m.sum()} plants, {(bad & m).sum()} fail")
    m = (i >= 0.9) & (j <= 1.1)
    print(f"  I >= 0.9 Ihat and J <= 1.1 Jhat: {m.sum()} plants, {(bad & m).sum()} fail, median "
          f"{np.median(late[m]):.3g}, p95 {np.percentile(late[m], 95):.3g}, max {late[m].max():.3g} rad")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/sweeps/robust_monte_carlo/results.parquet")
