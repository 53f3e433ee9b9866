"""The reported quantiles of a fitted distribution made exact: full lives only where the fit cannot place a sample.

The fit (``surrogate``) gives every sample's structural trips s_c (fitted) and its geometric trip g (exact,
the wear alone), so its life min(g, min_c s_c). If every fitted trip is within a relative bound of its full
life's, |log(s_c,full / s_c)| <= eps_c, every sample's full life lies in the interval
[min(g, min_c s_c e^-eps_c), min(g, min_c s_c e^eps_c)] (a point where the geometric trip comes first by
more than the bound: the structural trips cannot govern it, no life needed). eps_c is :data:`SAFETY` x the
criterion's largest leave-one-out log error at the anchors (at least the nominal life's), *measured*, and
checked again on every life run here (below).

For a quantile p of n samples (the k-th order statistic, ``numpy.quantile(method="inverted_cdf")``) the
full lives' k-th order statistic lies between the k-th smallest lower end A and the k-th smallest upper
end B. A sample whose interval ends below A is below it, one that starts above B above it, whatever its full
life: only the samples whose interval meets [A, B] need a full life (``band``). With their full lives in
place of their fitted ones, the k-th order statistic of the sample's lives *is* the full lives' (to the life
tolerance): the others keep their side. The band shrinks as lives come in (A and B close on the quantile):
the first round runs the samples whose interval holds the fitted quantile, each further round those whose
interval still meets [A, B], until none is left.

The bound is checked on every life run: a full life outside its interval widens eps to :data:`SAFETY` x the
largest error seen and the band is redrawn (more lives), so a fit worse than its anchors said costs lives,
not a wrong quantile. What stays assumed: that the samples not run are within eps (the anchors' and the
band's errors measured say how likely; ``exact_quantiles`` in the output states eps, the lives run and the
worst error seen), and that a structural criterion that tripped at no anchor trips at no sample. The other
statistics (mean, P(fail by H), the intervals' ends, the Sobol' indices) are from the fitted lives.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The bound as a multiple of the fit's largest measured (leave-one-out) log error.
SAFETY = 3.0
#: Rounds of full lives at most (each a run of the sweep executor).
MAX_ROUNDS = 6


@dataclass(frozen=True, eq=False)
class Bounds:
    """Every sample's exact geometric trip ``g`` (n,), its fitted structural trips ``s`` (n, c; hours, inf:
    none) of the criteria ``names`` and the horizon: its life interval at the bounds eps (c,) (module doc)."""

    g: np.ndarray
    s: np.ndarray
    max_hours: float
    names: tuple[str, ...] = ()

    def _capped(self, t: np.ndarray) -> np.ndarray:
        return np.where(t <= self.max_hours * (1 + 1e-12), t, np.inf)

    def fitted(self) -> np.ndarray:
        return self._capped(np.minimum(self.g, self.s.min(axis=1, initial=np.inf)))

    def interval(self, eps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo = np.minimum(self.g, (self.s * np.exp(-eps)).min(axis=1, initial=np.inf))
        hi = np.minimum(self.g, (self.s * np.exp(eps)).min(axis=1, initial=np.inf))
        return self._capped(lo), self._capped(hi)


def _order(x: np.ndarray, p: float) -> float:
    return float(np.quantile(x, p, method="inverted_cdf"))


def band(lo: np.ndarray, hi: np.ndarray, known: np.ndarray, quantiles: Sequence[float]) -> np.ndarray:
    """The samples not ``known`` whose interval meets [A, B] of some quantile (module doc)."""
    need = np.zeros(lo.size, dtype=bool)
    for p in quantiles:
        a, b = _order(lo, p), _order(hi, p)
        need |= (hi >= a) & (lo <= b)
    return need & ~known


def first_band(fit: np.ndarray, lo: np.ndarray, hi: np.ndarray, quantiles: Sequence[float]) -> np.ndarray:
    """The samples whose interval holds a fitted quantile (the first round: most of the final band)."""
    need = np.zeros(lo.size, dtype=bool)
    for p in quantiles:
        q = _order(fit, p)
        need |= (lo <= q) & (hi >= q)
    return need & (lo < hi)


def _log_error(full: np.ndarray, fit: np.ndarray, max_hours: float) -> np.ndarray:
    """|log(full / fit)| of the lives capped at the horizon (0 where both are beyond it)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        err = np.abs(np.log(np.minimum(full, max_hours) / np.minimum(fit, max_hours)))
    return np.where(np.isnan(err), 0.0, err)


def _violations(full: np.ndarray, lo: np.ndarray, hi: np.ndarray, err: np.ndarray, tol: float) -> np.ndarray:
    """The log error of each full life outside its interval (0 inside; ``tol`` hours: the life tolerance)."""
    return np.where((full < lo - tol) | (full > hi + tol), err, 0.0)


def exact_quantiles(
    bounds: Bounds,
    eps: np.ndarray,
    quantiles: Sequence[float],
    run_full: Callable[[np.ndarray], np.ndarray],
    tol_hours: float,
) -> dict[str, Any]:
    """Full lives for the band of every quantile (module doc). ``run_full(indices)`` runs those samples' full
    lives (the caller keeps their rows) and returns them (hours, inf beyond the horizon). Returns the summary
    the output states."""
    fit = bounds.fitted()
    lo, hi = bounds.interval(eps)
    known = lo >= hi  # the geometric trip first by more than eps: exact without a life
    full = np.full(fit.size, np.nan)
    eps0, worst, rounds, done = eps, 0.0, 0, np.zeros(fit.size, dtype=bool)
    need = first_band(fit, lo, hi, quantiles) & ~known
    while need.any() and rounds < MAX_ROUNDS:
        idx = np.flatnonzero(need)
        full[idx] = run_full(idx)
        done[idx] = True
        rounds += 1
        seen = _log_error(full[idx], fit[idx], bounds.max_hours)
        worst = max(worst, float(seen.max()))
        bad = _violations(full[idx], lo[idx], hi[idx], seen, tol_hours)
        if bad.max() > 0.0:
            eps = np.maximum(eps, SAFETY * float(bad.max()))
            lo, hi = bounds.interval(eps)
            known = (lo >= hi) & ~done
        lo_k, hi_k = np.where(done, full, lo), np.where(done, full, hi)
        need = band(lo_k, hi_k, known | done, quantiles)
    return {
        "method": "full lives for the samples the fit cannot place on their side of each quantile "
        "(cases.uncertainty.bands); the quantiles are the full lives' order statistics while every other "
        "sample's life is within the bound of its fitted one",
        "quantiles": [float(p) for p in quantiles],
        "safety_factor": SAFETY,
        "bound_log": dict(zip(bounds.names, map(float, eps0))),
        "bound_rel_max": math.expm1(float(np.max(eps0, initial=0.0))),
        "bound_widened_to_log": dict(zip(bounds.names, map(float, eps))) if np.any(eps != eps0) else None,
        "band_lives": int(done.sum()),
        "rounds": rounds,
        "unresolved": int(need.sum()),
        "exact_without_life": int(known.sum()),
        "band_max_rel_error": math.expm1(worst),
        "fitted": "mean, P(fail by H), the quantiles' intervals and the Sobol' indices",
    }
