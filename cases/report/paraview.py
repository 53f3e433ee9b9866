"""The ParaView series of a life run: ``flight.pvd`` and ``steps/step_NNNN.vtu``, one per solved row.

A ``.vtu`` holds a solve's fields (displacement, von Mises) on the worn mesh it was solved on, so one
is written for every row of history.csv where the scene was solved (``cases.report.history.solved_rows``),
named by that row (``steps/step_NNNN.vtu`` is row NNNN), and ``flight.pvd`` lists them at their hours:
the start, every trip (the life among them), the end, and each step where a structural margin could
trip. A row without a solve has no stress field to show, so it has no file (its wear state is in
history.csv); ParaView's time slider steps through the solved states. Another scene (``jam``):
``<scene>.pvd`` and ``steps/<scene>_NNNN.vtu``, its own solves.
"""

from __future__ import annotations

import base64
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import scenes
from .history import solved_rows

if TYPE_CHECKING:  # pragma: no cover
    from ..life import LifePrediction

#: A full turn is drawn from the helical-periodic sector by repeating it (the periodic
#: solution is the same in every sector); more copies than this are thinned out.
MAX_COPIES = 360


@dataclass(frozen=True, eq=False)
class ViewMesh:
    """A mesh as ParaView reads it: points, one block of cells in VTK's node order, point and cell data."""

    points: np.ndarray  # (n, 3)
    cell_type: str  # "hexahedron" or "tetra"
    cells: np.ndarray  # (m, 8 or 4)
    point_data: dict
    cell_data: dict


def view_mesh(fm, res, profile_t0_m, radius_m=None, hardfacing_left_m=None) -> ViewMesh:
    """The solved mesh, a sector repeated around one full turn (rotated and lifted by its lead).

    Point data, named with the thickness basis b of the mesh (``normal``: the sheet, normal to
    the carrying face; ``axial``): ``thickness_<b>_m``, ``wear_depth_<b>_m`` (loss from the new
    flight's ``profile_t0_m``, a number or values on ``radius_m``), ``displacement_m`` (rotated
    with its copy), ``von_mises_pa`` and, with a hardfacing, ``hardfacing_left_<b>_m``
    (remaining overlay at the node's radius). Cell data: ``subdomain`` (0 base, 1 hardfacing).
    """
    import mesh as meshpkg

    p = fm.mesh.p
    r = np.hypot(p[0], p[1])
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
    kind, cells = meshpkg.vtk_cells(fm)
    sub = np.zeros(cells.shape[0], dtype=np.int32)
    if "hardfacing" in fm.mesh.subdomains:
        sub[fm.mesh.subdomains["hardfacing"]] = 1
    extent = float(fm.extent_rad)
    copies = 1
    if extent < 2 * math.pi - 1e-9:
        copies = max(1, min(MAX_COPIES, int(round(2 * math.pi / extent))))
    g = fm.geometry
    a = np.arange(copies) * extent
    c, s = np.cos(a)[:, None], np.sin(a)[:, None]

    def turned(v):  # (n, 3) -> (copies * n, 3): each copy rotated about z by its angle
        x, y = c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]
        return np.stack([x, y, np.broadcast_to(v[:, 2], x.shape)], axis=-1).reshape(-1, 3)

    pts = turned(p.T)
    pts[:, 2] += np.repeat(np.arange(copies) * g.sign * g.lead_per_rad_m * extent, p.shape[1])
    pdata = {k: turned(v) if v.ndim == 2 and v.shape[1] == 3 else np.tile(v, copies) for k, v in data.items()}
    conn = (cells[None] + p.shape[1] * np.arange(copies)[:, None, None]).reshape(-1, cells.shape[1])
    return ViewMesh(pts, kind, conn, pdata, {"subdomain": np.tile(sub, copies)})


#: VTK's cell type numbers.
VTK_TYPES = {"hexahedron": 12, "tetra": 10}
_VTK_DTYPES = {"f8": "Float64", "i8": "Int64", "i4": "Int32", "u1": "UInt8"}


def _data_array(name: str, a: np.ndarray) -> str:
    """One DataArray, binary: zlib-compressed (level 1: docs/benchmarks.md) in
    VTK's block layout, base64, UInt64 header."""
    a = np.ascontiguousarray(a)
    raw = a.tobytes()
    block = 1 << 16
    chunks = [zlib.compress(raw[i : i + block], 1) for i in range(0, max(len(raw), 1), block)]
    last = len(raw) - (len(chunks) - 1) * block
    head = np.array([len(chunks), block, last, *map(len, chunks)], dtype="<u8").tobytes()
    comps = f' NumberOfComponents="{a.shape[1]}"' if a.ndim == 2 else ""
    kind = _VTK_DTYPES[a.dtype.str[1:]]
    return (
        f'<DataArray type="{kind}" Name="{name}"{comps} format="binary">'
        f"{base64.b64encode(head).decode()}{base64.b64encode(b''.join(chunks)).decode()}</DataArray>"
    )


