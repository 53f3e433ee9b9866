"""Stresses from the displacement: at quadrature points, and recovered to the vertices."""

from __future__ import annotations

import numpy as np


def displacement_gradient(grads: np.ndarray, u_local: np.ndarray) -> np.ndarray:
    """grad u at quadrature points (nel, nq, 3, 3) from scalar gradients (nel, nq, nb, 3)
    and element displacements (nel, nb, 3): H_ij = sum_a u_ai dphi_a/dx_j, one batched product
    per element, u_e^T (3 x nb) times the gradients (nb x nq 3) (:func:`flat_gradients`). Measured on
    the jam scene's 80 shaft elements: 0.40 ms against 1.7 ms for the same sum as an ``einsum``
    (docs/benchmarks.md 2026-12-18)."""
    nel, nq, _, dim = grads.shape
    h = np.matmul(u_local.transpose(0, 2, 1), flat_gradients(grads))  # (nel, 3, nq 3): [e, i, (q, j)]
    return h.reshape(nel, -1, nq, dim).transpose(0, 2, 1, 3)


def flat_gradients(grads: np.ndarray) -> np.ndarray:
    """The scalar gradients (nel, nq, nb, 3) as one (nb x nq 3) matrix per element, [e, a, (q, j)]."""
    nel, nq, nb, dim = grads.shape
    return grads.transpose(0, 2, 1, 3).reshape(nel, nb, nq * dim)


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
