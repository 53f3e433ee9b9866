"""PNG plots of a sweep's results (matplotlib, Agg backend).

- ``life_map.png``: life over two swept keys. Where other swept keys vary too,
  each cell shows the shortest life over them (the worst case). A grid gives
  a heat map with one annotated cell per value pair; scattered designs (a
  Latin hypercube) give a scatter coloured by life.
- ``life_vs_<key>.png``: life against each swept key, one point per design,
  coloured by the governing criterion.
- ``pareto_throughput_life.png``: throughput estimate (``cases.sweep.throughput``)
  against life; the Pareto front (no other design has both more throughput and
  a longer life) is drawn as a line.
- ``design_check.png`` (a sweep with ``[requirements]``, :func:`design_check`): the life
  at the requirement's quantile against the mass flow and the power, failing designs grey,
  the front of the passing designs marked.

Only ``ok`` designs with a finite life are drawn.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .pareto import pareto_front
from .plotting import pyplot

LIFE = "life_hours"


def wide(values) -> bool:
    """Life spanning more than a factor 20: draw it on a log scale."""
    import numpy as np

    v = np.asarray(values, float)
    v = v[np.isfinite(v) & (v > 0)]
    return v.size > 1 and v.max() / v.min() > 20.0


def _slug(key: str) -> str:
    return key.replace(".", "-")


def usable(df):
    """Rows drawn: status ok and a finite life."""
    import numpy as np

    if LIFE not in df.columns:
        return df.iloc[0:0]
    life = df[LIFE].astype(float)
    return df[(df["status"] == "ok") & np.isfinite(life)]


def map_table(df, kx: str, ky: str):
    """The life map's data: the shortest life for each (kx, ky) pair, as a pivot table
    (rows ky, columns kx; NaN where no design has that pair)."""
    return df.pivot_table(index=ky, columns=kx, values=LIFE, aggfunc="min")


def is_grid(table) -> bool:
    """Draw as a heat map: at most 400 cells, at least half of them filled."""
    return table.size <= 400 and bool(table.notna().values.mean() >= 0.5)


def life_map(df, kx: str, ky: str, path: Path, dropped: int = 0) -> Path:
    import numpy as np

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=110)
    table = map_table(df, kx, ky)
    from matplotlib.colors import LogNorm, Normalize

    norm = LogNorm() if wide(table.values.ravel()) else Normalize()
    if is_grid(table):
        img = ax.imshow(table.values, origin="lower", aspect="auto", cmap="viridis", norm=norm)
        ax.set_xticks(range(table.shape[1]), [f"{v:g}" for v in table.columns])
        ax.set_yticks(range(table.shape[0]), [f"{v:g}" for v in table.index])
        for (i, j), v in np.ndenumerate(table.values):
            if np.isfinite(v):
                # one format for every cell (whole hours, thousands separated); dark text on the
                # light end of viridis, white on the dark end, so every label reads
                r, g, b, _ = img.cmap(img.norm(v))
                dark = 0.299 * r + 0.587 * g + 0.114 * b > 0.5
                ax.text(j, i, f"{v:,.0f}", ha="center", va="center", fontsize=7, color="k" if dark else "w")
    else:  # scattered designs: one point per (kx, ky) pair, its shortest life
        worst = table.stack().rename(LIFE).reset_index()
        img = ax.scatter(worst[kx], worst[ky], c=worst[LIFE], cmap="viridis", s=30, norm=norm)
    fig.colorbar(img, ax=ax, label="life [h]" + (" (min over other keys)" if _others(df, kx, ky) else ""))
    ax.set_xlabel(kx)
    ax.set_ylabel(ky)
    ax.set_title("flight life")
    return _finish(plt, fig, path, dropped)


def _others(df, kx, ky) -> bool:
    return len(df.groupby([kx, ky])) < len(df)


def life_vs_key(df, key: str, path: Path, dropped: int = 0) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    groups = df.groupby("governing_criterion") if "governing_criterion" in df.columns else [("life", df)]
    for name, g in groups:
        ax.scatter(g[key], g[LIFE], s=18, label=str(name))
    if wide(df[LIFE]):
        ax.set_yscale("log")
    ax.set_xlabel(key)
    ax.set_ylabel("life [h]")
    ax.legend(title="governing", fontsize=7)
    ax.grid(alpha=0.3)
    return _finish(plt, fig, path, dropped)


def pareto(df, path: Path, dropped: int = 0) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=110)
    q = df["throughput_kg_per_s"].to_numpy(float) * 3.6  # t/h
    t = df[LIFE].to_numpy(float)
    ax.scatter(q, t, s=16, color="0.6", label="designs")
    front = sorted(pareto_front(-q, -t), key=lambda i: q[i])  # most throughput and life
    ax.plot(q[front], t[front], "o-", color="C3", label="Pareto front")
    if wide(t):
        ax.set_yscale("log")
    ax.set_xlabel("throughput estimate [t/h]  (rho fill pi (r_a^2 - r_i^2) v_z)")
    ax.set_ylabel("life [h]")
    ax.legend()
    ax.grid(alpha=0.3)
    return _finish(plt, fig, path, dropped)


#: x axes of the design check's chart: (column, label, larger is better)
CHECK_AXES = (
    ("mass_flow_t_per_h", "mass flow [t/h]", True, "t/h"),
    ("power_kw", "drive power at the flight [kW]", False, "kW"),
    ("power_standard_kw", "DIN 15262 motor power [kW]", False, "kW"),
    ("flight_mass_kg", "flight mass [kg]", False, "kg"),
)


def design_check(df, reqs, path: Path) -> Path | None:
    """``design_check.png``: the life the requirement applies to (``design_life_hours``, else the
    nominal life) against the mass flow and a power (or the mass): failing designs grey, passing
    ones coloured, the Pareto front of the passing designs marked, every limit dashed."""
    import numpy as np

    done = df[(df["status"] == "ok") & df["verdict"].notna()] if "verdict" in df.columns else df.iloc[0:0]
    ycol = "design_life_hours" if "design_life_hours" in done.columns else LIFE
    axes = [a for a in CHECK_AXES if a[0] in done.columns and done[a[0]].notna().any()][:2]
    if done.empty or not axes or ycol not in done.columns:
        return None
    limits = {r.quantity: r.limit for r in reqs.items}
    plt = pyplot()
    fig, axs = plt.subplots(1, len(axes), figsize=(6.0 * len(axes), 4.8), dpi=110, squeeze=False)
    y = done[ycol].to_numpy(float)
    ok = (done["verdict"] == "pass").to_numpy()
    qlabel = (
        f"life at P{100 * reqs.life_quantile:g} of the prior [h]"
        if ycol == "design_life_hours" and reqs.life_quantile is not None
        else "life [h]"
    )
    for ax, (col, label, more, unit) in zip(axs[0], axes):
        x = done[col].to_numpy(float)
        ax.scatter(x[~ok], y[~ok], s=14, color="0.75", label=f"fail ({int((~ok).sum())})")
        ax.scatter(x[ok], y[ok], s=22, color="C0", label=f"pass ({int(ok.sum())})")
        idx = np.flatnonzero(ok)
        if idx.size:
            front = idx[pareto_front(-x[idx] if more else x[idx], -y[idx])]
            front = front[np.argsort(x[front])]
            ax.plot(x[front], y[front], "o-", color="C3", mfc="none", ms=8, label="front of the passing designs")
        if col in limits:
            ax.axvline(limits[col], color="k", ls="--", lw=0.8, label=f"limit {limits[col]:g} {unit}")
        if "design_life_hours" in limits:
            ax.axhline(
                limits["design_life_hours"],
                color="k",
                ls=":",
                lw=0.8,
                label=f"life limit {limits['design_life_hours']:g} h",
            )
        if wide(y):
            ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel(qlabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"design check: {int(ok.sum())} of {len(done)} designs pass", fontsize=10)
    return _finish(plt, fig, path, int((df["status"] != "pending").sum()) - len(done))


def _finish(plt, fig, path: Path, dropped: int) -> Path:
    """Lay out, add the footnote on designs not drawn, write, close."""
    fig.tight_layout()
    _note(fig, dropped)
    fig.savefig(path)
    plt.close(fig)
    return path


def _note(fig, dropped: int) -> None:
    if dropped:
        fig.text(
            0.01,
            0.01,
            f"{dropped} design(s) not drawn: failed, or no failure within the horizon",
            fontsize=7,
            color="0.4",
        )


def write_plots(
    df, swept_keys: Sequence[str], out_dir: str | Path, map_keys: tuple[str, str] | None = None
) -> list[Path]:
    """Write every plot the results allow; return their paths."""
    out = Path(out_dir)
    ok = usable(df)
    if ok.empty:
        return []
    # drawn: ok with a finite life; the others are counted in a footnote
    dropped = int((df["status"] != "pending").sum()) - len(ok)
    numeric = [k for k in swept_keys if k in ok.columns and ok[k].nunique() > 1]
    written = [life_vs_key(ok, k, out / f"life_vs_{_slug(k)}.png", dropped) for k in numeric]
    pair = map_keys or (tuple(numeric[:2]) if len(numeric) >= 2 else None)
    if pair:
        written.append(life_map(ok, pair[0], pair[1], out / "life_map.png", dropped))
    written.append(pareto(ok, out / "pareto_throughput_life.png", dropped))
    return written
