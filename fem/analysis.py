"""``fem.solve``: deflection and stresses of one flight mesh under given loads.

What depends on the mesh topology only (DOF numbering, sparsity pattern and scatter map,
periodic pairing, the constraint transformation, the weld stations) is prepared once in
a :class:`Topology` and cached, so repeated solves on morphed meshes of the same
topology (the wear steps of the life loop) pay only for geometry-dependent work.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from skfem import MeshHex

from . import assembly, blocks
from .cache import LruCache, array_key
from .cells import Numbering, cell_values
from .constraints import match_periodic, rotation_z, transformation
from .elements import ElementSpec, element_spec
from .errors import FemError, out_of_range
from .facets import facet_points, facet_reference, facet_values, geometry_values, subset
from .loads import Loads, body_load, edge_load, facet_load, patch_facets
from .material import Material
from .meshlike import FlightMeshLike, HelicoidGeometry, underside_z
from .recovery import Stresses, stresses  # noqa: F401  (Stresses: its old place)
from .shaft import (  # noqa: F401
    ShaftForces,
    applied_moment,
    component_element_forces,
    dof_points,
    peak_by_offset,
    peaks,
    shaft_forces,
    shaft_gradients,
    weld_stations,
    weld_stress,
)
from .solvers import solve_spd
from .weld import WeldStress

ENDS = ("helical", "translation", "open")
#: What :func:`solve` recovers: every stress field ("all"); von Mises and its peaks ("peaks": principal NaN);
#: or only the displacement, tip, weld's linearised stress and resultants ("weld": fields None, peaks NaN).
RECOVER = ("all", "peaks", "weld")
REQUIRED_BOUNDARIES = ("carrying", "shaft", "outer")


@dataclass(frozen=True)
class StressResult:
    """Deflection and stresses of the flight (SI). Arrays: per mesh vertex or quadrature point."""

    tip_deflection_m: float  # largest |u| on the outer edge
    tip_axial_deflection_m: float  # the outer edge's u_z of largest magnitude (negative: down)
    weld_stress_pa: float  # linearised membrane + bending at the shaft: the failure stress
    weld_membrane_pa: float
    weld_bending_pa: float
    weld_corner_peak_pa: float  # raw singular corner peak (von Mises): reported, never used
    max_von_mises_pa: float  # over quadrature points and element vertices (includes the corner peak)
    max_principal_pa: float
    peak_away_from_weld_pa: float  # largest von Mises at r - r_i >= 2 t (the worn region)
    displacement_m: np.ndarray  # (n_vertices, 3)
    nodal_von_mises_pa: np.ndarray  # (n_vertices,)
    nodal_max_principal_pa: np.ndarray
    von_mises_qp_pa: np.ndarray  # (n_elements, n_qp)
    max_principal_qp_pa: np.ndarray
    weld: WeldStress
    dofs: int  # unknowns solved for (after clamping and periodicity)
    total_dofs: int
    solver: str
    element: str
    ends: str
    applied_load_n: np.ndarray  # resultant of all applied loads (3,)
    reaction_n: np.ndarray  # resultant of the clamp reactions (3,)
    seconds: dict = field(default_factory=dict)
    dof_displacement_m: np.ndarray = None  # (3 N,) every DOF of the quadratic basis (for fem.sections)
    applied_moment_nm: np.ndarray = None  # moment of the load vector about the origin (3,)
    reaction_moment_nm: np.ndarray = None  # moment of the clamp reactions about the origin (3,)
    away_offset_m: float = math.nan  # 2 t: the region of peak_away_from_weld_pa is r - r_i >= this
    peak_by_offset: tuple = None  # (offsets_m, peaks_pa): :func:`peak_by_offset` of von_mises_qp_pa

    def summary(self) -> dict:
        """The scalar results, JSON-ready."""
        keys = (
            "tip_deflection_m",
            "tip_axial_deflection_m",
            "weld_stress_pa",
            "weld_membrane_pa",
            "weld_bending_pa",
            "weld_corner_peak_pa",
            "max_von_mises_pa",
            "max_principal_pa",
            "peak_away_from_weld_pa",
            "dofs",
            "total_dofs",
            "solver",
            "element",
            "ends",
        )
        out = {k: getattr(self, k) for k in keys}
        out["applied_load_n"] = [float(v) for v in self.applied_load_n]
        out["reaction_n"] = [float(v) for v in self.reaction_n]
        out["applied_moment_nm"] = [float(v) for v in self.applied_moment_nm]
        out["reaction_moment_nm"] = [float(v) for v in self.reaction_moment_nm]
        out["seconds"] = dict(self.seconds)
        return out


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


def _check_mesh(flight_mesh: FlightMeshLike, spec: ElementSpec) -> None:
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
    _check_mesh(flight_mesh, spec)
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


def load_vector(flight_mesh: FlightMeshLike, basis, spec: ElementSpec, material: Material, loads: Loads):
    """Global load vector (3 N,), element body loads (or None), carrying-face loads and their facet
    values (:func:`carrying_values`: with a contact patch alone, only the facets it loads)."""
    mesh = flight_mesh.mesh
    g = flight_mesh.geometry
    f = np.zeros(3 * basis.N)
    fe_body = body_load(basis, loads, material.density_kg_per_m3)
    if fe_body is not None:
        np.add.at(f, assembly.vector_dofs(basis.element_dofs).ravel(), fe_body.ravel())
    fb = carrying_values(mesh, spec, loads, g)
    fe_face = facet_load(fb, loads, g)
    np.add.at(f, assembly.vector_dofs(fb.element_dofs).ravel(), fe_face.ravel())
    if loads.edge_line_load_n_per_m is not None:
        fo = facet_values(mesh, spec.make(), mesh.boundaries["outer"], spec.intorder)
        fe_edge = edge_load(fo, loads, float(flight_mesh.extent_rad), g)
        np.add.at(f, assembly.vector_dofs(fo.element_dofs).ravel(), fe_edge.ravel())
    return f, fe_body, fe_face, fb


def carrying_values(mesh, spec: ElementSpec, loads: Loads, geometry: HelicoidGeometry):
    """The facet values (``fem.facets.FacetValues``) of the carrying face that ``loads`` load: every
    facet, or with a contact patch alone (no traction, no uniform pressure) only the facets with a
    quadrature point inside the patch (``fem.loads.patch_facets``), the others' traction being exactly
    zero; picked on the quadrature points of the face's cached reference (its forward map only).
    The load vector is the whole face's to round-off (tests/test_fem_patch.py)."""
    ref = facet_reference(mesh, spec.make(), mesh.boundaries["carrying"], spec.intorder)
    if loads.patch is not None and loads.traction is None and loads.uniform_pressure_pa is None:
        ref = subset(ref, patch_facets(facet_points(mesh, ref), loads.patch, geometry))
    return geometry_values(mesh, ref)


