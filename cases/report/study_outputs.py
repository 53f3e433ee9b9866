"""The model ladder study's files: ``study.csv`` (a row per rung, :data:`cases.report.study.COLUMNS`),
the JSON summary and ``study.png`` (error against wall time with the Pareto front and the automatic
choice; the tip-governed life's error against the life run's wall time).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from .plotting import pyplot
from .study import COLUMNS, StudyResult


def write_csv(res: StudyResult, path: Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for row in res.rows():
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def summary(res: StudyResult) -> dict:
    ref = res.reference
    rows = res.rows()
    chosen = next(r for r in rows if r["chosen"])
    return {
        "reference": ref.__dict__,
        "target": res.target,
        "chosen": res.chosen.label,
        "chosen_error": chosen["error"],
        "chosen_wall_s": chosen["wall_s"],
        "chosen_on_front": chosen["on_front"],
        "case_default": res.case_default.label,
        "front": [res.points[i].rung.label for i in res.front],
        "seconds": res.seconds,
        "quick": res.quick,
        **res.meta,
    }


MARKERS = {"plate": "s", "sector": "o", "turn": "D", "turns": "^"}
COLOURS = {"HexS2": "tab:blue", "Hex2": "tab:orange", "TetP2": "tab:green", "TetP1": "tab:red", "": "k"}
FLOOR = 1e-6


def plot(res: StudyResult, path: Path) -> None:
    """``study.png``: the structural error against the wall time per evaluation (left), the tip-governed
    life's error against the life run's wall time (right); the automatic choice starred on both."""
    plt = pyplot()
    rows = res.rows()
    ch = next(i for i, p in enumerate(res.points) if p.rung == res.chosen)
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.5))
    _cost_panel(axes[0], res, rows, ch)
    _legend_keys(axes[0])
    handles, labels = axes[0].get_legend_handles_labels()
    axes[0].grid(True, which="both", alpha=0.3)
    _life_panel(axes[1], res, rows, ch)
    fig.suptitle(
        f"flightlife model ladder study ({'quick' if res.quick else 'full'}); reference "
        f"{res.reference.family}, Richardson order weld {res.reference.order_weld:.2f}, "
        f"tip {res.reference.order_tip:.2f}",
        fontsize=9,
    )
    fig.legend(handles, labels, loc="lower center", ncol=6, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0.0, 0.1, 1.0, 0.96))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _cost_panel(ax, res: StudyResult, rows: list[dict], ch: int) -> None:
    """Every rung's structural error against its wall time, the Pareto front, the automatic choice (``ch``)
    and the case's own model, against the target."""
    for row, p in zip(rows, res.points):
        out = "not a choice" in p.note
        ax.loglog(
            max(p.wall_s, 1e-5),
            max(row["error"], FLOOR),
            MARKERS[p.rung.model],
            color=COLOURS[p.rung.element],
            ms=6,
            alpha=0.85,
            mfc="none" if out else None,
        )
    fr = [res.points[i] for i in res.front]
    ax.loglog(
        [max(p.wall_s, 1e-5) for p in fr],
        [max(rows[i]["error"], FLOOR) for i in res.front],
        "k-",
        lw=1.2,
        label="Pareto front",
    )
    ax.loglog(
        max(res.points[ch].wall_s, 1e-5),
        max(rows[ch]["error"], FLOOR),
        "*",
        ms=20,
        mfc="none",
        mec="k",
        mew=1.5,
        label=f"automatic choice at target {res.target:g}: {res.chosen.label}",
    )
    de = next(i for i, p in enumerate(res.points) if p.rung == res.case_default)
    ax.loglog(
        max(res.points[de].wall_s, 1e-5),
        max(rows[de]["error"], FLOOR),
        "P",
        ms=13,
        mfc="none",
        mec="0.4",
        label=f"case's fem.* model: {res.case_default.label}",
    )
    ax.axhline(res.target, color="0.5", ls="--", lw=0.8)
    ax.set_xlabel("wall time per evaluation (s, all load cases, topology cached)")
    ax.set_ylabel("relative error, max(weld stress, tip deflection)")
    ax.set_title(f"structure on the worn flight at {res.reference.state_hours:,.0f} h")


def _legend_keys(ax) -> None:
    """The legend's keys: a colour per element, a marker per model, hollow for no choice."""
    for el, c in COLOURS.items():
        if el:
            ax.plot([], [], "o", color=c, label=el)
    for m, mk in MARKERS.items():
        ax.plot([], [], mk, color="0.5", label=m if m != "turns" else "open turns")
    ax.plot([], [], "o", color="0.5", mfc="none", label="hollow: not a choice (refused, or outside validity)")


def _life_panel(ax, res: StudyResult, rows: list[dict], ch: int) -> None:
    """The tip-governed life's error against the life run's wall time (x at 1: the life never tripped)."""
    for row, p in zip(rows, res.points):
        e = row["life_tip_error"]
        if math.isfinite(p.life_wall_s) and math.isfinite(e):
            ax.loglog(p.life_wall_s, max(e, FLOOR), MARKERS[p.rung.model], color=COLOURS[p.rung.element], ms=6)
        elif math.isfinite(p.life_wall_s):
            ax.loglog(p.life_wall_s, 1.0, "x", color=COLOURS[p.rung.element], ms=6)
    if math.isfinite(res.points[ch].life_wall_s) and math.isfinite(rows[ch]["life_tip_error"]):
        ax.loglog(
            res.points[ch].life_wall_s, max(rows[ch]["life_tip_error"], FLOOR), "*", ms=20, mfc="none", mec="k", mew=1.5
        )
    ax.set_xlabel("wall time of the life run (s)")
    ax.set_ylabel("relative error of the predicted life")
    ax.set_title("life, tip-deflection-governed variant (x at 1: never trips)")
    ax.grid(True, which="both", alpha=0.3)
