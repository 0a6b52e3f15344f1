"""Where a sweep runs: a local cluster, an existing Dask scheduler, or Dask workers submitted as
SLURM jobs (dask-jobqueue's SLURMCluster); and the failures that stop a sweep because of the
cluster, not of any run (`ClusterFailure`: one message with the cause and the remedy)."""

from __future__ import annotations

import os
import signal
import threading
from dataclasses import dataclass
from pathlib import Path

#: seconds to wait for an existing scheduler to answer
CONNECT_TIMEOUT_S = 10

PACKAGES_REMEDY = ("run the scheduler and every worker in an environment with the pinned packages of "
                   "python/requirements.txt and python/constraints.txt on Python 3.11 "
                   "(nothing of this repository is needed there: the client ships the code and the FMUs)")


class ClusterFailure(Exception):
    """The sweep cannot go on for a reason that is not any run's own."""

    def __init__(self, cause: str, remedy: str):
        super().__init__(f"{cause}\nremedy: {remedy}")
        self.cause, self.remedy = cause, remedy


@dataclass(frozen=True)
class Slurm:
    """`--slurm --jobs N [--queue NAME] [--walltime HH:MM:SS] [--memory SIZE]`: N SLURM jobs, one
    single-threaded Dask worker each."""

    jobs: int
    queue: str | None = None
    walltime: str = "01:00:00"
    memory: str = "2GB"
    #: network interface of the scheduler and the workers (e.g. ib0; lo for a one-node test)
    interface: str | None = None
    #: where the job scripts' output goes (slurm-<jobid>.out)
    log_directory: str | None = None
    account: str | None = None


def describe(scheduler, workers, slurm) -> str:
    if slurm is not None:
        return f"SLURM: {slurm.jobs} job(s) in {slurm.queue or 'the default partition'}"
    if scheduler:
        return f"scheduler {scheduler}"
    return f"local cluster of {workers or os.cpu_count() or 1} worker process(es)"


def connect(scheduler: str | None, workers: int | None, slurm: Slurm | None):
    """(client, cluster or None). Raises ClusterFailure when the scheduler cannot be reached or
    the SLURM jobs cannot be submitted."""
    from distributed import Client

    if slurm is not None:
        return _slurm(slurm)
    if scheduler:
        try:
            return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s"), None
        except (OSError, TimeoutError) as e:
            raise ClusterFailure(
                f"cannot reach the Dask scheduler at {scheduler} within {CONNECT_TIMEOUT_S} s "
                f"({type(e).__name__}: {e})",
                f"start it (`dask scheduler --host HOST --port PORT`, docs/sweeps.md), check the "
                f"address, and that this machine can reach that port") from None
    return _local(workers)


#: Dask settings of the local cluster's workers: no statistical profiler (a thread in each
#: worker that samples the task's stack every 10 ms for the dashboard's profile page: about 1 %
#: of a core per worker, taken from the runs)
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


def local_cluster(workers: int | None = None):
    """The local cluster of `--workers N` (default: one per core): N worker processes of one
    thread each, with nannies, on loopback; its HTTP server on a free port."""
    import dask
    from distributed import LocalCluster

    n = workers or os.cpu_count() or 1
    # Ctrl-C in a terminal reaches the whole process group: the worker processes start with
    # SIGINT ignored (Python keeps an ignored SIGINT), so only this client handles it
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        with dask.config.set(LOCAL_WORKER_CONFIG):  # the nannies hand it to their workers
            return LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                host="127.0.0.1", dashboard_address="127.0.0.1:0", silence_logs=40)
    finally:
        if main:
            signal.signal(signal.SIGINT, old)


def _local(workers):
    from distributed import Client

    cluster = local_cluster(workers)
    return Client(cluster), cluster