def solve(
    flight_mesh: FlightMeshLike,
    material: Material,
    loads: Loads,
    ends: str = "helical",
    element: str = "HexS2",
    solver: str = "auto",
    recover: str = "all",
) -> StressResult:
    """Solve linear elasticity on ``flight_mesh`` clamped at ``shaft``, ``outer`` free.

    ``ends``: 'helical' (periodic sector or turn: u_end = R(extent) u_start), 'translation'
    (the same on whole turns, where R = I) or 'open'. ``element``: 'HexS2' (default),
    'Hex2', 'TetP2'. ``recover``: :data:`RECOVER`. Returns a :class:`StressResult`; ``seconds``
    splits assembly, solve and recovery (``topology`` is the part cached across morphed meshes).
    """
    if recover not in RECOVER:
        raise out_of_range("recover", recover, "one of " + ", ".join(repr(r) for r in RECOVER))
    sec = {}
    t0 = time.perf_counter()
    spec = element_spec(element)
    _check_mesh(flight_mesh, spec)
    mesh = flight_mesh.mesh
    t1 = time.perf_counter()
    topo = topology(flight_mesh, element, ends)
    t2 = time.perf_counter()
    sec["topology"] = t2 - t1
    basis = cell_values(mesh, spec.make(), topo.element_dofs, topo.n_scalar, intorder=spec.intorder)
    lam, mu = material.lame_lambda_pa, material.shear_modulus_pa
    # open ends: only the upper block triangle of K_r, which PARDISO reads (blocks.UpperScatter)
    k = blocks.stiffness(basis, topo.pattern if topo.upper is None else topo.upper, lam, mu)
    f, fe_body, fe_face, fb = load_vector(flight_mesh, basis, spec, material, loads)
    t3 = time.perf_counter()
    sec["assembly"] = (t1 - t0) + (t3 - t2)

    if topo.t is not None:
        kr = topo.reduction.reduce(k)
        ur, name = solve_spd(kr, topo.t.T @ f, solver)
        u = topo.t @ ur
    else:
        fr = topo.free
        ur, name = solve_spd(k, f[fr], solver, upper=True)
        u = np.zeros(3 * topo.n_scalar)
        u[fr] = ur
    t4 = time.perf_counter()
    sec["solve"] = t4 - t3

    res = _recover(flight_mesh, basis, topo, material, f, u, fe_body, fe_face, fb, recover)
    t5 = time.perf_counter()
    sec["recovery"] = t5 - t4
    sec["total"] = t5 - t0
    return StressResult(
        **res,
        dofs=topo.dofs,
        total_dofs=3 * topo.n_scalar,
        solver=name,
        element=spec.name,
        ends=ends,
        seconds=sec,
        dof_displacement_m=u,
    )


