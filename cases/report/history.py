"""``history.csv`` of a life run: one row per history entry, and which of its values a solve gave.

Every row carries the wear state at its hour (``hours``, the thinnest point, the effective outer
radius) and the geometric margins (thickness, edge recession): the wear model gives them exactly at
every step. A scene's structural values (its demands and its structural criteria's margins) are
written only on the rows where the loop solved that scene, or where the scene's value is exact
without a solve (``Scene.is_exact``: the jam scene's lump passing the gap); on the other rows those
cells are empty, never the latest solve's values carried forward (``cases.scenes.screening``: the loop
solves a scene only where one of its margins could trip, with or without outputs). The column
``solved_<scene>`` (the last ones) is 1 on a row with that scene's own values, else 0.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import scenes

if TYPE_CHECKING:  # pragma: no cover
    from ..life import LifePrediction

#: The flight's own columns (the wear state's, then the first scene's demands).
HISTORY_COLUMNS = (
    "hours",
    "min_thickness_m",
    "effective_outer_radius_m",
    "tip_deflection_m",
    "weld_stress_pa",
    "max_von_mises_pa",
)
#: Of :data:`HISTORY_COLUMNS`, those the wear state gives at every row.
WEAR_COLUMNS = ("hours", "min_thickness_m", "effective_outer_radius_m")


def solved_rows(pred: LifePrediction, scene: str) -> np.ndarray:
    """Per history entry, whether it holds ``scene``'s own values: solved there, or exact without a solve."""
    sc = scenes.get(scene)
    return np.array([s.solved_in(scene) or sc.is_exact(s.result(scene)) for s in pred.history], dtype=bool)


def history_header(basis: str) -> list[str]:
    """history.csv's flight columns: the thickness column names its basis (``min_thickness_normal_m``)."""
    return [c.replace("thickness_m", f"thickness_{basis}_m") for c in HISTORY_COLUMNS]


def _cells(values, own: bool) -> list[str]:
    return [repr(float(v)) for v in values] if own else [""] * len(values)


def write_history(pred: LifePrediction, path: Path) -> None:
    """history.csv (module doc): the flight's columns, each scene's own demand columns, every criterion's
    margin, then ``solved_<scene>`` for each scene run."""
    names = list(pred.criteria)
    run = [scenes.get(sc) for sc in pred.scene_solves]
    own = {sc.name: solved_rows(pred, sc.name) for sc in run}
    first = scenes.primary().name
    margin_own = {n: own[str(scenes.scene_of(n))] if scenes.criterion(n).structural else None for n in names}
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            history_header(pred.thickness_basis)
            + [c for sc in run for c in sc.history_columns]
            + [f"margin_{n}" for n in names]
            + [f"solved_{sc.name}" for sc in run]
        )
        for i, s in enumerate(pred.history):
            row = [repr(float(getattr(s, c))) for c in WEAR_COLUMNS]
            row += _cells([getattr(s, c) for c in HISTORY_COLUMNS[len(WEAR_COLUMNS) :]], first in own and own[first][i])
            for sc in run:
                row += _cells(sc.history_values(s.result(sc.name)), own[sc.name][i])
            row += ["" if m is not None and not m[i] else repr(float(s.margins[n])) for n, m in margin_own.items()]
            w.writerow(row + [str(int(own[sc.name][i])) for sc in run])
