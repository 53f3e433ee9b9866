"""Direct solution of the symmetric positive definite system, solver chosen automatically.

Order of preference: MKL PARDISO (``pypardiso``) in its symmetric positive definite mode,
CHOLMOD (``scikit-sparse``), then scipy's SuperLU. The name of the one that ran is returned.
A model too large for the memory of this machine is refused before it is attempted.
"""

from __future__ import annotations

import ctypes
import glob
import importlib.util
import math
import os
import sys
from functools import lru_cache
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .blocks import upper_blocks, upper_triangle
from .cache import array_key
from .errors import FemError, out_of_range
from .pardiso import BLOCK_IPARM as BLOCK_IPARM  # fem.pardiso's names, importable here as before
from .pardiso import KEPT as KEPT
from .pardiso import KEPT_ORDERING as KEPT_ORDERING
from .pardiso import KeptAnalysis as KeptAnalysis
from .pardiso import solve_once

#: Memory of a direct solve per unknown: the peak resident memory of a cold ``fem.solve``
#: (one-thread PARDISO, open HexS2 turns) above the process after imports and meshing, measured up
#: to :data:`MEASURED_DOFS` (``bench/bench_ccx.py``; docs/benchmarks.md, cold full turns) and rounded up.
BYTES_PER_DOF = 16e3
MEASURED_DOFS = 137_640
SOLVERS = ("auto", "pardiso", "cholmod", "scipy")


@lru_cache(maxsize=1)
def _installed() -> tuple[str, ...]:
    out = []
    if importlib.util.find_spec("pypardiso") is not None:
        out.append("pardiso")
    if importlib.util.find_spec("sksparse") is not None:
        out.append("cholmod")
    out.append("scipy")
    return tuple(out)


def available() -> list[str]:
    """The direct solvers installed, preferred first (looked up once per process)."""
    return list(_installed())


#: Below this many unknowns "auto" takes scipy's SuperLU, faster than PARDISO there
#: (``bench/bench_solvers.py``; docs/benchmarks.md, direct solvers). The life loop's 2-degree
#: sector has 330.
SMALL_DOFS = 2000


def choose(name: str = "auto", n_dofs: int | None = None) -> str:
    if name not in SOLVERS:
        raise out_of_range("fem.solver", name, "one of " + ", ".join(repr(s) for s in SOLVERS))
    have = available()
    if name == "auto":
        if n_dofs is not None and n_dofs < SMALL_DOFS:
            return "scipy"
        return have[0]
    if name not in have:
        raise out_of_range("fem.solver", name, "one of the installed: " + ", ".join(repr(s) for s in have))
    return name


def available_memory_bytes() -> float:
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:  # pragma: no cover - not Linux
        pass
    return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def bytes_per_dof(n_dofs: int) -> float:
    """Memory per unknown of a direct solve of ``n_dofs``: :data:`BYTES_PER_DOF` up to the size it
    was measured at, growing like n^(1/3) above it (assumption: the factor of a 3-D mesh under
    nested dissection has O(n^(4/3)) entries, George 1973; Lipton, Rose and Tarjan 1979)."""
    return BYTES_PER_DOF * max(1.0, n_dofs / MEASURED_DOFS) ** (1.0 / 3.0)


def max_dofs(memory_bytes: float) -> int:
    """The largest direct solve that fits in 80 % of ``memory_bytes`` (:func:`bytes_per_dof`)."""
    budget = 0.8 * memory_bytes
    n = int(budget / BYTES_PER_DOF)
    if n <= MEASURED_DOFS:
        return n
    # n * BYTES_PER_DOF * (n / MEASURED_DOFS)^(1/3) = budget
    return int((budget / BYTES_PER_DOF * MEASURED_DOFS ** (1.0 / 3.0)) ** 0.75)


