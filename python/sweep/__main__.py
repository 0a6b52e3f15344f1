"""`python -m sweep SPEC.toml [--out DIR] [--scheduler ADDRESS] [--workers N]` (scripts/sweep)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .engine import SweepInterrupted, sweep
from .spec import SpecError, load


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/sweep", description=__doc__)
    ap.add_argument("spec", help="sweep spec (TOML)")
    ap.add_argument("--out", help="output directory (default results/sweeps/<spec name>)")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler, tcp://HOST:PORT")
    ap.add_argument("--workers", type=int, help="local cluster: number of worker processes (default: cores)")
    ap.add_argument("--batch", type=int, help="runs per Dask task (default: automatic)")
    ap.add_argument("--fmu-dir", help="directory of the .fmu files (default: fmu/)")
    ap.add_argument("--check", action="store_true", help="validate the spec, print the run count, run nothing")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--no-plots", action="store_true")
    a = ap.parse_args(argv)
    try:
        spec = load(a.spec, fmu_dir=a.fmu_dir)
    except SpecError as e:
        print(f"spec error: {e}", file=sys.stderr)
        return 2
    if a.check:
        print(f"{a.spec}: {len(spec.runs)} runs of {spec.model}, swept {', '.join(spec.swept) or 'nothing'}")
        return 0
    out = Path(a.out) if a.out else Path("results") / "sweeps" / Path(a.spec).stem
    try:
        rows = sweep(spec, out, scheduler=a.scheduler, workers=a.workers, batch=a.batch,
                     progress=not a.no_progress, plots=not a.no_plots)
    except SweepInterrupted:
        return 130
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    bad = sum(r["status"] != "ok" for r in rows)
    print(f"{len(rows)} runs in {out / 'results.parquet'} ({bad} not ok); summary: {out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
