"""Export the solved model as a CalculiX / Abaqus input deck (``.inp``).

Nodes are the DOF locations of the quadratic element (vertices and edge midpoints),
elements C3D20 on hexahedra (HexS2 and Hex2 models; the 27-node element has no
CalculiX counterpart, so its face and body centre nodes are dropped) and C3D10 on
tetrahedra. Written: material (*ELASTIC, *DENSITY), the clamp at the shaft (*BOUNDARY),
periodic ends as *EQUATION (u_end - R u_start = 0), and every load as its consistent
nodal forces (*CLOAD: the traction, centrifugal and gravity loads integrated with the
element's own shape functions, which C3D20 / C3D10 share). An engineer can re-solve the
deck in their own FE code and compare (tests/test_fem_calculix.py does, with CalculiX 2.20).

Numbers on *CLOAD and *EQUATION lines are written with at most 20 characters: CalculiX
reads each field with a Fortran ``f20.0`` and silently truncates a longer one (measured,
ccx 2.20: ``1.234567890123456e-03``, 21 characters, was read as ``1.234567890123456e-0``,
1000 times too large; a negative one failed with "*ERROR reading *CLOAD").
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from skfem import Basis, MeshHex

from .constraints import match_periodic, rotation_z
from .elements import ELEMENTS, element_spec
from .errors import FemError
from .loads import Loads
from .material import Material
from .meshlike import FlightMeshLike, underside_z

# Abaqus reference coordinates (unit cube / unit tetrahedron) of the nodes, in order.
_C3D20_CORNERS = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float
)
_C3D20_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
_C3D10_CORNERS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
_C3D10_EDGES = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]


CCX_FIELD_CHARS = 20  # CalculiX reads a numeric field with f20.0


def ccx_real(value: float) -> str:
    """``value`` in at most 20 characters: 14 significant digits, 13 for a 3-digit exponent."""
    text = f"{float(value):.13e}"
    return text if len(text) <= CCX_FIELD_CHARS else f"{float(value):.12e}"


def _reference_nodes(corners, edges):
    mids = np.array([(corners[a] + corners[b]) / 2 for a, b in edges])
    return np.vstack([corners, mids])


def _permutation(ref_abaqus: np.ndarray, ref_skfem: np.ndarray) -> np.ndarray:
    """perm[i] = local skfem DOF at Abaqus node i (matched by reference coordinates)."""
    d = np.linalg.norm(ref_abaqus[:, None, :] - ref_skfem[None, :, :], axis=2)
    perm = np.argmin(d, axis=1)
    if not np.allclose(d[np.arange(len(perm)), perm], 0):  # pragma: no cover - element change
        raise RuntimeError("reference nodes do not match")
    return perm


def connectivity(basis, hexes: bool) -> np.ndarray:
    """Abaqus-ordered node indices (0-based scalar DOFs) per element, positive volume."""
    if hexes:
        ref = _reference_nodes(_C3D20_CORNERS, _C3D20_EDGES)
        mirror = ref.copy()
        mirror[:, [0, 1]] = mirror[:, [1, 0]]  # swap xi and eta: the other orientation
        sk = ELEMENTS["HexS2"].make().doflocs
    else:
        ref = _reference_nodes(_C3D10_CORNERS, _C3D10_EDGES)
        mirror = ref.copy()
        mirror[:, [0, 1]] = mirror[:, [1, 0]]
        sk = ELEMENTS["TetP2"].make().doflocs
    p1, p2 = _permutation(ref, sk), _permutation(mirror, sk)
    ed = basis.element_dofs.T  # (nel, nloc)
    c1, c2 = ed[:, p1], ed[:, p2]
    x = basis.doflocs
    if hexes:
        a, b, c = (x[:, c1[:, i]] - x[:, c1[:, 0]] for i in (1, 3, 4))
    else:
        a, b, c = (x[:, c1[:, i]] - x[:, c1[:, 0]] for i in (1, 2, 3))
    vol = np.einsum("ie,ie->e", a, np.cross(b.T, c.T).T)
    return np.where((vol > 0)[:, None], c1, c2)


def write_inp(
    path: str | Path,
    flight_mesh: FlightMeshLike,
    material: Material,
    loads: Loads,
    element: str = "HexS2",
    ends: str = "open",
    print_displacements: bool = False,
) -> dict:
    """Write the deck; return counts and the total load (N) for checking.

    ``print_displacements``: also request ``*NODE PRINT, NSET=NALL`` / ``U``, so CalculiX
    prints every nodal displacement to its ``.dat`` file (node ``i + 1`` is scalar DOF ``i``
    of the quadratic basis: the mesh vertices first, in mesh order).
    """
    from .analysis import ENDS, load_vector

    spec = element_spec(element)
    if ends not in ENDS:
        raise FemError(f"fem.ends = {ends!r}: allowed one of " + ", ".join(repr(e) for e in ENDS))
    hexes = isinstance(flight_mesh.mesh, MeshHex)
    quad = element_spec("HexS2" if hexes else "TetP2")  # the exported element's own space
    basis = Basis(flight_mesh.mesh, quad.make(), intorder=quad.intorder)
    f, _, _, _ = load_vector(flight_mesh, basis, quad, material, loads)
    conn = connectivity(basis, hexes) + 1
    shaft, eqs, rot = _supports(flight_mesh, basis, ends)
    x = basis.doflocs
    lines = [
        "*HEADING",
        f"flightlife fem export: {spec.name} model as {quad.inp_type}, ends {ends}, SI units",
        "*NODE, NSET=NALL",
    ]
    lines += [f"{i + 1}, {x[0, i]:.12e}, {x[1, i]:.12e}, {x[2, i]:.12e}" for i in range(basis.N)]
    lines += _element_lines(quad.inp_type, conn)
    lines += _material_lines(material)
    ids = [str(i + 1) for i in shaft]
    lines += ["*NSET, NSET=SHAFT"] + [", ".join(ids[i : i + 16]) for i in range(0, len(ids), 16)]
    lines += ["*BOUNDARY", "SHAFT, 1, 3, 0.0"]
    lines += _equation_lines(eqs, rot)
    ff = f.reshape(-1, 3)
    lines += _step_lines(ff, print_displacements)
    Path(path).write_text("\n".join(lines), encoding="ascii")
    return {
        "nodes": int(basis.N),
        "elements": int(conn.shape[0]),
        "element_type": quad.inp_type,
        "total_load_n": ff.sum(axis=0),
        "equations": 3 * len(eqs),
        "clamped_nodes": int(shaft.size),
    }


def _supports(
    flight_mesh: FlightMeshLike, basis, ends: str
) -> tuple[np.ndarray, list[tuple[int, int]], np.ndarray | None]:
    """The clamped DOFs (the shaft's; with periodic ends also those paired with one), the periodic
    (start, end) DOF pairs of the other ends and the rotation that maps a start DOF onto its end one."""
    shaft = basis.get_dofs(flight_mesh.mesh.boundaries["shaft"]).all()
    if ends == "open":
        return shaft, [], None
    mesh, x = flight_mesh.mesh, basis.doflocs
    start = basis.get_dofs(mesh.boundaries["start"]).all()
    end = basis.get_dofs(mesh.boundaries["end"]).all()
    ext = float(flight_mesh.extent_rad)
    tol_m = 1e-6 * float(np.ptp(mesh.p, axis=1).max())
    slaves = match_periodic(x, start, end, ext, underside_z(flight_mesh.geometry, ext), tol_m)
    clamped = np.zeros(basis.N, dtype=bool)
    clamped[shaft] = True
    both = clamped[start] | clamped[slaves]
    clamped[slaves[both]] = True
    return np.flatnonzero(clamped), list(zip(start[~both], slaves[~both])), rotation_z(ext)


def _material_lines(material: Material) -> list[str]:
    """``*MATERIAL`` (elastic constants, density) and the flight's solid section of it."""
    return [
        "*MATERIAL, NAME=STEEL",
        "*ELASTIC",
        f"{material.youngs_modulus_pa:.6e}, {material.poisson_ratio:.6f}",
        "*DENSITY",
        f"{material.density_kg_per_m3:.6e}",
        "*SOLID SECTION, ELSET=FLIGHT, MATERIAL=STEEL",
    ]


def _step_lines(forces: np.ndarray, print_displacements: bool) -> list[str]:
    """The static step: every nonzero nodal force component (``forces`` (N, 3)) as ``*CLOAD``, and the
    outputs asked for (displacements and stresses to file, the shaft's reactions printed)."""
    nz = np.nonzero(np.abs(forces) > 0)
    lines = ["*STEP", "*STATIC", "*CLOAD"]
    lines += [f"{n + 1}, {d + 1}, {ccx_real(forces[n, d])}" for n, d in zip(*nz)]
    lines += ["*NODE FILE", "U", "*EL FILE", "S", "*NODE PRINT, NSET=SHAFT", "RF"]
    if print_displacements:
        lines += ["*NODE PRINT, NSET=NALL", "U"]
    return lines + ["*END STEP", ""]


def _element_lines(inp_type: str, conn: np.ndarray) -> list[str]:
    """``*ELEMENT`` with each element's nodes (1-based), at most 16 numbers to a line."""
    lines = [f"*ELEMENT, TYPE={inp_type}, ELSET=FLIGHT"]
    per_line = 15
    for e in range(conn.shape[0]):
        ids = [str(e + 1)] + [str(v) for v in conn[e]]
        first, rest = ids[: per_line + 1], ids[per_line + 1 :]
        lines.append(", ".join(first) + ("," if rest else ""))
        if rest:
            lines.append(", ".join(rest))
    return lines


def _equation_lines(eqs: list[tuple[int, int]], rot: np.ndarray | None) -> list[str]:
    """``*EQUATION``: each periodic pair's three components, the slave = rot @ the master."""
    if not eqs or rot is None:  # open ends: no pairs, no rotation
        return []
    lines = ["*EQUATION"]
    for m_, s_ in eqs:
        for i in range(3):
            terms = [(s_ + 1, i + 1, 1.0)] + [(m_ + 1, j + 1, -rot[i, j]) for j in range(3) if abs(rot[i, j]) > 1e-15]
            lines.append(str(len(terms)))
            lines.append(", ".join(f"{n}, {d}, {ccx_real(c)}" for n, d, c in terms))
    return lines
