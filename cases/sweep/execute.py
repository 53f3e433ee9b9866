"""Run one design where it lands (this process, a local worker process or a Dask worker).

:func:`run_task` is the only function shipped to workers. It takes a plain,
picklable task dict, rebuilds and validates the case, calls the runner and
returns one flat row. It never raises for a failing design: the exception's
type and one-line message go into the row, so a failure never stops a sweep.
:func:`run_pickled` runs it in a fresh process of its own (a Dask design's rerun
alone, ``cases.sweep.backends.Alone``).

A process-wide lock makes sure one design runs at a time per process, so a
Dask worker started with several threads still drives a single Gmsh.
"""

from __future__ import annotations

import importlib
import math
import os
import socket
import threading
import time
from collections.abc import Callable, Mapping
from datetime import UTC, datetime
from typing import Any

from ..input.loader import Case, validate

Runner = Callable[[Case], Mapping[str, Any]]

DEFAULT_RUNNER = "cases.life:run_design"

#: environment variables that pin the BLAS / OpenMP thread pools
BLAS_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}

#: row fields the machinery owns; a runner key with one of these names is stored as ``out.<name>``
RESERVED = (
    "design_id",
    "seq",
    "label",
    "status",
    "error",
    "error_type",
    "wall_s",
    "worker",
    "finished_utc",
    "throughput_kg_per_s",
    "case_json",
    "user_error",
    "rerun",
)

_RUN_LOCK = threading.Lock()


def resolve_runner(runner: str | Runner) -> Runner:
    """A callable, or ``"module:function"`` imported here."""
    if callable(runner):
        return runner
    mod, sep, func = str(runner).partition(":")
    if not sep or not mod or not func:
        from ..input.errors import CaseError

        raise CaseError(f"--runner = {runner!r}: allowed module:function, e.g. {DEFAULT_RUNNER}")
    return getattr(importlib.import_module(mod), func)


def _plain(v: Any) -> float | int | str | None:
    """A value SQLite stores as is: numbers, strings, None (numpy scalars unwrapped)."""
    if v is None or isinstance(v, str):
        return v
    if hasattr(v, "item") and not isinstance(v, (list, tuple)):
        v = v.item()
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, int):
        return v
    if isinstance(v, float):
        return v if not math.isnan(v) else None
    return str(v)


def one_line(exc: BaseException) -> str:
    """The exception's message on one line (first line of a multi-line message)."""
    text = str(exc).strip() or type(exc).__name__
    return " ".join(text.split())


def throughput(case: Case) -> float | None:
    """The design's throughput estimate (``cases.sweep.throughput``), or None where the case or the
    wear model refuses it (the row's error says why)."""
    from wear import InputError

    from ..input.errors import CaseError
    from .throughput import throughput_kg_per_s

    try:
        return throughput_kg_per_s(case)
    except (CaseError, InputError):  # the case's or the wear model's refusal; anything else is a bug
        return None


def run_task(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one design; return its row (status ``ok`` or ``error``) with its throughput estimate.

    The estimate is computed here, after the runner: the life has solved the design's bulk, which
    ``wear.bulk_balance`` remembers (2 ms against 8.5 ms alone), and the driver no longer computes
    it while it plans (9 s of one core for 1,000 designs before any worker started; issue 24)."""
    row: dict[str, Any] = {
        "design_id": task["design_id"],
        "status": "ok",
        "error": None,
        "error_type": None,
        "user_error": None,
        "throughput_kg_per_s": None,
    }
    t0 = time.perf_counter()
    case = None
    with _RUN_LOCK:
        try:
            case = validate(task["case"], source=task.get("source", ""))
            runner = resolve_runner(task["runner"])
            out = dict(runner(case))
            if case.requirements:  # a design check: its quantities and verdict, in the same row
                from .design_metrics import check_design

                out.update(check_design(case, out, runner))
            for k, v in out.items():
                row[f"out.{k}" if k in RESERVED else k] = _plain(v)
        except Exception as exc:  # noqa: BLE001 - recorded in the store, never stops the sweep
            row.update(
                status="error",
                error=one_line(exc),
                error_type=type(exc).__name__,
                user_error=int(bool(getattr(type(exc), "user_error", False))),
            )
        if case is not None:
            row["throughput_kg_per_s"] = _plain(throughput(case))
    row["wall_s"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    row["finished_utc"] = datetime.now(UTC).isoformat(timespec="milliseconds")
    return row


#: how often a pool worker checks that its driver still runs (seconds)
PARENT_POLL_S = 0.5


def _exit_when_orphaned(parent_pid: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent_pid:  # the driver died (even by SIGKILL): re-parented
            os._exit(1)


def pin_blas_threads(parent_pid: int | None = None) -> None:
    """Pool initializer: pin the BLAS thread pools of this worker process to one thread and,
    given the driver's pid, end this worker when the driver is gone (a killed driver would
    otherwise leave its pool's workers waiting on their queue for ever)."""
    os.environ.update(BLAS_ENV)
    if parent_pid is not None:
        threading.Thread(
            target=_exit_when_orphaned, args=(parent_pid,), daemon=True, name="flightlife-orphan-watch"
        ).start()


def run_pickled(payload: bytes, conn, parent_pid: int) -> None:
    """A fresh process's one design (a rerun alone, ``cases.sweep.backends.Alone``): the pickled task run and
    its row sent back on ``conn``. Ctrl-C is the driver's to handle (it ends this process)."""
    import pickle
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    pin_blas_threads(parent_pid)
    conn.send(run_task(pickle.loads(payload)))
    conn.close()
