"""The thickness trend a plant reads: ``trend.png``.

Operating hours since new on x; the sheet thickness on y. The thick line is the model's thickness
at the radius that decides the life (where the thickness is nearest its limit at the governing
trip), with the band of the rate's 90 % interval (ln rate normal, ``plan.rate_sd_ln``; the time
scaling: t(T; s) = t(T s; 1)); every curve stops where it reaches the limit. The readings appear
at their hours, coloured by their radius, each on (or off) the model's curve at that radius (thin
lines of the same colour; at most eight radii are drawn, the readings' own when they are few).
The thickness limit, the last inspection, the replace-by hour and the next inspection are drawn
and labelled inside the frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..input import adapters
from .plotting import colormap, drawn, figure

Z90 = 1.6448536269514722
MAX_CURVES = 8


def _curve(wm, st, times_s: np.ndarray) -> np.ndarray:
    """Thickness at every radius of ``st`` for every time (closed form, ``cases.uncertainty.readings``;
    not through ``update``, whose scipy.stats import is most of a second)."""
    from ..uncertainty.readings import thickness_at

    return np.asarray(thickness_at(wm, st, times_s))


def _until_limit(h: np.ndarray, t: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """The curve up to where it reaches ``limit`` (that point interpolated), nothing after."""
    below = np.flatnonzero(t <= limit)
    if below.size == 0:
        return h, t
    k = int(below[0])
    if k == 0:
        return h[:1], t[:1]
    f = (t[k - 1] - limit) / max(t[k - 1] - t[k], 1e-300)
    return np.append(h[:k], h[k - 1] + f * (h[k] - h[k - 1])), np.append(t[:k], limit)


@drawn
def plot_trend(pred, path: Path, case, inspections: Sequence = (), plan: dict | None = None) -> None:
    """``trend.png`` (module doc). ``case``: the case the run used (the fitted rate after inspections)."""
    frac = pred.limits.get("min_thickness_fraction") or 0.5
    i_fail = pred.failure_index()
    s_fail = pred.history[i_fail]
    t0 = np.broadcast_to(
        pred.nominal_thickness_m if pred.nominal_profile_m is None else pred.nominal_profile_m, pred.radius_m.shape
    )
    ratio = np.asarray(s_fail.thickness_m) / (frac * t0)
    j = int(np.argmin(ratio))
    r_crit = float(pred.radius_m[j])
    limit_mm = float(frac * t0[j]) * 1e3
    end_h = max(pred.history[-1].hours, (pred.life_hours or 0.0) * 1.05, 1.0)
    if plan and plan.get("replace_by_hours"):
        end_h = max(end_h, plan["replace_by_hours"] * 1.05)
    h = np.linspace(0.0, end_h, 600)
    sd = (plan or {}).get("rate_sd_ln")
    centre = (plan or {}).get("rate_centre_ln") or 0.0

    fig = figure((7.5, 4.6))
    ax = fig.subplots()
    fig.subplots_adjust(left=0.09, right=0.97 if not inspections else 0.93, top=0.93, bottom=0.11)
    wm, st = adapters.wear_setup(case, np.array([r_crit]))
    t_mid = _curve(wm, st, h * 3600.0 * math.exp(centre))[:, 0] * 1e3
    if sd:
        lo = _curve(wm, st, h * 3600.0 * math.exp(centre + Z90 * sd))[:, 0] * 1e3
        hi = _curve(wm, st, h * 3600.0 * math.exp(centre - Z90 * sd))[:, 0] * 1e3
        ha, ta = _until_limit(h, hi, limit_mm)
        hb, tb = _until_limit(h, lo, limit_mm)
        ax.fill(
            np.concatenate([ha, hb[::-1]]),
            np.concatenate([ta, tb[::-1]]),
            color="0.8",
            alpha=0.7,
            lw=0,
            label="90 % band of the wear rate",
        )
    hm, tm = _until_limit(h, t_mid, limit_mm)
    ax.plot(hm, tm, color="k", lw=2.0, label=f"model at r = {r_crit * 1e3:.0f} mm (decides the life)")

    _readings(fig, ax, pred, case, inspections, h, frac, centre)
    ax.axhline(limit_mm, color="C3", ls="--", lw=1.0, label=f"thickness limit {limit_mm:.2f} mm")
    ymin = min(limit_mm * 0.9, ax.get_ylim()[0])
    ax.set_ylim(ymin, float(np.max(t0)) * 1e3 * 1.03)
    ax.set_xlim(0.0, end_h)
    _marks(ax, inspections, plan, end_h, ymin)
    ax.set_xlabel("operating hours since new")
    ax.set_ylabel(
        "sheet thickness normal to the face (mm)" if pred.thickness_basis == "normal" else "axial thickness (mm)"
    )
    ax.set_title("Thickness trend: model, band, readings and limit", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=110)


def _readings(fig, ax, pred, case, inspections: Sequence, h, frac: float, centre: float) -> None:
    """The readings coloured by radius, each radius's model curve to its limit, and the colour bar."""
    readings = [
        (float(r), float(t), float(i.operating_hours)) for i in inspections for r, t in zip(i.radius_m, i.thickness_m)
    ]
    if not readings:
        return
    radii = np.unique(np.round([r for r, _, _ in readings], 6))
    shown = radii if radii.size <= MAX_CURVES else np.quantile(radii, np.linspace(0, 1, MAX_CURVES // 2 + 1))
    rmin, rmax = float(pred.radius_m[0]), float(pred.radius_m[-1])
    cmap = colormap("viridis")

    def colour(r):
        return cmap((r - rmin) / max(rmax - rmin, 1e-12))

    wm_r, st_r = adapters.wear_setup(case, shown)
    tc = _curve(wm_r, st_r, h * 3600.0 * math.exp(centre)) * 1e3
    t0_r = adapters.nominal_thickness(case, shown) * frac * 1e3
    for k, r in enumerate(shown):
        hk, tk = _until_limit(h, tc[:, k], float(t0_r[k]))
        ax.plot(hk, tk, color=colour(r), lw=0.8, alpha=0.8)
    sc = ax.scatter(
        [x[2] for x in readings],
        [x[1] * 1e3 for x in readings],
        c=[x[0] * 1e3 for x in readings],
        cmap=cmap,
        vmin=rmin * 1e3,
        vmax=rmax * 1e3,
        edgecolors="k",
        linewidths=0.5,
        s=28,
        zorder=5,
        label="readings (colour: radius)",
    )
    cb = fig.colorbar(sc, ax=ax, pad=0.01)
    cb.set_label("reading radius (mm)")


def _marks(ax, inspections: Sequence, plan: dict | None, end_h: float, ymin: float) -> None:
    """The last inspection, the replace-by hour and the next inspection as labelled vertical lines."""
    marks = []
    if inspections:
        marks.append((inspections[-1].operating_hours, "last inspection", "0.3"))
    if plan and plan.get("replace_by_hours") is not None:
        marks.append((plan["replace_by_hours"], f"replace by ({100 * plan['risk']:.3g} % risk)", "C3"))
    if plan and plan.get("next_inspection_hours") is not None and plan["next_inspection_hours"] <= end_h:
        marks.append((plan["next_inspection_hours"], "next inspection", "C0"))
    y_text = ymin + 0.04 * (ax.get_ylim()[1] - ymin)
    for x, label, c in marks:
        ax.axvline(x, color=c, ls=":", lw=1.0)
        ax.annotate(
            f"{label}, {x:,.0f} h",
            (x, y_text),
            rotation=90,
            fontsize=7,
            color=c,
            ha="right",
            va="bottom",
            xytext=(-2, 0),
            textcoords="offset points",
            annotation_clip=True,
        )
