"""MKL PARDISO called directly (ctypes) on a 3 x 3 block upper triangle in its BSR input.

One solve that keeps nothing (:func:`solve_once`: analysis, factorisation and solve, then all
memory released), or the one kept analysis of a block pattern (:data:`KEPT`, a
:class:`KeptAnalysis`) that later solves of the same pattern reuse. ``fem.solvers`` chooses
between them, prepares the arrays and checks the answer; ``lib`` is the libmkl_rt that pypardiso
loaded.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

#: PARDISO's parameters for the 3 x 3 block input (1-based numbers, as in MKL's manual):
#: 1 = user values; 2 = METIS nested dissection (the default); 10 = pivot perturbation 1e-8
#: (the symmetric default); 18 = -1, report nnz(L); 35 = 1, zero-based indices (then MKL reads
#: each block row-major, as scipy stores it); 37 = 3, the matrix in BSR format with 3 x 3
#: blocks. Everything else 0 = default (no scaling or matching, in-core, iterative refinement
#: only after perturbed pivots, which a positive definite matrix does not produce).
BLOCK_IPARM = {1: 1, 2: 2, 10: 8, 18: -1, 35: 1, 37: 3}

#: PARDISO's fill-reducing ordering (iparm 2) of a kept analysis: 0 = minimum degree, which gives
#: the jam scene's strip-like 10,752-DOF open turn a smaller factor than METIS; above
#: ``fem.solvers.KEEP_ANALYSIS_DOFS`` METIS stays (minimum degree is slower on full turns;
#: docs/benchmarks.md, "Measurements behind the code").
KEPT_ORDERING = 0


def block_iparm(ordering: int = BLOCK_IPARM[2]) -> np.ndarray:
    """:data:`BLOCK_IPARM` as PARDISO's zero-based array, with the fill-reducing ``ordering`` (iparm 2)."""
    iparm = np.zeros(64, dtype=np.int32)
    for i, v in BLOCK_IPARM.items():
        iparm[i - 1] = v
    iparm[1] = ordering
    return iparm


def solve_once(lib: Any, n: int, data: np.ndarray, ia: np.ndarray, ja: np.ndarray, b: np.ndarray, x: np.ndarray) -> int:
    """Analysis, factorisation and solve in one call (phase 13) into ``x``, then all of PARDISO's
    memory released (phase -1: bounded memory, no factorisation kept); the error code."""
    pt, iparm = np.zeros(64, dtype=np.int64), block_iparm()
    err = call(lib, pt, 13, n, data, ia, ja, iparm, b, x)
    call(lib, pt, -1, n, data, ia, ja, iparm, b, x)
    return err


class KeptAnalysis:
    """The one kept PARDISO analysis (``fem.solvers.KEEP_ANALYSIS_DOFS``): its pattern's key and MKL handle."""

    def __init__(self) -> None:
        self.key: object = None
        self.pt: Any = None
        self.iparm: Any = None
        self.args: Any = None

    def release(self, lib: Any) -> None:
        """Free all of PARDISO's memory for the kept pattern (phase -1)."""
        if self.key is not None:
            call(lib, self.pt, -1, *self.args)
        self.key = self.pt = self.iparm = self.args = None

    def solve(self, lib: Any, key: object, data, ia, ja, b, x) -> int:
        """Solve with the analysis of ``key`` (made first when another pattern is kept); the error code."""
        n = ia.size - 1
        if key != self.key:
            self.release(lib)
            self.pt, self.iparm = np.zeros(64, dtype=np.int64), block_iparm(KEPT_ORDERING)
            err = call(lib, self.pt, 11, n, data, ia, ja, self.iparm, b, x)
            # the arrays phase -1 is called with later (it reads none of their values)
            self.key, self.args = key, (n, data, ia.copy(), ja.copy(), self.iparm, b, x)
            if err != 0:
                self.release(lib)
                return err
        err = call(lib, self.pt, 23, n, data, ia, ja, self.iparm, b, x)
        call(lib, self.pt, 0, n, data, ia, ja, self.iparm, b, x)  # release the factor, keep the analysis
        if err != 0:
            self.release(lib)
        return err


#: The process's one kept analysis (re-exported as ``fem.solvers.KEPT``: the same object).
KEPT = KeptAnalysis()


def call(lib: Any, pt, phase: int, n: int, data, ia, ja, iparm, b, x) -> int:
    """One call of MKL's ``pardiso`` (maxfct = mnum = 1, mtype = 2, one right-hand side)."""
    i32 = ctypes.POINTER(ctypes.c_int32)
    f64 = ctypes.POINTER(ctypes.c_double)
    one = ctypes.c_int32(1)
    err = ctypes.c_int32(0)
    lib.pardiso(
        pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
        ctypes.byref(one),
        ctypes.byref(one),
        ctypes.byref(ctypes.c_int32(2)),
        ctypes.byref(ctypes.c_int32(phase)),
        ctypes.byref(ctypes.c_int32(n)),
        data.ctypes.data_as(f64),
        ia.ctypes.data_as(i32),
        ja.ctypes.data_as(i32),
        np.zeros(0, dtype=np.int32).ctypes.data_as(i32),
        ctypes.byref(one),
        iparm.ctypes.data_as(i32),
        ctypes.byref(ctypes.c_int32(0)),
        b.ctypes.data_as(f64),
        x.ctypes.data_as(f64),
        ctypes.byref(err),
    )
    return int(err.value)
