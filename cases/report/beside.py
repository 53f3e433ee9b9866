"""Two lists of output writers run side by side: one in a forked child process, one in the caller.

A life run's outputs are independent files (each plot, the ParaView series, history.csv), and drawing a
plot is single-threaded Python: on a 2-core machine half of them drawn in a child while the caller draws
the other half takes about half the time (docs/benchmarks.md). The child is a
``fork`` of the caller (everything imported and computed is shared, nothing is pickled); it runs its
writers and ends with ``os._exit`` (no handler of the caller's runs in it, its buffers are not flushed);
the caller waits for it and raises if it failed (its traceback on stderr). Where ``os.fork`` does not
exist, or ``FLIGHTLIFE_OUTPUT_PROCESSES=1``, both lists run in the caller, one after the other.
"""

from __future__ import annotations

import os
import sys
import traceback
from collections.abc import Callable, Sequence

#: The environment variable that turns the child off (``1``: every writer in the caller).
ENV = "FLIGHTLIFE_OUTPUT_PROCESSES"


class SideProcessError(RuntimeError):
    """A writer in the child process failed (its traceback went to stderr)."""


def forks() -> bool:
    """Whether :func:`run_beside` forks here."""
    return hasattr(os, "fork") and os.environ.get(ENV, "2").strip() != "1"


def run_beside(child: Sequence[Callable[[], object]], own: Sequence[Callable[[], object]]) -> None:
    """Run ``child``'s writers in a forked child while the caller runs ``own``'s; return when both are done."""
    if not child or not forks():
        for job in (*own, *child):
            job()
        return
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the child: its writers, then out without the caller's exit handlers
        code = 0
        try:
            for job in child:
                job()
        except BaseException:  # every failure reported to the caller through the exit status
            traceback.print_exc()
            code = 1
        finally:
            sys.stderr.flush()
            os._exit(code)
    try:
        for job in own:
            job()
    finally:
        _, status = os.waitpid(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SideProcessError(f"an output written in the side process {pid} failed (its traceback above)")
