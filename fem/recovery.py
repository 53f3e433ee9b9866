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


def lumped_projection(values_qp: np.ndarray, vertex_basis, n_vertices: int) -> np.ndarray:
    """Vertex values by row-sum (lumped) L2 projection onto the linear vertex basis:
    v_a = sum_e,q phi_a s w / sum_e,q phi_a w, with phi_a >= 0 on hexahedra and tetrahedra."""
    phi = np.stack([vertex_basis.basis[a][0].value for a in range(vertex_basis.Nbfun)])  # (nv, nel, nq)
    w = phi * vertex_basis.dx
    dofs = vertex_basis.element_dofs  # (nv, nel)
    num = np.bincount(dofs.ravel(), weights=np.einsum("aeq,eq->ae", w, values_qp).ravel(),
                      minlength=n_vertices)
    den = np.bincount(dofs.ravel(), weights=w.sum(axis=2).ravel(), minlength=n_vertices)
    return num / np.where(den > 0, den, 1.0)
