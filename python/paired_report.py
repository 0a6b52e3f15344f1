"""Adaptive against the same design's fixed gains, plant by plant, in a sweep result (issue 17's bars);
with --against, the same against another run of the same seeded study (another design's FMUs).

    python python/paired_report.py results/sweeps/robust_monte_carlo
    python python/paired_report.py results/sweeps/robust_monte_carlo --against results/sweeps/robust_monte_carlo@3a414b5

Reads DIR/results.parquet and DIR/spec.toml (written by scripts/sweep), pairs every adaptive run with
the fixed-gain run on the same plant (every swept variable but `adaptive` equal), and prints per rule
base: plants, diverged runs of each design, the median and 95th percentile of rms_late (a diverged run
counts as infinite), and on how many plants adaptation is worse than fixed by more than 10 %.

--against OLD_DIR pairs DIR's runs with OLD_DIR's run by run. The two must be the same study: the same
run indices with the same swept values row by row (same spec and seed; the FMUs may differ). Anything
else is refused, naming the first difference. It then prints, over the plants: on how many DIR's
adaptive design is worse than OLD_DIR's fixed gains by more than 10 % (rms_late > 1.1 × the old one),
on how many it is better and worse than OLD_DIR's adaptive design by more than 10 % (old > 1.1 × new,
new > 1.1 × old), the median of the ratio new/old of the adaptive designs (plants where both diverged
left out), and the median, 95th percentile and maximum of both adaptive designs.
"""

from __future__ import annotations

import argparse
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq


class Mismatch(Exception):
    """The two directories are not runs of the same study."""


def _late(r) -> float:
    return float("inf") if r["diverged"] or r["rms_late"] is None else float(r["rms_late"])


def load(folder) -> tuple[dict, list[dict], list[str]]:
    """spec.toml, the rows sorted by run index, and the swept variables that name a plant."""
    d = Path(folder)
    spec = tomllib.loads((d / "spec.toml").read_text())
    rows = sorted(pq.read_table(d / "results.parquet").to_pylist(), key=lambda r: int(r["run"]))
    if not rows:
        raise Mismatch(f"{folder}: results.parquet has no rows")
    swept = [*spec.get("grid", {}), *spec.get("random", {})]
    keys = [k for k in swept if k != "adaptive" and k in rows[0]]
    return spec, rows, keys


def percentile(x, q: float) -> float:
    """np.percentile's linear interpolation, with a diverged (infinite) neighbour giving inf, not nan."""
    v = np.sort(np.asarray(x, dtype=float))
    pos = q / 100 * (len(v) - 1)
    if np.isinf(v[int(np.ceil(pos))]):  # the upper neighbour (or the value itself)
        return float("inf")
    return float(np.percentile(v, q))


def pair(rows, keys) -> dict[tuple, dict[bool, float]]:
    """plant (its swept values) -> {adaptive: rms_late}, in run order."""
    by: dict[tuple, dict[bool, float]] = {}
    for r in rows:
        by.setdefault(tuple(r[k] for k in keys), {})[bool(r["adaptive"])] = _late(r)
    return by


def report(folder) -> None:
    _, rows, keys = load(folder)
    by = pair(rows, keys)
    pairs = [(v[True], v[False]) for v in by.values() if True in v and False in v]
    a, f = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    worse = int(np.sum(a > 1.1 * f))
    print(f"{folder}: {len(pairs)} plants; diverged adaptive {int(np.sum(np.isinf(a)))}, fixed {int(np.sum(np.isinf(f)))}")
    print(f"  rms_late adaptive: median {np.median(a):.3g}, p95 {percentile(a, 95):.3g}, max {np.max(a):.3g} rad")
    print(f"  rms_late fixed:    median {np.median(f):.3g}, p95 {percentile(f, 95):.3g} rad")
    print(f"  adaptation worse than fixed by more than 10 %: {worse} plants ({100 * worse / len(pairs):.1f} %)")


def _same(x, y) -> bool:
    if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
        return True
    return x == y


def check_same_study(new, old) -> list[str]:
    """Refuses (Mismatch) unless NEW and OLD hold the same runs of the same plants, row by row;
    the swept variables that name a plant."""
    spec_n, rows_n, keys_n = new
    spec_o, rows_o, keys_o = old
    if spec_n.get("model") != spec_o.get("model"):
        raise Mismatch(f"model {spec_n.get('model')!r} against {spec_o.get('model')!r}")
    if keys_n != keys_o:
        raise Mismatch(f"swept variables {keys_n} against {keys_o}")
    if len(rows_n) != len(rows_o):
        raise Mismatch(f"{len(rows_n)} runs against {len(rows_o)} (an unfinished sweep? rerun it to complete it)")
    for rn, ro in zip(rows_n, rows_o):
        if int(rn["run"]) != int(ro["run"]):
            raise Mismatch(f"run {rn['run']} has no counterpart (run {ro['run']} in its place)")
        for k in ["adaptive", *keys_n]:
            if not _same(rn[k], ro[k]):
                raise Mismatch(f"run {rn['run']}: {k} = {rn[k]!r} against {ro[k]!r}")
    return keys_n


def _stats(x) -> str:
    return f"median {np.median(x):.3g}, p95 {percentile(x, 95):.3g}, max {np.max(x):.3g} rad"


def against(folder, old_folder) -> None:
    new, old = load(folder), load(old_folder)
    try:
        keys = check_same_study(new, old)
    except Mismatch as e:
        raise Mismatch(f"{folder} and {old_folder} are not runs of the same study: {e}") from None
    by_n, by_o = pair(new[1], keys), pair(old[1], keys)
    plants = [p for p, v in by_n.items() if True in v and True in by_o[p] and False in by_o[p]]
    a = np.array([by_n[p][True] for p in plants])
    ao = np.array([by_o[p][True] for p in plants])
    fo = np.array([by_o[p][False] for p in plants])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = a / ao
    both = np.isnan(ratio)  # both diverged (inf / inf)
    print(f"{folder} against {old_folder}: {len(plants)} plants, the same in both row by row")
    print(f"  diverged adaptive: new {int(np.sum(np.isinf(a)))}, old {int(np.sum(np.isinf(ao)))}; "
          f"old fixed {int(np.sum(np.isinf(fo)))}")
    print(f"  new adaptive worse than old fixed by more than 10 %: {int(np.sum(a > 1.1 * fo))} plants")
    print(f"  new adaptive against old adaptive: better by more than 10 % on {int(np.sum(ao > 1.1 * a))}, "
          f"worse by more than 10 % on {int(np.sum(a > 1.1 * ao))} plants")
    print(f"  median ratio new/old adaptive: {np.median(ratio[~both]):.3g}"
          + (f" ({int(np.sum(both))} plants where both diverged left out)" if both.any() else ""))
    print(f"  rms_late new adaptive: {_stats(a)}")
    print(f"  rms_late old adaptive: {_stats(ao)}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", help="sweep output directory (results.parquet, spec.toml)")
    ap.add_argument("--against", metavar="OLD_DIR",
                    help="another run of the same seeded study (e.g. an older design's FMUs)")
    a = ap.parse_args(argv)
    try:
        report(a.folder)
        if a.against:
            against(a.folder, a.against)
    except Mismatch as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
