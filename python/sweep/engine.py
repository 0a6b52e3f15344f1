"""Client side: turn a spec into Dask tasks, collect rows as they finish, resume, report."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from . import report, runner
from .spec import Spec, load
from .store import Store


class SweepInterrupted(KeyboardInterrupt):
    pass


def project_commit() -> str:
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=12"],
                             capture_output=True, text=True, timeout=10)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def make_plan(spec: Spec, send_bytes: bool = False) -> runner.Plan:
    import fmpy

    refs = []
    order = list(spec.fmus)
    for ident in order:
        path = spec.fmus[ident]
        data = path.read_bytes()
        md = fmpy.read_model_description(str(path))
        refs.append(runner.FmuRef(ident, md.guid, hashlib.sha256(data).hexdigest(), str(path.resolve()),
                                  data if send_bytes else None))
    fixed = tuple((spec.variables[n].fmu, spec.variables[n].type, spec.variables[n].value_reference, v)
                  for n, v in spec.fixed.items())
    swept = tuple((n, (spec.variables[n].fmu, spec.variables[n].type, spec.variables[n].value_reference))
                  for n in spec.swept)
    return runner.Plan(spec.model, tuple(refs), spec.stop_time, spec.step, spec.late_from,
                       spec.time_limit, spec.diverged_above, tuple(spec.trajectory), fixed, swept)


def pending_runs(spec: Spec, store: Store) -> list[tuple]:
    """(index, values, key) of the runs not yet in the store; refuses a directory that holds
    results of another spec (same index, different run key)."""
    done = store.done_keys()
    todo = []
    for i, values in enumerate(spec.runs):
        key = spec.run_key(values)
        if i in done:
            if done[i] != key:
                raise ValueError(f"{store.dir} holds results of a different spec (run {i} differs); "
                                 f"use another --out directory")
            continue
        todo.append((i, values, key))
    extra = sorted(set(done) - set(range(len(spec.runs))))
    if extra:
        raise ValueError(f"{store.dir} holds runs beyond this spec's {len(spec.runs)} (e.g. {extra[0]}); "
                         f"use another --out directory")
    return todo


def run_serial(spec: Spec) -> list[dict]:
    """Every run in this process, in order (the reference the distributed result must equal)."""
    plan = make_plan(spec)
    rows = runner.run_batch(plan, [(i, v, spec.run_key(v)) for i, v in enumerate(spec.runs)])
    return rows


def _batches(todo: list, size: int) -> list[list]:
    return [todo[i:i + size] for i in range(0, len(todo), size)]


def sweep(spec_source, out_dir, scheduler: str | None = None, workers: int | None = None,
          batch: int | None = None, progress: bool = True, plots: bool = True,
          fmu_dir=None) -> list[dict]:
    """Run a sweep into out_dir (resuming what is there) and return all its rows.

    scheduler: address of an existing Dask scheduler (tcp://HOST:PORT); None starts a local
    cluster of `workers` worker processes (default: the number of cores), one thread each."""
    spec = spec_source if isinstance(spec_source, Spec) else load(spec_source, fmu_dir=fmu_dir)
    out = Path(out_dir)
    store = Store(out)
    todo = pending_runs(spec, store)
    commit = project_commit()
    total = len(spec.runs)
    if todo:
        _distribute(spec, store, todo, commit, scheduler, workers, batch, progress)
    store.close(complete=len(store.rows) == total)
    rows = [store.rows[i] for i in sorted(store.rows)]
    if plots:
        report.write(spec, rows, out)
    return rows


def _distribute(spec, store, todo, commit, scheduler, workers, batch, progress):
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        n = workers or os.cpu_count() or 1
        # Ctrl-C in a terminal reaches the whole process group: the worker processes start with
        # SIGINT ignored (Python keeps an ignored SIGINT), so only this client handles it
        main = threading.current_thread() is threading.main_thread()
        old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address="127.0.0.1:0", silence_logs=40)
        finally:
            if main:
                signal.signal(signal.SIGINT, old)
        client = Client(cluster)
    bar = _Progress(len(spec.runs), len(spec.runs) - len(todo), enabled=progress)
    futures = []
    try:
        shared_disk = scheduler is None
        plan = make_plan(spec)
        blobs = None
        if not shared_disk:
            # a remote worker may not see our files: send the FMU bytes once to every worker
            blobs = client.scatter({r.sha256: make_plan(spec, send_bytes=True).fmus[k].data
                                    for k, r in enumerate(plan.fmus)}, broadcast=True, hash=False)
            blobs = dict(blobs)
        n_workers = max(1, len(client.scheduler_info().get("workers", {})) or (workers or 1))
        size = batch or max(1, min(8, len(todo) // (8 * n_workers)))
        tag = hashlib.sha256(repr((spec.model, spec.run_key({}))).encode()).hexdigest()[:10]
        for b in _batches(todo, size):
            key = f"sweep-{tag}-{b[0][0]}-{b[-1][0]}"
            futures.append(client.submit(runner.run_batch, plan, b, blobs, key=key, pure=False,
                                         retries=0))
        by_future = {f.key: b for f, b in zip(futures, _batches(todo, size))}
        for fut in as_completed(futures):
            try:
                rows = fut.result()
            except Exception as e:  # the task itself was lost (KilledWorker …): rows say so
                rows = [_lost_row(i, v, k, e) for i, v, k in by_future[fut.key]]
            for r in rows:
                r["commit"] = commit
                if store.add(r):
                    bar.step(r)
            fut.release()
    except KeyboardInterrupt:
        bar.close()
        print(f"\ninterrupted: {len(store.rows)} of {len(spec.runs)} runs are in {store.dir}; "
              f"rerun the same command to resume", file=sys.stderr)
        for f in futures:
            f.cancel()
        store.close(complete=False)
        _shutdown(client, cluster)
        raise SweepInterrupted() from None
    bar.close()
    _shutdown(client, cluster)


def _shutdown(client, cluster):
    try:
        client.close(timeout=10)
    except Exception:
        pass
    if cluster is not None:
        try:
            cluster.close(timeout=10)
        except Exception:
            pass


def _lost_row(i, values, key, e) -> dict:
    import math

    row = {"run": i, "run_key": key, **values}
    row.update(rms=math.nan, rms_late=math.nan, peak_u=math.nan, chatter=math.nan,
               max_abs_err=math.nan, diverged=True, status="error",
               message=f"task lost: {type(e).__name__}: {e}", wall_s=math.nan, samples=0,
               guid="", worker_pid=-1)
    return row


class _Progress:
    """A one-line progress bar on stderr: runs done, rate, estimated time left, failures."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.total, self.done, self.enabled = total, done, enabled
        self.start_done = done
        self.t0 = time.monotonic()
        self.bad = 0
        self._last = 0.0
        self._draw(force=True)

    def step(self, row: dict):
        self.done += 1
        self.bad += row.get("status") != "ok"
        self._draw()

    def _draw(self, force=False):
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < 0.2 and self.done < self.total:
            return
        self._last = now
        frac = self.done / self.total if self.total else 1.0
        rate = (self.done - self.start_done) / max(now - self.t0, 1e-9)
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 30
        fill = int(width * frac)
        sys.stderr.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} "
                         f"{rate:6.1f} runs/s, {left:6.0f} s left, {self.bad} not ok ")
        sys.stderr.flush()

    def close(self):
        if self.enabled:
            self._draw(force=True)
            sys.stderr.write("\n")
