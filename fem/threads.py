"""Worker threads for the loops over elements: the element stiffness blocks and their scatter.

numpy's batched matrix products and ufunc loops, and scipy's compiled sparse products, release
the GIL, so the elements of one assembly split into contiguous ranges run on several cores
through threads, without copies. PARDISO (``fem.solvers``) runs on MKL's own threads.

How many threads (:func:`count`): ``OMP_NUM_THREADS`` where it is set (the sweep's workers and the
benchmarks' one-thread runs set it to 1: one process per core, no oversubscription), else the
cores this process may run on, at most :data:`MAX_THREADS`; :func:`limit` sets it for a caller.
A range is never smaller than :data:`MIN_ELEMENTS` elements, so a small model (the operating
scene's 20-element sector) never pays a thread's hand-over (about 50-100 us).

The pool is made on first use and dropped in a forked child (its threads do not exist there).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from typing import TypeVar

T = TypeVar("T")

#: At most this many threads (a second thread was measured on 2 cores only: docs/benchmarks.md).
MAX_THREADS = 8
#: The fewest elements one thread is handed: below 2 x this, one range on the caller's thread.
MIN_ELEMENTS = 128

_lock = threading.Lock()
_pool = None  # a concurrent.futures.ThreadPoolExecutor, imported on first use (a start imports none)
_limit: int | None = None


def count() -> int:
    """The number of threads an element loop may use (module docstring)."""
    if _limit is not None:
        return _limit
    env = os.environ.get("OMP_NUM_THREADS", "").strip()
    if env.isdigit() and int(env) > 0:
        return min(int(env), MAX_THREADS)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_THREADS))


def limit(n: int | None) -> None:
    """Use ``n`` threads from now on (None: back to :func:`count`'s rule)."""
    global _limit
    if n is not None and n < 1:
        raise ValueError(f"fem threads = {n}: allowed >= 1")
    _limit = n


def ranges(n_items: int, largest: int, threads: int | None = None) -> list[tuple[int, int]]:
    """Contiguous (lo, hi) ranges covering ``n_items``: as many as threads (each at least
    :data:`MIN_ELEMENTS`), each at most ``largest`` (a memory bound), in order."""
    threads = count() if threads is None else threads
    if n_items <= 0:
        return [(0, 0)]
    parts = max(1, min(threads, n_items // MIN_ELEMENTS))
    size = -(-n_items // parts) if n_items else 1
    size = max(1, min(size, largest))
    return [(lo, min(n_items, lo + size)) for lo in range(0, n_items, size)]


def run(func: Callable[[int, int], T], spans: Sequence[tuple[int, int]]) -> list[T]:
    """``[func(lo, hi) for lo, hi in spans]``, on the pool's threads when there is more than one span."""
    if len(spans) <= 1 or count() <= 1:
        return [func(lo, hi) for lo, hi in spans]
    pool = _get_pool()
    futures = [pool.submit(func, lo, hi) for lo, hi in spans[1:]]
    first = func(*spans[0])  # the caller's thread takes the first span
    return [first] + [f.result() for f in futures]


def _get_pool():
    global _pool
    with _lock:
        if _pool is None:
            from concurrent.futures import ThreadPoolExecutor

            _pool = ThreadPoolExecutor(max_workers=max(1, count() - 1), thread_name_prefix="fem")
        return _pool


def _drop_pool_in_child() -> None:
    global _pool
    _pool = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_drop_pool_in_child)
