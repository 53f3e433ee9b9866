"""The reference CSR assembler of the tests (moved out of ``fem.assembly``, issue 21 item 7): a
sparsity pattern with the scatter of every element entry, and the global stiffness batched from
``fem.assembly.element_blocks``. The production solves assemble by 3 x 3 node blocks
(``fem.blocks.BlockPattern``); the tests and ``bench/bench_fem.py`` compare against this one."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from fem.assembly import CHUNK, element_blocks
from fem.shaft import component_element_forces


@dataclass(frozen=True)
class Pattern:
    """CSR sparsity of the global matrix and where each element entry lands in it."""

    n: int
    indptr: np.ndarray
    indices: np.ndarray
    scatter: np.ndarray  # (nel * nloc * nloc,) positions in the CSR data array

    @property
    def nnz(self) -> int:
        return int(self.indices.size)

    def matrix(self, element_matrices: np.ndarray) -> sp.csr_matrix:
        data = np.bincount(self.scatter, weights=element_matrices.ravel(), minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))


def pattern(dofs: np.ndarray, n: int) -> Pattern:
    """The :class:`Pattern` of elements with global DOFs ``dofs`` (nel, nloc)."""
    nel, nloc = dofs.shape
    rows = np.repeat(dofs, nloc, axis=1).ravel()
    cols = np.tile(dofs, (1, nloc)).ravel()
    s = sp.csr_matrix((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(n, n))
    s.sum_duplicates()
    s.sort_indices()
    row_of = np.repeat(np.arange(n, dtype=np.int64), np.diff(s.indptr))
    keys_csr = row_of * n + s.indices
    scatter = np.searchsorted(keys_csr, rows.astype(np.int64) * n + cols)
    idx_t = np.int32 if keys_csr.size < 2**31 else np.int64
    return Pattern(n, s.indptr.copy(), s.indices.copy(), scatter.astype(idx_t))


def stiffness(basis, dofs: np.ndarray, pat: Pattern, lam, mu) -> sp.csr_matrix:
    """Global stiffness on ``basis`` (scalar skfem basis), batched in chunks of :data:`CHUNK`
    (a pattern with its own ``assemble``, ``fem.blocks.BlockPattern``, assembles 3 x 3 node blocks)."""
    if hasattr(pat, "assemble"):
        return pat.assemble(basis, lam, mu)
    nel = dofs.shape[0]
    dx = basis.dx
    data = np.zeros(pat.nnz)
    nloc = dofs.shape[1]
    lam_e = np.broadcast_to(np.asarray(lam, dtype=float), (nel,))
    mu_e = np.broadcast_to(np.asarray(mu, dtype=float), (nel,))
    grads_all = np.stack([basis.basis[a][0].grad for a in range(basis.Nbfun)])  # (nb, 3, nel, nq)
    for lo in range(0, nel, CHUNK):
        hi = min(nel, lo + CHUNK)
        ke = vector_order(element_blocks(grads_all[:, :, lo:hi], dx[lo:hi], lam_e[lo:hi], mu_e[lo:hi]))
        sl = pat.scatter[lo * nloc * nloc:hi * nloc * nloc]
        data += np.bincount(sl, weights=ke.ravel(), minlength=pat.nnz)
    return sp.csr_matrix((data, pat.indices, pat.indptr), shape=(pat.n, pat.n))


def vector_order(kb: np.ndarray) -> np.ndarray:
    """Element matrices (nel, 3 nb, 3 nb) in the vector-DOF order ``3 a + i`` from the node
    blocks (nel, nb, nb, 3, 3) of ``fem.assembly.element_blocks`` (a permutation copy)."""
    nel, nb, _, dim, _ = kb.shape
    return kb.transpose(0, 1, 3, 2, 4).reshape(nel, dim * nb, dim * nb)


def element_stiffness(grads: np.ndarray, dx: np.ndarray, lam, mu) -> np.ndarray:
    """Element stiffness matrices, shape (nel, 3 nb, 3 nb), of isotropic elasticity, from
    gradients (nel, nqp, nbfun, 3) (``fem.assembly.scalar_gradients``): ``element_blocks`` in the
    vector-DOF order ``3 a + i``."""
    return vector_order(element_blocks(grads.transpose(2, 3, 0, 1), dx, lam, mu))


def element_forces(grads: np.ndarray, dx: np.ndarray, u_local: np.ndarray, lam, mu) -> np.ndarray:
    """The elements' nodal forces K_e u_e (nel, 3 nb) by ``fem.shaft.component_element_forces``, from
    gradients (nel, nq, nb, 3) (``fem.assembly.scalar_gradients``) rearranged as [e, a, (j, q)]."""
    nel, nq, nb, dim = grads.shape
    g = grads.transpose(0, 2, 3, 1).reshape(nel, nb, dim * nq)
    return component_element_forces(g, dx, u_local, lam, mu)
