"""`python -m sweep SPEC.toml [--out DIR] [--scheduler ADDRESS | --slurm --jobs N | --workers N]`
(scripts/sweep; docs/sweeps.md).

Exit status: 0 every run ok; 2 spec or usage error; 3 the sweep completed but some runs are not
ok (diverged with fmi2Discard, error, timeout: counted by status on stderr); 4 stopped by the
cluster, not by a run (scheduler unreachable or gone, a worker that cannot load the task or the
FMU): the message names cause and remedy, the finished runs are kept and the same command
resumes; 130 interrupted (Ctrl-C or SIGTERM), also resumable."""

from __future__ import annotations

import argparse
import collections
import signal
import sys
from pathlib import Path

from .clusters import ClusterFailure, Slurm
from .engine import SweepInterrupted, sweep
from .spec import SpecError, load

EXIT_NOT_OK = 3
EXIT_CLUSTER = 4
EXIT_INTERRUPTED = 130


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/sweep", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", help="sweep spec (TOML)")
    ap.add_argument("--out", help="output directory (default results/sweeps/<spec name>)")
    where = ap.add_argument_group("where the runs go (default: a local cluster)")
    where.add_argument("--workers", type=int, help="local cluster: number of worker processes (default: cores)")
    where.add_argument("--scheduler", help="address of an existing Dask scheduler, tcp://HOST:PORT")
    where.add_argument("--slurm", action="store_true",
                       help="submit the Dask workers as SLURM jobs (dask-jobqueue SLURMCluster)")
    where.add_argument("--jobs", type=int, help="--slurm: number of jobs, one single-threaded worker each")
    where.add_argument("--queue", help="--slurm: partition (default: the cluster's default partition)")
    where.add_argument("--walltime", default="01:00:00", help="--slurm: per job, HH:MM:SS (default 01:00:00)")
    where.add_argument("--memory", default="2GB", help="--slurm: per job (default 2GB)")
    where.add_argument("--account", help="--slurm: account to charge")
    where.add_argument("--interface", help="--slurm: network interface of the scheduler and workers "
                       "(e.g. ib0; default: the address of this host's name)")
    ap.add_argument("--batch", type=int, help="runs per Dask task (default: automatic)")
    ap.add_argument("--fmu-dir", help="directory of the .fmu files (default: fmu/)")
    ap.add_argument("--check", action="store_true", help="validate the spec, print the run count, run nothing")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--no-plots", action="store_true")
    a = ap.parse_args(argv)
    if sum(bool(x) for x in (a.scheduler, a.slurm, a.workers)) > 1:
        ap.error("--workers, --scheduler and --slurm exclude each other")
    if a.slurm and not (a.jobs and a.jobs > 0):
        ap.error("--slurm needs --jobs N (N >= 1)")
    if a.jobs is not None and not a.slurm:
        ap.error("--jobs is for --slurm")
    try:
        spec = load(a.spec, fmu_dir=a.fmu_dir)
    except SpecError as e:
        print(f"spec error: {e}", file=sys.stderr)
        return 2
    if a.check:
        print(f"{a.spec}: {len(spec.runs)} runs of {spec.model}, swept {', '.join(spec.swept) or 'nothing'}")
        return 0
    out = Path(a.out) if a.out else Path("results") / "sweeps" / Path(a.spec).stem
    slurm = (Slurm(a.jobs, a.queue, a.walltime, a.memory, a.interface, account=a.account)
             if a.slurm else None)
    signal.signal(signal.SIGTERM, _terminate)  # like Ctrl-C: write what finished, release jobs
    try:
        rows = sweep(spec, out, scheduler=a.scheduler, workers=a.workers, batch=a.batch,
                     progress=not a.no_progress, plots=not a.no_plots, slurm=slurm)
    except SweepInterrupted:
        return EXIT_INTERRUPTED
    except ClusterFailure as e:
        print(f"\nsweep stopped: {e.cause}\nremedy: {e.remedy}\nthe finished runs are in {out}; "
              f"rerun the same command to resume", file=sys.stderr)
        return EXIT_CLUSTER
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    bad = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} runs in {out / 'results.parquet'} ({len(bad)} not ok); summary: {out / 'summary.md'}")
    if bad:
        print(not_ok_summary(bad, len(rows)), file=sys.stderr)
        return EXIT_NOT_OK
    return 0


def not_ok_summary(bad: list[dict], total: int) -> str:
    """'N of M runs not ok: 3 discard, 1 timeout' and the first message of each status."""
    by = collections.Counter(r["status"] for r in bad)
    lines = [f"{len(bad)} of {total} runs not ok: " + ", ".join(f"{n} {s}" for s, n in by.most_common())]
    for s in by:
        r = next(r for r in bad if r["status"] == s)
        lines.append(f"  {s}, e.g. run {r['run']}: {r['message']}")
    return "\n".join(lines)


def _terminate(signum, frame):
    raise KeyboardInterrupt


if __name__ == "__main__":
    sys.exit(main())
