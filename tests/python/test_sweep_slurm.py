"""`scripts/sweep SPEC --slurm --jobs N` on a one-node SLURM stood up for this module
(scripts/slurm_one_node.sh: munged, slurmctld, slurmd as root on 127.0.0.1, state in a temporary
folder; taken down at the end): every run correct, and no job left in squeue after a sweep that
succeeds, one stopped by the cluster (exit 4) and one interrupted with Ctrl-C (exit 130).

Skipped, with a WARNING, where Debian's slurm-wlm and munge are not installed (.ci/run installs
them)."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time
import warnings
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from conftest import REPO_ROOT
from test_sweep import (BLOCK_FMU_BINARY, STOCK_ENV, SWEEP_40, _check_against_serial, _journal_rows,
                        _stop, _wait, default_sigint, sweep, write_spec)

SLURM_TOOLS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel")


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    path = f"{os.environ.get('PATH', '')}{os.pathsep}/usr/sbin{os.pathsep}/sbin"
    missing = [t for t in SLURM_TOOLS if shutil.which(t, path=path) is None]
    if missing:
        msg = (f"WARNING: SLURM not installed ({', '.join(missing)} missing: apt-get install "
               f"slurm-wlm munge); the --slurm test did NOT run")
        warnings.warn(msg)
        pytest.skip(msg)
    d = tmp_path_factory.mktemp("slurm")
    script = REPO_ROOT / "scripts" / "slurm_one_node.sh"
    up = subprocess.run(["bash", str(script), "up", str(d)], capture_output=True, text=True, timeout=60)
    pid_files = [d / "slurmctld.pid", d / "slurmd.pid", d / "munge" / "munged.pid"]
    try:
        assert up.returncode == 0, up.stderr
        pids = [int(p.read_text()) for p in pid_files]
        env = {**STOCK_ENV, "SLURM_CONF": str(d / "slurm.conf"), "_SLURM_TEST_DIR": str(d)}
        yield env
    finally:
        subprocess.run(["bash", str(script), "down", str(d)], capture_output=True, timeout=60)
    for pid in pids:  # SLURM is down: no daemon left
        assert not os.path.exists(f"/proc/{pid}") or "zombie" in open(f"/proc/{pid}/status").read().lower(), pid


def _squeue(env) -> list[str]:
    r = subprocess.run(["squeue", "-h", "-o", "%i %j %T"], env=env, capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 0, r.stderr
    return r.stdout.split("\n")[:-1]


def _no_job_left(env):
    _wait(lambda: not _squeue(env), 20, "an empty squeue")


def _cmd(spec_path: Path, out: Path, fmu_dir: Path, *extra) -> list[str]:
    return ["bash", str(REPO_ROOT / "scripts" / "sweep"), str(spec_path), "--out", str(out),
            "--slurm", "--jobs", "2", "--walltime", "00:10:00", "--memory", "1GB",
            "--interface", "lo", "--fmu-dir", str(fmu_dir), "--no-progress", "--no-plots", *extra]


@pytest.fixture(scope="module")
def closed_loop(require_fmu):
    return require_fmu("FlexibleJointMrac")


def test_slurm_sweep_runs_every_run_and_releases_its_jobs(slurm, closed_loop, tmp_path):
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    spec = sweep.load(spec_path, fmu_dir=closed_loop.parent)
    out = tmp_path / "out"
    log_path = Path(slurm["_SLURM_TEST_DIR"]) / "log" / "slurmctld.log"
    jobs_before = set(re.findall(r"_slurm_rpc_submit_batch_job: JobId=(\d+)", log_path.read_text()))
    r = subprocess.run(_cmd(spec_path, out, closed_loop.parent), env=slurm, cwd=tmp_path,
                       capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    rows = pq.read_table(out / "results.parquet").to_pylist()
    _check_against_serial(spec, rows)
    # two jobs were submitted and both released (slurmctld's log; on a busy machine the first
    # worker may do every run before the second job is even allocated)
    log = (Path(slurm["_SLURM_TEST_DIR"]) / "log" / "slurmctld.log").read_text()
    submitted = set(re.findall(r"_slurm_rpc_submit_batch_job: JobId=(\d+)", log))
    assert len(submitted - jobs_before) == 2, log
    assert list((out / "slurm").glob("dask-worker-*.err")), "the jobs' output is in DIR/slurm"
    _no_job_left(slurm)


def test_slurm_jobs_released_when_the_cluster_fails(slurm, closed_loop, tmp_path):
    """Workers that cannot load the FMU (the fault reaches the jobs through the environment
    sbatch exports): exit 4 with the message, and the jobs are cancelled."""
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    (tmp_path / "fault").mkdir()
    (tmp_path / "fault" / "sitecustomize.py").write_text(BLOCK_FMU_BINARY)
    env = {**slurm, "PYTHONPATH": str(tmp_path / "fault")}
    r = subprocess.run(_cmd(spec_path, tmp_path / "out", closed_loop.parent), env=env, cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 4, r.stderr
    assert "cannot load FlexibleJointMrac.fmu" in r.stderr and "remedy:" in r.stderr
    _no_job_left(slurm)


def test_slurm_jobs_released_on_ctrl_c(slurm, closed_loop, tmp_path):
    spec_path = write_spec(tmp_path / "s40.toml", SWEEP_40)
    out = tmp_path / "out"
    cli = subprocess.Popen(_cmd(spec_path, out, closed_loop.parent, "--batch", "1"), env=slurm,
                           cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           start_new_session=True, preexec_fn=default_sigint)
    try:
        _wait(lambda: _journal_rows(out) >= 2, 120, "the first finished runs")
        assert _squeue(slurm), "the jobs run while the sweep does"
        os.killpg(cli.pid, signal.SIGINT)  # Ctrl-C in a terminal: the whole process group
        _, stderr = cli.communicate(timeout=60)
    finally:
        _stop(cli)
    assert cli.returncode == 130, stderr
    assert "interrupted:" in stderr
    _no_job_left(slurm)
    time.sleep(0.1)
