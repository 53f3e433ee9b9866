"""A command's process: the C allocator keeps freed large arrays, numpy's OpenBLAS runs one thread.

:func:`keep_freed_memory` is called by ``cases.cli.main`` for every command, :func:`one_blas_thread` by
the ``life`` command where the jam scene runs (its PARDISO solves); a library caller's process is left
as it is.

**The allocator.** glibc's malloc serves a request above its mmap threshold (128 kB at first, raised as large
blocks are freed, at most 32 MB on 64-bit) from a fresh ``mmap`` and gives the top of its heap
back to the system above its trim threshold; numpy then pays one page fault per 4 kB page the
first time it writes a new array. A life with the jam scene allocates and frees arrays of
10-20 MB at every solve of its 10,752-DOF open turn (the element blocks, the scattered blocks,
the reduced and upper block matrices, PARDISO's input), which would otherwise be fresh memory
at every solve (docs/benchmarks.md, "Measurements behind the code").

:func:`keep_freed_memory` fixes both thresholds (``mallopt``, as the environment variables
``MALLOC_MMAP_THRESHOLD_`` / ``MALLOC_TRIM_THRESHOLD_`` would): requests up to
:data:`MMAP_THRESHOLD_BYTES` come from the heap, and up to :data:`TRIM_THRESHOLD_BYTES` of freed
memory stays there for the next request. The process keeps its peak memory instead of returning
it (the jam life's peak is about 200 MB). Elsewhere than glibc (no ``mallopt``) it does nothing.

**BLAS threads.** numpy's OpenBLAS and MKL (PARDISO, ``fem.solvers``) each keep a pool of two
threads on this 2-core machine, and a pool's threads spin a while after their work: right after a
PARDISO factorisation numpy's small BLAS calls would wait for a core, so with the jam scene numpy's
OpenBLAS runs one thread (MKL left at its default). numpy's BLAS work in this project is small
(vector norms, batched 20 x 27 products). Not done for every command: threadpoolctl's import is a
cost of its own, and the default life runs no PARDISO solve.
:data:`OPENBLAS_THREADS` is set where the user has not set ``OPENBLAS_NUM_THREADS``: in the
environment (for a library loaded later, e.g. scipy's own OpenBLAS) and, through ``threadpoolctl``,
in every OpenBLAS already loaded.
"""

from __future__ import annotations

import ctypes
import os
import sys

#: mallopt's parameter numbers (glibc's malloc.h).
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: The largest mmap threshold glibc accepts on 64-bit (its DEFAULT_MMAP_THRESHOLD_MAX, 32 MB):
#: every array of a jam solve (at most about 20 MB) then comes from the heap.
MMAP_THRESHOLD_BYTES = 32 * 2**20
#: Freed memory kept at the heap's top before any is returned (assumption: a bound on what a process
#: holds beyond its need; 2.5x the jam life's peak of about 200 MB).
TRIM_THRESHOLD_BYTES = 512 * 2**20
#: numpy's (and scipy's) OpenBLAS threads in a command's process (module docstring).
OPENBLAS_THREADS = 1


def one_blas_thread() -> bool:
    """OpenBLAS on :data:`OPENBLAS_THREADS` threads unless ``OPENBLAS_NUM_THREADS`` is set; True when set here."""
    if "OPENBLAS_NUM_THREADS" in os.environ:
        return False
    os.environ["OPENBLAS_NUM_THREADS"] = str(OPENBLAS_THREADS)
    from threadpoolctl import ThreadpoolController

    ThreadpoolController().select(internal_api="openblas").limit(limits=OPENBLAS_THREADS)
    return True


def keep_freed_memory() -> bool:
    """Fix glibc's mmap and trim thresholds (module docstring); True when both were set."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) & bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