def write_vtu(path: Path, m: ViewMesh) -> None:
    """``m`` as a VTK XML unstructured grid (``.vtu``, what ParaView and meshio read), no meshio import.

    Written here rather than with meshio (the brief's library for mesh I/O) because meshio's import and
    its compression measured 0.2-0.5 s of the main job (issue 24 item 4; docs/benchmarks.md); the files
    are read back with meshio in tests/test_life.py and tests/test_user_outputs.py)."""
    n, k = m.cells.shape
    pd = "".join(_data_array(name, np.asarray(v, dtype="<f8")) for name, v in m.point_data.items())
    cd = "".join(_data_array(name, np.asarray(v, dtype="<i4")) for name, v in m.cell_data.items())
    path.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64" compressor="vtkZLibDataCompressor">\n<UnstructuredGrid>\n'
        f'<Piece NumberOfPoints="{len(m.points)}" NumberOfCells="{n}">\n'
        f"<Points>{_data_array('Points', np.asarray(m.points, dtype='<f8'))}</Points>\n"
        f"<Cells>{_data_array('connectivity', m.cells.astype('<i8').ravel())}"
        f"{_data_array('offsets', np.arange(k, k * n + 1, k, dtype='<i8'))}"
        f"{_data_array('types', np.full(n, VTK_TYPES[m.cell_type], dtype='u1'))}</Cells>\n"
        f"<PointData>{pd}</PointData>\n<CellData>{cd}</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )


#: How the .vtu fields differ from history.csv, written into every .pvd (ParaView shows the file's
#: comment in its information panel; the README's outputs paragraph says the same).
PVD_NOTE = (
    "<!-- timestep: operating hours of a row of history.csv where the scene was solved (steps/step_NNNN.vtu\n"
    "     is row NNNN; a row without a solve has no file: its solved_<scene> column is 0).\n"
    "     von_mises_pa: the nodal average of the element values; its maximum is below history.csv's\n"
    "     max_von_mises_pa, the maximum over quadrature points and element vertices (the weld corner\n"
    "     peak included).\n"
    "     The mesh ends where the sheet is thinner than 5 % of new (the meshed edge); history.csv's\n"
    "     effective_outer_radius_m is the wear model's edge (where the plate is worn through), so the\n"
    "     largest radius of a .vtu can be below it. -->"
)


def step_mesh(pred: LifePrediction, i: int, scene: str):
    """The :class:`ViewMesh` of history row ``i``'s solve of ``scene`` (:func:`view_mesh`), or None where the
    row kept no fields of a solve of it."""
    s = pred.history[i]
    fields = getattr(s.result(scene), "fields", None)
    if fields is None or not s.solved_in(scene):  # a row without a solve carries an earlier solve's fields
        return None
    fm, res = fields
    hf = s.hardfacing_left_m if pred.hardfacing_thickness_m > 0 else None
    t0 = pred.nominal_thickness_m if pred.nominal_profile_m is None else pred.nominal_profile_m
    return view_mesh(fm, res, t0, pred.radius_m, hf)


def write_pvd(
    pred: LifePrediction, folder: Path, scene: str | None = None, meshes: dict | None = None
) -> dict[int, Path]:
    """``flight.pvd`` and ``steps/step_NNNN.vtu`` for every row N solved in the first scene; another
    scene (``jam``): ``<scene>.pvd`` and ``steps/<scene>_NNNN.vtu`` (the jam's open turn under the lump).
    ``meshes``: row -> a :func:`step_mesh` already built (written as it is).

    Returns the path of every row written, by row."""
    scene = scene or scenes.primary().name
    primary = scene == scenes.primary().name
    steps = folder / "steps"
    steps.mkdir(exist_ok=True)
    entries = []
    written: dict[int, Path] = {}
    for i in np.flatnonzero(solved_rows(pred, scene)).tolist():
        m = (meshes or {}).get(i) or step_mesh(pred, i, scene)
        if m is None:  # an exact value (no solve, no mesh)
            continue
        name = f"{'step' if primary else scene}_{i:04d}.vtu"
        write_vtu(steps / name, m)
        written[i] = steps / name
        entries.append(f'    <DataSet timestep="{pred.history[i].hours!r}" group="" part="0" file="steps/{name}"/>')
    (folder / ("flight.pvd" if primary else f"{scene}.pvd")).write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"{PVD_NOTE}\n  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n"
    )
    return written
