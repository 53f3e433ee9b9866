"""The seeded quasi-Monte Carlo design: the sample of the inputs and the Saltelli matrices.

One scrambled Sobol' sequence (``scipy.stats.qmc.Sobol``, ``scramble=True``, seeded) in
2d dimensions, d the number of uncertain keys. Its first d coordinates are the sample A
(``--samples N`` points: the life distribution); its last d coordinates give B. The Sobol'
indices use the first ``n_sobol`` points (a power of 2, so the points are a balanced
(t, m, 2d)-net) of A and B and the matrices AB_i (A with column i taken from B), as
``scipy.stats.sobol_indices`` expects. Every unit coordinate is mapped to its key's
truncated distribution by the inverse CDF (``distributions.Uncertain.ppf``).

With N = 2^m every one-dimensional projection of A holds exactly one point in each
interval [k / N, (k + 1) / N): the empirical CDF of each key is within 1 / N of the
truncated distribution's, so a statistic that is a monotone function of one key is within
the quantile band p +- 1 / N (``marginal_error``: the measured Kolmogorov distance for
any N).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..input.distributions import Uncertain
from ..input.errors import CaseError


@dataclass(frozen=True, eq=False)
class Design:
    keys: tuple[str, ...]
    a_unit: np.ndarray  # (N, d) in [0, 1)
    a: np.ndarray  # (N, d) input values
    b: np.ndarray  # (n_sobol, d)
    ab: np.ndarray  # (d, n_sobol, d): ab[i] = a[:n_sobol] with column i from b
    seed: int

    @property
    def n(self) -> int:
        return self.a.shape[0]

    @property
    def n_sobol(self) -> int:
        return self.b.shape[0]


def check_samples(n) -> int:
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise CaseError(f"--samples = {n!r}: allowed a whole number >= 2")
    if n > 1_000_000:
        raise CaseError(f"--samples = {n!r}: allowed at most 1000000")
    return n


def pow2_floor(n: int) -> int:
    return 1 << (max(int(n), 1).bit_length() - 1)


def sobol_unit(d: int, n: int, seed: int) -> np.ndarray:
    """The first ``n`` points of a scrambled, seeded Sobol' sequence in [0, 1)^d."""
    from scipy.stats import qmc

    m = max(1, math.ceil(math.log2(max(n, 2))))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns about d > 21201 only
        pts = qmc.Sobol(d=d, scramble=True, rng=np.random.default_rng(seed)).random_base2(m)
    return pts[:n]


def make_design(uncertain: tuple[Uncertain, ...], n: int, seed: int = 0, n_sobol: int | None = None) -> Design:
    """``n`` samples of the uncertain keys and the Saltelli matrices of ``n_sobol`` points."""
    n = check_samples(n)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CaseError(f"--seed = {seed!r}: allowed a whole number >= 0 (the same seed gives the same samples)")
    d = len(uncertain)
    keys = tuple(u.key for u in uncertain)
    if d == 0:
        empty = np.zeros((n, 0))
        return Design(keys, empty, empty, np.zeros((0, 0)), np.zeros((0, 0, 0)), seed)
    ns = pow2_floor(n if n_sobol is None else min(n_sobol, n))
    unit = sobol_unit(2 * d, n, seed)
    a_unit, b_unit = unit[:, :d], unit[:ns, d:]

    def values(u: np.ndarray) -> np.ndarray:
        return np.column_stack([unc.ppf(u[:, j]) for j, unc in enumerate(uncertain)])

    a, b = values(a_unit), values(b_unit)
    ab = np.repeat(a[None, :ns, :], d, axis=0)
    for i in range(d):
        ab[i, :, i] = b[:, i]
    return Design(keys, a_unit, a, b, ab, seed)


def marginal_error(a_unit: np.ndarray) -> float:
    """Largest Kolmogorov distance of a column of ``a_unit`` from the uniform distribution."""
    if a_unit.size == 0:
        return 0.0
    n = a_unit.shape[0]
    s = np.sort(a_unit, axis=0)
    i = np.arange(1, n + 1)[:, None]
    return float(np.max(np.maximum(i / n - s, s - (i - 1) / n)))
