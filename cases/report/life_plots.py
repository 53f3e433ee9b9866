"""The plots of a life run: ``thickness.png`` and ``margins.png`` (``margins_<scene>.png`` for every other scene).

Each is drawn once by Agg on a ``cases.report.plotting.figure`` (no pyplot, no layout engine: the axes are
placed once). The thickness and the geometric margins are drawn at every row of the history (the wear
state gives them exactly); a scene's stresses, deflection and structural margins at the rows where it was
solved (``cases.report.history.solved_rows``), as markers joined by lines: between two solves the line is a
guide, not a result.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import scenes
from .history import solved_rows
from .plotting import colormap, drawn, figure

if TYPE_CHECKING:  # pragma: no cover
    from ..life import LifePrediction


@drawn
def plot_thickness(pred: LifePrediction, path: Path) -> None:
    """Thickness profile t(r) at a dozen times from the start to the life, the last at the life
    itself (the governing trip); nothing after it (the plant's question ends there)."""
    fig = figure((7, 4.2))
    ax = fig.add_axes((0.1, 0.12, 0.87, 0.8))
    hist = pred.history[: pred.failure_index() + 1]
    picks = np.unique(np.linspace(0, len(hist) - 1, min(12, len(hist))).round().astype(int))
    cmap = colormap("viridis")
    for n, i in enumerate(picks):
        s = hist[i]
        at_life = i == len(hist) - 1 and pred.life_hours is not None
        ax.plot(
            pred.radius_m * 1e3,
            s.thickness_m * 1e3,
            color=cmap(n / max(1, len(picks) - 1)),
            lw=2.2 if at_life else 1.2,
            label=f"{s.hours:,.0f} h" + (" (the life)" if at_life else ""),
        )
    t0 = pred.nominal_thickness_m if pred.nominal_profile_m is None else pred.nominal_profile_m
    frac = pred.limits.get("min_thickness_fraction")
    if frac:
        ax.plot(
            pred.radius_m * 1e3,
            np.broadcast_to(frac * t0 * 1e3, pred.radius_m.shape),
            color="k",
            ls="--",
            lw=0.8,
            label="thickness limit",
        )
    ax.set_xlabel("radius r (mm)")
    ax.set_ylabel(
        "sheet thickness normal to the face t (mm)" if pred.thickness_basis == "normal" else "axial thickness t (mm)"
    )
    ax.set_title(
        f"Flight thickness over time (life {pred.life_hours:,.0f} h, {pred.governing_criterion})"
        if pred.life_hours is not None
        else "Flight thickness over time"
    )
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=120)


@drawn
def plot_margins(pred: LifePrediction, path: Path, scene: str | None = None, yield_pa: float | None = None) -> None:
    """The scene's stresses and deflection and its criteria's margins over time, with the trip times
    (``scene``: a registered scene's name; the scene draws its own demands, ``Scene.plot_demands``, at the
    rows where it was solved). The trip labels stay inside the frame; a margin that starts below
    1 says so in its legend entry (the scene's load on the new flight, not wear); with ``yield_pa`` a
    stress above the yield strength is marked as a linear-elastic result past yield."""
    scene = scene or scenes.primary().name
    h = np.array([s.hours for s in pred.history])
    own = solved_rows(pred, scene)
    fig = figure((7, 6.5))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    fig.subplots_adjust(left=0.12, right=0.89, top=0.95, bottom=0.08, hspace=0.12)
    _demands_panel(
        ax1, replace(pred, history=tuple(s for s, o in zip(pred.history, own) if o)), h[own], scene, yield_pa
    )
    _margins_panel(ax2, pred, h, own, scene)
    fig.savefig(path, dpi=120)