def _recover(
    flight_mesh: FlightMeshLike,
    basis,
    topo: Topology,
    material: Material,
    f,
    u,
    fe_body,
    fe_face,
    fb,
    recover: str = "all",
) -> dict:
    """Every result of a solved displacement ``u``: stresses, tip, weld, peaks, resultants (``recover``
    "weld": no stress field, peak or corner value; "peaks": no principal stress, :data:`RECOVER`)."""
    uu = u.reshape(-1, 3)
    tip = uu[topo.outer]
    i_tip = int(np.argmax(np.linalg.norm(tip, axis=1)))
    shaft = shaft_forces(basis, topo, material, u, fe_body, fe_face, fb)
    weld, t_root = weld_stress(flight_mesh, topo, shaft)
    r_sh, x_sh = shaft.forces, shaft.points.T  # the clamp reactions K u - f, by element and shaft DOF
    out = dict(
        tip_deflection_m=float(np.linalg.norm(tip[i_tip])),
        tip_axial_deflection_m=float(tip[int(np.argmax(np.abs(tip[:, 2]))), 2]),
        weld_stress_pa=weld.stress_pa,
        weld_membrane_pa=weld.membrane_pa,
        weld_bending_pa=weld.bending_pa,
        away_offset_m=2.0 * t_root,
        displacement_m=uu[: flight_mesh.mesh.nvertices].copy(),
        weld=weld,
        applied_load_n=f.reshape(-1, 3).sum(axis=0),
        reaction_n=r_sh.sum(axis=0),
        applied_moment_nm=applied_moment(basis, topo, f),
        reaction_moment_nm=np.cross(x_sh, r_sh).sum(axis=0),
    )
    if recover == "weld":
        return {**out, **dict.fromkeys(FIELD_VALUES, math.nan), **dict.fromkeys(FIELD_ARRAYS)}
    st = stresses(flight_mesh.mesh, basis, uu, material, principal=recover == "all")
    corner_peak, peak_away, by_offset = peaks(flight_mesh, basis, topo, st, t_root)
    return dict(
        out,
        weld_corner_peak_pa=corner_peak,
        max_von_mises_pa=float(max(st.von_mises_qp.max(), st.von_mises_vertex.max())),
        max_principal_pa=float(max(st.max_principal_qp.max(), st.max_principal_vertex.max())),
        peak_away_from_weld_pa=peak_away,
        peak_by_offset=by_offset,
        nodal_von_mises_pa=st.nodal_von_mises,
        nodal_max_principal_pa=st.nodal_max_principal,
        von_mises_qp_pa=st.von_mises_qp,
        max_principal_qp_pa=st.max_principal_qp,
    )


#: The StressResult values and arrays of the stress fields (NaN / None with ``recover="weld"``).
FIELD_VALUES = ("weld_corner_peak_pa", "max_von_mises_pa", "max_principal_pa", "peak_away_from_weld_pa")
FIELD_ARRAYS = (
    "peak_by_offset",
    "nodal_von_mises_pa",
    "nodal_max_principal_pa",
    "von_mises_qp_pa",
    "max_principal_qp_pa",
)
