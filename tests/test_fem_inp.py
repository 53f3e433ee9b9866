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


def _parse_deck(text: str):
    """Independent minimal reader of the deck: nodes, C3D10 elements, clamped set, equations, loads."""
    blocks = re.split(r"^\*", text, flags=re.M)
    nodes, elems, shaft, eqs, loads = {}, [], [], [], []
    for b in blocks:
        head, _, body = b.partition("\n")
        key = head.split(",")[0].strip().upper()
        rows = [r for r in body.strip().splitlines() if r.strip()]
        if key == "NODE":
            for r in rows:
                i, x, y, z = r.split(",")
                nodes[int(i)] = (float(x), float(y), float(z))
        elif key == "ELEMENT":
            for r in rows:
                elems.append([int(v) for v in r.split(",")[1:]])
        elif key == "NSET" and "SHAFT" in head:
            shaft += [int(v) for r in rows for v in r.split(",")]
        elif key == "EQUATION":
            k = 0
            while k < len(rows):
                n = int(rows[k])
                vals = rows[k + 1].split(",")
                eqs.append([(int(vals[3 * j]), int(vals[3 * j + 1]), float(vals[3 * j + 2])) for j in range(n)])
                k += 2
        elif key == "CLOAD":
            for r in rows:
                i, d, v = r.split(",")
                loads.append((int(i), int(d), float(v)))
    return nodes, elems, shaft, eqs, loads


@pytest.mark.parametrize("ends", ["open", "helical"])
def test_deck_resolves_to_the_same_displacements(tmp_path, ends):
    """Re-solve the exported C3D10 deck with stock skfem (asm, its own P2 basis, constraints
    rebuilt from *BOUNDARY and *EQUATION as written): the vertex displacements equal fem.solve's."""
    from scipy.spatial import cKDTree
    import scipy.sparse as sps
    from scipy.sparse.linalg import spsolve
    from skfem import Basis, ElementTetP2, ElementVector, MeshTet, asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    sm = sector(nr=4, nc=3, nl=2, extent_deg=12.0, tet=True)
    mat = fem.Material()
    path = tmp_path / "deck.inp"
    write_inp(path, sm, mat, LOADS, element="TetP2", ends=ends)
    nodes, elems, shaft, eqs, loads = _parse_deck(path.read_text())
    xyz = np.array([nodes[i] for i in sorted(nodes)])
    corners = np.array(elems)[:, :4] - 1
    used = np.unique(corners)
    remap = np.full(xyz.shape[0], -1)
    remap[used] = np.arange(used.size)
    m = MeshTet(xyz[used].T, remap[corners].T)
    vb = Basis(m, ElementVector(ElementTetP2()), intorder=2)
    k = asm(linear_elasticity(*lame_parameters(mat.youngs_modulus_pa, mat.poisson_ratio)), vb).tocsr()
    sb = Basis(m, ElementTetP2())
    dist, node_of_dof = cKDTree(xyz).query(sb.doflocs.T)
    assert dist.max() < 1e-12
    dof_of_node = np.empty(xyz.shape[0], dtype=int)
    dof_of_node[node_of_dof] = np.arange(sb.N)
    n = 3 * sb.N
    f = np.zeros(n)
    for i, d, v in loads:
        f[3 * dof_of_node[i - 1] + d - 1] += v
    fixed = np.zeros(n, dtype=bool)
    for i in shaft:
        fixed[3 * dof_of_node[i - 1] + np.arange(3)] = True
    dep = {3 * dof_of_node[e[0][0] - 1] + e[0][1] - 1: e for e in eqs}
    indep = [j for j in range(n) if not fixed[j] and j not in dep]
    col = {j: c for c, j in enumerate(indep)}
    rows, cols, vals = [], [], []
    for j in indep:
        rows.append(j), cols.append(col[j]), vals.append(1.0)
    for j, e in dep.items():
        for node, d, c in e[1:]:
            rows.append(j), cols.append(col[3 * dof_of_node[node - 1] + d - 1]), vals.append(-c / e[0][2])
    t = sps.csr_matrix((vals, (rows, cols)), shape=(n, len(indep)))
    u = t @ spsolve((t.T @ k @ t).tocsc(), t.T @ f)
    res = fem.solve(sm, mat, LOADS, element="TetP2", ends=ends)
    u_vert = u.reshape(-1, 3)[dof_of_node[: sm.mesh.nvertices]]
    assert np.abs(u_vert - res.displacement_m).max() <= 1e-8 * np.abs(res.displacement_m).max()
