"""The sparsity pattern and the constraint map of the global matrix, built on 3 x 3 node blocks.

Every node carries 3 displacement components coupled in full 3 x 3 blocks, so the pattern is
the node pattern with each entry a block: nb^2 index pairs per element are sorted, 9x fewer
than the (3 nb)^2 scalar (vector-DOF) pairs of an element matrix, and the element matrices are
added block entry by block entry. The clamp and the periodic constraint act on nodes too
(a clamped node loses its block row and column; a slave node's block is rotated onto its
master): ``K_r = T^T K T`` becomes a gather of K's blocks, the rotation of the few blocks
on the end face, and a scatter into the reduced block pattern, all index maps fixed per
topology, instead of two sparse matrix products.

The matrix is held as scipy's block sparse rows (BSR, 3 x 3 blocks) and handed to the
direct solver as CSR (scipy's compiled ``tocsr``); no index array of (3 nb)^2 entries per
element is ever built. An open model's K is not assembled at all: the element blocks are
scattered straight into the upper block triangle of K_r that PARDISO reads (:class:`UpperScatter`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import threads
from .assembly import element_blocks

#: Elements whose node blocks :func:`stiffness` computes and scatters in one pass (their blocks,
#: 29 kB per HexS2 element, stay in cache between the two; ``fem.assembly.element_blocks`` holds one
#: work array per pass). 64 was the fastest pass measured (docs/benchmarks.md, "Measurements behind
#: the code").
SCATTER_PASS = 64


@dataclass(frozen=True, eq=False)
class NodePattern:
    """CSR pattern of the node (3 x 3 block) graph, sorted indices."""

    n: int
    indptr: np.ndarray
    indices: np.ndarray

    @property
    def nnz(self) -> int:
        return int(self.indices.size)

    def rows(self) -> np.ndarray:
        return np.repeat(np.arange(self.n, dtype=np.int64), np.diff(self.indptr))


def node_pattern(rows: np.ndarray, cols: np.ndarray, n: int) -> tuple[NodePattern, np.ndarray]:
    """The node CSR of the pairs (rows, cols) and the position of each pair in it.

    Pairs already in strictly increasing order (the blocks K keeps of an open model, renumbered
    by a monotone node map) are their own pattern: no sort. Others are sorted by
    :func:`sorted_unique`."""
    key = rows.astype(np.int64) * n + cols
    if key.size and bool(np.all(key[1:] > key[:-1])):
        uniq, pos = key, np.arange(key.size)
    else:
        uniq, pos = sorted_unique(key)
    r = uniq // n
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(r, minlength=n), out=indptr[1:])
    return NodePattern(n, indptr, (uniq - r * n)), pos.reshape(-1)


def sorted_unique(key: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(key, return_inverse=True)`` by a stable argsort (numpy's timsort, which merges
    the sorted runs the keys come in: :func:`element_pattern`'s one run per element) instead of
    np.unique's quicksort (docs/benchmarks.md, "Measurements behind the code")."""
    order = np.argsort(key, kind="stable")
    ks = key[order]
    new = np.empty(ks.size, dtype=bool)
    new[:1] = True
    np.not_equal(ks[1:], ks[:-1], out=new[1:])
    inverse = np.empty(ks.size, dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    return ks[new], inverse


@dataclass(frozen=True, eq=False)
class BlockPattern:
    """The global matrix as 3 x 3 node blocks (BSR): the node pattern and, for every element,
    the block each of its nb x nb node pairs lands in."""

    nodes: NodePattern
    pos: np.ndarray  # (nel, nb, nb) block index of each element node pair

    @property
    def n(self) -> int:
        return 3 * self.nodes.n

    @property
    def nnz(self) -> int:
        """Blocks of the global matrix (what :meth:`scatter` returns)."""
        return self.nodes.nnz

    def bsr(self, blocks: np.ndarray) -> sp.bsr_matrix:
        return sp.bsr_matrix((blocks, self.nodes.indices, self.nodes.indptr), shape=(self.n, self.n))

    def assemble(self, basis, lam, mu) -> sp.bsr_matrix:
        return stiffness(basis, self, lam, mu)

    def scatter(self, lo: int, element_blocks: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The global blocks (nnz, 3, 3) of the node blocks (c, nb, nb, 3, 3) of elements lo .. lo + c
        (``fem.assembly.element_blocks``), by :func:`add_blocks` (added into ``out`` if given): no
        (3 nb)^2 index array is ever formed."""
        c = element_blocks.shape[0]
        return add_blocks(self.pos[lo : lo + c].reshape(-1), element_blocks.reshape(-1, 3, 3), self.nnz, out=out)


def add_blocks(
    target: np.ndarray, blocks: np.ndarray, nnz: int, columns: np.ndarray | None = None, out: np.ndarray | None = None
) -> np.ndarray:
    """out[t] += the sum of ``blocks`` (m, 3, 3) with ``target`` t, shape (nnz, 3, 3) (``out`` None: a new
    zero array): one product of a 0/1 scatter matrix (nnz x m, one entry per column, built from
    ``target`` as it is, no sort) with the blocks as rows of 9 (scipy's compiled CSC kernel: one output
    array, where 9 bincounts, one per block entry, would make nine, each paid in page faults by a cold
    process).
    ``columns`` (m + 1,): the scatter matrix's column pointers when some blocks land nowhere (an empty
    column: the block is never read) and ``target`` lists the landing blocks only.

    The product adds into ``out`` in place (scipy's ``csc_matvecs``, which its own product calls on
    a zeroed result), so :func:`stiffness` scatters each cache-sized pass of element blocks while
    they are in cache, into one global array per thread."""
    m = blocks.shape[0]
    ptr = np.arange(m + 1, dtype=target.dtype) if columns is None else columns.astype(target.dtype, copy=False)
    if out is None:
        out = np.zeros((nnz, 3, 3))
    x = np.ascontiguousarray(blocks, dtype=float).reshape(m, 9)
    if _csc_matvecs is not None and out.flags.c_contiguous and out.dtype == float:
        _csc_matvecs(nnz, m, 9, ptr, target, _ones(target.size), x.ravel(), out.reshape(-1))
    else:  # pragma: no cover - a scipy without the kernel
        out += (sp.csc_matrix((np.ones(target.size), target, ptr), shape=(nnz, m)) @ x).reshape(nnz, 3, 3)
    return out


try:  # scipy's compiled kernel behind csc_matrix @ dense: Y += A X (scipy.sparse._compressed)
    from scipy.sparse._sparsetools import csc_matvecs as _csc_matvecs
except ImportError:  # pragma: no cover
    _csc_matvecs = None

_ONES = np.ones(0)


def _ones(n: int) -> np.ndarray:
    """A read-only array of n ones (the scatter matrix's values), grown as needed. Thread-safe:
    each caller slices the array it checked (or made), whatever another thread stores meanwhile."""
    global _ONES
    ones = _ONES
    if ones.size < n:
        ones = np.ones(max(n, 2 * ones.size))
        ones.flags.writeable = False
        _ONES = ones
    return ones[:n]


def element_pattern(node_dofs: np.ndarray, n_nodes: int) -> BlockPattern:
    """The :class:`BlockPattern` of elements with nodes ``node_dofs`` (nel, nb), 3 components each:
    nb^2 node pairs per element are sorted, not (3 nb)^2 scalar pairs. Each element's nodes are
    put in increasing order first, so that its nb^2 pairs are one sorted run of keys
    (:func:`sorted_unique` merges nel runs); the positions are then taken back to the element's
    own node order."""
    nel, nb = node_dofs.shape
    perm = np.argsort(node_dofs, axis=1)
    nodes = np.take_along_axis(node_dofs, perm, axis=1)
    rows = np.repeat(nodes, nb, axis=1).ravel()
    cols = np.tile(nodes, (1, nb)).ravel()
    npat, pos = node_pattern(rows, cols, n_nodes)
    back = np.argsort(perm, axis=1)  # the sorted place of each of the element's own nodes
    e = np.arange(nel)[:, None, None]
    pos = pos.reshape(nel, nb, nb)[e, back[:, :, None], back[:, None, :]]
    idx_t = np.int32 if npat.nnz < 2**31 else np.int64
    return BlockPattern(npat, pos.astype(idx_t))


@dataclass(frozen=True, eq=False)
class Reduction:
    """K_r = T^T K T on node blocks: clamped nodes dropped, slave nodes rotated onto their masters.

    Each surviving block of K (both nodes unclamped, ``keep``) is rotated when its row node
    (R^T B) or column node (B R) is a slave (u_slave = R u_master) and added into the reduced
    block pattern at ``target``: index maps fixed per topology.
    """

    keep: np.ndarray  # (nkept,) blocks of K that survive
    target: np.ndarray  # (nkept,) their block in K_r
    rot_left: np.ndarray  # (nkept,) the row node is a slave
    rot_right: np.ndarray  # (nkept,) the column node is a slave
    rotation: np.ndarray  # (3, 3)
    reduced: NodePattern
    one_to_one: bool = False  # target == arange: no block of K_r is a sum (no slaves), K_r is a gather

    def reduce(self, k: sp.bsr_matrix) -> sp.bsr_matrix:
        """K_r as node blocks (BSR, sorted block indices: ``fem.solvers`` hands its upper block
        triangle to PARDISO as it is)."""
        b = k.data[self.keep]
        if self.rot_left.any():
            b[self.rot_left] = np.einsum("ji,ejk->eik", self.rotation, b[self.rot_left])
        if self.rot_right.any():
            b[self.rot_right] = b[self.rot_right] @ self.rotation
        out = b if self.one_to_one else add_blocks(self.target, b, self.reduced.nnz)
        n = 3 * self.reduced.n
        return sp.bsr_matrix((out, self.reduced.indices, self.reduced.indptr), shape=(n, n))


def reduction(pattern: BlockPattern, node_col: np.ndarray, slave: np.ndarray, rotation: np.ndarray | None) -> Reduction:
    """The :class:`Reduction` of ``pattern`` for the node map (``node_map``)."""
    npat = pattern.nodes
    r, c = npat.rows(), npat.indices.astype(np.int64)
    keep = np.flatnonzero((node_col[r] >= 0) & (node_col[c] >= 0))
    m = int(node_col.max()) + 1 if node_col.size else 0
    red, target = node_pattern(node_col[r[keep]], node_col[c[keep]], m)
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    return Reduction(
        keep=keep,
        target=target,
        rot_left=slave[r[keep]],
        rot_right=slave[c[keep]],
        rotation=rot,
        reduced=red,
        one_to_one=bool(np.array_equal(target, np.arange(target.size))),
    )


@dataclass(frozen=True, eq=False)
class UpperScatter:
    """The upper block triangle of K_r of an open model (clamped nodes dropped, no slaves) straight
    from the element blocks: the block PARDISO reads (``fem.solvers``) and nothing else.

    Of an element's nb^2 node blocks those of two kept nodes with the row node's reduced number at
    most the column node's land in the triangle (each off-diagonal pair of nodes once: K_e is
    symmetric, so its other block is the transpose of a block K already holds); the rest are never
    read (empty columns of the scatter matrix, :func:`add_blocks`). One index map per topology: no
    whole K, no gather by :meth:`Reduction.reduce`, no mask of :func:`upper_blocks`.
    """

    upper: NodePattern  # the upper block triangle of K_r (int32 indices)
    columns: np.ndarray  # (nel nb^2 + 1,) int32: element block i lands at target[columns[i]:columns[i + 1]]
    target: np.ndarray  # (m,) int32: the triangle's block of each landing element block
    per_element: int  # nb^2

    @property
    def n(self) -> int:
        return 3 * self.upper.n

    @property
    def nnz(self) -> int:
        """Blocks of the triangle (what :meth:`scatter` returns)."""
        return self.upper.nnz

    def bsr(self, blocks: np.ndarray) -> sp.bsr_matrix:
        return sp.bsr_matrix((blocks, self.upper.indices, self.upper.indptr), shape=(self.n, self.n))

    def scatter(self, lo: int, element_blocks: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The triangle's blocks (nnz, 3, 3) of the node blocks (c, nb, nb, 3, 3) of elements lo .. lo + c
        (added into ``out`` if given)."""
        a, b = lo * self.per_element, (lo + element_blocks.shape[0]) * self.per_element
        ptr = self.columns[a : b + 1]
        return add_blocks(
            self.target[ptr[0] : ptr[-1]], element_blocks.reshape(-1, 3, 3), self.nnz, ptr - ptr[0], out=out
        )


def upper_scatter(pattern: BlockPattern, red: Reduction) -> UpperScatter:
    """The :class:`UpperScatter` of ``pattern`` reduced by ``red`` (an open model's: a gather, no rotation)."""
    if not red.one_to_one or red.rot_left.any() or red.rot_right.any():
        raise ValueError("upper_scatter: the reduction of an open model (a gather of K's blocks) only")
    rows = red.reduced.rows()
    tri = red.reduced.indices >= rows
    where = np.full(pattern.nodes.nnz, -1, dtype=np.int64)  # K's block -> its block in the triangle
    where[red.keep[tri]] = np.arange(int(tri.sum()))
    lands = where[pattern.pos.reshape(-1)]
    hit = lands >= 0
    columns = np.zeros(hit.size + 1, dtype=np.int32)
    np.cumsum(hit, out=columns[1:])
    ptr = np.zeros(red.reduced.n + 1, dtype=np.int32)
    np.cumsum(np.bincount(rows[tri], minlength=red.reduced.n), out=ptr[1:])
    upper = NodePattern(red.reduced.n, ptr, red.reduced.indices[tri].astype(np.int32))
    per_element = int(pattern.pos[0].size) if pattern.pos.size else 0
    return UpperScatter(upper, columns, lands[hit].astype(np.int32), per_element)


def stiffness(
    basis, pattern: BlockPattern | UpperScatter, lam, mu, chunk: int | None = None, scatter_pass: int | None = None
) -> sp.bsr_matrix:
    """Global stiffness as node blocks (BSR): one range of elements per ``fem.threads`` thread (ranges
    of at most ``chunk`` elements if given), each in passes of :data:`SCATTER_PASS` elements whose
    node blocks (``fem.assembly.element_blocks``) are scattered by :meth:`BlockPattern.scatter` (or,
    for an :class:`UpperScatter`, into the reduced upper block triangle) into the range's one global
    block array; the ranges' arrays are summed here, in range order (the same sums on any machine
    with the same number of threads)."""
    nel = basis.dx.shape[0]
    lam_e = np.broadcast_to(np.asarray(lam, dtype=float), (nel,))
    mu_e = np.broadcast_to(np.asarray(mu, dtype=float), (nel,))
    grads_all = getattr(basis, "grads", None)  # fem.cells.CellValues holds them stacked already
    if grads_all is None:
        grads_all = np.stack([basis.basis[a][0].grad for a in range(basis.Nbfun)])  # (nb, 3, nel, nq)
    nb = grads_all.shape[0]
    nnz = pattern.nnz

    def part(lo: int, hi: int) -> np.ndarray:
        # each pass's element blocks are scattered while in cache, into the range's one global array
        out = np.zeros((nnz, 3, 3))
        step = SCATTER_PASS if scatter_pass is None else scatter_pass
        buf = np.empty((max(1, min(step, hi - lo)), nb, nb, 3, 3))
        for a in range(lo, hi, step):
            b = min(hi, a + step)
            pattern.scatter(
                a, element_blocks(grads_all[:, :, a:b], basis.dx[a:b], lam_e[a:b], mu_e[a:b], out=buf[: b - a]), out=out
            )
        return out

    # one range per thread (each holds one global array: ``chunk`` splits further, e.g. the tests')
    parts = threads.run(part, threads.ranges(nel, nel if chunk is None else chunk))
    out = parts[0]
    for p in parts[1:]:
        out += p
    return pattern.bsr(out)


def node_map(
    n: int, indep: np.ndarray, masters: np.ndarray | None = None, slaves: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(node_col, slave) of ``fem.constraints.transformation``'s map: independent nodes numbered
    in order, each slave on its master's number (clamped, -1, when the master is clamped)."""
    col = np.full(n, -1, dtype=np.int64)
    col[indep] = np.arange(indep.size)
    slave = np.zeros(n, dtype=bool)
    if slaves is not None and slaves.size:
        col[slaves] = col[masters]
        slave[slaves] = col[masters] >= 0
    return col, slave


def upper_triangle(k: sp.csr_matrix) -> sp.csr_matrix:
    """The upper triangle (with the diagonal) of a CSR matrix: one mask over its entries
    (scipy's ``triu`` goes through COO and sorts again: 1.3 s at 39.6k DOFs here)."""
    rows = np.repeat(np.arange(k.shape[0]), np.diff(k.indptr))
    mask = k.indices >= rows
    ptr = np.zeros(k.shape[0] + 1, dtype=k.indptr.dtype)
    np.cumsum(np.bincount(rows[mask], minlength=k.shape[0]), out=ptr[1:])
    return sp.csr_matrix((k.data[mask], k.indices[mask], ptr), shape=k.shape)


def upper_blocks(k: sp.bsr_matrix) -> sp.bsr_matrix:
    """The upper block triangle (block column >= block row, diagonal blocks whole) of a BSR matrix
    with sorted block indices: one mask over its blocks. For a symmetric matrix it holds the upper
    triangle of every diagonal block and each off-diagonal entry once, so it is the matrix that
    PARDISO's BSR input for symmetric types (``iparm[36] > 0``) describes."""
    r, _ = k.blocksize
    nbr = k.shape[0] // r
    rows = np.repeat(np.arange(nbr), np.diff(k.indptr))
    mask = k.indices >= rows
    ptr = np.zeros(nbr + 1, dtype=k.indptr.dtype)
    np.cumsum(np.bincount(rows[mask], minlength=nbr), out=ptr[1:])
    return sp.bsr_matrix((k.data[mask], k.indices[mask], ptr), shape=k.shape)
