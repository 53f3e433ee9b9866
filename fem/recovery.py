"""Stresses from the displacement: at quadrature points, and recovered to the vertices."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import ElementHex1, ElementTetP1, MeshHex


def displacement_gradient(grads: np.ndarray, u_local: np.ndarray) -> np.ndarray:
    """grad u at quadrature points (nel, nq, 3, 3) from scalar gradients (nel, nq, nb, 3)
    and element displacements (nel, nb, 3): H_ij = sum_a u_ai dphi_a/dx_j, one batched product
    per element, u_e^T (3 x nb) times the gradients (nb x nq 3) (:func:`flat_gradients`)."""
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


@dataclass(frozen=True)
class Stresses:
    """Von Mises and largest principal stress at the quadrature points (n_elements, n_qp), at
    each element's own vertices (n_elements, n_vertices per element) and vertex-averaged."""

    von_mises_qp: np.ndarray
    max_principal_qp: np.ndarray
    von_mises_vertex: np.ndarray
    max_principal_vertex: np.ndarray
    nodal_von_mises: np.ndarray
    nodal_max_principal: np.ndarray


def _vertex_element(mesh):
    return ElementHex1() if isinstance(mesh, MeshHex) else ElementTetP1()


def stresses(mesh, basis, uu: np.ndarray, material, principal: bool = True) -> Stresses:
    """The stresses of the displacement ``uu`` (N, 3), in element chunks (``fem.CHUNK``); without
    ``principal`` the principal stresses and the vertex averages are NaN (what a life step does not
    read, ``fem.solve(recover="peaks")``: two eigenvalue solves per solve saved, issue 24)."""
    from .assembly import CHUNK
    from .cells import cell_values

    lam, mu = material.lame_lambda_pa, material.shear_modulus_pa
    nel = mesh.t.shape[1]
    vm = np.empty((nel, basis.dx.shape[1]))
    p1 = np.empty_like(vm) if principal else np.full_like(vm, np.nan)
    grads_all = np.stack([basis.basis[a][0].grad for a in range(basis.Nbfun)])
    for lo in range(0, nel, CHUNK):
        hi = min(nel, lo + CHUNK)
        gr = grads_all[:, :, lo:hi].transpose(2, 3, 0, 1)
        sig = cauchy_stress(displacement_gradient(gr, uu[basis.element_dofs[:, lo:hi].T]), lam, mu)
        vm[lo:hi] = von_mises(sig)
        if principal:
            p1[lo:hi] = max_principal(sig)
    # the element's own stress at its vertices (a quadrature rule whose points are the
    # reference vertices, in the order of mesh.t), averaged over the elements at each vertex
    ref = _vertex_element(mesh).doflocs.T
    bv = cell_values(mesh, basis.elem, basis.element_dofs, basis.N, quadrature=(ref, np.ones(ref.shape[1])))
    gv = np.stack([bv.basis[a][0].grad for a in range(bv.Nbfun)]).transpose(2, 3, 0, 1)
    sig_v = cauchy_stress(displacement_gradient(gv, uu[basis.element_dofs.T]), lam, mu)
    vm_v = von_mises(sig_v)
    nv = mesh.nvertices
    if not principal:
        p1_v, none = np.full_like(vm_v, np.nan), np.full(nv, np.nan)
        return Stresses(vm, p1, vm_v, p1_v, none, none)
    p1_v = max_principal(sig_v)
    return Stresses(vm, p1, vm_v, p1_v, vertex_average(vm_v, mesh.t, nv), vertex_average(p1_v, mesh.t, nv))
