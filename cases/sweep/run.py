"""Drive a sweep: plan the store, run what is not done yet, write each row as it finishes.

Resume semantics (``resume=True``):

- designs whose row is ``ok`` or ``error`` are skipped (``retry_errors=True``
  runs the ``error`` ones again);
- ``pending`` designs (planned, or in flight when a run was killed) run again;
- designs added to the sweep file since are planned and run;
- a store holding designs that are no longer in the sweep file is refused
  (it would mix two sweeps), as is an existing store without ``resume``;
- a store whose verdicts were made against other ``[requirements]`` is refused (the
  finished rows keep their verdict columns, so they must be the same requirements);
- a damaged store (truncated, overwritten) is refused without ``resume``; with it,
  the store is moved aside, its readable finished rows are copied into a new one and
  the rest run again.

When the run ends (finished, failed or interrupted) the store's WAL is checkpointed
into ``results.sqlite``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..input.errors import CaseError
from . import store
from .backends import Backend, connect_client, iter_rows
from .estimate import describe
from .execute import DEFAULT_RUNNER, Runner
from .ids import canonical_json
from .spec import Sweep


@dataclass(frozen=True)
class SweepResult:
    """What one invocation did."""

    store_path: str
    n_designs: int  # in the sweep
    n_skipped: int  # already done (resume)
    n_run: int  # run by this invocation
    n_ok: int  # of n_run
    n_error: int  # of n_run
    wall_s: float  # from the first submission to the last row
    n_failed: int = 0  # designs of the sweep whose stored row is ``error`` when the run ends

    @property
    def designs_per_s(self) -> float:
        return self.n_run / self.wall_s if self.wall_s > 0 else float("nan")


def plan_rows(sweep: Sweep) -> list[dict[str, Any]]:
    """The store's planned row for every design: id, position, label, inputs (the throughput estimate
    comes with the design's row from its worker: ``cases.sweep.execute.run_task``)."""
    rows = []
    for d in sweep.designs:
        row: dict[str, Any] = {
            "design_id": d.design_id,
            "seq": d.seq,
            "label": d.label,
            "case_json": canonical_json(d.case),
        }
        for k in sweep.input_keys:
            v = d.case[k]
            row[k] = int(v) if isinstance(v, bool) else v
        rows.append(row)
    return rows


def requirements_text(sweep: Sweep) -> str:
    """The design check's requirements as canonical JSON ("null": none), kept in the store's meta:
    the verdicts of a resumed store were made against these (``check_out_dir``)."""
    import json

    reqs = sweep.requirements
    return json.dumps(None if reqs is None else reqs.as_dict(), sort_keys=True)


def check_out_dir(sweep: Sweep, out_dir: str | Path, resume: bool) -> None:
    """Refuse to mix sweeps in one store; cheap, runs before any worker starts."""
    path = store.store_path(out_dir)
    if not path.exists():
        return
    damage = store.damage(path)
    if damage is not None:
        if resume:
            return  # salvaged under the store's lock (run_sweep)
        raise CaseError(
            f"--out = {str(out_dir)!r}: its results store is damaged ({damage}); allowed: "
            "--resume, which moves it aside, keeps the finished rows it can still read "
            "and runs the rest, or a new --out folder"
        )
    if not resume:
        raise CaseError(
            f"--out = {str(out_dir)!r}: holds a results store already; "
            "allowed: --resume to continue it, or a new folder"
        )
    conn = store.connect(path)
    try:
        stale = set(store.ids_by_status(conn)) - {d.design_id for d in sweep.designs}
        checked = store.meta(conn).get("requirements", "null")  # a store made before issue 25: none
    finally:
        conn.close()
    now = requirements_text(sweep)
    if checked != now:
        raise CaseError(
            f"--resume: {str(path)!r} holds verdicts against other requirements ({checked}); "
            f"{Path(sweep.path).name} now has {now}; allowed: the same [requirements], or a new "
            "--out folder"
        )
    if stale:
        raise CaseError(
            f"--resume: {str(path)!r} holds {len(stale)} designs that are not in "
            f"{Path(sweep.path).name} (was the sweep or its base case edited?); "
            "allowed: the same sweep, or a new --out folder"
        )


def run_sweep(
    sweep: Sweep,
    out_dir: str | Path,
    *,
    backend: Backend = Backend(),
    runner: str | Runner = DEFAULT_RUNNER,
    resume: bool = False,
    retry_errors: bool = False,
    progress: bool = True,
    on_row: Callable[[Mapping[str, Any]], None] | None = None,
    client=None,
) -> SweepResult:
    """Run every design of ``sweep`` not yet done; one store row per design in ``out_dir``.

    ``client``: an already connected :class:`distributed.Client` to run on (with
    ``backend.kind == "dask"``); it is left open. Otherwise the backend starts
    and stops its own workers.
    """
    out = Path(out_dir)
    check_out_dir(sweep, out, resume)
    todo = _todo(sweep, out, retry_errors)
    own = client is None
    client, cluster = _connect(sweep, todo, backend, runner, client, progress)
    try:
        run = _run_in_store(sweep, out, backend, runner, client, progress, on_row, retry_errors)
    finally:
        if own and client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    n_tasks, n_ok, n_err, wall, n_failed = run
    return SweepResult(
        store_path=str(store.store_path(out)),
        n_designs=len(sweep.designs),
        n_skipped=len(sweep.designs) - n_tasks,
        n_run=n_ok + n_err,
        n_ok=n_ok,
        n_error=n_err,
        wall_s=wall,
        n_failed=n_failed,
    )


