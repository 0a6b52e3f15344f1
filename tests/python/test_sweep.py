"""The sweep command (python/sweep, scripts/sweep): spec validation, metrics, divergence rows,
resume after SIGINT, the result folder's provenance, and real stock Dask clusters on loopback
(docs/sweeps.md's commands): one that loses a worker mid-sweep, a worker that cannot load the FMU,
a scheduler unreachable or gone.

Short runs (2-3 s simulated) keep this file to well under a minute; every server binds to
127.0.0.1 and is stopped in a finally block."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from conftest import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "python"))
import sweep  # noqa: E402
from sweep import metrics  # noqa: E402
from sweep.fmu_vars import Var, coerce  # noqa: E402

VENV_BIN = Path(sys.executable).parent
ENV = {**os.environ, "PYTHONPATH": str(REPO_ROOT / "python")}
METRIC_COLS = ("rms", "rms_late", "peak_u", "chatter", "max_abs_err")


@pytest.fixture(scope="module")
def closed_loop(require_fmu):
    return require_fmu("FlexibleJointMrac")


def spec_dict(**kw):
    d = {"model": "FlexibleJointMrac", "stop_time": 2.0, "late_from": 1.0,
         "fixed": {"x0[1]": 0.0, "x0[3]": 0.0}}
    d.update(kw)
    return d


def write_spec(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# ------------------------------------------------------------------ spec validation


@pytest.mark.parametrize("bad, field", [
    ({"grid": {"kk": [1.0]}}, "grid.kk"),
    ({"grid": {"k": []}}, "grid.k"),
    ({"grid": {"adaptive": [1.5]}}, "grid.adaptive[0]"),
    ({"grid": {"k": ["soft"]}}, "grid.k[0]"),
    ({"grid": {"fuzzyModel": [3]}}, "grid.fuzzyModel[0]"),
    ({"grid": {"fuzzyModel": ["TSK"]}}, "grid.fuzzyModel[0]"),
    ({"grid": {"x[1]": [0.1]}}, 'grid."x[1]"'),  # an output
    ({"fixed": {"k": 30.0}, "grid": {"k": [20.0]}}, "grid.k"),
    ({"random": {"samples": 3, "seed": 1, "k": {"uniform": [40.0, 20.0]}}}, "random.k.uniform"),
    ({"random": {"samples": 3, "k": {"uniform": [20.0, 40.0]}}}, "random.seed"),
    ({"random": {"samples": 0, "seed": 1, "k": {"normal": [30.0, 1.0]}}}, "random.samples"),
    ({"random": {"samples": 3, "seed": 1, "adaptive": {"uniform": [0.0, 1.0]}}}, "random.adaptive"),
    ({"stop_time": -1.0}, "stop_time"),
    ({"colour": "red"}, "colour"),
    ({"fixed": {"lateFrom": 1.0}}, "fixed.lateFrom"),  # the sweep sets it from late_from
])
def test_spec_error_names_the_field(closed_loop, bad, field):
    with pytest.raises(sweep.SpecError) as e:
        sweep.load(spec_dict(**bad), fmu_dir=closed_loop.parent)
    assert str(e.value).startswith(field + ":"), str(e.value)


def test_declared_range_is_enforced():
    """min/max from the model description (the variable's or its declared type's) refuse values."""
    v = Var("k", "Real", "parameter", "tunable", 1, 31.0, min=0.0, max=100.0)
    assert coerce(v, 50, "grid.k[0]") == 50.0
    with pytest.raises(ValueError, match=r"^grid.k\[1\]: k = -1.0 is below its declared min 0"):
        coerce(v, -1.0, "grid.k[1]")
    with pytest.raises(ValueError, match="above its declared max 100"):
        coerce(v, 101.0, "grid.k[2]")


def test_declared_ranges_of_the_fmu_are_used(closed_loop):
    """Any variable of the built FMU that declares a min is refused below it (none yet: skip)."""
    md_vars = sweep.load(spec_dict(), fmu_dir=closed_loop.parent).variables
    ranged = [v for v in md_vars.values() if v.min is not None and v.type == "Real"
              and v.causality == "parameter" and "." not in v.name]
    if not ranged:
        pytest.skip("no parameter of this FMU build declares a min")
    v = ranged[0]
    with pytest.raises(sweep.SpecError, match=rf"grid\.\"?{v.name}"):
        sweep.load(spec_dict(grid={v.name: [v.min - 1.0]}), fmu_dir=closed_loop.parent)


def test_expansion_grid_times_samples_is_reproducible(closed_loop):
    d = spec_dict(grid={"k": [20.0, 40.0], "adaptive": [True, False]},
                  random={"samples": 5, "seed": 7, "Mamp": {"uniform": [0.0, 0.2]},
                          "M0": {"uniform_rel": 0.2}})
    a = sweep.load(d, fmu_dir=closed_loop.parent)
    b = sweep.load(d, fmu_dir=closed_loop.parent)
    assert len(a.runs) == 2 * 2 * 5
    assert a.runs == b.runs
    m0 = [r["M0"] for r in a.runs]
    assert all(0.8 * 0.2687 <= x <= 1.2 * 0.2687 for x in m0)
    # each grid point sees the same 5 samples
    assert [r["Mamp"] for r in a.runs[:5]] == [r["Mamp"] for r in a.runs[5:10]]


@pytest.mark.parametrize("study", sorted(p.name for p in (REPO_ROOT / "studies").glob("*.toml")))
def test_shipped_studies_validate(closed_loop, study):
    """Every spec in studies/ loads against the built FMUs; the sensor-noise study may only be
    refused for naming sensor-model parameters this FMU build does not have yet."""
    try:
        spec = sweep.load(REPO_ROOT / "studies" / study, fmu_dir=closed_loop.parent)
    except sweep.SpecError as e:
        assert study == "monte_carlo_plants.toml", str(e)
        assert "unknown variable" in str(e) and any(
            n in str(e) for n in ("linkEncoderCounts", "motorEncoderCounts", "velocityNoise", "noiseSeed")), str(e)
        pytest.skip(f"this FMU build has no sensor model: {e}")
    assert len(spec.runs) >= 12  # every shipped spec is a study, not a single run


# ------------------------------------------------------------------ metrics


def test_metrics_against_hand_values():
    t = np.arange(11) * 1.0
    x1 = np.array([0.0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]) * 0.1
    qd = np.zeros(11)
    u = np.array([0.0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0])
    m = metrics.compute(t, x1, qd, u, late_from=5.0, diverged_above=math.pi, completed=True)
    assert m["rms"] == pytest.approx(math.sqrt(sum((0.1 * i) ** 2 for i in range(11)) / 11), rel=1e-15)
    assert m["rms_late"] == pytest.approx(math.sqrt(sum((0.1 * i) ** 2 for i in range(5, 11)) / 6), rel=1e-15)
    assert m["peak_u"] == 1.0
    assert m["chatter"] == pytest.approx(1.0)  # diffs are +-1 alternating, mean 0
    assert m["diverged"] is False
    assert metrics.compute(t, x1 * 40, qd, u, late_from=5.0, diverged_above=math.pi,
                           completed=True)["diverged"] is True


def test_diverging_run_is_a_row_and_the_sweep_completes(closed_loop, tmp_path):
    """omega0 = 1 (the paper's Eq. 39) with the link-encoder ESO (estimator 1) diverges within 3 s
    from rest at pi/6; omega0 = 20 does not. (The default estimator 3 keeps even omega0 = 1 bounded.)"""
    d = spec_dict(stop_time=3.0, fixed={"estimator": 1}, grid={"omega0": [1.0, 20.0]})
    rows = sweep.sweep(sweep.load(d, fmu_dir=closed_loop.parent), tmp_path / "div", workers=1,
                       progress=False)
    assert [r["run"] for r in rows] == [0, 1]
    by = {r["omega0"]: r for r in rows}
    assert by[1.0]["diverged"] is True and by[1.0]["max_abs_err"] > math.pi
    assert by[20.0]["diverged"] is False and by[20.0]["status"] == "ok"
    assert (tmp_path / "div" / "summary.md").read_text().count("| omega0=") == 2


def test_run_over_its_time_limit_is_a_timeout_row(closed_loop, tmp_path):
    """A run made slow on purpose (maxInternalStep = 1e-6: 1,000 internal steps per 1 ms) and
    a 0.05 s limit: a `timeout` row (diverged, metrics of what was recorded); the next run is fine."""
    d = spec_dict(stop_time=3.0, time_limit=0.05, grid={"maxInternalStep": [1e-6, 5e-4]})
    rows = sweep.sweep(sweep.load(d, fmu_dir=closed_loop.parent), tmp_path / "slow", workers=1,
                       progress=False, plots=False)
    slow, fine = rows
    assert slow["status"] == "timeout" and "time limit" in slow["message"]
    assert slow["diverged"] is True and 1 < slow["samples"] < 3001
    assert fine["status"] == "ok" and fine["samples"] == 3001


def test_two_fmu_loop_equals_closed_loop_fmu(closed_loop, require_fmu):
    require_fmu("TsFuzzyMrac")
    require_fmu("FlexibleJoint")
    g = {"adaptive": [True, False]}
    a = sweep.run_serial(sweep.load(spec_dict(grid=g), fmu_dir=closed_loop.parent))
    b = sweep.run_serial(sweep.load(spec_dict(grid=g, model="TsFuzzyMrac+FlexibleJoint"),
                                    fmu_dir=closed_loop.parent))
    for ra, rb in zip(a, b):
        assert rb["status"] == "ok"
        for c in METRIC_COLS:
            assert abs(ra[c] - rb[c]) <= 1e-9, (c, ra[c], rb[c])


def test_task_code_ships_once_and_tasks_are_small(closed_loop):
    """The ~50 kB of task code travels in a worker plugin (once per sweep); a task is the
    lookup function plus its runs; a process without the plugin's code answers with a failure
    (the client stops the sweep on it), with the code it runs the batch like run_serial."""
    import functools
    import pickle

    from sweep import engine, runner, shipping

    assert shipping.STATE == runner._STATE
    spec = sweep.load(spec_dict(stop_time=0.5, late_from=0.25, grid={"k": [20.0, 30.0]}),
                      fmu_dir=closed_loop.parent)
    code = shipping.TaskCode(functools.partial(runner.run_batch, engine.make_plan(spec)))
    task = shipping.ByValue(shipping.run_registered)
    runs = [(i, v, spec.run_key(v)) for i, v in enumerate(spec.runs)]
    assert len(code.blob) > 20_000 and len(pickle.dumps(task)) < 2_000
    missing = pickle.loads(pickle.dumps(task))(code.name, runs)
    assert missing["failure"] == "code" and missing["fmu"] is None
    again = pickle.loads(pickle.dumps(code))  # as a worker gets it
    again.setup(worker=None)
    try:
        rows = pickle.loads(pickle.dumps(task))(code.name, runs)
    finally:
        again.teardown(worker=None)
    for r, s in zip(rows, sweep.run_serial(spec)):
        assert r["run"] == s["run"] and r["rms"] == s["rms"] and r["status"] == "ok"


# ------------------------------------------------------------------ processes

SWEEP_40 = """\
title = "test: 40 runs"
model = "FlexibleJointMrac"
stop_time = 2.0
step = 1e-4          # 20,000 calls per run: long enough to kill a worker mid-sweep
late_from = 1.0
[fixed]
"x0[1]" = 0.0
"x0[3]" = 0.0
[grid]
adaptive = [true, false]
[random]
samples = 20
seed = 3
k = { uniform = [20.0, 45.0] }
Mamp = { uniform = [0.0, 0.25] }
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _journal_rows(out: Path) -> int:
    j = out / "results.journal.jsonl"
    return j.read_text().count("\n") if j.is_file() else 0


def _journal_pids(out: Path) -> set:
    j = out / "results.journal.jsonl"
    if not j.is_file():
        return set()
    pids = set()
    for line in j.read_text().splitlines():
        try:
            pids.add(json.loads(line)["worker_pid"])
        except (ValueError, KeyError):
            pass  # a line being written
    return pids


def _wait(cond, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _stop(p: subprocess.Popen):
    if p.poll() is None:
        p.terminate()
        try:
            p.wait(10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(10)


def _check_against_serial(spec, rows):
    assert sorted(r["run"] for r in rows) == list(range(len(spec.runs))), "every run exactly once"
    serial = sweep.run_serial(spec)
    for r, s in zip(sorted(rows, key=lambda r: r["run"]), serial):
        assert r["run_key"] == s["run_key"]
        assert r["status"] == s["status"] == "ok", r["message"]
        assert r["diverged"] == s["diverged"]
        for c in METRIC_COLS:
            assert abs(r[c] - s[c]) <= 1e-12, (r["run"], c, r[c], s[c])


#: the documented cluster commands (docs/sweeps.md, "Workers and FMUs"), PORT filled in; the
#: scheduler and the workers get no PYTHONPATH and run in a folder outside the repository
SCHEDULER_CMD = "dask scheduler --host 127.0.0.1 --port {port} --no-dashboard"
WORKER_CMD = "dask worker tcp://127.0.0.1:{port} --nthreads 1 --host 127.0.0.1 --no-dashboard"
#: the environment of a stock scheduler/worker: the venv's bin on PATH (as `source .venv/bin/activate`
#: gives), nothing of this repository on PYTHONPATH
STOCK_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
STOCK_ENV["PATH"] = f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}"


def _documented(cmd: str, port: int) -> list[str]:
    return cmd.format(port=port).split()


def test_docs_show_the_tested_cluster_commands():
    doc = (REPO_ROOT / "docs" / "sweeps.md").read_text()
    for cmd in (SCHEDULER_CMD, WORKER_CMD):
        assert cmd.format(port=8786) in doc, cmd
    assert "PYTHONPATH=" not in doc  # no step puts anything of this repository on a path


class StockCluster:
    """`dask scheduler` and n `dask worker`s as the docs start them, in a folder of their own."""

    def __init__(self, tmp: Path, n: int, worker_env: dict | None = None):
        self.port = _free_port()
        self.addr = f"tcp://127.0.0.1:{self.port}"
        self.cwd = tmp / "elsewhere"
        self.cwd.mkdir(exist_ok=True)
        self.procs = []
        self.scheduler = self._start(SCHEDULER_CMD, STOCK_ENV)
        self.workers = [self._start(WORKER_CMD, worker_env or STOCK_ENV) for _ in range(n)]

    def _start(self, cmd, env):
        log = open(self.cwd / f"{len(self.procs)}.log", "w")
        p = subprocess.Popen(_documented(cmd, self.port), env=env, cwd=self.cwd, stdout=log,
                             stderr=subprocess.STDOUT)
        self.procs.append(p)
        return p

    def wait_for_workers(self, n: int, timeout: float = 60):
        """Until n workers are registered with the scheduler (the client sizes its tasks by the
        worker threads it sees)."""
        from distributed import Client

        with Client(self.addr, timeout="30s") as c:
            c.wait_for_workers(n, timeout=timeout)

    def add_worker(self, env=None):
        self.workers.append(self._start(WORKER_CMD, env or STOCK_ENV))
        return self.workers[-1]

    def stop(self):
        for p in reversed(self.procs):
            _stop(p)


def _scripts_sweep(spec_path: Path, out: Path, addr: str, fmu_dir: Path, *extra) -> list[str]:
    """The documented client command, `scripts/sweep SPEC --scheduler ADDRESS`."""
    return ["bash", str(REPO_ROOT / "scripts" / "sweep"), str(spec_path), "--out", str(out),
            "--scheduler", addr, "--fmu-dir", str(fmu_dir), "--no-progress", "--no-plots", *extra]


def _children(p: subprocess.Popen) -> list[int]:
    import psutil

    try:
        return [c.pid for c in psutil.Process(p.pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


@pytest.mark.parametrize("tasks", [["--batch", "1"], []], ids=["one-run-tasks", "guided-chunks"])
def test_cluster_loses_a_worker_and_every_run_is_done_once(closed_loop, tmp_path, tasks):
    """Stock scheduler + two stock workers (each a nanny and its worker process), no PYTHONPATH,
    another working directory: the 40 runs are all correct although one worker process is
    SIGKILLed mid-sweep (its nanny starts a new one, which gets the FMU and the task code from
    the plugins), with tasks of one run each and with the default chunking (tasks of 10, 7, 5 …
    runs: a killed task's runs are all redone elsewhere, and each is kept once)."""
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    spec = sweep.load(spec_path, fmu_dir=closed_loop.parent)
    assert len(spec.runs) == 40
    cluster = StockCluster(tmp_path, 2)
    try:
        cluster.wait_for_workers(2)
        out = tmp_path / "out"
        cli = subprocess.Popen(_scripts_sweep(spec_path, out, cluster.addr, closed_loop.parent, *tasks),
                               env=STOCK_ENV, cwd=cluster.cwd, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        cluster.procs.append(cli)

        def both_delivered():
            pids = _journal_pids(out)
            return _journal_rows(out) >= 4 and all(set(_children(w)) & pids for w in cluster.workers)

        # kill only once both workers have delivered runs (so both took part) and most remain
        _wait(both_delivered, 120, "finished runs from both workers")
        victim = sorted(set(_children(cluster.workers[0])) & _journal_pids(out))[0]
        os.kill(victim, signal.SIGKILL)  # the worker is lost with whatever it was running
        done_at_kill = _journal_rows(out)
        stdout, stderr = cli.communicate(timeout=240)
        assert cli.returncode == 0, stderr
        assert done_at_kill < 40, "the worker was killed only after the sweep had finished"
        rows = pq.read_table(out / "results.parquet").to_pylist()
        assert not (out / "results.journal.jsonl").exists()
        pids = {r["worker_pid"] for r in rows}
        assert victim in pids and len(pids) >= 2, "both workers ran something"
        _check_against_serial(spec, rows)
    finally:
        cluster.stop()


BLOCK_MODULE = """\
import sys
class _Block:  # a worker environment without {name}
    def find_spec(self, name, path=None, target=None):
        if name == "{name}" or name.startswith("{name}."):
            raise ImportError(f"No module named {{name!r}}")
sys.meta_path.insert(0, _Block())
"""
BLOCK_FMPY = BLOCK_MODULE.format(name="fmpy")
BLOCK_FMU_BINARY = """\
import ctypes
_init = ctypes.CDLL.__init__
def _refuse(self, name, *a, **k):  # a worker that cannot load the FMU's binary
    if name and "binaries" in str(name):
        raise OSError(f"{name}: wrong ELF class: ELFCLASS32")
    _init(self, name, *a, **k)
ctypes.CDLL.__init__ = _refuse
"""


@pytest.mark.parametrize("fault, message, resume", [
    (BLOCK_FMPY, "cannot import what the task needs to load FlexibleJointMrac.fmu: ImportError: No module named 'fmpy'", True),
    (BLOCK_FMU_BINARY, "cannot load FlexibleJointMrac.fmu: Exception: Failed to load shared library", False),
    # the task code (shipped once, shipping.TaskCode) imports numpy as it is rebuilt
    (BLOCK_MODULE.format(name="numpy"), "cannot load the sweep's task code: ImportError: No module named 'numpy'", False),
], ids=["no-fmpy", "fmu-binary", "no-numpy"])
def test_a_worker_that_cannot_load_the_fmu_stops_the_sweep(closed_loop, tmp_path, fault, message, resume):
    """One healthy and one broken worker (a sitecustomize on its PYTHONPATH is the fault): the
    sweep exits 4 within 30 s with one message naming cause and remedy, keeps the runs that
    finished, and (once) the same command completes the sweep once the broken worker is gone."""
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    spec = sweep.load(spec_path, fmu_dir=closed_loop.parent)
    (tmp_path / "fault").mkdir()
    (tmp_path / "fault" / "sitecustomize.py").write_text(fault)
    broken_env = {**STOCK_ENV, "PYTHONPATH": str(tmp_path / "fault")}
    cluster = StockCluster(tmp_path, 1)
    try:
        broken = cluster.add_worker(broken_env)
        out = tmp_path / "out"
        cmd = _scripts_sweep(spec_path, out, cluster.addr, closed_loop.parent, "--batch", "1")
        _wait(lambda: len(_children(broken)) > 0 and len(_children(cluster.workers[0])) > 0, 60,
              "both worker processes")
        time.sleep(1.0)  # both registered with the scheduler
        t0 = time.monotonic()
        r = subprocess.run(cmd, env=STOCK_ENV, cwd=cluster.cwd, capture_output=True, text=True, timeout=60)
        took = time.monotonic() - t0
        assert r.returncode == 4, (r.returncode, r.stderr)
        assert took < 30, took
        assert r.stderr.count("sweep stopped:") == 1 and message in r.stderr, r.stderr
        assert "remedy:" in r.stderr and "rerun the same command to resume" in r.stderr
        kept = {x["run"]: x for x in sweep.read(out)}
        assert all(x["status"] == "ok" for x in kept.values()), "no run is blamed for the worker"
        if not resume:
            return
        _stop(broken)
        r2 = subprocess.run(cmd, env=STOCK_ENV, cwd=cluster.cwd, capture_output=True, text=True, timeout=240)
        assert r2.returncode == 0, r2.stderr
        rows = pq.read_table(out / "results.parquet").to_pylist()
        for i, x in kept.items():
            assert rows[i]["worker_pid"] == x["worker_pid"], "kept runs are not redone"
        _check_against_serial(spec, rows)
    finally:
        cluster.stop()


def test_workers_that_join_after_the_sweep_started_get_code_and_fmus(closed_loop, tmp_path):
    """The sweep starts on a stock scheduler with no worker (as SLURM jobs still queued); the
    FMU files and the task code are registered once, before any task: a worker started
    afterwards gets both from the scheduler and runs every run."""
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    spec = sweep.load(spec_path, fmu_dir=closed_loop.parent)
    cluster = StockCluster(tmp_path, 0)
    try:
        out = tmp_path / "out"
        cmd = [a for a in _scripts_sweep(spec_path, out, cluster.addr, closed_loop.parent) if a != "--no-progress"]
        err = tmp_path / "stderr.txt"
        with open(err, "w") as f:
            cli = subprocess.Popen(cmd, env=STOCK_ENV, cwd=cluster.cwd, stdout=subprocess.PIPE,
                                   stderr=f, text=True)
        cluster.procs.append(cli)
        # the progress line says so once the plugins are registered and the tasks submitted
        _wait(lambda: "waiting for workers to connect" in err.read_text(), 60, "the sweep to wait for workers")
        assert cli.poll() is None and _journal_rows(out) == 0
        worker = cluster.add_worker()
        cli.communicate(timeout=240)
        assert cli.returncode == 0, err.read_text()
        rows = pq.read_table(out / "results.parquet").to_pylist()
        assert {r["worker_pid"] for r in rows} <= set(_children(worker))
        _check_against_serial(spec, rows)
    finally:
        cluster.stop()


def test_scheduler_unreachable_or_gone_exits_4(closed_loop, tmp_path):
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    port = _free_port()  # nothing listens there
    r = subprocess.run([sys.executable, "-m", "sweep", str(spec_path), "--out", str(tmp_path / "a"),
                        "--scheduler", f"tcp://127.0.0.1:{port}", "--fmu-dir", str(closed_loop.parent),
                        "--no-progress"], env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert r.returncode == 4, r.stderr
    assert f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in r.stderr and "remedy:" in r.stderr
    cluster = StockCluster(tmp_path, 1)
    try:
        out = tmp_path / "b"
        cli = subprocess.Popen([sys.executable, "-m", "sweep", str(spec_path), "--out", str(out),
                                "--scheduler", cluster.addr, "--batch", "1", "--fmu-dir",
                                str(closed_loop.parent), "--no-progress", "--no-plots"], env=ENV,
                               cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        cluster.procs.append(cli)
        _wait(lambda: _journal_rows(out) >= 2, 120, "the first finished runs")
        cluster.scheduler.kill()
        _, stderr = cli.communicate(timeout=30)
        assert cli.returncode == 4, stderr
        assert "sweep stopped: lost the connection to the Dask scheduler" in stderr, stderr
        assert len(pq.read_table(out / "results.parquet")) >= 2  # what finished is kept
    finally:
        cluster.stop()


def test_runs_not_ok_exit_3_with_counts(closed_loop, tmp_path):
    spec_path = write_spec(tmp_path / "slow.toml", """\
model = "FlexibleJointMrac"
stop_time = 3.0
time_limit = 0.05
[grid]
maxInternalStep = [1e-6, 5e-4]
""")
    r = subprocess.run([sys.executable, "-m", "sweep", str(spec_path), "--out", str(tmp_path / "o"),
                        "--workers", "1", "--fmu-dir", str(closed_loop.parent), "--no-progress",
                        "--no-plots"], env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 3, r.stderr
    assert "1 of 2 runs not ok: 1 timeout" in r.stderr and "timeout, e.g. run 0: time limit" in r.stderr


def test_result_folder_reproduces_itself(closed_loop, tmp_path):
    """spec.toml (the spec as run: a dict spec written as TOML) reruns to the same run keys;
    provenance.json names the FMU (GUID, SHA-256), the commit and the package versions."""
    import hashlib

    d = spec_dict(stop_time=0.5, late_from=0.25, grid={"k": [20.0, 30.0], "fuzzyModel": ["EFM", "LFM"]},
                  random={"samples": 2, "seed": 4, "Mamp": {"uniform": [0.0, 0.2]}},
                  title='a "quoted" title')
    out = tmp_path / "o"
    rows = sweep.sweep(sweep.load(d, fmu_dir=closed_loop.parent), out, workers=1, progress=False,
                       plots=False)
    again = sweep.load(out / "spec.toml", fmu_dir=closed_loop.parent)
    assert [again.run_key(v) for v in again.runs] == [r["run_key"] for r in rows]
    prov = json.loads((out / "provenance.json").read_text())
    fmu = prov["fmus"][0]
    assert fmu["model"] == "FlexibleJointMrac" and fmu["guid"] == rows[0]["guid"]
    assert fmu["sha256"] == hashlib.sha256(closed_loop.read_bytes()).hexdigest()
    assert prov["commit"] == rows[0]["commit"]
    inv = prov["invocations"][-1]
    assert inv["runs_added"] == 8
    import dask
    import fmpy

    assert inv["packages"]["dask"] == dask.__version__ and inv["packages"]["fmpy"] == fmpy.__version__
    assert inv["cluster_versions"]["workers"], "the workers' versions are recorded"


def default_sigint():
    """preexec_fn of the sweeps the Ctrl-C tests interrupt: SIGINT back to its default action. A
    test run started as a background job of a non-interactive shell (`bash .ci/run &`) inherits
    SIGINT ignored, Python then installs no KeyboardInterrupt handler, and the sweep would run to
    the end and exit 0 (seen on a clean clone started that way)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_then_resume_runs_every_run_once(closed_loop, tmp_path):
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    spec = sweep.load(spec_path, fmu_dir=closed_loop.parent)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "sweep", str(spec_path), "--out", str(out), "--workers", "2",
           "--batch", "1", "--fmu-dir", str(closed_loop.parent), "--no-progress", "--no-plots"]
    cli = subprocess.Popen(cmd, env=ENV, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, preexec_fn=default_sigint)
    try:
        _wait(lambda: _journal_rows(out) >= 3, 120, "the first finished runs")
        cli.send_signal(signal.SIGINT)
        _, stderr = cli.communicate(timeout=60)
    finally:
        _stop(cli)
    assert cli.returncode == 130, stderr
    first = pq.read_table(out / "results.parquet").to_pylist()
    assert 3 <= len(first) < 40
    assert len({r["run"] for r in first}) == len(first)
    r2 = subprocess.run(cmd, env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert r2.returncode == 0, r2.stderr
    rows = pq.read_table(out / "results.parquet").to_pylist()
    kept = {r["run"]: r for r in rows}
    for r in first:  # the runs of the first part were kept, not redone
        assert kept[r["run"]]["worker_pid"] == r["worker_pid"]
    _check_against_serial(spec, rows)
    # a third invocation has nothing left to do
    r3 = subprocess.run(cmd, env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r3.returncode == 0 and len(pq.read_table(out / "results.parquet")) == 40
