"""Statistics of a life sample: quantiles, probability of failure by H, governing shares,
and the Sobol' indices of the life.

- Quantiles are the empirical inverse CDF (``numpy.quantile(method="inverted_cdf")``). A
  life not reached within ``life.max_hours`` counts as longer than the horizon (so a
  quantile can be "> max_hours", reported as None). The mean is over lives capped at the
  horizon (``mean_capped``), with the count of capped ones.
- Error stated with every quantile: the distribution-free 95 % interval of the quantile
  from the order statistics of an independent sample (binomial), and with every P(fail by H)
  its Clopper-Pearson interval; a scrambled Sobol' sample is at least as accurate for smooth
  inputs, so both are conservative. For a life that is
  a monotone function of one key, the QMC band is sharper: p +- ``marginal_error``
  (``sampling``).
- Sobol' indices: ``scipy.stats.sobol_indices`` (Saltelli 2010 first order, Jansen total)
  on the Saltelli matrices of ``sampling.Design``, the lives capped at the horizon; 95 %
  confidence intervals by the BCa bootstrap of the same estimators (999 resamples) drawn from
  ``seed`` (``--seed``), so a rerun is bit-identical (scipy's ``SobolResult.bootstrap`` draws
  from numpy's global state, a different interval every run).
- When the indices mean nothing (a handful of samples can give a first-order index above 1),
  they are skipped with the reason (:func:`skip_reason`), two stated rules:
  fewer than :data:`MIN_SOBOL_POINTS` points, or a 95 % interval wider than
  :data:`MAX_INDEX_INTERVAL`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import stats

QUANTILES = (0.05, 0.5, 0.95)
#: Bootstrap resamples of the indices' intervals.
N_RESAMPLES = 999
#: Fewest points of the Sobol' design whose bootstrap interval means anything: n points have only
#: C(2n - 1, n) distinct resamples (3 at 2 points, 35 at 4, 462 at 6), fewer than the N_RESAMPLES
#: drawn below 7; 8 (a power of 2, as the design needs) has 6,435.
MIN_SOBOL_POINTS = 8
#: Widest 95 % interval of a reported index, clipped to [0, 1] (the range of an index): a wider one
#: cannot say whether its key explains most of the life's variance or little of it. Measured on the
#: default case (cases/lx200.toml, seed 0, the thickness runner; always K's interval): clipped 0.72
#: wide at 8 points, 0.65 at 16, 0.39 at 32, 0.46 at 64 (docs/uncertainty.md), so its indices are
#: reported from 32 points (--samples 192) on; the width falls about as 1 / sqrt(points).
MAX_INDEX_INTERVAL = 0.5


def lives_array(rows: Sequence[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    """Lives (inf: not reached) and an ``ok`` mask, from sample rows."""
    ok = np.array([r.get("status", "ok") == "ok" for r in rows], dtype=bool)
    life = np.array([np.inf if r.get("life_hours") is None else float(r["life_hours"]) for r in rows])
    return life, ok


def quantile_interval(x_sorted: np.ndarray, p: float, level: float = 0.95) -> tuple[float, float]:
    """Distribution-free interval of the p-quantile from order statistics (binomial)."""
    n = x_sorted.size
    lo_k = int(stats.binom.ppf((1 - level) / 2, n, p))
    hi_k = int(stats.binom.ppf(1 - (1 - level) / 2, n, p)) + 1
    lo = x_sorted[max(lo_k - 1, 0)]
    hi = x_sorted[min(hi_k - 1, n - 1)]
    return float(lo), float(hi)


def _binomial_ci(k: int, n: int, level: float = 0.95) -> list[float]:
    """Clopper-Pearson interval of a probability from k of n (exact for an independent sample)."""
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=level, method="exact")
    return [float(ci.low), float(ci.high)]


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def life_statistics(
    rows: Sequence[dict[str, Any]],
    by_hours: Sequence[float] = (),
    max_hours: float = math.inf,
    start_hours: float = 0.0,
) -> dict[str, Any]:
    """P5 / P50 / P95 with intervals, mean, P(fail by H), governing shares of a sample."""
    life, ok = lives_array(rows)
    n_err = int((~ok).sum())
    x = np.sort(life[ok])
    n = x.size
    out: dict[str, Any] = {"n": len(rows), "n_ok": n, "n_error": n_err, "start_hours": start_hours}
    if n == 0:
        return out
    q = {}
    for p in QUANTILES:
        v = float(np.quantile(x, p, method="inverted_cdf"))
        lo, hi = quantile_interval(x, p)
        q[f"P{round(100 * p)}"] = {"hours": _finite(v), "ci95": [_finite(lo), _finite(hi)]}
    out["quantiles"] = q
    capped = np.minimum(x, max_hours)
    out["mean_capped"] = float(capped.mean()) if math.isfinite(max_hours) or np.isfinite(x).all() else None
    out["not_reached"] = int(np.isinf(x).sum())
    out["spread"] = float(x[-1] - x[0]) if np.isfinite(x).all() else None
    out["p_fail_by"] = {f"{h:g}": float(np.mean(x <= h)) for h in by_hours}
    out["p_fail_by_ci95"] = {f"{h:g}": _binomial_ci(int(np.sum(x <= h)), n) for h in by_hours}
    govs: dict[str, int] = {}
    for r, good in zip(rows, ok):
        if good:
            g = r.get("governing_criterion") or "none"
            govs[g] = govs.get(g, 0) + 1
    out["governing_share"] = {g: c / n for g, c in sorted(govs.items(), key=lambda kv: -kv[1])}
    return out


def sobol(
    f_a: np.ndarray, f_b: np.ndarray, f_ab: np.ndarray, keys: Sequence[str], seed: int = 0, level: float = 0.95
) -> dict[str, Any] | None:
    """First-order and total Sobol' indices with bootstrap intervals; None for a constant output."""
    f_a, f_b, f_ab = (np.asarray(v, dtype=float) for v in (f_a, f_b, f_ab))
    n = f_a.size
    if len(keys) == 0 or n < 2 or np.ptp(np.concatenate([f_a, f_b])) == 0.0:
        return None
    if f_ab.shape[0] == 1:  # scipy collapses the d = 1 shapes: add an input the output ignores
        f_ab = np.vstack([f_ab, f_a[None, :]])
    res = stats.sobol_indices(
        func={"f_A": f_a[None, :], "f_B": f_b[None, :], "f_AB": f_ab[:, None, :]}, n=n, rng=np.random.default_rng(seed)
    )
    # one output: scipy returns shape (d,) here (docs: (s, d))
    s1, st = np.ravel(res.first_order), np.ravel(res.total_order)
    d = f_ab.shape[0]
    mean = np.mean(np.concatenate([f_a, f_b]))  # scipy's centring (Sobol' & Levitan 1999), once, as its bootstrap
    ca, cb, cab = f_a - mean, f_b - mean, f_ab - mean

    def statistic(idx):  # the estimators of scipy's default method on a resample (tested equal)
        s1_, st_ = saltelli_2010(ca[idx], cb[idx], cab[:, idx])
        return np.concatenate([s1_, st_])

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # BCa is degenerate for an index that is exactly 0 or 1
        boot = stats.bootstrap(
            [np.arange(n)],
            statistic,
            method="BCa",
            n_resamples=N_RESAMPLES,
            confidence_level=level,
            vectorized=False,
            rng=np.random.default_rng(seed),
        )
    lo, hi = np.ravel(boot.confidence_interval.low), np.ravel(boot.confidence_interval.high)
    c1, ct = (lo[:d], hi[:d]), (lo[d:], hi[d:])
    indices: dict[str, dict[str, Any]] = {}
    out: dict[str, Any] = {
        "n": n,
        "level": level,
        "seed": seed,
        "method": f"scipy.stats.sobol_indices (Saltelli 2010 / Jansen), BCa bootstrap CI ({N_RESAMPLES} resamples)",
        "indices": indices,
    }
    for j, k in enumerate(keys):
        indices[k] = {
            "first": float(s1[j]),
            "first_ci": [float(c1[0][j]), float(c1[1][j])],
            "total": float(st[j]),
            "total_ci": [float(ct[0][j]), float(ct[1][j])],
        }
    out["sum_first"] = float(np.sum(s1[: len(keys)]))
    return out


