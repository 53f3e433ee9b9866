"""``fem.topologies``: what a solve needs of a mesh's topology only, built once and cached.

A :class:`Topology` holds the DOF numbering, the sparsity pattern and its scatter map, the
periodic pairing or the clamp's elimination, the constraint transformation and the shaft's
elements, for one mesh connectivity, element and end condition. :func:`topology` keeps them
in :data:`TOPOLOGIES` (memory) and an open model's in ``fem.store`` (disk), so repeated solves
on morphed meshes of the same topology (the wear steps of the life loop) pay only for the
geometry-dependent work in ``fem.analysis``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import MeshHex

from . import assembly, blocks
from .cache import LruCache, array_key
from .cells import Numbering
from .constraints import match_periodic, rotation_z, transformation
from .elements import ElementSpec, element_spec
from .errors import FemError, out_of_range
from .meshlike import FlightMeshLike, underside_z

ENDS = ("helical", "translation", "open")
REQUIRED_BOUNDARIES = ("carrying", "shaft", "outer")


@dataclass(frozen=True)
class Topology:
    """Everything that depends on the mesh connectivity, element and end conditions only."""

    spec: ElementSpec
    ends: str
    n_scalar: int
    edofs: np.ndarray  # (nel, 3 nb) global vector DOFs per element
    pattern: blocks.BlockPattern
    t: sp.csr_matrix | None  # u = T u_r (periodic); None: plain elimination
    free: np.ndarray  # free vector DOFs (used when t is None)
    shaft: np.ndarray  # scalar DOFs on the shaft (clamped)
    outer: np.ndarray  # scalar DOFs on the outer edge
    shaft_elements: np.ndarray  # elements with a DOF on the shaft
    shaft_local: np.ndarray  # (n_shaft_elements, nb) bool: local DOF on the shaft
    shaft_facets: np.ndarray
    reduction: blocks.Reduction | None = None  # K_r = T^T K T (or K[free][:, free]) on node blocks
    upper: blocks.UpperScatter | None = None  # open ends: K_r's upper block triangle from the element blocks
    dof_owner: np.ndarray | None = None  # (2, N): one (element, local DOF) of each scalar DOF

    @property
    def element_dofs(self) -> np.ndarray:
        """Scalar DOFs per element (nb, nel), skfem's ``Basis.element_dofs``."""
        return self.edofs[:, 0::3].T // 3

    @property
    def dofs(self) -> int:
        return int(self.t.shape[1] if self.t is not None else self.free.size)


#: Topologies by mesh connectivity, element and ends; a full-turn topology holds its scatter
#: map (4 bytes per element-matrix entry), so only a few are kept.
TOPOLOGIES: LruCache[Topology] = LruCache(4)


def _turns(extent_rad: float) -> float:
    return extent_rad / (2.0 * math.pi)


def check_mesh(flight_mesh: FlightMeshLike, spec: ElementSpec) -> None:
    mesh = flight_mesh.mesh
    kind = "hex" if isinstance(mesh, MeshHex) else "tet"
    if kind != spec.mesh_kind:
        raise FemError(
            f"fem.element = {spec.name!r}: needs a {spec.mesh_kind} mesh, got {kind}; "
            f"allowed {'HexS2 or Hex2' if kind == 'hex' else 'TetP2'} on this mesh"
        )
    missing = [b for b in REQUIRED_BOUNDARIES if b not in (mesh.boundaries or {})]
    if missing:
        raise FemError(
            f"mesh.boundaries = {sorted(mesh.boundaries or {})}: missing {missing}; "
            f"allowed meshes from mesh.build_flight"
        )


