"""Write a life prediction to its output folder: JSON summary, CSV history, ParaView files, plots, report.

Everything here reads a finished :class:`cases.life.LifePrediction`; nothing computes physics, and
nothing solves: the files show the solves the loop made (``cases.scenes.screening``: the same with
outputs as without). The folder is written through :func:`cases.report.outputs.staged_output`, so it
is complete or absent. The parts, each a module of ``cases.report``: ``history`` (history.csv: the
wear state at every row, a scene's values only on its solved rows), ``paraview`` (flight.pvd: a .vtu
per solved row), ``life_plots`` (thickness.png, margins.png), ``flight_view`` (flight_3d.png),
``trend_plot`` (trend.png), ``html`` (report.html); ``beside`` draws half of them in a forked child.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from .. import scenes
from .beside import run_beside
from .flight_view import render_flight
from .history import HISTORY_COLUMNS, history_header, solved_rows, write_history  # noqa: F401  (their old place)
from .life_plots import plot_margins, plot_thickness
from .outputs import json_text, staged_output
from .paraview import MAX_COPIES, PVD_NOTE, step_mesh, write_pvd  # noqa: F401  (their old place)
from .plotting import preload

if TYPE_CHECKING:  # pragma: no cover
    from ..life import LifePrediction


def write_outputs(
    pred: LifePrediction, out_dir: Path, extra: dict, *, run_case=None, inspections=(), warnings=()
) -> float:
    """Every output of ``flightlife life`` into ``out_dir``, complete or not at all; returns the seconds.

    ``run_case``: the case the run used (the fitted rate after inspections): with it the thickness
    trend ``trend.png`` (``cases.report.trend_plot``, the readings ``inspections`` on it) is drawn;
    ``report.html`` (``cases.report.html``) is always written, with ``warnings`` in its inspection part."""
    t0 = time.perf_counter()
    with staged_output(out_dir) as d:
        shown = failure_view(pred)  # the 3-D view's row and scene, its mesh built once for both files
        primary = scenes.primary().name
        fy = (extra.get("case") or {}).get("material", {}).get("yield_strength_pa")  # past yield marked
        own: list[Callable[[], object]] = [partial(write_history, pred, d / "history.csv")]
        side: list[Callable[[], object]] = []
        for scene in pred.scene_solves:  # every scene: its ParaView series and its margins plot
            mesh = {shown[0]: shown[2]} if shown is not None and shown[1] == scene else None
            own.append(partial(write_pvd, pred, d, scene=scene, meshes=mesh))
            name = "margins.png" if scene == primary else f"margins_{scene}.png"
            # the first scene's plot here, every other's beside: the two sides about even with the jam scene on
            (own if scene == primary else side).append(partial(plot_margins, pred, d / name, scene=scene, yield_pa=fy))
        own.append(partial(plot_thickness, pred, d / "thickness.png"))
        if shown is not None:
            side.append(partial(draw_failure, pred, shown, d / "flight_3d.png"))
        if run_case is not None:  # the trend with the readings, the band and the plan's hours
            from .trend_plot import plot_trend

            side.append(partial(plot_trend, pred, d / "trend.png", run_case, inspections, extra.get("plan")))
        preload()  # matplotlib once, before the fork shares it
        run_beside(side, own)  # cases.report.beside: half the writers in a forked child on a second core
        from .html import life_report

        life_report(pred, extra, d, warnings)  # one self-contained HTML page, from the files above
        seconds = time.perf_counter() - t0
        extra = {**extra, "seconds": {**extra.get("seconds", {}), "outputs": seconds}}
        write_summary(pred, d / "summary.json", extra)  # last: its presence marks a complete folder
    return seconds


def failure_view(pred: LifePrediction):
    """(row, scene, mesh) of the 3-D view: the governing trip's row as the governing criterion's scene
    solved it (the first scene where the criterion is geometric: every scene is solved at such a trip),
    else the latest solved row of that scene before it; None when the run kept no fields."""
    gov = pred.governing_criterion
    scene = scenes.scene_of(gov) if gov and scenes.criterion(gov).structural else scenes.primary().name
    rows = solved_rows(pred, str(scene))[: pred.failure_index() + 1].nonzero()[0]
    for i in rows[::-1].tolist():
        m = step_mesh(pred, i, str(scene))
        if m is not None:
            return i, str(scene), m
    return None


def draw_failure(pred: LifePrediction, shown, path: Path) -> None:
    """flight_3d.png of :func:`failure_view`'s row: coloured by the failed quantity, the sheet thickness
    where a geometric criterion governs, else von Mises."""
    i, scene, view = shown
    s = pred.history[i]
    gov = pred.governing_criterion or "none"
    by = "thickness" if pred.governing_criterion and not scenes.criterion(gov).structural else "von_mises"
    what = (
        f"worn flight at failure, {s.hours:,.0f} h ({gov})"
        if i == pred.failure_index()
        else (f"worn flight at {s.hours:,.0f} h, the last solve before failure ({gov})")
    )
    if scene != scenes.primary().name:
        what += f", {scene} scene"
    render_flight(view, path, what, shaft_radius_m=float(pred.radius_m[0]), scalars=by)


def write_summary(pred: LifePrediction, path: Path, extra: dict | None = None) -> None:
    body = pred.summary()
    if extra:
        body.update(extra)
    path.write_text(json_text(body))
