"""The weld's and the shaft's side of a solve: the nodal forces of the elements at the shaft (the clamp
reactions without a product of the whole K with u), the applied moment, the weld stations and their
linearised stress, and the stress peaks away from the weld (``fem.analysis.solve`` calls them)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import assembly
from .facets import (
    facet_areas,
)
from .material import Material
from .meshlike import FlightMeshLike, HelicoidGeometry, underside_z
from .recovery import (
    cauchy_stress,
)
from .weld import WeldStress, linearised

if TYPE_CHECKING:
    from .recovery import Stresses
    from .topologies import Topology


def _angles(x: np.ndarray, start_rad: float, geometry: HelicoidGeometry, t_mid: float) -> np.ndarray:
    """Unwrapped angle from the start face of points x (3, k) of the flight (``t_mid``: the
    height above the underside the points are unwrapped about)."""
    th = np.mod(np.arctan2(x[1], x[0]) - start_rad, 2.0 * math.pi)
    if geometry.pitch_m > 0.0:
        absolute = th + start_rad
        k = np.round(((x[2] - t_mid) / (geometry.sign * geometry.lead_per_rad_m) - absolute) / (2.0 * math.pi))
        th = th + 2.0 * math.pi * k
    return th


@dataclass(frozen=True)
class ShaftForces:
    """The nodal forces K_e u_e - f_e of the elements at the shaft, one row per (element, local DOF on
    the shaft): summed, they are the clamp reactions K u - f (only these elements reach the shaft)."""

    forces: np.ndarray  # (m, 3)
    points: np.ndarray  # (3, m) the DOF's location
    element: np.ndarray  # (m,) its position in ``Topology.shaft_elements``


def shaft_forces(basis, topo: Topology, material: Material, u, fe_body, fe_face, fb) -> ShaftForces:
    """The :class:`ShaftForces` of the displacement ``u`` (the shaft elements' nodal forces
    K_e u_e, :func:`component_element_forces`, the element loads taken off). The reactions come from them instead of a product of the whole K with u (the
    open model's K is never assembled: ``fem.blocks.UpperScatter``)."""
    se = topo.shaft_elements
    lam, mu = material.lame_lambda_pa, material.shear_modulus_pa
    qe = component_element_forces(
        shaft_gradients(basis, se), basis.dx[se], u.reshape(-1, 3)[basis.element_dofs[:, se].T], lam, mu
    )
    pos = _shaft_position(topo, basis.dx.shape[0])
    if fe_body is not None:
        qe -= fe_body[se]
    face_el = fb.tind
    hit = pos[face_el] >= 0
    np.add.at(qe, pos[face_el[hit]], -fe_face[hit])
    qe = qe.reshape(se.size, -1, 3)
    el_idx, loc = np.nonzero(topo.shaft_local)
    return ShaftForces(qe[el_idx, loc], dof_points(basis, se[el_idx], loc), el_idx)


def weld_stress(flight_mesh: FlightMeshLike, topo: Topology, shaft: ShaftForces) -> tuple[WeldStress, float]:
    """(the linearised weld stress from the element nodal forces at the shaft DOFs, the root
    thickness t_root measured on the mesh)."""
    zeta, t_root = _root_section(flight_mesh, shaft.points)
    station, area, centres = weld_stations(flight_mesh, topo, t_root)
    return linearised(shaft.forces, shaft.points, zeta, station[shaft.element], area, centres), t_root


def _by_component(grads: np.ndarray) -> np.ndarray:
    """Gradients (nel, nq, nb, 3) (``assembly.scalar_gradients``) as [e, a, (j, q)] (nel, nb, 3 nq)."""
    nel, nq, nb, dim = grads.shape
    return grads.transpose(0, 2, 3, 1).reshape(nel, nb, dim * nq)


def component_element_forces(g: np.ndarray, dx: np.ndarray, u_local: np.ndarray, lam, mu) -> np.ndarray:
    """The elements' nodal forces K_e u_e (nel, 3 nb), in the vector-DOF order ``3 a + i``, as the
    internal forces q_ai = sum_q w_q sigma_ij dphi_a/dx_j of the stress of ``u_local`` (nel, nb, 3),
    without forming the (3 nb)^2 matrices; from the gradients by component, g[e, a, (j, q)] =
    dphi_a/dx_j at point q (:func:`shaft_gradients`), one (nb x 3 nq) matrix per element that both
    batched products read:
    H[e, i, (j, q)] = u_e^T g_e, then q_e = g_e S_e with S[e, (j, q), i] = w_q sigma_ij."""
    nel, nb, m = g.shape
    h = np.matmul(u_local.transpose(0, 2, 1), g).reshape(nel, 3, 3, -1).transpose(0, 3, 1, 2)  # [e, q, i, j]
    sig = cauchy_stress(h, lam, mu)  # symmetric in i, j
    sw = (sig * dx[:, :, None, None]).transpose(0, 3, 1, 2).reshape(nel, m, 3)  # [e, (j, q), i]
    return np.matmul(g, sw).reshape(nel, -1)


def shaft_gradients(basis, elements: np.ndarray) -> np.ndarray:
    """The scalar gradients of ``elements`` by component (nel, nb, 3 nq), [e, a, (j, q)]
    (:func:`component_element_forces`): from a ``fem.cells.CellValues``' (nb, 3, nel, nq) one gather of
    runs of nq values (a stock basis: ``assembly.scalar_gradients`` first)."""
    g = getattr(basis, "grads", None)
    if g is None:
        return _by_component(assembly.scalar_gradients(basis, elements))
    nb, dim, _, nq = g.shape
    return g.transpose(2, 0, 1, 3)[elements].reshape(len(elements), nb, dim * nq)


def dof_points(basis, elements: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Locations (dim, m) of the local DOFs ``local`` of ``elements`` (m,): the geometric map at the
    element's reference DOF points (``fem.cells.CellValues.doflocs`` for those DOFs only, to round-off;
    a stock basis: its ``doflocs``): no location of any other DOF is computed."""
    ref = getattr(basis, "ref", None)
    if ref is None or not hasattr(basis, "p"):
        return basis.doflocs[:, basis.element_dofs[local, elements]]
    xe = basis.p[:, basis.t[:, elements]]  # (dim, nv, m)
    return np.einsum("ikm,km->im", xe, ref.geo_at_dofs[:, local])


def applied_moment(basis, topo: Topology, f: np.ndarray) -> np.ndarray:
    """The moment of the load vector about the origin, sum_d x_d x f_d (3,), over the loaded DOFs only
    (a contact patch loads a few dozen of the turn's 3,584), each located in one of its elements
    (``Topology.dof_owner``, :func:`dof_points`)."""
    owner = topo.dof_owner
    assert owner is not None, "a topology built by fem.analysis has its DOFs' owners"
    f3 = f.reshape(-1, 3)
    d = np.unique(np.flatnonzero(f) // 3)
    x = dof_points(basis, owner[0, d], owner[1, d])
    return np.cross(x.T, f3[d]).sum(axis=0)


def _shaft_position(topo: Topology, n_elements: int) -> np.ndarray:
    """Position of each element in ``topo.shaft_elements`` (-1: not a shaft element)."""
    pos = np.full(n_elements, -1)
    pos[topo.shaft_elements] = np.arange(topo.shaft_elements.size)
    return pos


def _root_section(flight_mesh: FlightMeshLike, pts: np.ndarray) -> tuple[np.ndarray, float]:
    """(height of the shaft points ``pts`` above the underside, the root thickness)."""
    g, start = flight_mesh.geometry, flight_mesh.start_rad
    # two passes: the first unwraps with the underside (valid for t < H / 2), the second mid-section
    th = _angles(pts, start, g, 0.0)
    zeta = pts[2] - underside_z(g, th + start)
    t_root = float(np.ptp(zeta))
    th = _angles(pts, start, g, 0.5 * t_root)
    zeta = pts[2] - underside_z(g, th + start)
    return zeta, float(np.ptp(zeta))


def weld_stations(flight_mesh: FlightMeshLike, topo: Topology, t_root: float):
    """(station of each shaft element, by the angle of its centroid; the weld area of each
    station; the stations' centre angles). One station on periodic ends; on open ends about one
    per root thickness of shaft circumference, each a run of whole shaft elements spanning the
    section: a bin that no element's centroid falls in (a thin sheet on a coarse or graded
    circumferential mesh: 50 of 81 bins on the jam turn at 1 mm) is dropped, and a bin whose
    elements do not span the root section (:func:`_merge_partial`) joins its neighbour, so every
    station holds shaft points over the whole thickness and its linearised stress is finite."""
    mesh, g = flight_mesh.mesh, flight_mesh.geometry
    se = topo.shaft_elements
    extent = float(flight_mesh.extent_rad)
    n_bins = 1 if topo.ends != "open" else max(1, int(round(extent * g.inner_radius_m / t_root)))
    fac_area = facet_areas(mesh, topo.shaft_facets)
    fac_el = mesh.f2t[0, topo.shaft_facets]
    cen = mesh.p[:, mesh.t[:, se]].mean(axis=1)
    bins = np.clip((_angles(cen, flight_mesh.start_rad, g, 0.5 * t_root) / extent * n_bins).astype(int), 0, n_bins - 1)
    if n_bins > 1:
        bins = _merge_partial(flight_mesh, topo, bins, t_root)
    used, station = np.unique(bins, return_inverse=True)
    pos = _shaft_position(topo, mesh.t.shape[1])
    area = np.bincount(station[pos[fac_el]], weights=fac_area, minlength=used.size)
    return station, area, (used + 0.5) * extent / n_bins


def _merge_partial(flight_mesh: FlightMeshLike, topo: Topology, bins: np.ndarray, t_root: float) -> np.ndarray:
    """``bins`` (one per shaft element) with every bin whose shaft facets span less than half the
    root section (a bin cut between the layers of a column, or holding no shaft facet) relabelled to the next non-empty bin
    (the last to the one before). A loop over bins, not elements: at most one pass per bin."""
    mesh, g = flight_mesh.mesh, flight_mesh.geometry
    xf = mesh.p[:, mesh.facets[:, topo.shaft_facets]]  # (3, nvf, nf)
    flat = xf.reshape(3, -1)
    zeta = (
        flat[2] - underside_z(g, _angles(flat, flight_mesh.start_rad, g, 0.5 * t_root) + flight_mesh.start_rad)
    ).reshape(xf.shape[1:])
    elem = _shaft_position(topo, mesh.t.shape[1])[mesh.f2t[0, topo.shaft_facets]]
    bins = bins.copy()
    for _ in range(int(np.unique(bins).size)):
        used, label = np.unique(bins, return_inverse=True)
        label = label[elem]  # a bin with no shaft facet spans nothing
        if used.size == 1:
            break
        lo = np.full(used.size, np.inf)
        hi = np.full(used.size, -np.inf)
        np.minimum.at(lo, label, zeta.min(axis=0))
        np.maximum.at(hi, label, zeta.max(axis=0))
        short = np.flatnonzero(hi - lo < 0.5 * t_root)
        if short.size == 0:
            break
        k = int(short[0])
        bins[bins == used[k]] = used[k + 1] if k + 1 < used.size else used[k - 1]
    return bins


def peaks(
    flight_mesh: FlightMeshLike, basis, topo: Topology, st: Stresses, t_root: float
) -> tuple[float, float, tuple]:
    """(the raw corner peak: the largest element-vertex von Mises at a vertex on the shaft;
    the largest quadrature-point von Mises at r - r_i >= 2 t_root, NaN if none; that peak for
    any region edge, :func:`peak_by_offset`)."""
    mesh = flight_mesh.mesh
    nv = mesh.nvertices
    on_shaft_v = np.zeros(nv, dtype=bool)
    on_shaft_v[topo.shaft[topo.shaft < nv]] = True
    corner = float(st.von_mises_vertex[on_shaft_v[mesh.t.T]].max())
    xq = np.asarray(basis.global_coordinates())
    offset = np.hypot(xq[0], xq[1]) - flight_mesh.geometry.inner_radius_m
    away = offset >= 2.0 * t_root
    return (
        corner,
        float(st.von_mises_qp[away].max()) if away.any() else float("nan"),
        peak_by_offset(offset, st.von_mises_qp),
    )


def peak_by_offset(offset_m: np.ndarray, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest ``value`` at offset >= c as a staircase in c: (offsets_m, peaks) with the offsets
    falling and the peaks rising, max(value[offset >= c]) = peaks[k] for the last k with
    offsets_m[k] >= c. The peak away from the weld of a thinner root (a smaller edge 2 t) is
    read off it (``cases.scenes.screening``)."""
    o, v = np.ravel(offset_m), np.ravel(value)
    order = np.argsort(-o, kind="stable")
    o, run = o[order], np.maximum.accumulate(v[order])
    keep = np.append(True, run[1:] > run[:-1])  # the first point of each level
    return o[keep], run[keep]
