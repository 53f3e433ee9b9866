"""``flight_3d.png``: the worn flight in 3-D, drawn with matplotlib's Agg (no VTK start-up).

The mesh's outer surface (every element face that belongs to one element only) is projected
orthographically along a view from the side and a little above, sorted far to near and painted in that
order (the painter's algorithm: the flight's faces are small and do not cross, so the nearest face wins
everywhere), each face coloured by the mean of its nodes' values and shaded by its angle to the view
(a light at the eye). The shaft is drawn as a grey cylinder of small faces sorted with the flight's; the
flight's faces on the shaft (the weld face, inside it) are left out. Drawn once by Agg with matplotlib,
which the other plots load anyway. Hand-written rather than pyvista (the brief's library for rendering)
because pyvista/VTK's start-up and off-screen render measured 0.9-1.8 s of the main job's 2-4 s
(issue 24 item 4; docs/benchmarks.md, the main job with every output).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plotting import colormap, drawn, figure

#: The six faces of a VTK hexahedron (corner order) and the four of a tetrahedron.
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
TET_FACES = np.array([[0, 2, 1, 1], [0, 1, 3, 3], [1, 2, 3, 3], [0, 3, 2, 2]])  # a triangle: its last node twice
#: From the side and a little above (the helix's rise over the turn reads clearly), z up.
VIEW = np.array([1.0, -1.0, 0.55])
#: The shaft's faces around and along it.
AROUND, ALONG = 64, 48


def round_range(lo: float, hi: float) -> tuple[float, float, int]:
    """(lo, hi, labels) widened to round values, for colour-bar ticks at round numbers."""
    span = max(hi - lo, 1e-12)
    step = 10 ** np.floor(np.log10(span / 4))
    for k in (1, 2, 2.5, 5, 10):
        if span / (k * step) <= 5:
            step *= k
            break
    lo_r, hi_r = np.floor(lo / step) * step, np.ceil(hi / step) * step
    return float(lo_r), float(hi_r), int(round((hi_r - lo_r) / step)) + 1


def surface_faces(points: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The boundary faces (corner node indices, 4 each; a triangle repeats its last node) of hexahedra
    (8 corners) or tetrahedra (4): the faces that occur in one cell only; and each one's outward normal
    (away from its cell's centre, whatever the node order)."""
    local = HEX_FACES if cells.shape[1] == 8 else TET_FACES
    faces = cells[:, local].reshape(-1, 4)
    owner = np.repeat(np.arange(len(cells)), len(local))
    _, first, counts = np.unique(np.sort(faces, axis=1), axis=0, return_index=True, return_counts=True)
    keep = first[counts == 1]
    faces, owner = faces[keep], owner[keep]
    q = points[faces]
    n = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    away = q.mean(axis=1) - points[cells[owner]].mean(axis=1)
    return faces, n * np.sign(np.einsum("ij,ij->i", n, away))[:, None]


def cylinder_faces(radius_m: float, z0: float, z1: float, n_around: int = AROUND, n_up: int = ALONG) -> np.ndarray:
    """Quadrilaterals (n, 4, 3) of a cylinder about z from ``z0`` to ``z1``, small enough to sort with the
    flight, then its top (``n_around`` triangles, their last node twice)."""
    a = np.linspace(0.0, 2 * np.pi, n_around + 1)
    z = np.linspace(z0, z1, n_up + 1)
    ring = np.stack([radius_m * np.cos(a), radius_m * np.sin(a)], axis=1)
    grid = np.meshgrid(np.arange(n_around), np.arange(n_up), indexing="ij")
    i, k = grid[0].ravel(), grid[1].ravel()
    corners = [(i, k), (i + 1, k), (i + 1, k + 1), (i, k + 1)]
    side = np.stack([np.column_stack([ring[ii], z[kk]]) for ii, kk in corners], axis=1)
    rim = np.column_stack([ring, np.full(n_around + 1, z1)])
    fan = np.stack([np.broadcast_to([0.0, 0.0, z1], (n_around, 3)), rim[:-1], rim[1:], rim[1:]], axis=1)
    return np.concatenate([side, fan])  # the side, then its top as a fan of triangles


def _camera() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The screen's right and up axes and the direction to the eye (unit vectors)."""
    eye = VIEW / np.linalg.norm(VIEW)
    right = np.cross(np.array([0.0, 0.0, 1.0]), eye)
    right /= np.linalg.norm(right)
    return right, np.cross(eye, right), eye


