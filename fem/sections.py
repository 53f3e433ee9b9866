"""Linearised (membrane + bending) stress on through-thickness lines of a structured hex mesh.

The failure stress of a local load (the jam's contact patch) is classified like the weld
stress (docs/fem.md, "Stress measures"): the value at a point under a load is not used;
the stress along a stress classification line (SCL) through the thickness is split into
its membrane part (the mean) and its bending part (the linear part), as in the stress
linearisation of pressure-vessel codes (ASME BPVC VIII-2, Annex 5-A). The SCLs here are
the axial centre lines of the element columns of a structured flight mesh
(``mesh.build_flight``'s hexahedra, structured indices in ``FlightMesh.node_index``): the
line at the element's reference centre (xi, eta) = (1/2, 1/2), through every layer,
like the weld's axial section at the shaft.

Along a line of axial height t (coordinate zeta from the underside), per component of
the stress tensor in the local frame (e_r, the face's tangent e_s, the face normal n):

    sigma_m = (1 / t) int sigma dzeta,   sigma_b = (6 / t^2) int sigma (zeta - t / 2) dzeta

with the bending part taken for the in-plane components (rr, ss, rs) only (the
through-thickness components carry membrane only, as in Annex 5-A). The linearised
equivalent stress of the line is max(VM(sigma_m + sigma_b), VM(sigma_m - sigma_b)). The
integrals use 4 Gauss points per element layer (the displacement is quadratic, so the
stress is a polynomial of degree <= 2 per layer along the line: exact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from skfem import MeshHex

from .cells import cell_reference, dofs, physical_gradients
from .elements import element_spec
from .errors import FemError
from .material import Material
from .recovery import cauchy_stress, displacement_gradient, von_mises

_GX, _GW = np.polynomial.legendre.leggauss(4)
_ZETA = 0.5 * (_GX + 1.0)
_WZ = 0.5 * _GW


@dataclass(frozen=True, eq=False)
class ColumnStress:
    """Linearised stress of every element column (arrays over the columns)."""

    radius_m: np.ndarray  # radius of the line
    angle_rad: np.ndarray  # its polar angle (atan2, not unwrapped)
    z_mid_m: np.ndarray  # axial middle of the line
    thickness_m: np.ndarray  # axial height t of the line
    membrane_pa: np.ndarray  # von Mises of the membrane tensor
    stress_pa: np.ndarray  # max von Mises of membrane +- bending: the linearised stress
    column: np.ndarray  # (2, n): structured (i, j) of the column's elements
    elements: np.ndarray  # (n_layers, n) element index per layer


def _columns(flight_mesh):
    """(elements (layers, ncol), (i, j) (2, ncol)) of the structured hex mesh, layers bottom up."""
    mesh = flight_mesh.mesh
    if not isinstance(mesh, MeshHex):
        raise FemError(
            "mesh.kind = 'tet': allowed 'hex' for the through-thickness linearisation (structured element columns)"
        )
    ijk = flight_mesh.node_index[:, mesh.t].min(axis=1)  # (3, nel) lowest corner of each element
    layers = int(ijk[2].max()) + 1
    order = np.lexsort((ijk[2], ijk[0], ijk[1]))  # by column (j, i), then layer
    if order.size % layers:
        raise FemError("mesh: element columns of unequal height; allowed structured flight meshes")
    el = order.reshape(-1, layers).T  # (layers, ncol)
    return el, ijk[:2, el[0]]


def linearised_columns(flight_mesh, result, material: Material, element: str = "HexS2", select=None) -> ColumnStress:
    """The linearised stress on the centre lines of the element columns of ``flight_mesh``.

    ``select``: optional boolean function of (radius_m, angle_rad, z_mid_m) arrays of the
    columns' centre lines, to evaluate only some columns (the rest are not computed)."""
    el, ij = _columns(flight_mesh)
    p, t = flight_mesh.mesh.p, flight_mesh.mesh.t
    cen = 0.5 * (p[:, t[:, el[0]]].mean(axis=1) + p[:, t[:, el[-1]]].mean(axis=1))
    keep = (
        np.ones(el.shape[1], dtype=bool)
        if select is None
        else np.asarray(select(np.hypot(cen[0], cen[1]), np.arctan2(cen[1], cen[0]), cen[2]), bool)
    )
    return _linearise(flight_mesh, result, material, element, el[:, keep], ij[:, keep], (0.5, 0.5))


