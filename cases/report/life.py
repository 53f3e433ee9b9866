"""Write a life prediction to its output folder: JSON summary, CSV history, plots.

Everything here reads a finished :class:`cases.life.LifePrediction`; nothing computes
physics. The folder is written through :func:`cases.report.outputs.staged_output`, so it is
complete or absent.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import scenes
from .outputs import json_text, staged_output
from .plotting import pyplot

if TYPE_CHECKING:  # pragma: no cover
    from ..life import LifePrediction

HISTORY_COLUMNS = (
    "hours",
    "min_thickness_m",
    "effective_outer_radius_m",
    "tip_deflection_m",
    "weld_stress_pa",
    "max_von_mises_pa",
)


def write_outputs(
    pred: LifePrediction, out_dir: Path, extra: dict, *, run_case=None, inspections=(), warnings=()
) -> float:
    """Every output of ``flightlife life`` into ``out_dir``, complete or not at all; returns the seconds.

    ``run_case``: the case the run used (the fitted rate after inspections): with it the thickness
    trend ``trend.png`` (``cases.report.trend_plot``, the readings ``inspections`` on it) is drawn;
    ``report.html`` (``cases.report.html``) is always written, with ``warnings`` in its inspection part."""
    t0 = time.perf_counter()
    with staged_output(out_dir) as d:
        write_history(pred, d / "history.csv")
        vtus = write_pvd(pred, d)
        plot_thickness(pred, d / "thickness.png")
        fy = (extra.get("case") or {}).get("material", {}).get("yield_strength_pa")  # issue 23: past yield marked
        primary = scenes.primary().name
        plot_margins(pred, d / "margins.png", scene=primary, yield_pa=fy)
        for scene in pred.scene_solves:  # every other scene: its own margins plot and its own ParaView series
            if scene != primary:
                plot_margins(pred, d / f"margins_{scene}.png", scene=scene, yield_pa=fy)
                write_pvd(pred, d, scene=scene)
        if vtus:
            i = pred.failure_index()
            s = pred.history[i]
            gov = pred.governing_criterion or "none"
            # issue 23: coloured by the failed quantity: the sheet thickness where a geometric criterion governs
            by = "thickness" if gov in ("thickness", "edge_recession") else "von_mises"
            render_flight(
                vtus[i],
                d / "flight_3d.png",
                f"worn flight at failure, {s.hours:,.0f} h ({gov})",
                shaft_radius_m=float(pred.radius_m[0]),
                scalars=by,
            )
        if run_case is not None:  # issue 23: the trend with the readings, the band and the plan's hours
            from .trend_plot import plot_trend

            plot_trend(pred, d / "trend.png", run_case, inspections, extra.get("plan"))
        from .html import life_report

        life_report(pred, extra, d, warnings)  # issue 23: one self-contained HTML page
        seconds = time.perf_counter() - t0
        extra = {**extra, "seconds": {**extra.get("seconds", {}), "outputs": seconds}}
        write_summary(pred, d / "summary.json", extra)  # last: its presence marks a complete folder
    return seconds


def history_header(basis: str) -> list[str]:
    """history.csv's columns: the thickness column names its basis (``min_thickness_normal_m``)."""
    return [c.replace("thickness_m", f"thickness_{basis}_m") for c in HISTORY_COLUMNS]


def write_history(pred: LifePrediction, path: Path) -> None:
    names = list(pred.criteria)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        own = [scenes.get(sc) for sc in pred.scene_solves]  # each scene's own demand columns
        w.writerow(
            history_header(pred.thickness_basis)
            + [c for sc in own for c in sc.history_columns]
            + [f"margin_{n}" for n in names]
        )
        for s in pred.history:
            w.writerow(
                [repr(float(getattr(s, c))) for c in HISTORY_COLUMNS]
                + [repr(v) for sc in own for v in sc.history_values(s.result(sc.name))]
                + [repr(float(s.margins[n])) for n in names]
            )


def write_summary(pred: LifePrediction, path: Path, extra: dict | None = None) -> None:
    body = pred.summary()
    if extra:
        body.update(extra)
    path.write_text(json_text(body))


