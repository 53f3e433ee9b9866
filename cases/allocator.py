"""The C allocator's policy in a command's process: freed large arrays are kept for the next solve.

glibc's malloc serves a request above its mmap threshold (128 kB at first, raised as large
blocks are freed, at most 32 MB on 64-bit) from a fresh ``mmap`` and gives the top of its heap
back to the system above its trim threshold; numpy then pays one page fault per 4 kB page the
first time it writes a new array. A life with the jam scene allocates and frees arrays of
10-20 MB at every solve of its 10,752-DOF open turn (the element blocks, the scattered blocks,
the reduced and upper block matrices, PARDISO's input), so most of that memory was fresh each
time: in a fresh process the block scatter product (scipy's ``csc_matvecs``) took 0.17 s of the
life against 0.04 s once the allocator had settled in a second life in the same process
(profiled, docs/benchmarks.md 2026-12-16, "The jam scene's life: minimum degree and the
allocator").

:func:`keep_freed_memory` fixes both thresholds (``mallopt``, as the environment variables
``MALLOC_MMAP_THRESHOLD_`` / ``MALLOC_TRIM_THRESHOLD_`` would): requests up to
:data:`MMAP_THRESHOLD_BYTES` come from the heap, and up to :data:`TRIM_THRESHOLD_BYTES` of freed
memory stays there for the next request. The process keeps its peak memory instead of returning
it (the jam life's peak is about 200 MB). The command line calls it (``cases.cli.main``); a library
caller's process is left as it is. Elsewhere than glibc (no ``mallopt``) it does nothing.
"""

from __future__ import annotations

import ctypes
import sys

#: mallopt's parameter numbers (glibc's malloc.h).
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: The largest mmap threshold glibc accepts on 64-bit (its DEFAULT_MMAP_THRESHOLD_MAX, 32 MB):
#: every array of a jam solve (at most about 20 MB) then comes from the heap.
MMAP_THRESHOLD_BYTES = 32 * 2**20
#: Freed memory kept at the heap's top before any is returned (assumption: a bound, well above the
#: jam life's 200 MB peak would not be needed; 512 MB keeps a life's working set on a machine of
#: several GB).
TRIM_THRESHOLD_BYTES = 512 * 2**20


def keep_freed_memory() -> bool:
    """Fix glibc's mmap and trim thresholds (module docstring); True when both were set."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) & bool(mallopt(M_TRIM_THRESHOLD,
                                                                               TRIM_THRESHOLD_BYTES))
