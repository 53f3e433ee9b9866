"""PNG plots of a life distribution (matplotlib, Agg backend).

- ``life_cdf.png``: the empirical CDF of the sampled lives (or remaining lives), P5 / P50 /
  P95 marked, and the deterministic life (the case's nominal values) as a vertical line;
  lives beyond ``life.max_hours`` are off the right edge (the CDF stays below 1).
- ``sensitivity.png``: first-order and total Sobol' indices per uncertain key with their
  confidence intervals.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .plotting import pyplot


def life_cdf(
    lives_h: np.ndarray,
    path: Path,
    *,
    nominal_h: float | None,
    quantiles: Mapping[str, Any],
    title: str,
    xlabel: str = "life (operating hours)",
) -> Path:
    plt = pyplot()
    x = np.sort(np.asarray(lives_h, dtype=float))
    n = x.size
    fin = x[np.isfinite(x)]
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    if fin.size:
        ax.step(
            np.concatenate([[fin[0]], fin]),
            np.concatenate([[0.0], np.arange(1, fin.size + 1) / n]),
            where="post",
            color="C0",
            label=f"sampled ({n} samples)",
        )
    for name, q in quantiles.items():
        h = q.get("hours") if isinstance(q, Mapping) else q
        if h is not None:
            ax.axvline(h, color="0.6", lw=0.8, ls=":")
            ax.annotate(name, (h, 0.02), rotation=90, fontsize=8, color="0.35", ha="right")
    if nominal_h is not None:
        ax.axvline(nominal_h, color="C3", lw=1.5, label=f"deterministic {nominal_h:,.0f} h")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("probability of failure by then")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def sensitivity(sens: Mapping[str, Any], path: Path, title: str) -> Path:
    plt = pyplot()
    keys = list(sens["indices"])
    idx = sens["indices"]
    y = np.arange(len(keys))
    fig, ax = plt.subplots(figsize=(7, 0.5 * len(keys) + 1.6), dpi=110)
    for off, kind, color in ((-0.18, "first", "C0"), (0.18, "total", "C1")):
        v = np.array([idx[k][kind] for k in keys])
        ci = np.array([idx[k][f"{kind}_ci"] for k in keys])
        err = np.abs(np.vstack([v - ci[:, 0], ci[:, 1] - v]))
        ax.barh(
            y + off,
            v,
            height=0.34,
            color=color,
            xerr=err,
            capsize=3,
            label=f"{kind} order ({round(100 * sens['level'])} % CI)",
        )
    ax.set_yticks(y, keys, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("Sobol' index of the life")
    ax.axvline(0, color="k", lw=0.6)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
