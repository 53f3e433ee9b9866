"""``write_mesh``: a flight mesh to .msh / .vtu / .xdmf with meshio, point and cell data included."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import bad
from .flightmesh import BOUNDARIES, FlightMesh
from .grid import HEX_CORNERS

FORMATS = {".msh": "gmsh", ".vtu": "vtu", ".xdmf": "xdmf"}

#: skfem MeshHex1 local node -> VTK/Gmsh hexahedron order (bottom face counter-clockwise, then top).
_VTK_HEX = [
    next(n for n, c in enumerate(HEX_CORNERS.tolist()) if c == list(v))
    for v in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
]


def vtk_cells(fm: FlightMesh) -> tuple[str, np.ndarray]:
    """The mesh's cells as VTK orders their nodes: ("hexahedron" or "tetra", connectivity (n_elements, 8 or 4))."""
    t = fm.mesh.t
    if t.shape[0] == 8:
        return "hexahedron", np.ascontiguousarray(t[_VTK_HEX].T)
    return "tetra", np.ascontiguousarray(t.T)


def to_meshio(fm: FlightMesh, point_data: dict | None = None, cell_data: dict | None = None):
    """A ``meshio.Mesh``: one cell block, the subdomain as integer cell data ``subdomain``
    (0 base, 1 hardfacing), and the given data (arrays of length n_nodes / n_elements)."""
    import meshio

    m = fm.mesh
    n_nodes, n_el = m.p.shape[1], m.t.shape[1]
    cells = [vtk_cells(fm)]
    sub = np.zeros(n_el, dtype=np.int32)
    if "hardfacing" in m.subdomains:
        sub[m.subdomains["hardfacing"]] = 1
    cdata = {"subdomain": [sub]}
    for name, arr in (cell_data or {}).items():
        a = np.asarray(arr)
        if a.shape[0] != n_el:
            raise bad(f"cell_data[{name!r}]", a.shape, f"an array with {n_el} rows (one per element)")
        cdata[name] = [a]
    pdata = {}
    for name, arr in (point_data or {}).items():
        a = np.asarray(arr)
        if a.shape[0] != n_nodes:
            raise bad(f"point_data[{name!r}]", a.shape, f"an array with {n_nodes} rows (one per node)")
        pdata[name] = a
    return meshio.Mesh(points=np.ascontiguousarray(m.p.T), cells=cells, point_data=pdata, cell_data=cdata)


def boundary_point_tags(fm: FlightMesh) -> dict[str, np.ndarray]:
    """0/1 node indicator per boundary name (written as point data so viewers can show the tags)."""
    n = fm.mesh.p.shape[1]
    out = {}
    for name in BOUNDARIES:
        flag = np.zeros(n, dtype=np.int32)
        flag[np.unique(fm.mesh.facets[:, fm.mesh.boundaries[name]])] = 1
        out[f"tag_{name}"] = flag
    return out


def check_path(path) -> str:
    """The meshio format for ``path``'s suffix, or a MeshError."""
    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise bad("path", str(path), "a file name ending in " + ", ".join(FORMATS))
    return fmt


def write_mesh(path, fm: FlightMesh, point_data: dict | None = None, cell_data: dict | None = None) -> Path:
    """Write ``fm`` to ``path`` (.msh, .vtu or .xdmf by suffix); boundary tags go in as point data."""
    p = Path(path)
    fmt = check_path(p)
    pd = {**boundary_point_tags(fm), **(point_data or {})}
    mio = to_meshio(fm, pd, cell_data)
    if fmt == "gmsh":
        # gmsh needs integer physical/geometrical tags per cell. Binary: meshio 5.3.5's ASCII
        # writer prints numpy 2 scalars as "np.float64(1.0)" in $NodeData (unreadable).
        n_el = fm.mesh.t.shape[1]
        mio.point_data = {k: np.asarray(v, dtype=float) for k, v in mio.point_data.items()}
        mio.cell_data = {k: [np.asarray(v[0], dtype=float)] for k, v in mio.cell_data.items()}
        mio.cell_data["gmsh:physical"] = [mio.cell_data["subdomain"][0] + 1]
        mio.cell_data["gmsh:geometrical"] = [np.ones(n_el, dtype=np.int32)]
        mio.write(p, file_format="gmsh", binary=True)
    else:
        mio.write(p, file_format=fmt)
    return p