def topology(flight_mesh: FlightMeshLike, element: str = "HexS2", ends: str = "helical", basis=None) -> Topology:
    """The cached :class:`Topology` of ``flight_mesh`` (built on first use)."""
    spec = element_spec(element)
    if ends not in ENDS:
        raise out_of_range("fem.ends", ends, "one of " + ", ".join(repr(e) for e in ENDS))
    check_mesh(flight_mesh, spec)
    mesh = flight_mesh.mesh
    g = flight_mesh.geometry
    extent = float(flight_mesh.extent_rad)
    key = (array_key(mesh.t), mesh.p.shape, spec.name, ends, round(extent, 12), float(g.pitch_m), g.handedness)
    if ends == "open" and basis is None:  # kept on disk between processes too (fem.store)
        return TOPOLOGIES.get(key, lambda: _stored_topology(flight_mesh, spec))
    return TOPOLOGIES.get(key, lambda: _build_topology(flight_mesh, spec, ends, basis))


#: A topology that took at least this long to build is written to ``fem.store`` (the open turn of
#: the jam scene: 38-45 ms; an open sector of a few elements is rebuilt in about 1 ms).
STORE_MIN_BUILD_S = 0.005


def _stored_topology(flight_mesh: FlightMeshLike, spec: ElementSpec) -> Topology:
    """An open model's topology from ``fem.store``, else built (and stored when it took a while):
    it depends on the connectivity, the clamped and free boundaries and the element only."""
    from . import store

    mesh = flight_mesh.mesh
    parts = (
        np.asarray(mesh.t),
        np.asarray(mesh.boundaries["shaft"]),
        np.asarray(mesh.boundaries["outer"]),
        mesh.p.shape,
        spec.name,
    )
    arrays = store.load("topology", parts)
    if arrays is not None:
        try:
            return _topology_from_arrays(arrays, spec)
        except (KeyError, ValueError, TypeError):  # a file of another layout: build it again
            pass
    t0 = time.perf_counter()
    topo = _build_topology(flight_mesh, spec, "open", None)
    if time.perf_counter() - t0 >= STORE_MIN_BUILD_S:
        store.save("topology", parts, _topology_arrays(topo))
    return topo


def _node_pattern_arrays(prefix: str, p: blocks.NodePattern) -> dict:
    return {f"{prefix}.n": np.asarray(p.n), f"{prefix}.indptr": p.indptr, f"{prefix}.indices": p.indices}


def _node_pattern(a: dict, prefix: str) -> blocks.NodePattern:
    return blocks.NodePattern(int(a[f"{prefix}.n"]), a[f"{prefix}.indptr"], a[f"{prefix}.indices"])


def _topology_arrays(t: Topology) -> dict:
    """An open model's :class:`Topology` as named arrays (``fem.store``), :func:`_topology_from_arrays`' input."""
    r, u = t.reduction, t.upper
    if r is None or u is None:
        raise ValueError(f"fem.store keeps open topologies only, got ends = {t.ends!r} (no reduction or upper scatter)")
    return {
        "n_scalar": np.asarray(t.n_scalar),
        "edofs": t.edofs,
        "free": t.free,
        "shaft": t.shaft,
        "outer": t.outer,
        "shaft_elements": t.shaft_elements,
        "shaft_local": t.shaft_local,
        "shaft_facets": t.shaft_facets,
        "pattern.pos": t.pattern.pos,
        **_node_pattern_arrays("pattern.nodes", t.pattern.nodes),
        "reduction.keep": r.keep,
        "reduction.target": r.target,
        "reduction.rot_left": r.rot_left,
        "reduction.rot_right": r.rot_right,
        "reduction.rotation": r.rotation,
        "reduction.one_to_one": np.asarray(r.one_to_one),
        **_node_pattern_arrays("reduction.reduced", r.reduced),
        "upper.columns": u.columns,
        "upper.target": u.target,
        "upper.per_element": np.asarray(u.per_element),
        **_node_pattern_arrays("upper.upper", u.upper),
        "dof_owner": t.dof_owner,
    }


