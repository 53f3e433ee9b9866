"""Batch life predictions: sweep files, design generation, runners, the results store, the quantities a
design check compares (``design_metrics``); the figures and the design check's files are in
``cases.report`` (``sweep_plots``, ``design_check``).

A sweep file names a base case and varies dotted case keys (a grid, an explicit
list of designs, a Latin hypercube). Every design is a validated case with a
stable id; designs run serially, in local processes, or on Dask distributed;
each finished design becomes one row of an SQLite store. See ``docs/sweep.md``.
"""

from .backends import Backend
from .run import SweepResult, run_sweep
from .spec import Design, Sweep, load_sweep
from .store import read_results
from .throughput import throughput_kg_per_s

__all__ = [
    "Backend",
    "Design",
    "Sweep",
    "SweepResult",
    "load_sweep",
    "read_results",
    "run_sweep",
    "throughput_kg_per_s",
]
