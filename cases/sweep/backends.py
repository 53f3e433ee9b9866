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
  restarted by its nanny. Dask counts a death against every design assigned to
  that worker (running or queued behind the one running), so after its retries
  (``distributed.scheduler.allowed-failures``) a good design that was merely
  queued there ends as ``KilledWorker`` too: each such design is rerun once,
  alone in a fresh process on this machine (:class:`Alone`), while the sweep
  goes on. Only a design that kills that process too is recorded as an error
  (``KilledWorker``); the row's ``rerun`` says how its rerun ended.
"""

from __future__ import annotations

import logging
import os
import re
import socket
from collections import deque
from collections.abc import Generator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from multiprocessing import get_context
from multiprocessing.connection import wait
from typing import Any

from ..input.errors import CaseError
from .execute import BLAS_ENV, one_line, pin_blas_threads, run_pickled, run_task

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


#: the ``rerun`` of a design that Dask ended as ``KilledWorker``, before how the rerun ended
RERUN = "rerun alone in a fresh process, its Dask workers having died while it was assigned to them"

#: how long the driver waits on a rerun before it looks at Dask's finished designs again (seconds)
RERUN_POLL_S = 0.05


class Alone:
    """Designs Dask ended as ``KilledWorker``, rerun one at a time, each alone in a fresh spawned process of
    this machine (its BLAS pools pinned; it ends when the driver does), with the same runner: Dask blames a
    worker's death on every design assigned to it, the crashing one and those queued behind it."""

    def __init__(self) -> None:
        self._waiting: deque[tuple[Mapping[str, Any], str]] = deque()
        self._task: Mapping[str, Any] = {}
        self._killed = ""  # Dask's KilledWorker, one line
        self._proc: Any = None
        self._recv: Any = None

    @property
    def busy(self) -> bool:
        return self._proc is not None

    def add(self, task: Mapping[str, Any], killed: str) -> None:
        self._waiting.append((task, killed))
        self._start()

    def _start(self) -> None:
        if self._proc is not None or not self._waiting:
            return
        import cloudpickle  # with distributed; pickles a runner given as a callable, as Dask does

        self._task, self._killed = self._waiting.popleft()
        ctx = get_context("spawn")
        self._recv, send = ctx.Pipe(duplex=False)
        payload = cloudpickle.dumps(self._task)
        self._proc = ctx.Process(target=run_pickled, args=(payload, send, os.getpid()), name="flightlife-rerun")
        with _env(BLAS_ENV):
            self._proc.start()
        send.close()  # the child holds the only sending end: its death reads as end of file

    def wait(self, timeout_s: float) -> None:
        """Until the rerun has sent its row or died, at most ``timeout_s``."""
        if self._proc is not None:
            wait([self._recv, self._proc.sentinel], timeout_s)

    def finished(self) -> Generator[dict[str, Any], None, None]:
        """The row of the rerun, if it has ended (the next one started)."""
        if self._proc is None or not self._recv.poll():
            return
        try:
            row = self._recv.recv()
        except EOFError:  # it died before it sent its row
            row = None
        self._proc.join()
        code, pid = self._proc.exitcode, self._proc.pid
        self._recv.close()
        self._proc = None
        task, killed = self._task, self._killed
        self._start()
        if row is not None:
            row["rerun"] = f"{RERUN}: {row['status']}"
            yield row
            return
        died = f"signal {-code}" if code < 0 else f"exit code {code}"
        yield {
            "design_id": task["design_id"],
            "status": "error",
            "error": "a worker process died running this design (a crash, e.g. in Gmsh), and so did its rerun "
            f"alone in a fresh process ({died}): {killed}",
            "error_type": "KilledWorker",
            "user_error": 0,
            "rerun": f"{RERUN}: died ({died})",
            "worker": f"{socket.gethostname()}:{pid}",
            "finished_utc": datetime.now(UTC).isoformat(timespec="milliseconds"),
        }

    def close(self) -> None:
        """The rerun running ended, the waiting ones dropped (their designs stay pending)."""
        self._waiting.clear()
        if self._proc is not None:
            self._proc.kill()
            self._proc.join()
            self._recv.close()
            self._proc = None


def _dask_row(fut, task: Mapping[str, Any], alone: Alone) -> dict[str, Any] | None:
    """A finished future's row; None for a ``KilledWorker``, handed to ``alone`` to rerun."""
    if fut.status == "finished":
        return fut.result()
    try:  # the worker died running it (KilledWorker), or the task was lost or cancelled
        exc = fut.exception()
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as cancelled:  # noqa: BLE001 - a cancelled future raises CancelledError
        exc = cancelled
    if type(exc).__name__ == "KilledWorker":
        alone.add(task, one_line(exc))
        return None
    return {
        "design_id": task["design_id"],
        "status": "error",
        "error": one_line(exc),
        "error_type": type(exc).__name__,
        "user_error": 0,
    }


def _dask(tasks: Sequence[Mapping[str, Any]], client) -> Generator[dict[str, Any], None, None]:
    """Rows as Dask finishes them, and the reruns' (:class:`Alone`) as they end: while a rerun runs, the
    driver keeps recording Dask's rows (it waits on the rerun ``RERUN_POLL_S`` at a time)."""
    from distributed import as_completed as dask_completed

    futures = client.map(run_task, list(tasks), pure=False)
    by_key = {f.key: t for f, t in zip(futures, tasks)}
    done = dask_completed(futures)
    alone = Alone()
    try:
        while True:
            if done.has_ready() or not (alone.busy or done.is_empty()):
                fut = next(done)  # blocks only while no rerun runs
                row = _dask_row(fut, by_key[fut.key], alone)
                fut.release()
                if row is not None:
                    yield row
            elif alone.busy:
                alone.wait(RERUN_POLL_S)
            else:
                break
            yield from alone.finished()
    finally:
        alone.close()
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
