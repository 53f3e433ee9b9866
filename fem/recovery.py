"""Stresses from the displacement: at quadrature points, and recovered to the vertices."""

from __future__ import annotations

import numpy as np


def displacement_gradient(grads: np.ndarray, u_local: np.ndarray) -> np.ndarray:
    """grad u at quadrature points (nel, nq, 3, 3) from scalar gradients (nel, nq, nb, 3)
    and element displacements (nel, nb, 3): H_ij = sum_a u_ai dphi_a/dx_j."""
    return np.einsum("eai,eqaj->eqij", u_local, grads)


def cauchy_stress(h: np.ndarray, lam, mu) -> np.ndarray:
    """sigma = lam tr(eps) I + 2 mu eps with eps = sym(H); lam, mu scalars or (nel,)."""
    lam = np.asarray(lam, dtype=float).reshape(-1, 1, 1, 1)
    mu = np.asarray(mu, dtype=float).reshape(-1, 1, 1, 1)
    eps = 0.5 * (h + np.swapaxes(h, -1, -2))
    tr = np.trace(eps, axis1=-2, axis2=-1)[..., None, None]
    return lam * tr * np.eye(3) + 2.0 * mu * eps


def von_mises(s: np.ndarray) -> np.ndarray:
    d = s - np.trace(s, axis1=-2, axis2=-1)[..., None, None] * np.eye(3) / 3.0
    return np.sqrt(1.5 * np.einsum("...ij,...ij->...", d, d))


def max_principal(s: np.ndarray) -> np.ndarray:
    return np.linalg.eigvalsh(s)[..., -1]


def vertex_average(values_ev: np.ndarray, t: np.ndarray, n_vertices: int) -> np.ndarray:
    """Nodal values: the mean over the elements at each vertex of the element's own value
    there (``values_ev`` (nel, nv) at the element's vertices in the order of ``t`` (nv, nel))."""
    num = np.bincount(t.T.ravel(), weights=values_ev.ravel(), minlength=n_vertices)
    cnt = np.bincount(t.T.ravel(), minlength=n_vertices)
    return num / np.maximum(cnt, 1)


def locate(mesh, mapping, x: np.ndarray, tol_m: float, iters: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Element and reference coordinates (3, k, 1) of points ``x`` (3, k) of a curved mesh.

    Candidates by bounding box, then a fixed number of clipped Newton steps of the inverse
    isoparametric map for every (point, candidate) pair at once; the pair that maps back
    closest wins. A point up to ``tol_m`` outside the discrete surface (chords and twisted
    faces of a helicoid) is taken at its clipped image on that surface. (skfem's own finder
    splits hexahedra into straight tetrahedra and misses such points.)
    """
    pts = mesh.p[:, mesh.t]  # (3, nv, nel)
    lo, hi = pts.min(axis=1), pts.max(axis=1)
    pad = tol_m
    inside = np.all((x[:, :, None] >= lo[:, None, :] - pad) & (x[:, :, None] <= hi[:, None, :] + pad), axis=0)
    ip, ie = np.nonzero(inside)  # candidate pairs
    xp = x[:, ip][:, :, None]
    dim = mesh.p.shape[0]
    ref = np.full((dim, ip.size, 1), 0.25 if mesh.t.shape[0] == dim + 1 else 0.5)
    for _ in range(iters):
        dx = np.einsum("ijkl,jkl->ikl", mapping.invDF(ref, ie), xp - mapping.F(ref, ie))
        ref = ref + dx
        if mesh.t.shape[0] == dim + 1:  # simplex: stay in the reference tetrahedron
            ref = np.clip(ref, 0.0, 1.0)
            ref = ref / np.maximum(1.0, ref.sum(axis=0, keepdims=True))
        else:
            ref = np.clip(ref, 0.0, 1.0)
    res = np.linalg.norm((mapping.F(ref, ie) - xp)[:, :, 0], axis=0)
    order = np.lexsort((res, ip))
    first = np.r_[True, ip[order][1:] != ip[order][:-1]]
    best = order[first]
    if best.size != x.shape[1] or np.any(res[best] > tol_m):
        raise ValueError(f"point outside the mesh by more than {tol_m:g} m")
    return ie[best], ref[:, best]
