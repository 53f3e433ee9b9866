"""Element quality: scaled Jacobian at quadrature points and aspect ratio, vectorised."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grid import HEX_CORNERS

_G = 0.5 / np.sqrt(3.0)
#: 2 x 2 x 2 Gauss points on skfem's reference hexahedron [0, 1]^3, plus the centre (last).
_HEX_POINTS = np.array([[0.5 + a, 0.5 + b, 0.5 + c] for a in (-_G, _G) for b in (-_G, _G) for c in (-_G, _G)]
                       + [[0.5, 0.5, 0.5]])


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


def _scaled(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    det = np.linalg.det(jac)
    norms = np.linalg.norm(jac, axis=-2)  # column norms
    return det, det / np.prod(norms, axis=-1)


def hex_quality(p: np.ndarray, t: np.ndarray) -> Quality:
    """Quality of trilinear hexahedra (skfem order): scaled Jacobian det J / (|J_1||J_2||J_3|)
    at the 2 x 2 x 2 Gauss points, aspect ratio max/min |J_d| at the centre."""
    x = p.T[t.T]  # (ne, 8, 3)
    jac = np.einsum("eax,qad->eqxd", x, _HEX_DN)  # (ne, nq, 3, 3): columns d/dxi_d
    det, sj = _scaled(jac[:, :-1])
    cn = np.linalg.norm(jac[:, -1], axis=-2)
    aspect = cn.max(axis=1) / cn.min(axis=1)
    return Quality(float(sj.min()), float(aspect.max()), float(det.min()))


def tet_quality(p: np.ndarray, t: np.ndarray) -> Quality:
    """Quality of linear tetrahedra: scaled Jacobian sqrt(2) det / (product of edge lengths at a corner),
    minimum over corners (1 for the regular tetrahedron); aspect ratio longest/shortest edge."""
    x = p.T[t.T]  # (ne, 4, 3)
    sjs, dets = [], []
    for c in range(4):  # four corners, not elements: a fixed tiny loop
        o = [(c + 1) % 4, (c + 2) % 4, (c + 3) % 4]
        e = x[:, o, :] - x[:, c : c + 1, :]
        d = np.linalg.det(e) * (1.0 if c % 2 == 0 else -1.0)
        dets.append(d)
        sjs.append(np.sqrt(2.0) * d / np.prod(np.linalg.norm(e, axis=-1), axis=-1))
    edges = x[:, [1, 2, 3, 2, 3, 3], :] - x[:, [0, 0, 0, 1, 1, 2], :]
    ln = np.linalg.norm(edges, axis=-1)
    aspect = ln.max(axis=1) / ln.min(axis=1)
    return Quality(float(np.min(sjs)), float(aspect.max()), float(np.min(dets)))


def mesh_quality(mesh) -> Quality:
    """Quality of an skfem MeshHex1 or MeshTet1."""
    if mesh.t.shape[0] == 8:
        return hex_quality(mesh.p, mesh.t)
    return tet_quality(mesh.p, mesh.t)