def linearised_at(
    flight_mesh, result, material: Material, radius_m: float, angle_rad: float, element: str = "HexS2"
) -> ColumnStress:
    """The linearised stress on the axial line through (radius_m, angle_rad) of the flight:
    ``angle_rad`` unwrapped along the helicoid from the mesh's start (a structured mesh's
    circumferential node angles ``mesh.grid.thetas``); the line's element column is found
    from the structured indices and its reference point by Newton on the plan map."""
    from mesh.grid import thetas

    el, ij = _columns(flight_mesh)
    radii, th = flight_mesh.radii_m, thetas(flight_mesh.spec)
    i = int(np.clip(np.searchsorted(radii, radius_m) - 1, 0, radii.size - 2))
    j = int(np.clip(np.searchsorted(th, angle_rad) - 1, 0, th.size - 2))
    col = np.flatnonzero((ij[0] == i) & (ij[1] == j))
    if col.size != 1:
        raise FemError(
            f"linearised_at: radius_m = {radius_m:g}, angle_rad = {angle_rad:g}: allowed a point of the meshed flight"
        )
    el = el[:, col]
    target = np.array([radius_m * math.cos(angle_rad), radius_m * math.sin(angle_rad)])
    xi = _plan_inverse(flight_mesh.mesh, int(el[0, 0]), target)
    return _linearise(flight_mesh, result, material, element, el, ij[:, col], xi)


def _plan_inverse(mesh, e: int, target: np.ndarray) -> tuple[float, float]:
    """Reference (xi, eta) of the plan point ``target`` (x, y) in hex ``e`` (its plan map does
    not depend on zeta: every node column of the structured mesh is axial)."""
    from skfem import ElementHex1

    el1 = ElementHex1()
    xy = mesh.p[:2, mesh.t[:, e]]  # (2, 8)
    y = np.array([0.5, 0.5])
    for _ in range(30):
        pt = np.array([[y[0]], [y[1]], [0.0]])
        basis = [el1.lbasis(pt, a) for a in range(8)]  # once per vertex function
        phi = np.array([v[0][0] for v in basis])  # (8,)
        dphi = np.array([d[:2, 0] for _, d in basis])  # (8, 2)
        r = xy @ phi - target
        step = np.linalg.solve(xy @ dphi, r)
        y = y - step
        if np.abs(step).max() < 1e-13:
            break
    if not (np.all(y > -1e-9) and np.all(y < 1 + 1e-9)):
        raise FemError(
            f"linearised_at: point {target.tolist()} outside its element column; allowed a point of the meshed flight"
        )
    return float(y[0]), float(y[1])