def plot_thickness(pred: LifePrediction, path: Path) -> None:
    """Thickness profile t(r) at a dozen times from the start to the life, the last at the life
    itself (the governing trip); nothing after it (issue 23: the plant's question ends there)."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
    hist = pred.history[: pred.failure_index() + 1]
    picks = np.unique(np.linspace(0, len(hist) - 1, min(12, len(hist))).round().astype(int))
    cmap = plt.get_cmap("viridis")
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
    plt.close(fig)


def plot_margins(pred: LifePrediction, path: Path, scene: str | None = None, yield_pa: float | None = None) -> None:
    """The scene's stresses and deflection and its criteria's margins over time, with the trip times
    (``scene``: a registered scene's name; the scene draws its own demands, ``Scene.plot_demands``). Issue 23: the
    trip labels stay inside the frame; a margin that starts below 1 says so in its legend entry (the
    scene's load on the new flight, not wear); with ``yield_pa`` a stress above the yield strength is
    marked as a linear-elastic result past yield."""
    plt = pyplot()
    scene = scene or scenes.primary().name
    h = np.array([s.hours for s in pred.history])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True, constrained_layout=True)
    _demands_panel(ax1, pred, h, scene, yield_pa)
    _margins_panel(ax2, pred, h, scene)
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------- ParaView export
#: A full turn is drawn from the helical-periodic sector by repeating it (the periodic
#: solution is the same in every sector); more copies than this are thinned out.
MAX_COPIES = 360


def _demands_panel(ax1, pred: LifePrediction, h, scene: str, yield_pa: float | None) -> None:
    """The scene's stresses (left axis, with the allowable and where a stress passes yield) and its tip
    deflection (right axis) over time."""
    tip = scenes.get(scene).plot_demands(ax1, pred, h)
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
    ax1b.plot(h, tip, color="C3", label="tip deflection (um)")
    ax1.set_ylabel("stress (MPa)")
    ax1b.set_ylabel("tip deflection (um)", color="C3")
    lines, labels = ax1.get_legend_handles_labels()
    lines_b, labels_b = ax1b.get_legend_handles_labels()
    ax1.legend(lines + lines_b, labels + labels_b, loc="best", fontsize=8)
    ax1.grid(alpha=0.3)


def _margins_panel(ax2, pred: LifePrediction, h, scene: str) -> None:
    """The scene's criteria's margins over time, each trip marked and labelled inside the frame."""
    from ..life import SCENE

    styles = ("-", "--", "-.", ":")
    lo = 0.0
    for n, name in enumerate(c for c in pred.criteria if SCENE[c] == scene):
        m = np.array([s.margins[name] for s in pred.history])
        lo = min(lo, float(np.nanmin(m)))
        label = name
        if m[0] < 0.995:  # below 1 at the start: the scene's load on the new flight (not wear) uses it
            label += (
                f" (starts at {m[0]:.2f}: the {scene} load on the "
                f"{'new' if not pred.start_hours else 'inspected'} flight)"
            )
        # distinct colour and dash: curves that lie on each other (margins near 1) stay visible
        ax2.plot(h, m, label=label, color=f"C{n}", ls=styles[n % len(styles)], lw=1.6 - 0.2 * (n % 3))
        trip = pred.criteria[name].trip_hours
        if trip is not None:
            ax2.axvline(trip, color=f"C{n}", ls="--", lw=0.8)
            # x in data, y in axes fraction: the rotated label stays inside the frame at any margin range;
            # on the right of its line near the left edge, else on its left
            left = trip < h[0] + 0.08 * max(h[-1] - h[0], 1e-9)
            ax2.annotate(
                f"{name} trips, {trip:,.0f} h",
                (trip, 0.97),
                xycoords=ax2.get_xaxis_transform(),
                rotation=90,
                fontsize=7,
                color=f"C{n}",
                ha="left" if left else "right",
                va="top",
                xytext=(2 if left else -2, 0),
                textcoords="offset points",
            )
    ax2.axhline(0.0, color="k", lw=0.8)
    ax2.set_ylim(min(-0.05, lo - 0.05), 1.05)  # every margin's whole range
    ax2.set_xlabel("operating hours")
    ax2.set_ylabel("margin (1 = new, 0 = fails)")
    ax2.legend(fontsize=8, loc="lower left")
    ax2.grid(alpha=0.3)


def _view_mesh(fm, res, profile_t0_m, radius_m=None, hardfacing_left_m=None):
    """The solved mesh as a meshio.Mesh, a sector repeated around one full turn.

    Point data, named with the thickness basis b of the mesh (``normal``: the sheet, normal to
    the carrying face; ``axial``): ``thickness_<b>_m``, ``wear_depth_<b>_m`` (loss from the new
    flight's ``profile_t0_m``, a number or values on ``radius_m``), ``displacement_m`` (rotated
    with its copy), ``von_mises_pa`` and, with a hardfacing, ``hardfacing_left_<b>_m``
    (remaining overlay at the node's radius).
    """
    import math

    import meshio

    import mesh as meshpkg

    r = np.hypot(fm.mesh.p[0], fm.mesh.p[1])
    t = fm.profile(r)
    t0 = profile_t0_m if np.ndim(profile_t0_m) == 0 else np.interp(r, radius_m, profile_t0_m)
    b = fm.geometry.thickness_basis
    data = {
        f"thickness_{b}_m": t,
        f"wear_depth_{b}_m": t0 - t,
        "displacement_m": res.displacement_m,
        "von_mises_pa": res.nodal_von_mises_pa,
    }
    if hardfacing_left_m is not None:
        data[f"hardfacing_left_{b}_m"] = np.interp(r, radius_m, hardfacing_left_m)
    base = meshpkg.to_meshio(fm, data)
    extent = float(fm.extent_rad)
    copies = 1
    if extent < 2 * math.pi - 1e-9:
        copies = max(1, min(MAX_COPIES, int(round(2 * math.pi / extent))))
    if copies == 1:
        return base
    g = fm.geometry
    rise = g.sign * g.lead_per_rad_m * extent
    pts, cells, pdata = [], [], {k: [] for k in base.point_data}
    n = base.points.shape[0]
    block = base.cells[0]
    for k in range(copies):
        a = k * extent
        c, s = math.cos(a), math.sin(a)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        pts.append(base.points @ rot.T + np.array([0.0, 0.0, k * rise]))
        cells.append(block.data + k * n)
        for name, arr in base.point_data.items():
            pdata[name].append(arr @ rot.T if arr.ndim == 2 and arr.shape[1] == 3 else arr)
    cdata = {name: [np.concatenate([arrs[0]] * copies)] for name, arrs in base.cell_data.items()}
    return meshio.Mesh(
        points=np.concatenate(pts),
        cells=[(block.type, np.concatenate(cells))],
        point_data={k: np.concatenate(v) for k, v in pdata.items()},
        cell_data=cdata,
    )


#: How the .vtu fields differ from history.csv, written into every .pvd (ParaView shows the file's
#: comment in its information panel; docs/life.md says the same).
PVD_NOTE = (
    "<!-- timestep: operating hours, one per row of history.csv (steps/step_NNNN.vtu is row NNNN).\n"
    "     von_mises_pa: the nodal average of the element values; its maximum is below history.csv's\n"
    "     max_von_mises_pa, the maximum over quadrature points and element vertices (the weld corner\n"
    "     peak included).\n"
    "     The mesh ends where the sheet is thinner than 5 % of new (the meshed edge); history.csv's\n"
    "     effective_outer_radius_m is the wear model's edge (where the plate is worn through), so the\n"
    "     largest radius of a .vtu can be below it. -->"
)


def write_pvd(pred: LifePrediction, folder: Path, scene: str | None = None) -> list[Path]:
    """``flight.pvd`` and ``steps/step_NNNN.vtu`` per history entry (N = its index in history.csv);
    another scene (``jam``): ``<scene>.pvd`` and ``steps/<scene>_NNNN.vtu`` (the jam's open turn under the lump).

    Returns the path for every history entry (entries without fields are not written)."""
    import meshio

    scene = scene or scenes.primary().name
    primary = scene == scenes.primary().name
    steps = folder / "steps"
    steps.mkdir(exist_ok=True)
    entries = []
    written = []
    for i, s in enumerate(pred.history):
        name = f"{'step' if primary else scene}_{i:04d}.vtu"
        written.append(steps / name)
        fields = getattr(s.result(scene), "fields", None)
        if fields is None:
            continue
        fm, res = fields
        hf = s.hardfacing_left_m if pred.hardfacing_thickness_m > 0 else None
        t0 = pred.nominal_thickness_m if pred.nominal_profile_m is None else pred.nominal_profile_m
        meshio.write(steps / name, _view_mesh(fm, res, t0, pred.radius_m, hf))
        entries.append(f'    <DataSet timestep="{s.hours!r}" group="" part="0" file="steps/{name}"/>')
    (folder / ("flight.pvd" if primary else f"{scene}.pvd")).write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"{PVD_NOTE}\n  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n"
    )
    return written


def _headless_vtk() -> None:
    """Without an X display, let VTK render through EGL from the start instead of trying X first
    (which prints "bad X server connection" on every headless run; libEGL: install-system-deps.sh)."""
    import os

    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def _round_range(lo: float, hi: float) -> tuple[float, float, int]:
    """(lo, hi, labels) widened to round values, for colour-bar ticks at round numbers."""
    span = max(hi - lo, 1e-12)
    step = 10 ** np.floor(np.log10(span / 4))
    for k in (1, 2, 2.5, 5, 10):
        if span / (k * step) <= 5:
            step *= k
            break
    lo_r, hi_r = np.floor(lo / step) * step, np.ceil(hi / step) * step
    return float(lo_r), float(hi_r), int(round((hi_r - lo_r) / step)) + 1


def render_flight(
    vtu: Path, path: Path, title: str, shaft_radius_m: float | None = None, scalars: str = "von_mises"
) -> None:
    """A 3D view of the worn flight coloured by von Mises, or by the sheet thickness
    (``scalars = "thickness"``, the failed quantity of the geometric criteria; issue 23), with its
    scale (pyvista, off-screen): the flight fills the frame, the shaft is drawn (grey, when
    ``shaft_radius_m`` is given), the worn outer edge shows as the lit rim, and the colour bar has
    ticks at round values."""
    _headless_vtk()
    import pyvista as pv

    pv.OFF_SCREEN = True
    grid = pv.read(str(vtu))
    if scalars == "thickness":
        name = next(n for n in grid.point_data if n.startswith("thickness_"))
        field, bar, cmap = "thickness_mm", "thickness (mm)", "viridis"  # a short title: inside the frame
        grid[field] = grid[name] * 1e3
        title += "; colour: thickness"
    else:
        field, bar, cmap = "von_mises_mpa", "von Mises (MPa)", "turbo"
        grid[field] = grid["von_mises_pa"] / 1e6
    lo, hi, n_labels = _round_range(float(grid[field].min()), float(grid[field].max()))
    p = pv.Plotter(off_screen=True, window_size=(1000, 750))
    p.add_mesh(
        grid,
        scalars=field,
        cmap=cmap,
        show_edges=False,
        clim=(lo, hi),
        scalar_bar_args={
            "title": bar,
            "n_labels": n_labels,
            "fmt": "%.3g",
            "title_font_size": 16,
            "label_font_size": 14,
            "vertical": True,
            "position_x": 0.86,
            "position_y": 0.15,
            "height": 0.7,
            "width": 0.06,
        },
    )
    x0, x1, y0, y1, z0, z1 = grid.bounds
    if shaft_radius_m:
        p.add_mesh(
            pv.Cylinder(
                center=(0.0, 0.0, 0.5 * (z0 + z1)),
                direction=(0.0, 0.0, 1.0),
                radius=shaft_radius_m,
                height=1.15 * (z1 - z0),
            ),
            color="lightgrey",
        )
    p.add_text(title, font_size=12 if len(title) <= 48 else 10, position="upper_edge")  # inside the frame
    # from the side and a little above: the helix's rise over the turn reads clearly
    p.view_vector((1.0, -1.0, 0.55), viewup=(0.0, 0.0, 1.0))
    p.reset_camera()
    p.camera.zoom(1.35)
    p.screenshot(str(path))
    p.close()
