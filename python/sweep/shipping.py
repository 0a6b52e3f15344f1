"""How the task code and the FMUs reach a cluster that has none of this project's files.

A stock `dask scheduler` and stock `dask worker`s (the pinned packages of python/requirements.txt,
nothing on their PYTHONPATH, any working directory) run a sweep because the client ships both:

- the code by value, once per sweep: `python/sweep` and `python/cosim.py` are registered with
  cloudpickle's `register_pickle_by_value`; `TaskCode`, a worker plugin, carries the sweep's task
  function (runner.run_batch with the sweep's Plan, ~50 kB of cloudpickle bytes), which each
  worker rebuilds once and keeps in its process-wide state under the plugin's name (a hash of the
  bytes). A task is then `run_registered(name, runs)`: a function of a few hundred bytes that
  looks the code up, and the runs themselves. Dask pickles a task graph with plain pickle (by
  reference, which would need `import sweep` on the scheduler and on every worker); `ByValue`
  makes the graph and the plugins carry the code itself (a pickled ByValue is the call
  `cloudpickle.loads(<bytes>)`), which the scheduler and the workers rebuild with nothing of ours
  installed;
- the FMU files: `FmuFiles`, a worker plugin holding the `.fmu` bytes, registered once per
  sweep; the scheduler gives it to every worker, including workers that join later (SLURM jobs
  that start late, a restarted worker), which write the files into their local directory.
"""

from __future__ import annotations

import hashlib
import os
import sys
import threading

import cloudpickle
from distributed.diagnostics.plugin import WorkerPlugin

#: the modules that travel by value (the client has them on sys.path; workers need not)
BY_VALUE = ("sweep", "cosim")
#: runner._STATE, spelled out: the plugins and run_registered must not reference the runner
#: module (it would travel with every task, and unpickling a plugin would import numpy)
STATE = "_tsfuzzy_sweep_worker_state"


def worker_state():
    """runner._state() without the runner module: the process-wide worker state, with the FMU
    files sent by the client (`files`: sha256 -> path) and the task code (`tasks`: plugin name
    -> function; `task_errors`: plugin name -> (kind, error) where it could not be rebuilt)."""
    import sys
    import types

    st = sys.modules.get(STATE)
    if st is None:
        st = sys.modules[STATE] = types.ModuleType(STATE, "sweep worker state (python/sweep/runner.py)")
    for attr in ("fmus", "buffers", "files", "tasks", "task_errors"):
        st.__dict__.setdefault(attr, {})
    return st


def register_by_value():
    for name in BY_VALUE:
        mod = sys.modules.get(name)
        if mod is None:
            mod = __import__(name)
        if name not in cloudpickle.list_registry_pickle_by_value():
            cloudpickle.register_pickle_by_value(mod)


class ByValue:
    """`obj` (a function, a class …) that unpickles from its cloudpickle bytes: a pickled
    ByValue is the call `cloudpickle.loads(bytes)`, which needs only cloudpickle to run."""

    def __init__(self, obj):
        register_by_value()
        self.obj = obj
        self.blob = cloudpickle.dumps(obj)

    def __call__(self, *args, **kwargs):
        return self.obj(*args, **kwargs)

    def __reduce__(self):
        return cloudpickle.loads, (self.blob,)


class FmuFiles(WorkerPlugin):
    """The sweep's `.fmu` files (sha256 -> bytes), written into each worker's local directory
    and announced to the task code (worker_state().files) when the worker takes the plugin."""

    def __init__(self, files: dict[str, bytes]):
        self.files = files
        self.name = "tsfuzzy-sweep-fmus-" + hashlib.sha256("".join(sorted(files)).encode()).hexdigest()[:12]

    def setup(self, worker):
        st = worker_state()
        folder = os.path.join(worker.local_directory, "tsfuzzy-sweep-fmus")
        os.makedirs(folder, exist_ok=True)
        for sha, data in self.files.items():
            path = os.path.join(folder, f"{sha}.fmu")
            if not os.path.isfile(path):
                tmp = path + ".tmp"
                with open(tmp, "wb") as f:
                    f.write(data)
                os.replace(tmp, path)
            st.files[sha] = path
        # the packages the task code and the FMUs' loading import (numpy, fmpy: ~0.1 s), in a
        # thread while the client is still pickling and registering the code
        threading.Thread(target=_preimport, name="tsfuzzy-sweep-preimport", daemon=True).start()

    def __reduce__(self):
        # the class itself travels by value (a worker cannot import sweep.shipping)
        return ByValue(FmuFiles), (self.files,)


def _preimport():
    try:
        import fmpy.fmi2  # noqa: F401 - and numpy, which fmpy imports
    except Exception:  # noqa: BLE001 - the task meets the same error and reports it
        pass


class TaskCode(WorkerPlugin):
    """The sweep's task function, shipped once: every worker (also one that joins later) rebuilds
    it from its cloudpickle bytes when it takes the plugin and keeps it under `name` in the
    process-wide worker state, where `run_registered` finds it. A worker that cannot rebuild it
    (a package missing) keeps the error instead, which its first task reports."""

    def __init__(self, fn, warm=None, blob: bytes | None = None):
        if blob is None:
            register_by_value()
            blob = cloudpickle.dumps((fn, warm))  # one copy of the code for both
        self.blob = blob
        self.name = "tsfuzzy-sweep-code-" + hashlib.sha256(blob).hexdigest()[:16]

    def setup(self, worker):
        """Rebuild the code; start `warm` (loading the FMUs) in a thread of its own, so the
        worker's first task finds them loaded or being loaded."""
        st = worker_state()
        tasks, errors = st.tasks, st.task_errors
        try:
            fn, warm = cloudpickle.loads(self.blob)
        except Exception as e:  # noqa: BLE001 - reported by the first task on this worker
            errors[self.name] = ("import" if isinstance(e, ImportError) else "code", f"{type(e).__name__}: {e}")
            return
        tasks[self.name] = fn
        errors.pop(self.name, None)
        if warm is not None:
            threading.Thread(target=warm, name="tsfuzzy-sweep-warm-up", daemon=True).start()

    def teardown(self, worker):
        worker_state().tasks.pop(self.name, None)

    def __reduce__(self):
        return ByValue(TaskCode), (None, None, self.blob)


def run_registered(name: str, runs: list):
    """The task: the sweep's code registered as `name` (TaskCode) on these runs; if this worker
    has not got it, a `failure` dict (the client stops the sweep on it, sweep/clusters.py)."""
    import sys

    st = sys.modules.get(STATE)
    fn = getattr(st, "tasks", {}).get(name)
    if fn is not None:
        return fn(runs)
    import os
    import socket

    kind, error = getattr(st, "task_errors", {}).get(name, ("code", "the sweep's task code did not reach this worker (its plugin was not set up)"))
    return {"failure": kind, "fmu": None, "error": error, "host": socket.gethostname(), "pid": os.getpid()}