def _linearise(
    flight_mesh, result, material: Material, element: str, el: np.ndarray, ij: np.ndarray, xi_eta
) -> ColumnStress:
    """The linearisation (module doc) on the axial lines at reference (xi, eta) of columns ``el``."""
    if result.dof_displacement_m is None:
        raise FemError("result.dof_displacement_m = None: allowed a StressResult of fem.solve")
    spec = element_spec(element)
    mesh = flight_mesh.mesh
    n_l, n_c = el.shape
    if n_c == 0:
        empty = np.empty(0)
        return ColumnStress(empty, empty, empty, empty, empty, empty, np.empty((2, 0), int), el)
    pts = np.vstack([np.full(_ZETA.size, xi_eta[0]), np.full(_ZETA.size, xi_eta[1]), _ZETA])
    elem = spec.make()
    num = dofs(mesh, elem)  # the topology's numbering (element_dofs, N), cached
    cells = el.ravel()
    # the line's points on its elements only (the reference data cached per topology)
    ref = cell_reference(mesh, elem, (pts, _WZ), num.element_dofs, num.N)
    x = np.einsum("ike,kq->ieq", mesh.p[:, mesh.t[:, cells]], ref.geo_n)  # (3, n_l n_c, nq)
    grads = physical_gradients(mesh.p, mesh.t[:, cells], ref)[0].transpose(2, 3, 0, 1)
    uu = result.dof_displacement_m.reshape(-1, 3)
    sig = cauchy_stress(
        displacement_gradient(grads, uu[num.element_dofs[:, cells].T]),
        material.lame_lambda_pa,
        material.shear_modulus_pa,
    )  # (n_l n_c, nq, 3, 3)
    z = x[2].reshape(n_l, n_c, -1)
    z_bot, z_top = _layer_ends(mesh, el, xi_eta)
    t = z_top[-1] - z_bot[0]  # (n_c,)
    dz = (z_top - z_bot)[:, :, None] * _WZ[None, None, :]  # (n_l, n_c, nq); z is linear along the line
    zeta = z - z_bot[0][None, :, None] - 0.5 * t[None, :, None]
    x0 = x.reshape(3, n_l, n_c, -1)[:, 0, :, 0]
    q = _local_frame(x0, flight_mesh.geometry)  # (n_c, 3, 3) rows e_r, e_s, n
    loc = np.einsum("cai,lcqij,cbj->lcqab", q, sig.reshape(n_l, n_c, -1, 3, 3), q)
    s_m = np.einsum("lcqab,lcq->cab", loc, dz) / t[:, None, None]
    s_b = 6.0 * np.einsum("lcqab,lcq->cab", loc, dz * zeta) / (t * t)[:, None, None]
    s_b[:, 2, :] = 0.0  # bending of the in-plane components only
    s_b[:, :, 2] = 0.0
    eq = np.maximum(von_mises(s_m + s_b), von_mises(s_m - s_b))
    return ColumnStress(
        radius_m=np.hypot(x0[0], x0[1]),
        angle_rad=np.arctan2(x0[1], x0[0]),
        z_mid_m=0.5 * (z_bot[0] + z_top[-1]),
        thickness_m=t,
        membrane_pa=von_mises(s_m),
        stress_pa=eq,
        column=ij,
        elements=el,
    )


def _layer_ends(mesh, el, xi_eta=(0.5, 0.5)):
    """Axial z of the line at (xi, eta) at the bottom and top of every element (n_l, n_c): the
    mesh's trilinear map at reference zeta = 0 and 1."""
    from skfem import ElementHex1

    ends = np.array([[xi_eta[0]] * 2, [xi_eta[1]] * 2, [0.0, 1.0]])
    vel = ElementHex1()
    n = np.stack([vel.lbasis(ends, k)[0] for k in range(mesh.t.shape[0])])  # (8, 2)
    z = np.einsum("ke,kq->eq", mesh.p[2, mesh.t[:, el.ravel()]], n).reshape(el.shape[0], el.shape[1], 2)
    return z.min(axis=2), z.max(axis=2)  # the reference zeta may point down (skfem's vertex order)


def _local_frame(x: np.ndarray, geometry) -> np.ndarray:
    """Rows e_r, e_s (helix tangent), n (carrying-face normal) at points x (3, n): (n, 3, 3)."""
    s = 1.0 if geometry.handedness == "right" else -1.0
    c = geometry.pitch_m / (2.0 * math.pi)
    r = np.hypot(x[0], x[1])
    er = np.stack([x[0] / r, x[1] / r, np.zeros_like(r)], axis=1)
    et = np.stack([-x[1] / r, x[0] / r, np.zeros_like(r)], axis=1)
    rho = np.hypot(r, c)[:, None]
    es = (s * r[:, None] * et + c * np.array([0.0, 0.0, 1.0])) / rho
    n = np.cross(er, es)
    return np.stack([er, es, n], axis=1)
