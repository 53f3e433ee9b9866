"""The exported CalculiX/Abaqus deck reads back with meshio: counts, ordering, total load."""

from __future__ import annotations

import re

import meshio
import numpy as np
import pytest

import fem
from fem.inp import _C3D10_EDGES, _C3D20_EDGES, write_inp
from test_fem_support import sector

LOADS = fem.Loads(uniform_pressure_pa=5e3, angular_speed_rad_per_s=29.3, gravity_m_per_s2=9.81)


def _cload_total(text: str) -> np.ndarray:
    block = text.split("*CLOAD")[1].split("*")[0]
    tot = np.zeros(3)
    for line in block.strip().splitlines():
        node, dof, val = line.split(",")
        tot[int(dof) - 1] += float(val)
    return tot


@pytest.mark.parametrize("element,tet", [("HexS2", False), ("Hex2", False), ("TetP2", True)])
@pytest.mark.parametrize("ends", ["open", "helical"])
def test_inp_reads_back_with_meshio(tmp_path, element, tet, ends):
    sm = sector(nr=4, nc=3, nl=2, extent_deg=12.0, tet=tet)
    path = tmp_path / "flight.inp"
    info = write_inp(path, sm, fem.Material(), LOADS, element=element, ends=ends)
    back = meshio.read(path)
    ctype = "tetra10" if tet else "hexahedron20"
    n_el = sm.mesh.t.shape[1]
    n_nodes = sm.mesh.nvertices + sm.mesh.edges.shape[1]  # vertices and edge midpoints
    assert back.points.shape[0] == n_nodes == info["nodes"]
    assert [c.type for c in back.cells] == [ctype] and back.cells[0].data.shape[0] == n_el
    res = fem.solve(sm, fem.Material(), LOADS, element=element, ends=ends)
    text = path.read_text()
    assert _cload_total(text) == pytest.approx(res.applied_load_n, rel=1e-12, abs=1e-12)
    # Abaqus / VTK node order: mid-edge nodes at the midpoints of their corner pairs, positive volume
    c = back.cells[0].data
    x = back.points
    edges = _C3D10_EDGES if tet else _C3D20_EDGES
    nc = 4 if tet else 8
    for k, (a, b) in enumerate(edges):
        assert np.allclose(x[c[:, nc + k]], 0.5 * (x[c[:, a]] + x[c[:, b]]), atol=1e-12)
    i1, i2, i3 = (1, 2, 3) if tet else (1, 3, 4)
    vol = np.einsum("ij,ij->i", x[c[:, i1]] - x[c[:, 0]],
                    np.cross(x[c[:, i2]] - x[c[:, 0]], x[c[:, i3]] - x[c[:, 0]]))
    assert np.all(vol > 0)
    n_eq = len(re.findall(r"^\*EQUATION", text, flags=re.M))
    assert (n_eq == 1) == (ends == "helical") and (info["equations"] > 0) == (ends == "helical")
