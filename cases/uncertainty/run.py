"""Run the lives of a sample on the sweep executors, resumable like a sweep.

The sample's groups (``scaling.group_samples``) become the designs of a sweep over the
uncertain keys: each reference case is one design with its stable id
(``cases.sweep.ids``), run by ``cases.sweep.run_sweep`` on the serial, process-pool or
Dask backend (``--scheduler`` too), one row per finished design in ``DIR/results.sqlite``.
``--resume`` skips the groups already done; the same case, ``--samples`` and ``--seed``
give the same groups, so a killed run loses only the lives in flight. Each sample's row
is its group's row scaled in time (``scaling.scale_row``).
"""

from __future__ import annotations

import sqlite3
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..input.loader import Case
from ..sweep import Backend, Design, Sweep, run_sweep
from ..sweep.ids import design_id
from ..sweep.store import store_path
from .scaling import Group, group_samples, reference_case, scale_row


def plan(case: Case, keys: Sequence[str], values: np.ndarray) -> tuple[list[Group], Sweep]:
    """The groups of the sample and the sweep that runs their reference lives."""
    base = case.deterministic()
    groups = group_samples(base, keys, values)
    designs: list[Design] = []
    seen: dict[str, int] = {}
    for g in groups:
        ref = reference_case(base, g)
        did = design_id(ref)
        if did not in seen:
            seen[did] = len(designs)
            designs.append(Design(did, len(designs), None, g.overrides, ref))
    input_keys = tuple(keys) + (("life.max_hours",) if "life.max_hours" not in keys else ())
    sweep = Sweep(
        path=case.source or "case",
        base_path=case.source,
        base=base,
        input_keys=input_keys,
        swept_keys=tuple(keys),
        designs=tuple(designs),
    )
    return groups, sweep


def _rows(path: Path) -> dict[str, dict[str, Any]]:
    conn = sqlite3.connect(str(path), timeout=30.0)
    conn.row_factory = sqlite3.Row
    try:
        return {r["design_id"]: dict(r) for r in conn.execute("SELECT * FROM designs")}
    finally:
        conn.close()


def run_samples(
    case: Case,
    keys: Sequence[str],
    values: np.ndarray,
    out_dir: str | Path,
    *,
    backend: Backend = Backend("serial"),
    runner: Any = "cases.life:run_design",
    resume: bool = False,
    progress: bool = False,
    start_hours: float = 0.0,
) -> dict[str, Any]:
    """Every sample's life row (in order), and how many lives ran.

    Returns ``{"rows": [...], "groups": G, "designs": D, "run": R, "skipped": S, "seconds": s}``;
    a row is ``scaling.scale_row``'s, plus ``status`` / ``error`` and the group's index.
    """
    groups, sweep = plan(case, keys, values)
    if len(sweep.designs) <= 2 and backend.scheduler is None:
        backend = Backend("serial")  # starting workers costs more than one or two lives
    res = run_sweep(sweep, out_dir, backend=backend, runner=runner, resume=resume, progress=progress)
    done = _rows(store_path(out_dir))
    max_hours = case["life.max_hours"]
    rows: list[dict[str, Any] | None] = [None] * values.shape[0]
    base = case.deterministic()
    for gi, g in enumerate(groups):
        ref = done[design_id(reference_case(base, g))]
        for i, f in zip(g.members, g.factors):
            if ref["status"] != "ok":
                row = {"life_hours": None, "governing_criterion": None, "status": "error", "error": ref["error"]}
            else:
                row = {**scale_row(ref, f, max_hours, start_hours), "status": "ok", "error": None}
            row["group"] = gi
            rows[i] = row
    return {
        "rows": rows,
        "groups": len(groups),
        "designs": len(sweep.designs),
        "run": res.n_run,
        "skipped": res.n_skipped,
        "seconds": res.wall_s,
    }
