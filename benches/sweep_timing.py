"""Cost of the sweep path: runs per second serially in one process and on a local Dask cluster
of 1 and 2 worker processes, their ratio, and the per-run overhead (everything a run costs beyond
its own FMU loop: task scheduling, transfer, fmi2Reset/initialization, metrics, result writing,
the FMU's transfer and extraction on each worker; the local cluster's own start, ~2 s once per
sweep, is not counted). The targets of issue 20 are printed beside: serial >= 50 runs/s for 30 s
runs on one core, 2 workers >= 1.8 x 1 worker.

    .venv/bin/python benches/sweep_timing.py [--runs 80] [--stop-time 30] [--record]

By default the closed-loop FMU computes the metrics itself and a run is 30 long fmi2DoStep calls
(the fast path, `metrics_from = fmu`); --record times the 1 ms master that records every sample
(the path of a spec whose step is not controlPeriod, and the cost before issue 20). The FMU loop
time of each run (`wall_s`, measured in the worker around fmi2Reset ... the last call) is the
FMU's own run time as a Python master sees it; the serial line also gives the process CPU time
per run, which leaves out the time the process waits for a core on a busy machine.
Overhead per run = (elapsed x workers) / runs - mean FMU loop time."""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import sweep  # noqa: E402
from sweep import runner  # noqa: E402


def spec(runs: int, stop_time: float) -> dict:
    return {"model": "FlexibleJointMrac", "stop_time": stop_time, "late_from": min(5.0, stop_time / 2),
            "fixed": {"x0[1]": 0.0, "x0[3]": 0.0},
            "random": {"samples": runs, "seed": 1, "k": {"uniform_rel": 0.2}}}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=80)
    ap.add_argument("--stop-time", type=float, default=30.0)
    ap.add_argument("--fmu-dir", default=str(ROOT / "fmu"))
    ap.add_argument("--record", action="store_true", help="time the 1 ms recording master instead")
    a = ap.parse_args()
    s = sweep.load(spec(a.runs, a.stop_time), fmu_dir=a.fmu_dir)
    if a.record:  # every run through the 1 ms master (local cluster workers too: they get this code)
        runner._fast_path = lambda plan, values: False

    # in-process, serial: one extraction, then the runs back to back
    c0, t0 = time.process_time(), time.perf_counter()
    serial = sweep.run_serial(s)
    t_serial, c_serial = time.perf_counter() - t0, time.process_time() - c0
    loop = statistics.fmean(r["wall_s"] for r in serial)
    path = serial[0]["metrics_from"]
    print(f"{a.runs} runs of {a.stop_time:g} s, FlexibleJointMrac, metrics from the "
          f"{'FMU (long steps)' if path == 'fmu' else '1 ms record'}")
    rate = a.runs / t_serial
    print(f"serial in-process: {rate:.2f} runs/s (target >= 50: {'met' if rate >= 50 else 'NOT met'}); "
          f"CPU time per run {c_serial / a.runs * 1e3:.1f} ms ({a.runs / c_serial:.1f} runs per CPU second); "
          f"FMU loop per run (mean) {loop * 1e3:.1f} ms; overhead per run "
          f"{(t_serial / a.runs - loop) * 1e3:.2f} ms (incl. the one extraction)")
    rates = {}
    from distributed import LocalCluster

    for workers in (1, 2):
        out = Path(tempfile.mkdtemp(prefix="sweep_timing_"))
        # the cluster is started first and not timed (a one-off cost per sweep, ~2 s here);
        # the FMU bytes are sent to the workers and extracted there within the timed part
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0", silence_logs=40)
        try:
            t0 = time.perf_counter()
            rows = sweep.sweep(s, out, scheduler=cluster.scheduler_address, progress=False, plots=False)
            elapsed = time.perf_counter() - t0
        finally:
            cluster.close()
            shutil.rmtree(out, ignore_errors=True)
        assert len(rows) == a.runs and all(r["status"] == "ok" for r in rows)
        loop_w = statistics.fmean(r["wall_s"] for r in rows)
        per_run = elapsed * workers / a.runs
        over = per_run - loop_w
        rates[workers] = a.runs / elapsed
        print(f"local cluster, {workers} worker(s): {rates[workers]:.2f} runs/s (elapsed {elapsed:.2f} s); FMU loop per run {loop_w * 1e3:.1f} ms; overhead per run {over * 1e3:.2f} ms "
              f"= {100 * over / loop_w:.1f} % of the FMU loop")
    ratio = rates[2] / rates[1]
    print(f"ratio 2 workers / 1 worker: {ratio:.2f} (target >= 1.8: {'met' if ratio >= 1.8 else 'NOT met'})")


if __name__ == "__main__":
    main()