def _slurm(s: Slurm):
    main = threading.current_thread() is threading.main_thread()
    sigint = signal.getsignal(signal.SIGINT) if main else None
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError as e:
        raise ClusterFailure(f"--slurm needs dask-jobqueue ({e})",
                             "install the pinned python/requirements.txt (scripts/venv.sh does)") from None
    finally:
        # importing dask_jobqueue (its runner module) sets SIGINT to sys.exit(): a Ctrl-C would
        # end this process with status 0 and leave the jobs queued; keep ours (KeyboardInterrupt)
        if main and sigint is not None:
            signal.signal(signal.SIGINT, sigint)
    import sys

    from distributed import Client

    if s.log_directory:
        Path(s.log_directory).mkdir(parents=True, exist_ok=True)
    kw = dict(cores=1, processes=1, memory=s.memory, walltime=s.walltime, queue=s.queue,
              account=s.account, python=sys.executable, log_directory=s.log_directory,
              interface=s.interface, worker_extra_args=["--no-dashboard"])
    # the scheduler runs in this process; each job runs one worker process with one thread
    try:
        cluster = SLURMCluster(**{k: v for k, v in kw.items() if v is not None})
        cluster.scale(jobs=s.jobs)
    except Exception as e:  # noqa: BLE001 - sbatch missing, refused, bad option
        raise ClusterFailure(f"cannot submit the workers as SLURM jobs ({type(e).__name__}: {e})",
                             "check that sbatch, squeue and scancel work on this machine (a SLURM "
                             "login node) and the --queue, --walltime and --memory values") from None
    return Client(cluster), cluster


def close(client, cluster):
    """Close the client, then the cluster (a SLURMCluster cancels its jobs: scancel)."""
    import logging

    # the client logs its reconnection attempts to a scheduler already gone: not news here
    logging.getLogger("distributed.client").setLevel(logging.CRITICAL)
    try:
        client.close(timeout=10)
    except Exception:  # noqa: BLE001
        pass
    if cluster is not None:
        try:
            cluster.close(timeout=30)
        except Exception:  # noqa: BLE001
            pass


def failure_of_result(res: dict) -> ClusterFailure:
    """A worker's `failure` dict (runner.run_batch) as the sweep's message."""
    where = f"worker on {res.get('host')} (pid {res.get('pid')})"
    if res.get("fmu") is None:  # shipping.run_registered: the task code itself did not load
        return ClusterFailure(f"the {where} cannot load the sweep's task code: {res.get('error')}",
                              PACKAGES_REMEDY)
    if res.get("failure") == "import":
        return ClusterFailure(f"the {where} cannot import what the task needs to load "
                              f"{res.get('fmu')}.fmu: {res.get('error')}", PACKAGES_REMEDY)
    return ClusterFailure(
        f"the {where} cannot load {res.get('fmu')}.fmu: {res.get('error')}",
        "the workers must be able to load the FMU's binary (binaries/linux64: x86-64 Linux with "
        "glibc >= 2.17; other platforms need `cargo fmu --add-binary`, docs/portability.md) and "
        "to write their temporary directory")


def failure_of_exception(e: BaseException, scheduler: str | None) -> ClusterFailure | None:
    """A task that raised (run_batch never raises for a run): the cluster's failure, or None
    for KilledWorker (a task that took down workers repeatedly: its runs become error rows)."""
    from distributed.client import FutureCancelledError
    from distributed.scheduler import KilledWorker

    text = f"{type(e).__name__}: {e}"
    if isinstance(e, KilledWorker):
        return None
    lost = isinstance(e, FutureCancelledError) and "scheduler-connection-lost" in str(e)
    if lost or isinstance(e, OSError):  # CommClosedError: a result in flight when it went
        return ClusterFailure(f"lost the connection to the Dask scheduler {scheduler or ''}".rstrip(),
                              "check that the scheduler is still running (it may have been stopped "
                              "or run out of memory) and rerun the same command: it resumes")
    if "deserializ" in str(e).lower():
        return ClusterFailure(f"the scheduler or a worker could not load the sweep's task ({text})",
                              PACKAGES_REMEDY)
    return ClusterFailure(f"a task failed outside any run ({text})", PACKAGES_REMEDY)