def check_size(n_dofs: int, memory_bytes: float | None = None) -> None:
    """Refuse a direct solve that would not fit (80 % of the available memory)."""
    mem = available_memory_bytes() if memory_bytes is None else memory_bytes
    limit = max_dofs(mem)
    if n_dofs > limit:
        raise FemError(
            f"model dofs = {n_dofs}: allowed at most {limit} on this machine "
            f"({mem / 1e9:.1f} GB available, a direct solve needs about "
            f"{bytes_per_dof(n_dofs) / 1e3:.0f} kB per DOF at this size, measured); coarsen the mesh "
            "or use the sector model"
        )


_PARDISO: list[Any] = []


def _pardiso():
    """One PyPardisoSolver per process. Without PYPARDISO_MKL_RT, pypardiso finds libmkl_rt by a
    recursive glob over sys.prefix, twice (its import makes a default solver): about 2 s here.
    A non-recursive look in sys.prefix/lib finds the pip-installed library at once."""
    if not _PARDISO:
        if "PYPARDISO_MKL_RT" not in os.environ:
            found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), key=len)
            if found:
                os.environ["PYPARDISO_MKL_RT"] = found[0]
        import pypardiso

        _PARDISO.append(pypardiso.PyPardisoSolver(mtype=2))  # real symmetric positive definite
    return _PARDISO[0]


#: Largest relative residual |K u - f| / |f| (force imbalance over the load) accepted from a
#: direct solve. Measured: well-posed flight models 1e-10, a plate worn to a quarter of its
#: thickness 2e-6; elements of aspect ratio 200 give 7e-4, and at 2e4 the answer is silently
#: wrong by five orders with a residual of 3 (tests/test_stability.py, docs/stability.md).
RESIDUAL_LIMIT = 1e-4


def residual(k: sp.spmatrix, u: np.ndarray, f: np.ndarray, upper: bool = False) -> float:
    """Relative residual |K u - f| / |f| (the absolute one when f = 0); ``upper``: ``k`` is the upper
    block triangle of K (:func:`upper_matvec`)."""
    nf = _norm(f)
    r = _norm((upper_matvec(k, u) if upper else k @ u) - f)
    return r / nf if nf > 0.0 else r


def _norm(x: np.ndarray) -> float:
    """The 2-norm of a vector as a plain sum of squares, not BLAS: above 10,000 entries OpenBLAS's
    dot wakes its second thread, which then competes for the 2 cores with PARDISO's MKL threads
    (docs/benchmarks.md, "Measurements behind the code"). No overflow: |x|^2 of
    forces in newtons is far below the float range."""
    return math.sqrt(float(np.sum(x * x)))


def _ill_conditioned(n: int, what: str) -> FemError:
    return FemError(
        f"fem.solve residual = {what}: allowed <= {RESIDUAL_LIMIT:g} (relative, {n} DOFs); the system "
        f"is ill-conditioned (elements of extreme aspect ratio or a flight worn to a film): refine "
        f"radially, use fewer layers through the thickness or raise mesh.thickness_floor_m"
    )


def solve_spd(k: sp.spmatrix, f: np.ndarray, solver: str = "auto", upper: bool = False) -> tuple[np.ndarray, str]:
    """Solve K u = f for symmetric positive definite K; return (u, solver name).

    ``upper``: ``k`` is K's upper block triangle (3 x 3 BSR, sorted; ``fem.blocks.UpperScatter``),
    which PARDISO reads as it is; the other solvers get the whole K (:func:`symmetric_from_upper`).
    The relative residual is checked against ``RESIDUAL_LIMIT``: an ill-conditioned
    system raises :class:`FemError` instead of returning a wrong answer.
    """
    name = choose(solver, k.shape[0])
    check_size(k.shape[0])
    if upper and name != "pardiso":
        k, upper = symmetric_from_upper(k), False
    u = _direct(k, f, name, upper)
    res = residual(k, u, f, upper)
    if not res <= RESIDUAL_LIMIT:  # also catches nan
        raise _ill_conditioned(k.shape[0], f"{res:.3g}")
    return u, name