def _connect(sweep: Sweep, todo: list, backend: Backend, runner, client, progress: bool) -> tuple:
    """(client, cluster): a new Dask LocalCluster's (or the scheduler's) when the sweep runs on Dask without
    a ``client`` of its own (a bad scheduler fails here, before any file); the plan announced."""
    cluster = None
    workers = 1 if backend.kind == "serial" else backend.n_workers
    if backend.kind == "dask" and todo and client is None:
        client, cluster = connect_client(backend)
        if progress:
            workers = len(client.scheduler_info().get("workers", {}))
            print(f"flightlife sweep: {backend.describe()} ({workers} workers connected)", file=sys.stderr)
    if progress:
        print(
            f"flightlife sweep: {len(todo):,} of {len(sweep.designs):,} designs to run; "
            f"{describe(len(todo), max(1, workers), runner == DEFAULT_RUNNER, [d.case for d in todo])}",
            file=sys.stderr,
        )
    return client, cluster


def _run_in_store(sweep: Sweep, out: Path, backend: Backend, runner, client, progress: bool, on_row, retry_errors):
    """The store planned under its lock and every design still to run recorded: (tasks run, ok, errors,
    wall time from the first submission, designs whose stored row is ``error``)."""
    out.mkdir(parents=True, exist_ok=True)
    lock = store.lock(out)  # one sweep per store at a time; released when this process ends
    recovered = _salvage(store.store_path(out), len(sweep.designs))
    conn = store.create(store.store_path(out))
    try:
        todo = _planned(conn, sweep, runner, recovered, retry_errors)
        tasks = [
            {"design_id": d.design_id, "case": d.case.to_dict(), "source": d.case.source, "runner": runner}
            for d in todo
        ]
        t0 = time.perf_counter()
        n_ok, n_err = _record_rows(conn, tasks, backend, client, progress, on_row)
        wall = time.perf_counter() - t0
        status = store.ids_by_status(conn)
        n_failed = sum(status.get(d.design_id) == "error" for d in sweep.designs)
    finally:
        try:
            store.checkpoint(conn)  # also on Ctrl-C: results.sqlite alone holds every row
        finally:
            conn.close()
            lock.close()
    return len(tasks), n_ok, n_err, wall, n_failed


def _planned(conn, sweep: Sweep, runner, recovered: list, retry_errors: bool) -> list:
    """The store's plan written (with the rows salvaged from a killed run), and the designs still to run."""
    store.plan(
        conn,
        plan_rows(sweep),
        {
            "sweep_file": str(Path(sweep.path).resolve()),
            "base_case": sweep.base_path,
            "input_keys": list(sweep.input_keys),
            "swept_keys": list(sweep.swept_keys),
            "runner": runner if isinstance(runner, str) else f"{runner.__module__}:{runner.__qualname__}",
            "n_designs": len(sweep.designs),
            "requirements": requirements_text(sweep),
        },
    )
    planned = {d.design_id for d in sweep.designs}
    for row in recovered:
        if row["design_id"] in planned:
            store.record(conn, row)
    status = store.ids_by_status(conn)
    if retry_errors:
        store.reset(conn, [i for i, st in status.items() if st == "error"])
        status = store.ids_by_status(conn)
    todo = [d for d in sweep.designs if status[d.design_id] == "pending"]
    return todo


def _record_rows(conn, tasks: list, backend: Backend, client, progress: bool, on_row) -> tuple[int, int]:
    """Every task's row recorded in the store as it arrives (with the progress bar): (ok, errors)."""
    n_ok = n_err = 0
    bar = _bar(len(tasks), progress)
    clear = "rerun" in store.columns(conn)  # a design run again (--retry-errors) loses an earlier rerun's note
    try:
        with closing(iter_rows(tasks, backend, client)) as rows:
            for row in rows:
                if clear:
                    row.setdefault("rerun", None)
                store.record(conn, row)
                if row["status"] == "ok":
                    n_ok += 1
                else:
                    n_err += 1
                if on_row is not None:
                    on_row(row)
                if bar is not None:
                    bar.set_postfix_str(f"{n_err} errors", refresh=False)
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return n_ok, n_err


def _salvage(path: Path, n_designs: int) -> list[dict[str, Any]]:
    """A damaged store is moved aside; its readable finished rows, to be copied into a new one."""
    damage = store.damage(path) if path.exists() else None
    if damage is None:
        return []
    # rowids run 1..(designs ever planned); the margin covers designs planned by an earlier run
    aside, rows = store.salvage(path, max_rowid=2 * n_designs + 1000)
    print(
        f"flightlife sweep: {str(path)!r} was damaged ({damage}); moved to {str(aside)!r}; "
        f"{len(rows)} finished rows recovered, the other designs run again",
        file=sys.stderr,
    )
    return rows


def _todo(sweep: Sweep, out: Path, retry_errors: bool) -> list:
    """Designs to run: not in the store, ``pending``, or (retry_errors) ``error``."""
    path = store.store_path(out)
    if not path.exists():
        return list(sweep.designs)
    if store.damage(path) is not None:
        return list(sweep.designs)  # salvaged under the lock; assume all may need to run
    conn = store.connect(path)
    try:
        status = store.ids_by_status(conn)
    finally:
        conn.close()
    again = {"pending", "error"} if retry_errors else {"pending"}
    return [d for d in sweep.designs if status.get(d.design_id, "pending") in again]


def _bar(total: int, progress: bool):
    if not progress or total == 0:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="design", desc="sweep", file=sys.stderr, dynamic_ncols=True, smoothing=0.1)
