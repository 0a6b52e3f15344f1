"""Client side: turn a spec into Dask tasks, collect rows as they finish, resume, report."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import datetime
import functools
import hashlib
import subprocess
import sys
import time
from pathlib import Path

from . import clusters, manifest, report, runner, shipping
from .spec import Spec, load
from .store import Store


class SweepInterrupted(KeyboardInterrupt):
    pass


#: runs per Dask task at most: a 30 s run is ~10 ms with the FMU's own metrics, so a task of 32
#: keeps the scheduler's and the transfer's per-task cost small next to the runs
MAX_BATCH = 32
#: default chunking ("guided"), with two or more worker threads: each task takes
#: 1 / (GUIDED x worker threads) of the runs left, at most MAX_BATCH, at least MIN_GUIDED, so the
#: tasks shrink towards the end of the sweep: the workers finish together instead of one idling
#: through another's last long task, with few tasks (each costs the client, the scheduler and
#: the worker a few ms of CPU, taken from the runs on a machine whose cores run workers). One
#: thread: tasks of MAX_BATCH (nothing to balance)
GUIDED = 2
MIN_GUIDED = 2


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
    fmu_metrics, period, mis = (), (), ()
    if len(refs) == 1 and all(n in spec.variables for n in runner.FMU_METRICS):
        fmu_metrics = tuple(spec.variables[n].value_reference for n in runner.FMU_METRICS)
        cp, ms = spec.variables.get("controlPeriod"), spec.variables.get("maxInternalStep")
        if cp is not None and cp.start is not None:
            period = (cp.value_reference, float(cp.start))
        if ms is not None and ms.start is not None:
            mis = (ms.value_reference, float(ms.start))
    return runner.Plan(spec.model, tuple(refs), spec.stop_time, spec.step, spec.late_from,
                       spec.time_limit, spec.diverged_above, tuple(spec.trajectory), fixed, swept,
                       fmu_metrics, period, mis)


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


def _batches(todo: list, threads: int, size: int | None = None) -> list[list]:
    """The pending runs in tasks, in run order: `size` runs each (--batch), or guided (GUIDED)."""
    out, i = [], 0
    while i < len(todo):
        if size:
            n = size
        elif threads <= 1:
            n = MAX_BATCH
        else:
            n = max(MIN_GUIDED, min(MAX_BATCH, (len(todo) - i) // (GUIDED * threads)))
        out.append(todo[i:i + n])
        i += n
    return out


def sweep(spec_source, out_dir, scheduler: str | None = None, workers: int | None = None,
          batch: int | None = None, progress: bool = True, plots: bool = True,
          fmu_dir=None, slurm: clusters.Slurm | None = None) -> list[dict]:
    """Run a sweep into out_dir (resuming what is there) and return all its rows.

    scheduler: address of an existing Dask scheduler (tcp://HOST:PORT); slurm: Dask workers as
    SLURM jobs (clusters.Slurm); neither: a local cluster of `workers` worker processes (default:
    the number of cores), one thread each. Raises ClusterFailure (after writing every finished
    run) when the cluster, not a run, stops the sweep; SweepInterrupted on Ctrl-C / SIGTERM."""
    spec = spec_source if isinstance(spec_source, Spec) else load(spec_source, fmu_dir=fmu_dir)
    # provenance (git describe, the pinned packages' versions) in a thread, while the client
    # connects and the workers start: neither delays the first task
    with concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="sweep-provenance") as pool:
        commit = pool.submit(project_commit)
        packages = pool.submit(manifest.pinned_versions)
        return _sweep(spec, Path(out_dir), scheduler, workers, batch, progress, plots, slurm,
                      commit, packages)


def _sweep(spec, out, scheduler, workers, batch, progress, plots, slurm, commit_f, packages_f):
    store = Store(out)
    todo = pending_runs(spec, store)
    commit = _Lazy(commit_f)
    total = len(spec.runs)
    plan = make_plan(spec)
    changed = manifest.other_fmus(out, plan)
    if changed and todo:
        print(f"WARNING: {', '.join(changed)}.fmu differ from the FMUs of the runs already in {out} "
              f"(provenance.json); the folder will hold runs of both builds", file=sys.stderr)
    manifest.write_spec(spec, out)
    started = datetime.datetime.now(datetime.timezone.utc)
    before = len(store.rows)
    where = clusters.describe(scheduler, workers, slurm)
    versions = None
    try:
        if todo:
            versions = _distribute(spec, plan, store, todo, commit, scheduler, workers, batch,
                                   progress, slurm, out)
    finally:
        store.close(complete=len(store.rows) == total)
        manifest.record(out, plan, str(commit), where, len(store.rows) - before, versions, started,
                        packages_f.result())
    rows = [store.rows[i] for i in sorted(store.rows)]
    if plots:
        report.write(spec, rows, out)
    return rows


def _distribute(spec, plan, store, todo, commit, scheduler, workers, batch, progress, slurm, out):
    """Submit the pending runs, collect their rows; the scheduler's and workers' package
    versions (for provenance.json)."""
    from distributed import as_completed

    if slurm is not None and slurm.log_directory is None:
        slurm = dataclasses.replace(slurm, log_directory=str(out / "slurm"))
    # the task code is pickled (~20 ms) in a thread while the client connects and sends the FMUs
    shipping.register_by_value()
    pickler = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="sweep-pickle")
    code_f = pickler.submit(shipping.TaskCode, functools.partial(runner.run_batch, plan),
                            functools.partial(runner.warm, plan))
    pickler.shutdown(wait=False)
    client, cluster = clusters.connect(scheduler, workers, slurm)
    bar = _Progress(len(spec.runs), len(spec.runs) - len(todo), enabled=progress)
    futures = []
    versions = None
    try:
        # the FMU files and the task code travel from here, once per sweep (sweep/shipping.py):
        # the scheduler and the workers need the pinned packages only
        try:
            client.register_plugin(shipping.FmuFiles({r.sha256: Path(r.path).read_bytes()
                                                      for r in plan.fmus}))
        except Exception as e:  # noqa: BLE001 - a worker that cannot take the files
            raise clusters.ClusterFailure(
                f"a worker could not take the FMU files ({type(e).__name__}: {e})",
                "the workers must be able to write their local directory (dask worker "
                "--local-directory)") from None
        code = code_f.result()
        try:  # never raises on a worker: one that cannot rebuild the code says so in its first task
            client.register_plugin(code)
        except Exception as e:  # noqa: BLE001
            raise clusters.ClusterFailure(f"a worker could not take the sweep's task code "
                                          f"({type(e).__name__}: {e})", clusters.PACKAGES_REMEDY) from None
        task = shipping.ByValue(shipping.run_registered)  # a few hundred bytes per task
        threads = (slurm.jobs if slurm else 0) or max(
            1, sum(w.get("nthreads", 1) for w in client.scheduler_info().get("workers", {}).values())
            or (workers or 1))
        tag = hashlib.sha256(repr((spec.model, spec.run_key({}))).encode()).hexdigest()[:10]
        batches = _batches(todo, threads, batch)
        # one message to the scheduler for all the tasks, highest priority first (run order)
        futures = client.map(task, [code.name] * len(batches), batches, pure=False, retries=0,
                             key=[f"sweep-{tag}-{b[0][0]}-{b[-1][0]}" for b in batches])
        by_future = {f.key: b for f, b in zip(futures, batches)}
        ac = as_completed(futures)
        while not ac.is_empty():
            if not ac.has_ready():
                time.sleep(0.02)
                bar.idle(client)
                continue
            for fut in ac.next_batch(block=False):
                try:
                    res = fut.result()
                except Exception as e:  # noqa: BLE001 - classified: the cluster's, or the run's
                    failure = clusters.failure_of_exception(e, scheduler)
                    if failure is not None:
                        raise failure from None
                    res = [_lost_row(i, v, k, e) for i, v, k in by_future[fut.key]]
                if isinstance(res, dict):
                    raise clusters.failure_of_result(res)
                for r in res:
                    r["commit"] = str(commit)
                bar.steps(store.add_many(res))
                fut.release()
        bar.close()
        versions = _versions(client)
    except KeyboardInterrupt:
        bar.close()
        print(f"\ninterrupted: {len(store.rows)} of {len(spec.runs)} runs are in {store.dir}; "
              f"rerun the same command to resume", file=sys.stderr)
        _cancel(futures)
        clusters.close(client, cluster)
        raise SweepInterrupted() from None
    except Exception:  # ClusterFailure, or anything unforeseen: the jobs are released either way
        bar.close()
        _cancel(futures)
        clusters.close(client, cluster)
        raise
    clusters.close(client, cluster)
    return versions


class _Lazy:
    """str() of a concurrent future's result, waited for at the first use."""

    def __init__(self, future):
        self.future = future

    def __str__(self):
        return self.future.result()


def _cancel(futures):
    for f in futures:
        try:
            f.cancel()
        except Exception:  # noqa: BLE001 - the scheduler may be gone
            pass


def _versions(client) -> dict | None:
    """Package versions of the scheduler and each worker, as Dask reports them."""
    try:
        v = client.get_versions(check=False)
    except Exception:  # noqa: BLE001 - provenance is best effort once the runs are in
        return None
    return {"scheduler": v.get("scheduler"), "workers": v.get("workers")}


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

    def steps(self, rows: list[dict]):
        self.done += len(rows)
        self.bad += sum(r.get("status") != "ok" for r in rows)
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

    def idle(self, client):
        """Nothing finished lately: say so when the cluster has no worker (SLURM jobs queued)."""
        if not self.enabled or time.monotonic() - self._last < 2.0:
            return
        try:
            n = len(client.scheduler_info().get("workers", {}))
        except Exception:  # noqa: BLE001
            return
        if n == 0:
            self._last = time.monotonic()
            sys.stderr.write(f"\r{self.done}/{self.total}: waiting for workers to connect ")
            sys.stderr.flush()

    def close(self):
        if self.enabled:
            self._draw(force=True)
            sys.stderr.write("\n")