def _direct(k: sp.spmatrix, f: np.ndarray, name: str, upper: bool = False) -> np.ndarray:
    if name == "pardiso":
        ps = _pardiso()
        if _blocked(k):
            return _pardiso_blocks(ps.libmkl, k if upper else upper_blocks(k), f)
        try:
            u = ps.solve(upper_triangle(k.tocsr()) if k.has_sorted_indices else sp.triu(k, format="csr"), f)
        except Exception as exc:  # noqa: BLE001 - pypardiso raises a bare Exception on a zero pivot
            ps.free_memory(everything=True)
            if "error code" not in str(exc):
                raise
            raise _ill_conditioned(k.shape[0], f"not computed (PARDISO: {exc})") from exc
        ps.free_memory(everything=True)  # bounded memory: keep no factorisation between solves
        return np.asarray(u).ravel()
    if name == "cholmod":  # pragma: no cover - not installed here
        from sksparse.cholmod import cholesky

        return cholesky(sp.csc_matrix(k))(f)
    return spla.spsolve(sp.csc_matrix(k), f, permc_spec="MMD_AT_PLUS_A")


def _blocked(k: sp.spmatrix) -> bool:
    return (
        sp.issparse(k)
        and k.format == "bsr"
        and k.blocksize == (3, 3)
        and bool(k.has_sorted_indices)
        and ctypes.sizeof(ctypes.c_void_p) == 8
    )


def _pardiso_blocks(lib, ku: sp.bsr_matrix, f: np.ndarray) -> np.ndarray:
    """Solve K u = f with MKL PARDISO (``lib``: the libmkl_rt that pypardiso loaded), real symmetric
    positive definite (mtype 2), on K's upper block triangle ``ku`` (:func:`fem.blocks.upper_blocks`,
    ``fem.blocks.UpperScatter``) in PARDISO's BSR input
    (``iparm[36] = 3``, zero-based): analysis, factorisation and solve in one call (phase 13),
    then all of its memory released (phase -1); up to :data:`KEEP_ANALYSIS_DOFS` the analysis is
    kept for the next solve of the same pattern (``fem.pardiso.KEPT``). pypardiso's ``solve``
    takes CSR or CSC only, hence these calls.

    On the block input the fill-reducing ordering and the symbolic factorisation work on the node
    graph (a third of the DOFs), with the same nnz(L) as the scalar CSR triangle, no iterative
    refinement steps, and no scalar CSR copy or triangle of K is built."""
    nbr = ku.shape[0] // 3
    data = np.ascontiguousarray(ku.data)  # zero-based: row-major blocks, scipy's own layout
    ia = np.ascontiguousarray(ku.indptr, dtype=np.int32)
    ja = np.ascontiguousarray(ku.indices, dtype=np.int32)
    b = np.ascontiguousarray(f, dtype=float)
    x = np.zeros_like(b)
    if ku.shape[0] <= KEEP_ANALYSIS_DOFS:
        err = KEPT.solve(lib, (nbr, array_key(ia), array_key(ja)), data, ia, ja, b, x)
    else:
        err = solve_once(lib, nbr, data, ia, ja, b, x)  # bounded memory: keep no factorisation
    if err != 0:
        raise _ill_conditioned(ku.shape[0], f"not computed (PARDISO error code {err})")
    return x


#: Up to this many unknowns PARDISO's analysis of a block pattern (METIS ordering and symbolic
#: factorisation, phase 11) is kept for the next solve of the same pattern, which then runs the
#: numerical factorisation and solve only (phase 23) and releases the factor (phase 0). The
#: repeated solves are morphed meshes of one topology: the life loop's jam scene (10,752 DOFs),
#: the result equal to a fresh analysis' to 1e-15. Above it every solve keeps nothing (memory bounded).
KEEP_ANALYSIS_DOFS = 20_000


