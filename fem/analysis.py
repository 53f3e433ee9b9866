"""``fem.solve``: deflection and stresses of one flight mesh under given loads.

:func:`solve` takes the mesh's cached :class:`~fem.topologies.Topology` (``fem.topologies``:
DOF numbering, sparsity pattern, periodic pairing, constraint transformation), assembles the
stiffness and the load vector on the morphed geometry, solves for the displacement and recovers
the results (tip, weld, stresses, peaks, resultants) into a :class:`StressResult`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import assembly, blocks
from .cells import cell_values
from .elements import ElementSpec, element_spec
from .errors import out_of_range
from .facets import facet_points, facet_reference, facet_values, geometry_values, subset
from .loads import Loads, body_load, edge_load, facet_load, patch_facets
from .material import Material
from .meshlike import FlightMeshLike, HelicoidGeometry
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
from .topologies import ENDS, TOPOLOGIES, Topology, check_mesh, dof_owner, topology  # noqa: F401  (old place)
from .weld import WeldStress

#: What :func:`solve` recovers: every stress field ("all"); von Mises and its peaks ("peaks": principal NaN);
#: or only the displacement, tip, weld's linearised stress and resultants ("weld": fields None, peaks NaN).
RECOVER = ("all", "peaks", "weld")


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
    dof_displacement_m: np.ndarray | None = None  # (3 N,) every DOF of the quadratic basis (for fem.sections)
    applied_moment_nm: np.ndarray | None = None  # moment of the load vector about the origin (3,)
    reaction_moment_nm: np.ndarray | None = None  # moment of the clamp reactions about the origin (3,)
    away_offset_m: float = math.nan  # 2 t: the region of peak_away_from_weld_pa is r - r_i >= this
    peak_by_offset: tuple | None = None  # (offsets_m, peaks_pa): :func:`peak_by_offset` of von_mises_qp_pa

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
        out["applied_moment_nm"] = _floats(self.applied_moment_nm)
        out["reaction_moment_nm"] = _floats(self.reaction_moment_nm)
        out["seconds"] = dict(self.seconds)
        return out


def _floats(a: np.ndarray | None) -> list[float] | None:
    return None if a is None else [float(v) for v in a]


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
    check_mesh(flight_mesh, spec)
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

    u, name = displacement(topo, k, f, solver)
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


def displacement(topo: Topology, k, f: np.ndarray, solver: str) -> tuple[np.ndarray, str]:
    """Every DOF's displacement (3 N,) of ``K u = f`` under the topology's constraints, and the
    solver's name: periodic ends solve ``T^T K T u_r = T^T f`` (u = T u_r), open ends the free DOFs of
    ``k`` (its upper block triangle) with the shaft's clamped at zero."""
    if topo.t is not None:
        if topo.reduction is None:
            raise ValueError("a periodic topology without its reduction (fem.topologies.Topology.reduction)")
        ur, name = solve_spd(topo.reduction.reduce(k), topo.t.T @ f, solver)
        return topo.t @ ur, name
    ur, name = solve_spd(k, f[topo.free], solver, upper=True)
    u = np.zeros(3 * topo.n_scalar)
    u[topo.free] = ur
    return u, name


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
