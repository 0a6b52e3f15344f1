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
Overhead per run = (elapsed x workers) / runs - mean FMU loop time.

Other sessions' work on the same cores shows in every figure: each line gives the CPU seconds of
the client process (which also runs the local cluster's scheduler and nannies) and of the worker
processes during the sweep, how many cores other processes kept busy meanwhile on average (the
machine's busy time from /proc/stat less this bench's own CPU time), and the 1-minute load
average before and after it. --repeat N
runs the 1- and 2-worker sweeps N times, alternately, and prints the ratio of each pair, the
median ratio, and the ratio of the median 2-worker and 1-worker rates over the lines during which
other processes kept at most --quiet cores busy (the figure an otherwise idle machine gives)."""

from __future__ import annotations

import argparse
import os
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
    ap.add_argument("--repeat", type=int, default=1, help="pairs of 1- and 2-worker sweeps (default 1)")
    ap.add_argument("--quiet", type=float, default=0.1,
                    help="with --repeat: also the ratio of the median rates of the lines during which "
                         "other processes kept at most this many cores busy (default 0.1)")
    a = ap.parse_args()
    s = sweep.load(spec(a.runs, a.stop_time), fmu_dir=a.fmu_dir)
    if a.record:  # every run through the 1 ms master (local cluster workers too: they get this code)
        runner._fast_path = lambda plan, values: False

    # in-process, serial: one extraction, then the runs back to back
    load0, b0 = _load(), _busy()
    c0, t0 = time.process_time(), time.perf_counter()
    serial = sweep.run_serial(s)
    t_serial, c_serial = time.perf_counter() - t0, time.process_time() - c0
    others = _cores(_others(b0, _busy(), c_serial, t_serial))
    loop = statistics.fmean(r["wall_s"] for r in serial)
    path = serial[0]["metrics_from"]
    print(f"{a.runs} runs of {a.stop_time:g} s, FlexibleJointMrac, metrics from the "
          f"{'FMU (long steps)' if path == 'fmu' else '1 ms record'}")
    rate = a.runs / t_serial
    print(f"serial in-process: {rate:.2f} runs/s (target >= 50: {'met' if rate >= 50 else 'NOT met'}); "
          f"CPU time per run {c_serial / a.runs * 1e3:.1f} ms ({a.runs / c_serial:.1f} runs per CPU second); "
          f"FMU loop per run (mean) {loop * 1e3:.1f} ms; overhead per run "
          f"{(t_serial / a.runs - loop) * 1e3:.2f} ms (incl. the one extraction); other processes: {others}; "
          f"load {load0} -> {_load()}")
    print(shipped(s))
    ratios, lines = [], []
    for rep in range(a.repeat):
        rates = {}
        for workers in (1, 2):
            rates[workers], others = cluster_line(s, a.runs, workers)
            lines.append((workers, rates[workers], others))
        ratios.append(rates[2] / rates[1])
        ratio = ratios[-1]
        print(f"ratio 2 workers / 1 worker: {ratio:.3f} (target >= 1.8: {'met' if ratio >= 1.8 else 'NOT met'})")
    if a.repeat > 1:
        med = statistics.median(ratios)
        print(f"median ratio of {a.repeat} pairs: {med:.3f} (target >= 1.8: {'met' if med >= 1.8 else 'NOT met'}); "
              f"each: {', '.join(f'{r:.2f}' for r in ratios)}")
        quiet = {w: [r for ww, r, o in lines if ww == w and o is not None and o <= a.quiet] for w in (1, 2)}
        if quiet[1] and quiet[2]:
            q1, q2 = statistics.median(quiet[1]), statistics.median(quiet[2])
            print(f"lines during which other processes kept <= {a.quiet:g} cores busy: 1 worker {q1:.2f} runs/s "
                  f"(median of {len(quiet[1])}), 2 workers {q2:.2f} runs/s (median of {len(quiet[2])}): ratio "
                  f"{q2 / q1:.3f} (target >= 1.8: {'met' if q2 / q1 >= 1.8 else 'NOT met'})")
        else:
            print(f"no 1-worker and 2-worker lines both with other processes <= {a.quiet:g} cores")


def shipped(s) -> str:
    """What a sweep sends: the task code once (shipping.TaskCode, pickled as the scheduler and
    the workers receive it) and, per task, the lookup function and the runs."""
    import functools
    import pickle

    from sweep import engine, shipping

    plan = engine.make_plan(s)
    code = shipping.TaskCode(functools.partial(runner.run_batch, plan), functools.partial(runner.warm, plan))
    runs = [(i, v, s.run_key(v)) for i, v in enumerate(s.runs[:25])]
    task = pickle.dumps((shipping.ByValue(shipping.run_registered), code.name, runs))
    return (f"shipped: the task code once per sweep, {len(pickle.dumps(code)) / 1e3:.1f} kB (plugin); "
            f"a task of {len(runs)} runs {len(task) / 1e3:.1f} kB")


def _load() -> str:
    return f"{os.getloadavg()[0]:.2f}"


def _busy() -> float | None:
    """CPU seconds the whole machine has been busy (all cores, every process) since boot, from
    /proc/stat (None elsewhere)."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    user, nice, system, _idle, _iowait, irq, softirq, steal = (v + [0] * 8)[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _others(busy0, busy1, ours: float, elapsed: float) -> float | None:
    """The cores other processes (other sessions) kept busy meanwhile, on average."""
    if busy0 is None or busy1 is None:
        return None
    return max(0.0, (busy1 - busy0 - ours) / elapsed)


def _cores(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.2f} cores"


def _cpu(procs) -> dict:
    out = {}
    for p in procs:
        try:
            t = p.cpu_times()
            out[p.pid] = t.user + t.system
        except Exception:  # noqa: BLE001 - a process gone
            pass
    return out


def cluster_line(s, runs: int, workers: int) -> float:
    """One sweep on a fresh local cluster of `workers` processes (as `scripts/sweep --workers N`
    starts it: one thread each, nannies); its rate in runs/s, printed with its figures."""
    import psutil

    from sweep import clusters

    out = Path(tempfile.mkdtemp(prefix="sweep_timing_"))
    # the cluster `scripts/sweep --workers N` starts, started first and not timed (a one-off
    # cost per sweep, ~2 s here); the FMU bytes and the task code are sent to the workers
    # within the timed part
    cluster = clusters.local_cluster(workers)
    me = psutil.Process()
    kids = [p for p in me.children(recursive=True) if "resource_tracker" not in " ".join(p.cmdline())]
    load0 = _load()
    try:
        c0, b0 = _cpu([me, *kids]), _busy()
        t0 = time.perf_counter()
        rows = sweep.sweep(s, out, scheduler=cluster.scheduler_address, progress=False, plots=False)
        elapsed = time.perf_counter() - t0
        c1, b1 = _cpu([me, *kids]), _busy()
    finally:
        cluster.close()
        shutil.rmtree(out, ignore_errors=True)
    assert len(rows) == runs and all(r["status"] == "ok" for r in rows)
    loop_w = statistics.fmean(r["wall_s"] for r in rows)
    over = elapsed * workers / runs - loop_w
    rate = runs / elapsed
    client = c1.get(me.pid, 0) - c0.get(me.pid, 0)
    worker_cpu = sum(c1[k] - c0.get(k, 0) for k in c1 if k != me.pid)
    others = _others(b0, b1, client + worker_cpu, elapsed)
    print(f"local cluster, {workers} worker(s): {rate:.2f} runs/s (elapsed {elapsed:.2f} s); FMU loop per run "
          f"{loop_w * 1e3:.1f} ms; overhead per run {over * 1e3:.2f} ms = {100 * over / loop_w:.1f} % of the "
          f"FMU loop; CPU s: client+scheduler {client:.2f}, workers {worker_cpu:.2f}; other processes: "
          f"{_cores(others)}; load {load0} -> {_load()}")
    return rate, others

if __name__ == "__main__":
    main()
