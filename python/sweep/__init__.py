"""Parameter sweeps and Monte-Carlo studies of the FMUs on Dask (docs/sweeps.md).

    import sweep
    rows = sweep.sweep("studies/k_mamp_map.toml", "results/k_mamp")          # local cluster
    rows = sweep.sweep(spec, "out", scheduler="tcp://127.0.0.1:8786")         # existing cluster
    rows = sweep.sweep(spec, "out", slurm=sweep.Slurm(jobs=8, queue="short"))  # SLURM jobs
    spec = sweep.load("studies/k_mamp_map.toml")                              # validate only
"""

from .clusters import ClusterFailure, Slurm
from .engine import SweepInterrupted, run_serial, sweep
from .spec import Spec, SpecError, load
from .store import read

__all__ = ["sweep", "load", "run_serial", "read", "Spec", "SpecError", "SweepInterrupted",
           "ClusterFailure", "Slurm"]