def symmetric_from_upper(ku: sp.spmatrix) -> sp.csr_matrix:
    """The whole symmetric K (CSR) of its upper block triangle ``ku`` (diagonal blocks whole): its
    scalar upper triangle U and U's strict part transposed (for the solvers that take all of K)."""
    u = upper_triangle(sp.csr_matrix(ku))
    return (u + sp.triu(u, k=1).T).tocsr()


class _Descr(ctypes.Structure):
    """MKL's ``matrix_descr``: type, fill mode, diagonal (mkl_spblas.h)."""

    _fields_ = [("type", ctypes.c_int), ("mode", ctypes.c_int), ("diag", ctypes.c_int)]


#: mkl_spblas.h's enums: SPARSE_OPERATION_NON_TRANSPOSE, SPARSE_MATRIX_TYPE_SYMMETRIC, SPARSE_FILL_MODE_UPPER,
#: SPARSE_DIAG_NON_UNIT, SPARSE_INDEX_BASE_ZERO, SPARSE_LAYOUT_ROW_MAJOR (the blocks' layout).
_NON_TRANSPOSE, _SYMMETRIC, _UPPER, _NON_UNIT, _ZERO_BASED, _ROW_MAJOR = 10, 21, 41, 50, 0, 101


def upper_matvec(ku: sp.spmatrix, x: np.ndarray) -> np.ndarray:
    """K x of a symmetric K from its upper block triangle ``ku`` (``fem.blocks.UpperScatter``; diagonal
    blocks whole). With MKL (pypardiso's libmkl_rt): its sparse BLAS on the 3 x 3 block triangle as a
    symmetric matrix (``mkl_sparse_d_mv``), no copy, on one MKL thread (two threads lose badly when
    another process holds a core). Without MKL, or for another matrix, K x by
    :func:`symmetric_from_upper`."""
    x = np.ascontiguousarray(x, dtype=float)
    if not (_blocked(ku) and "pardiso" in available()):
        return symmetric_from_upper(ku) @ x
    lib = _pardiso().libmkl
    ia = np.ascontiguousarray(ku.indptr, dtype=np.int32)
    ja = np.ascontiguousarray(ku.indices, dtype=np.int32)
    y = np.empty_like(x)
    before = lib.MKL_Set_Num_Threads_Local(1)
    try:
        err = _mkl_symmetric_mv(lib, ia, ja, np.ascontiguousarray(ku.data), x, y)
    finally:
        lib.MKL_Set_Num_Threads_Local(before)  # 0: back to MKL's global number (PARDISO's two)
    if err != 0:
        raise FemError(f"MKL sparse BLAS status = {err}: allowed 0 (the symmetric product of K's upper block triangle)")
    return y


def _mkl_symmetric_mv(lib, ia, ja, data, x, y) -> int:
    """y = K x by ``mkl_sparse_d_mv`` on a handle of the zero-based 3 x 3 BSR upper triangle (ia, ja, data),
    made and destroyed here (it holds no copy); MKL's status."""
    i32, f64 = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
    n = ia.size - 1
    handle = ctypes.c_void_p()
    err = lib.mkl_sparse_d_create_bsr(
        ctypes.byref(handle),
        _ZERO_BASED,
        _ROW_MAJOR,
        n,
        n,
        3,
        ia.ctypes.data_as(i32),
        ia[1:].ctypes.data_as(i32),
        ja.ctypes.data_as(i32),
        data.ctypes.data_as(f64),
    )
    if err != 0:
        return err
    try:
        return lib.mkl_sparse_d_mv(
            _NON_TRANSPOSE,
            ctypes.c_double(1.0),
            handle,
            _Descr(_SYMMETRIC, _UPPER, _NON_UNIT),
            x.ctypes.data_as(f64),
            ctypes.c_double(0.0),
            y.ctypes.data_as(f64),
        )
    finally:
        lib.mkl_sparse_destroy(handle)
