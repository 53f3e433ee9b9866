"""Where designs run: in this process, in local worker processes, or on Dask distributed.

Every backend is a generator of finished rows, in completion order, from a list
of task dicts (see :func:`cases.sweep.execute.run_task`). Closing the generator
stops its workers.

- ``serial``: one after the other in this process.
- ``processes``: a :class:`concurrent.futures.ProcessPoolExecutor` of spawned
  processes (never forked: Gmsh and threads do not survive a fork), each with
  its BLAS pools pinned to one thread; a worker whose driver is gone (killed) exits
  within a second.
- ``dask``: a :class:`distributed.LocalCluster` of ``workers`` processes with
  one thread each (the default), or the Dask scheduler at ``scheduler``. Dask's
  nannies set ``OMP_NUM_THREADS`` / ``MKL_NUM_THREADS`` / ``OPENBLAS_NUM_THREADS``
  to 1 before a worker starts (``distributed.nanny.pre-spawn-environ``; pinned
  here explicitly for a LocalCluster). A worker that dies on a design is
  restarted by its nanny; after Dask's retries the design is recorded as an
  error (``KilledWorker``) and the sweep goes on.
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Generator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any

from ..input.errors import CaseError
from .execute import BLAS_ENV, one_line, pin_blas_threads, run_task

KINDS = ("dask", "processes", "serial")

_ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


@dataclass(frozen=True)
class Backend:
    """How to run: ``kind`` in :data:`KINDS`, ``workers`` (default: all cores), ``scheduler``."""

    kind: str = "processes"
    workers: int | None = None
    scheduler: str | None = None
    connect_timeout_s: float = 5.0

    def __post_init__(self):
        if self.kind not in KINDS:
            raise CaseError(f"--executor = {self.kind!r}: allowed one of {', '.join(KINDS)}")
        if self.workers is not None and (
            isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1
        ):
            raise CaseError(f"--workers = {self.workers!r}: allowed a whole number >= 1")
        if self.scheduler is not None:
            check_address(self.scheduler)
            if self.kind != "dask":
                raise CaseError(f"--executor = {self.kind!r}: allowed only 'dask' with --scheduler")
        if not self.connect_timeout_s > 0:
            raise CaseError(f"--connect-timeout-s = {self.connect_timeout_s!r}: allowed > 0")

    @property
    def n_workers(self) -> int:
        """``workers``, or the cores this process may run on."""
        if self.workers:
            return self.workers
        try:
            return len(os.sched_getaffinity(0)) or 1
        except AttributeError:  # pragma: no cover - not Linux
            return os.cpu_count() or 1

    def describe(self) -> str:
        if self.kind == "serial":
            return "serial (this process)"
        if self.scheduler:
            return f"Dask scheduler {self.scheduler}"
        what = "Dask LocalCluster" if self.kind == "dask" else "local processes"
        return f"{what}, {self.n_workers} worker{'s' if self.n_workers > 1 else ''}"


def check_address(address: str) -> None:
    m = _ADDRESS.match(address)
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise CaseError(
            f"--scheduler = {address!r}: allowed tcp://HOST:PORT with PORT in [1, 65535], e.g. tcp://127.0.0.1:8786"
        )


def _serial(tasks: Sequence[Mapping[str, Any]]) -> Generator[dict[str, Any], None, None]:
    for task in tasks:
        yield run_task(task)


@contextmanager
def _env(extra: Mapping[str, str]):
    """Set environment variables while worker processes are spawned; restore after."""
    old = {k: os.environ.get(k) for k in extra}
    os.environ.update(extra)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _processes(tasks: Sequence[Mapping[str, Any]], n: int) -> Generator[dict[str, Any], None, None]:
    with _env(BLAS_ENV):
        pool = ProcessPoolExecutor(
            max_workers=n, mp_context=get_context("spawn"), initializer=pin_blas_threads, initargs=(os.getpid(),)
        )
        futures = [pool.submit(run_task, t) for t in tasks]
    try:
        for fut in as_completed(futures):
            try:
                yield fut.result()
            except BrokenProcessPool:
                raise CaseError(
                    "--executor = 'processes': a worker process died (a crash inside a design); "
                    "finished rows are kept; allowed: --resume, or --executor dask, which "
                    "records such a design as an error"
                ) from None
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def connect_client(backend: Backend):
    """A Dask client: to ``backend.scheduler``, or to a new LocalCluster."""
    import dask
    from distributed import Client, LocalCluster

    if backend.scheduler:
        try:
            return Client(backend.scheduler, timeout=backend.connect_timeout_s), None
        except (OSError, TimeoutError):
            raise CaseError(
                f"--scheduler = {backend.scheduler!r}: no Dask scheduler answered within "
                f"{backend.connect_timeout_s:g} s; allowed the address that 'dask scheduler' "
                "prints, e.g. tcp://127.0.0.1:8786"
            ) from None
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}) or {})
    environ.update(BLAS_ENV)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        # loopback only; no dashboard, and the scheduler's HTTP server on a free port
        cluster = LocalCluster(
            n_workers=backend.n_workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        )
    return Client(cluster), cluster


def _dask(tasks: Sequence[Mapping[str, Any]], client) -> Generator[dict[str, Any], None, None]:
    from distributed import as_completed as dask_completed

    futures = client.map(run_task, list(tasks), pure=False)
    ids = {f.key: t["design_id"] for f, t in zip(futures, tasks)}
    try:
        for fut in dask_completed(futures):
            if fut.status == "finished":
                yield fut.result()
            else:  # the worker died running it (KilledWorker), or the task was lost or cancelled
                try:
                    exc = fut.exception()
                except (KeyboardInterrupt, SystemExit):
                    raise
                except BaseException as cancelled:  # noqa: BLE001 - a cancelled future raises CancelledError
                    exc = cancelled
                msg = one_line(exc)
                if type(exc).__name__ == "KilledWorker":
                    msg = f"a worker process died running this design (a crash, e.g. in Gmsh): {msg}"
                yield {
                    "design_id": ids[fut.key],
                    "status": "error",
                    "error": msg,
                    "error_type": type(exc).__name__,
                    "user_error": 0,
                }
            fut.release()
    finally:
        client.cancel([f for f in futures if not f.done()])


def iter_rows(
    tasks: Sequence[Mapping[str, Any]], backend: Backend, client=None
) -> Generator[dict[str, Any], None, None]:
    """Finished rows of ``tasks`` in completion order. ``client``: a connected Dask client."""
    if backend.kind == "serial" or not tasks:
        return _serial(tasks)
    if backend.kind == "processes":
        return _processes(tasks, min(backend.n_workers, len(tasks)))
    return _dask(tasks, client)