def _topology_from_arrays(a: dict, spec: ElementSpec) -> Topology:
    red = blocks.Reduction(
        keep=a["reduction.keep"],
        target=a["reduction.target"],
        rot_left=a["reduction.rot_left"],
        rot_right=a["reduction.rot_right"],
        rotation=a["reduction.rotation"],
        reduced=_node_pattern(a, "reduction.reduced"),
        one_to_one=bool(a["reduction.one_to_one"]),
    )
    upper = blocks.UpperScatter(
        _node_pattern(a, "upper.upper"), a["upper.columns"], a["upper.target"], int(a["upper.per_element"])
    )
    return Topology(
        spec,
        "open",
        int(a["n_scalar"]),
        a["edofs"],
        blocks.BlockPattern(_node_pattern(a, "pattern.nodes"), a["pattern.pos"]),
        None,
        a["free"],
        a["shaft"],
        a["outer"],
        a["shaft_elements"],
        a["shaft_local"],
        a["shaft_facets"],
        red,
        upper,
        a["dof_owner"],
    )


def _build_topology(flight_mesh: FlightMeshLike, spec: ElementSpec, ends: str, basis) -> Topology:
    mesh = flight_mesh.mesh
    g = flight_mesh.geometry
    extent = float(flight_mesh.extent_rad)
    if ends == "translation" and abs(_turns(extent) - round(_turns(extent))) > 1e-9:
        raise FemError(
            f"fem.ends = 'translation': needs whole turns, extent = "
            f"{math.degrees(extent):g} deg; allowed a multiple of 360 deg (or ends = 'helical')"
        )
    if basis is None:  # numbering and DOF locations only: no CellBasis (fem.cells.Numbering)
        basis = Numbering(mesh, spec.make())
    n = basis.N
    edofs = assembly.vector_dofs(basis.element_dofs)
    pat = blocks.element_pattern(basis.element_dofs.T, n)
    shaft = _facet_dofs(basis, mesh.boundaries["shaft"])
    outer = _facet_dofs(basis, mesh.boundaries["outer"])
    if ends == "open":
        mask = np.ones(3 * n, dtype=bool)
        mask[(3 * shaft[:, None] + np.arange(3)).ravel()] = False
        t, free = None, np.flatnonzero(mask)
        red = blocks.reduction(pat, *blocks.node_map(n, np.flatnonzero(mask[0::3])), None)
    else:
        for b in ("start", "end"):
            if b not in mesh.boundaries:
                raise FemError(f"fem.ends = {ends!r}: mesh has no {b!r} boundary; allowed 'open' for this mesh")
        start = _facet_dofs(basis, mesh.boundaries["start"])
        end = _facet_dofs(basis, mesh.boundaries["end"])
        shift = underside_z(g, extent)
        size = float(np.ptp(mesh.p, axis=1).max())
        slaves = match_periodic(basis.doflocs, start, end, extent, shift, 1e-6 * size)
        t, indep = transformation(n, shaft, start, slaves, rotation_z(extent))
        free = np.empty(0, dtype=np.int64)
        red = blocks.reduction(pat, *blocks.node_map(n, indep, start, slaves), rotation_z(extent))
    on_shaft = np.zeros(n, dtype=bool)
    on_shaft[shaft] = True
    sel = on_shaft[basis.element_dofs]  # (nb, nel)
    shaft_elements = np.flatnonzero(sel.any(axis=0))
    return Topology(
        spec,
        ends,
        n,
        edofs,
        pat,
        t,
        free,
        shaft,
        outer,
        shaft_elements,
        sel[:, shaft_elements].T.copy(),
        np.asarray(mesh.boundaries["shaft"]),
        red,
        blocks.upper_scatter(pat, red) if ends == "open" else None,
        dof_owner(basis.element_dofs, n),
    )


def dof_owner(element_dofs: np.ndarray, n: int) -> np.ndarray:
    """(2, n): for each scalar DOF one element holding it and its local index there (of ``element_dofs``
    (nb, nel)), a consistent pair from the flat position a nel + e."""
    nb, nel = element_dofs.shape
    at = np.zeros(n, dtype=np.int64)
    at[element_dofs.ravel()] = np.arange(nb * nel)
    local, element = np.divmod(at, nel)
    return np.stack([element, local])


def _facet_dofs(basis, facets) -> np.ndarray:
    """The sorted DOFs on ``facets``: ``fem.cells.Numbering.facet_dofs``, or a stock basis' ``get_dofs``."""
    fast = getattr(basis, "facet_dofs", None)
    return fast(facets) if fast is not None else basis.get_dofs(facets).all()
