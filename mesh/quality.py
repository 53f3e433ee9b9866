"""Element quality: scaled Jacobian at quadrature points and aspect ratio, vectorised."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grid import HEX_CORNERS

_G = 0.5 / np.sqrt(3.0)
#: 2 x 2 x 2 Gauss points on skfem's reference hexahedron [0, 1]^3, plus the centre (last).
_HEX_POINTS = np.array(
    [[0.5 + a, 0.5 + b, 0.5 + c] for a in (-_G, _G) for b in (-_G, _G) for c in (-_G, _G)] + [[0.5, 0.5, 0.5]]
)


def _hex_shape_gradients(xi: np.ndarray) -> np.ndarray:
    """d N_a / d xi_d of the trilinear hexahedron at points xi (n, 3): shape (n, 8, 3)."""
    bits = HEX_CORNERS.astype(float)  # (8, 3)
    f = np.where(bits[None] == 1.0, xi[:, None, :], 1.0 - xi[:, None, :])  # (n, 8, 3) factor per axis
    df = np.where(bits[None] == 1.0, 1.0, -1.0) * np.ones_like(f)
    g = np.empty_like(f)
    g[..., 0] = df[..., 0] * f[..., 1] * f[..., 2]
    g[..., 1] = f[..., 0] * df[..., 1] * f[..., 2]
    g[..., 2] = f[..., 0] * f[..., 1] * df[..., 2]
    return g


_HEX_DN = _hex_shape_gradients(_HEX_POINTS)


@dataclass(frozen=True)
class Quality:
    """Worst values over the mesh."""

    min_scaled_jacobian: float
    max_aspect_ratio: float
    min_jacobian: float


@dataclass(frozen=True)
class QualityLimits:
    """What ``morph`` accepts: positive Jacobians, scaled Jacobian and aspect ratio bounded.

    The scaled-Jacobian floor catches inverted and collapsing elements. It is
    low because the tetrahedra of a split thin-plate hexahedron are slivers by
    construction (their scaled Jacobian is about the layer height over the
    radial element width, 1e-4 for a 0.2 mm plate); hexahedra of the helicoid
    stay near n_z^2 >= 0.02 over the supported ranges. Anisotropy is bounded by
    the aspect ratio instead.
    """

    min_scaled_jacobian: float = 1e-5
    max_aspect_ratio: float = 5000.0


def _det3(j: np.ndarray) -> np.ndarray:
    """Determinants of (..., 3, 3) matrices by the explicit rule (much faster than linalg.det here)."""
    return (
        j[..., 0, 0] * (j[..., 1, 1] * j[..., 2, 2] - j[..., 1, 2] * j[..., 2, 1])
        - j[..., 0, 1] * (j[..., 1, 0] * j[..., 2, 2] - j[..., 1, 2] * j[..., 2, 0])
        + j[..., 0, 2] * (j[..., 1, 0] * j[..., 2, 1] - j[..., 1, 1] * j[..., 2, 0])
    )


def _col_norms(j: np.ndarray) -> np.ndarray:
    return np.sqrt(j[..., 0, :] ** 2 + j[..., 1, :] ** 2 + j[..., 2, :] ** 2)


_DN_FLAT = np.ascontiguousarray(_HEX_DN.transpose(1, 0, 2).reshape(8, -1))  # (8, nq * 3)


def hex_quality(p: np.ndarray, t: np.ndarray) -> Quality:
    """Quality of trilinear hexahedra (skfem order): scaled Jacobian det J / (|J_1||J_2||J_3|)
    at the 2 x 2 x 2 Gauss points, aspect ratio max/min |J_d| at the centre."""
    ne = t.shape[1]
    nq = _HEX_POINTS.shape[0]
    x = p[:, t]  # (3, 8, ne)
    xt = np.ascontiguousarray(x.transpose(2, 0, 1)).reshape(ne * 3, 8)
    jac = (xt @ _DN_FLAT).reshape(ne, 3, nq, 3).transpose(0, 2, 1, 3)  # (ne, nq, x, d)
    gauss = jac[:, :-1]
    det = _det3(gauss)
    sj = det / np.prod(_col_norms(gauss), axis=-1)
    cn = _col_norms(jac[:, -1])
    aspect = cn.max(axis=1) / cn.min(axis=1)
    return Quality(float(sj.min()), float(aspect.max()), float(det.min()))


@dataclass(frozen=True, eq=False)
class HexPlanTerms:
    """The parts of the hexahedra's Jacobians that depend on x and y only (kept by a morph that moves
    nodes axially): per element and point the cross product of the x and y rows, and their squares."""

    cross: np.ndarray  # (ne, nq, 3): J_x-row x J_y-row
    xy_sq: np.ndarray  # (ne, nq, 3): J_xd^2 + J_yd^2 per column d


def _hex_jac_rows(coord: np.ndarray, t: np.ndarray) -> np.ndarray:
    """d coord / d xi_d at every point: (ne, nq, 3) for one coordinate row (n_nodes,)."""
    ne = t.shape[1]
    return (coord[t].T @ _DN_FLAT).reshape(ne, _HEX_POINTS.shape[0], 3)


def hex_plan_terms(p: np.ndarray, t: np.ndarray) -> HexPlanTerms:
    jx, jy = _hex_jac_rows(p[0], t), _hex_jac_rows(p[1], t)
    return HexPlanTerms(cross=np.cross(jx, jy), xy_sq=jx * jx + jy * jy)


def hex_quality_axial(z: np.ndarray, t: np.ndarray, terms: HexPlanTerms) -> Quality:
    """:func:`hex_quality` for nodes whose x and y are those of ``terms`` (same result, about 3x faster):
    det J = J_z-row . (J_x-row x J_y-row)."""
    jz = _hex_jac_rows(z, t)
    sq = terms.xy_sq + jz * jz
    det = np.einsum("eqd,eqd->eq", jz[:, :-1], terms.cross[:, :-1])
    norms = np.sqrt(sq)
    sj = det / np.prod(norms[:, :-1], axis=-1)
    cn = norms[:, -1]
    aspect = cn.max(axis=1) / cn.min(axis=1)
    return Quality(float(sj.min()), float(aspect.max()), float(det.min()))


#: the three edges (indices into 01, 02, 03, 12, 13, 23) meeting at each corner of a tetrahedron
_TET_CORNER_EDGES = np.array([[0, 1, 2], [0, 3, 4], [1, 3, 5], [2, 4, 5]])


def tet_quality(p: np.ndarray, t: np.ndarray) -> Quality:
    """Quality of linear tetrahedra: scaled Jacobian sqrt(2) det / (product of the edge lengths at a
    corner), minimum over the corners (1 for the regular tetrahedron; det = 6 V is the same at every
    corner); aspect ratio longest/shortest edge."""
    x0, x1, x2, x3 = (p[:, t[c]] for c in range(4))  # (3, ne) each
    e01, e02, e03 = x1 - x0, x2 - x0, x3 - x0
    det = (
        e01[0] * (e02[1] * e03[2] - e02[2] * e03[1])
        - e01[1] * (e02[0] * e03[2] - e02[2] * e03[0])
        + e01[2] * (e02[0] * e03[1] - e02[1] * e03[0])
    )
    edges = (e01, e02, e03, x2 - x1, x3 - x1, x3 - x2)
    ln = np.sqrt(np.stack([e[0] * e[0] + e[1] * e[1] + e[2] * e[2] for e in edges]))  # (6, ne)
    c = _TET_CORNER_EDGES
    prod = ln[c[:, 0]] * ln[c[:, 1]] * ln[c[:, 2]]  # (4, ne)
    sj = np.sqrt(2.0) * det / prod.max(axis=0)
    aspect = ln.max(axis=0) / ln.min(axis=0)
    return Quality(float(sj.min()), float(aspect.max()), float(det.min()))


def mesh_quality(mesh) -> Quality:
    """Quality of an skfem MeshHex1 or MeshTet1."""
    if mesh.t.shape[0] == 8:
        return hex_quality(mesh.p, mesh.t)
    return tet_quality(mesh.p, mesh.t)
