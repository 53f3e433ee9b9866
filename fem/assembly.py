"""Batched assembly of the linear-elastic stiffness.

Stock ``skfem.asm`` calls the bilinear form once per pair of local basis functions
(60 x 60 calls for HexS2); here the element matrices of all elements come from one
batched matrix product over the quadrature points (:func:`element_blocks`), which
``fem.blocks.BlockPattern`` scatters by 3 x 3 node blocks into the global matrix (the tests'
reference CSR assembler is ``tests/reference_assembly.py``).

Local vector DOF ``3 a + i`` is component ``i`` of scalar basis function ``a``, the
global one ``3 d + i`` of scalar DOF ``d``: the numbering of ``skfem.ElementVector``.
"""

from __future__ import annotations

import numpy as np

#: elements per batch: bounds the temporary element-matrix memory (about 30 kB per HexS2 element).
CHUNK = 4096


def scalar_gradients(basis, elements: np.ndarray | None = None) -> np.ndarray:
    """Physical gradients of the scalar basis functions, shape (nel, nqp, nbfun, 3) (of ``elements``
    only: a ``fem.cells.CellValues`` holds them stacked already, a stock basis is stacked first)."""
    g = getattr(basis, "grads", None)  # (nb, 3, nel, nq)
    if g is None:
        g = np.stack([basis.basis[a][0].grad for a in range(basis.Nbfun)])
    if elements is not None:
        g = g[:, :, elements]
    return np.ascontiguousarray(g.transpose(2, 3, 0, 1))


#: Elements per pass of :func:`element_blocks`: its work array (the 9 component products, 29 kB per
#: HexS2 element) stays in one core's cache; 64 was the fastest chunk measured (docs/benchmarks.md,
#: "Measurements behind the code"). ``fem.blocks.stiffness`` calls it on passes of 64, one chunk each.
CACHE_CHUNK = 64


def element_blocks(grads: np.ndarray, dx: np.ndarray, lam, mu, out: np.ndarray | None = None) -> np.ndarray:
    """Element stiffness matrices of isotropic elasticity as 3 x 3 node blocks:
    ``out[e, a, b, i, j] = K_e[3 a + i, 3 b + j]``, shape (nel, nb, nb, 3, 3), the layout of a
    BSR matrix's blocks (``fem.blocks`` scatters them as they are).

    ``grads``: physical gradients of the scalar basis functions in skfem's layout (nb, 3, nel, nq)
    (``basis.basis[a][0].grad`` stacked, ``fem.cells.CellValues.grads``); ``dx`` (nel, nq);
    ``lam``, ``mu`` scalars or per-element arrays (nel,).

    K_e[a i, b j] = sum_q w_q (lam G_ai G_bj + mu G_aj G_bi + mu delta_ij G_ak G_bk). With
    T_ij[a, b] = sum_q w_q G_ai G_bj (6 batched products of the gradients as they are, no copy;
    T_ji = T_ij^T): K_ii = (lam + mu) T_ii + mu (T_00 + T_11 + T_22), K_ij = lam T_ij + mu T_ij^T,
    K_ji = K_ij^T, each computed in place in a component-major (3, 3, c, nb, nb) work array, which one
    transposition, (9, c nb^2) to (c nb^2, 9), moves into ``out``: :data:`CACHE_CHUNK` elements at a
    time (no temporary per component pair, no copy of the gradients).
    """
    nb, dim, nel, _ = grads.shape
    nb2 = nb * nb
    lam_e = np.broadcast_to(np.asarray(lam, dtype=float), (nel,))
    mu_e = np.broadcast_to(np.asarray(mu, dtype=float), (nel,))
    if out is None:
        out = np.empty((nel, nb, nb, dim, dim))
    if nel == 0:
        return out
    res = out if out.flags.c_contiguous else np.empty(out.shape)
    flat = res.reshape(nel * nb2, dim * dim)
    work = np.empty((dim, dim, min(nel, CACHE_CHUNK), nb, nb))  # component-major: contiguous passes
    for lo in range(0, nel, CACHE_CHUNK):  # blocks of elements, vectorised within each
        hi = min(nel, lo + CACHE_CHUNK)
        g = grads[:, :, lo:hi]
        gw = g * dx[lo:hi]  # in grads' memory order (np.multiply's order "K")
        w = work[:, :, : hi - lo]
        for i in range(dim):
            for j in range(i, dim):
                np.matmul(gw[:, i].transpose(1, 0, 2), g[:, j].transpose(1, 2, 0), out=w[i, j])
        _combine(w, lam_e[lo:hi, None, None], mu_e[lo:hi, None, None])
        np.copyto(flat[lo * nb2 : hi * nb2], w.reshape(dim * dim, -1).T)  # one pass into the node blocks
    if res is not out:
        out[...] = res
    return out


def _combine(w: np.ndarray, la: np.ndarray, m: np.ndarray) -> None:
    """The node blocks' components from the products T_ij (i <= j) in ``w`` (3, 3, c, nb, nb), in place:
    K_ii = (lam + mu) T_ii + mu tr T, K_ij = lam T_ij + mu T_ij^T, K_ji = K_ij^T (``la``, ``m`` (c, 1, 1))."""
    dim = w.shape[0]
    ms = w[0, 0] + w[1, 1]
    for i in range(2, dim):
        ms += w[i, i]
    ms *= m
    for i in range(dim):
        for j in range(i + 1, dim):
            np.multiply(w[i, j].transpose(0, 2, 1), m, out=w[j, i])  # mu T_ij^T
            w[i, j] *= la
            w[i, j] += w[j, i]
            np.copyto(w[j, i], w[i, j].transpose(0, 2, 1))
        w[i, i] *= la + m
        w[i, i] += ms


def vector_dofs(scalar_element_dofs: np.ndarray) -> np.ndarray:
    """Global vector DOFs per element (nel, 3 nb) from skfem's scalar ``element_dofs`` (nb, nel)."""
    d = scalar_element_dofs.T[:, :, None] * 3 + np.arange(3)
    return d.reshape(d.shape[0], -1)
