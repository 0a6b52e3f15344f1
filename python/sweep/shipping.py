"""How the task code and the FMUs reach a cluster that has none of this project's files.

A stock `dask scheduler` and stock `dask worker`s (the pinned packages of python/requirements.txt,
nothing on their PYTHONPATH, any working directory) run a sweep because the client ships both:

- the code by value: `python/sweep` and `python/cosim.py` are registered with cloudpickle's
  `register_pickle_by_value`, and each task's function is a `ByValue`, which pickles as
  `cloudpickle.loads(<its cloudpickle bytes>)`. Dask pickles a task graph with plain pickle (by
  reference, which would need `import sweep` on the scheduler and on every worker); the wrapper
  makes the graph carry the code itself, which the scheduler and the workers rebuild from the
  bytes with nothing of ours installed;
- the FMU files: `FmuFiles`, a worker plugin holding the `.fmu` bytes, registered once per
  sweep; the scheduler gives it to every worker, including workers that join later (SLURM jobs
  that start late, a restarted worker), which write the files into their local directory.
"""

from __future__ import annotations

import hashlib
import os
import sys

import cloudpickle
from distributed.diagnostics.plugin import WorkerPlugin

from . import runner

#: the modules that travel by value (the client has them on sys.path; workers need not)
BY_VALUE = ("sweep", "cosim")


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
    and announced to the task code (runner._state().files) when the worker takes the plugin."""

    def __init__(self, files: dict[str, bytes]):
        self.files = files
        self.name = "tsfuzzy-sweep-fmus-" + hashlib.sha256("".join(sorted(files)).encode()).hexdigest()[:12]

    def setup(self, worker):
        st = runner._state()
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

    def __reduce__(self):
        # the class itself travels by value (a worker cannot import sweep.shipping)
        return ByValue(FmuFiles), (self.files,)
