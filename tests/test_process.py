"""A command's process policy (``cases.commands.process``): the allocator keeps freed large arrays (the
operating system's own count of page faults says so) and numpy's OpenBLAS runs one thread unless
the user set ``OPENBLAS_NUM_THREADS``."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

FAULTS = """
import resource, sys
import numpy as np
from cases import process
if sys.argv[1] == "configured":
    process.keep_freed_memory()
n = 20 * 2**20 // 8


def solve():  # arrays of 20, 20 and 10 MB made and freed together, as in one jam solve
    a, b, c = np.ones(n), np.ones(n), np.ones(n // 2)
    del a, b, c


solve()
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
solve()
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0) / (2.5 * n * 8 / 4096))
"""


def _run(code: str, *args: str, env: dict | None = None) -> str:
    return subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True, check=True,
                          env=env).stdout.strip()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_a_second_solve_s_arrays_reuse_the_freed_memory_without_page_faults():
    """Page faults per 4 kB page of a second solve's arrays, counted by the operating system: glibc's
    default gives the freed memory back and faults again (0.12 per page here: the kernel maps
    several pages a fault), the configured allocator reuses it (none)."""
    default = float(_run(FAULTS, "default"))
    configured = float(_run(FAULTS, "configured"))
    assert default > 0.0
    assert configured <= 0.1 * default


THREADS = """
from threadpoolctl import threadpool_info
import numpy
from cases import process
print(process.one_blas_thread(), sorted({i["num_threads"] for i in threadpool_info() if i["internal_api"] == "openblas"}))
"""


def test_openblas_runs_one_thread_unless_the_user_set_it():
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    assert _run(THREADS, env=env) == "True [1]"
    assert _run(THREADS, env={**env, "OPENBLAS_NUM_THREADS": "2"}) == "False [2]"