def _shade(normals: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """A light at the eye: 0.45 + 0.55 cos of each face's normal to the view."""
    return 0.45 + 0.55 * np.abs(normals @ eye) / np.maximum(np.linalg.norm(normals, axis=1), 1e-300)


def painted(
    points: np.ndarray,
    cells: np.ndarray,
    values: np.ndarray,
    clim: tuple[float, float],
    cmap,
    shaft_radius_m: float | None,
):
    """The faces to paint, far to near, those turned away from the eye left out (hidden behind the
    others of a closed surface): (2-D polygons (n, 4, 2), RGBA colours (n, 4))."""
    right, up, eye = _camera()
    faces, normals = surface_faces(points, cells)
    seen = normals @ eye > 0.0
    if shaft_radius_m:  # the weld face lies on the shaft: hidden inside it
        r = np.hypot(points[:, 0], points[:, 1])
        seen &= ~np.all(r[faces] <= shaft_radius_m * (1 + 1e-6), axis=1)
    faces, normals = faces[seen], normals[seen]
    quads = points[faces]
    norm = (values[faces].mean(axis=1) - clim[0]) / max(clim[1] - clim[0], 1e-300)
    rgba = cmap(np.clip(norm, 0.0, 1.0))
    if shaft_radius_m:
        z0, z1 = float(points[:, 2].min()), float(points[:, 2].max())
        pad = 0.075 * (z1 - z0)
        shaft = cylinder_faces(shaft_radius_m, z0 - pad, z1 + pad)
        outward = shaft.mean(axis=1) * np.array([1.0, 1.0, 0.0])  # the side's normals, radial
        outward[-AROUND:] = [0.0, 0.0, 1.0]  # its top's
        shaft, outward = shaft[outward @ eye > 0.0], outward[outward @ eye > 0.0]
        quads = np.concatenate([quads, shaft])
        normals = np.concatenate([normals, outward])
        rgba = np.concatenate([rgba, np.tile([0.75, 0.75, 0.75, 1.0], (len(shaft), 1))])
    rgba[:, :3] *= _shade(normals, eye)[:, None]
    order = np.argsort(quads.mean(axis=1) @ eye)  # far first
    flat = np.stack([quads @ right, quads @ up], axis=-1)[order]
    return flat, rgba[order]


@drawn
def render_flight(
    view, path: Path, title: str, shaft_radius_m: float | None = None, scalars: str = "von_mises"
) -> None:
    """A 3-D view of the worn flight ``view`` (a ``cases.report.paraview.ViewMesh``) coloured
    by von Mises, or by the sheet thickness (``scalars = "thickness"``, the failed quantity of the geometric
    criteria), with its colour bar at round values; the shaft grey where ``shaft_radius_m`` is
    given. Drawn once, by Agg (module doc)."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import Normalize

    if scalars == "thickness":
        name = next(n for n in view.point_data if n.startswith("thickness_"))
        values, bar, cmap = view.point_data[name] * 1e3, "thickness (mm)", colormap("viridis")
        title += "; colour: thickness"
    else:
        values, bar, cmap = view.point_data["von_mises_pa"] / 1e6, "von Mises (MPa)", colormap("turbo")
    lo, hi, n_labels = round_range(float(values.min()), float(values.max()))
    flat, rgba = painted(view.points, view.cells, values, (lo, hi), cmap, shaft_radius_m)
    fig = figure((8.0, 6.0))
    ax = fig.add_axes((0.02, 0.02, 0.8, 0.88))
    ax.add_collection(
        PolyCollection(flat, facecolors=rgba, edgecolors=rgba, linewidths=0.25, antialiased=False), autolim=False
    )  # the limits are set below (autolim would measure every path)
    ax.set_xlim(flat[..., 0].min(), flat[..., 0].max())
    ax.set_ylim(flat[..., 1].min(), flat[..., 1].max())
    ax.set_aspect("equal")
    ax.set_axis_off()
    fig.suptitle(title, fontsize=12 if len(title) <= 60 else 10, y=0.97)  # inside the frame
    cax = fig.add_axes((0.86, 0.15, 0.03, 0.65))
    from matplotlib.cm import ScalarMappable

    cb = fig.colorbar(ScalarMappable(Normalize(lo, hi), cmap), cax=cax, ticks=np.linspace(lo, hi, n_labels))
    cb.set_label(bar)
    fig.savefig(path, dpi=120)