def saltelli_2010(f_a: np.ndarray, f_b: np.ndarray, f_ab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First-order (Saltelli et al. 2010, Table 2 (b)) and total (Jansen 1999, Table 2 (f)) indices of
    one output: ``f_a``, ``f_b`` shape (n,), ``f_ab`` shape (d, n); the variance from A and B only
    (AB is not independent of them). The formulas of ``scipy.stats.sobol_indices``' default method."""
    var = np.var(np.concatenate([f_a, f_b]))
    with np.errstate(divide="ignore", invalid="ignore"):
        first = np.mean(f_b * (f_ab - f_a), axis=-1) / var
        total = 0.5 * np.mean((f_a - f_ab) ** 2, axis=-1) / var
    return np.where(np.isfinite(first), first, 0.0), np.where(np.isfinite(total), total, 0.0)  # as scipy: var 0


def widest_interval(sens: dict[str, Any]) -> tuple[float, str, str]:
    """(width, key, "first" or "total") of the widest 95 % interval of a :func:`sobol` result, each
    interval clipped to [0, 1], the range of an index."""

    def clipped(ci):
        return max(0.0, min(ci[1], 1.0) - max(ci[0], 0.0))

    return max((clipped(v[f"{o}_ci"]), k, o) for k, v in sens["indices"].items() for o in ("first", "total"))


def skip_reason(n_points: int, sens: dict[str, Any] | None) -> str | None:
    """Why the Sobol' indices of ``n_points`` are not a result (None: they are): fewer points than
    :data:`MIN_SOBOL_POINTS`, or an interval of ``sens`` wider than :data:`MAX_INDEX_INTERVAL`."""
    if n_points < MIN_SOBOL_POINTS:
        return (
            f"{n_points} points are below {MIN_SOBOL_POINTS}, the fewest whose bootstrap interval means "
            f"anything ({n_points} points have {math.comb(2 * n_points - 1, n_points):,} distinct resamples, "
            f"{MIN_SOBOL_POINTS} have {math.comb(2 * MIN_SOBOL_POINTS - 1, MIN_SOBOL_POINTS):,}, against the "
            f"{N_RESAMPLES} drawn)"
        )
    if sens is None:
        return None
    width, key, order = widest_interval(sens)
    if width > MAX_INDEX_INTERVAL:
        return (
            f"with {n_points} points the 95 % bootstrap interval of {key}'s {order}-order index covers "
            f"{width:.2f} of [0, 1], more than {MAX_INDEX_INTERVAL:g}: it cannot say whether the key explains "
            "most of the life's variance or little of it"
        )
    return None


def points_for_interval(n_points: int, width: float, target: float = MAX_INDEX_INTERVAL) -> int:
    """The power of 2 of points at which an interval ``width`` wide at ``n_points`` is expected to
    narrow to ``target``, if the width falls as 1 / sqrt(points) (about so: tests/test_sobol_small.py)."""
    need = max(MIN_SOBOL_POINTS, math.ceil(n_points * (width / target) ** 2))
    return 1 << (need - 1).bit_length()