def _demands_panel(ax1, pred: LifePrediction, h, scene: str, yield_pa: float | None) -> None:
    """The scene's stresses (left axis, with the allowable and where a stress passes yield) and its tip
    deflection (right axis) over time, at the rows of ``pred`` (those where the scene was solved)."""
    tip = scenes.get(scene).plot_demands(ax1, pred, h)
    for line in ax1.get_lines():
        line.set_marker("o")
        line.set_markersize(3)
    allowable = pred.limits["allowable_stress_pa"] / 1e6
    top = max(line.get_ydata().max() for line in ax1.get_lines())
    if allowable <= 3.0 * top:  # drawn only where it does not flatten the curves; else named in the legend
        ax1.axhline(allowable, color="k", ls="--", lw=0.8, label=f"allowable {allowable:.4g} MPa")
    else:
        ax1.plot([], [], " ", label=f"allowable {allowable:.4g} MPa (far above)")
    if yield_pa is not None and top > yield_pa / 1e6:  # linear elasticity past yield: an upper estimate
        fy = yield_pa / 1e6
        ax1.axhspan(
            fy,
            top * 1.05,
            color="C3",
            alpha=0.08,
            lw=0,
            label=f"above yield {fy:.4g} MPa: linear-elastic, overstates a plastic state",
        )
        ax1.axhline(fy, color="C3", ls="-.", lw=0.8)
    ax1b = ax1.twinx()
    ax1b.plot(h, tip, color="C3", marker="o", ms=3, label="tip deflection (um)")
    ax1.set_ylabel("stress (MPa)")
    ax1b.set_ylabel("tip deflection (um)", color="C3")
    from matplotlib.lines import Line2D

    lines, labels = ax1.get_legend_handles_labels()
    lines_b, labels_b = ax1b.get_legend_handles_labels()
    solved = Line2D([], [], ls="", marker="o", ms=3, color="0.4")  # what a marker is: a computed state
    ax1.legend(
        lines + lines_b + [solved],
        labels + labels_b + [f"markers: the {len(h)} states computed (solved, or exact); lines: a guide"],
        loc="best",
        fontsize=8,
    )
    ax1.grid(alpha=0.3)


def _margins_panel(ax2, pred: LifePrediction, h, own, scene: str) -> None:
    """The scene's criteria's margins over time (a structural one at the solved rows ``own``, with markers),
    each trip marked and labelled inside the frame."""
    styles = ("-", "--", "-.", ":")
    lo = 0.0
    for n, name in enumerate(c for c in pred.criteria if scenes.scene_of(c) == scene):
        at = own if scenes.criterion(name).structural else np.ones_like(own)
        m = np.array([s.margins[name] for s in pred.history])[at]
        lo = min(lo, float(np.nanmin(m)))
        label = name
        if m[0] < 0.995:  # below 1 at the start: the scene's load on the new flight (not wear) uses it
            label += (
                f" (starts at {m[0]:.2f}: the {scene} load on the "
                f"{'new' if not pred.start_hours else 'inspected'} flight)"
            )
        # distinct colour and dash: curves that lie on each other (margins near 1) stay visible
        ax2.plot(
            h[at],
            m,
            label=label,
            color=f"C{n}",
            ls=styles[n % len(styles)],
            lw=1.6 - 0.2 * (n % 3),
            marker="o" if scenes.criterion(name).structural else None,
            ms=3,
        )
        trip = pred.criteria[name].trip_hours
        if trip is not None:
            _trip_mark(ax2, trip, name, f"C{n}", h)
    ax2.axhline(0.0, color="k", lw=0.8)
    ax2.set_ylim(min(-0.05, lo - 0.05), 1.05)  # every margin's whole range
    ax2.set_xlabel("operating hours")
    ax2.set_ylabel("margin (1 = new, 0 = fails)")
    ax2.legend(fontsize=8, loc="lower left")
    ax2.grid(alpha=0.3)


def _trip_mark(ax2, trip: float, name: str, colour: str, h) -> None:
    """A trip's vertical line and its rotated label, inside the frame: x in data, y in axes fraction, on
    the right of its line near the left edge, else on its left."""
    ax2.axvline(trip, color=colour, ls="--", lw=0.8)
    left = trip < h[0] + 0.08 * max(h[-1] - h[0], 1e-9)
    ax2.annotate(
        f"{name} trips, {trip:,.0f} h",
        (trip, 0.97),
        xycoords=ax2.get_xaxis_transform(),
        rotation=90,
        fontsize=7,
        color=colour,
        ha="left" if left else "right",
        va="top",
        xytext=(2 if left else -2, 0),
        textcoords="offset points",
    )
