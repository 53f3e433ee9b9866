"""The life at a quantile of the ``[uncertainty]`` prior, at about one life per design.

Where it is exact. Every wear depth rate is K / H_v times a sliding power that depends on
neither (Eqs. 1-2), and nothing else in the life (loads, structure, limits) depends on them;
so a change of only the *rate keys* (``cases.uncertainty.scaling.rate_exponents``: K always;
H_v without a hardfacing, whose two layers would wear at different ratios) multiplies every
trip time by s_0 / s, with s = prod key^exponent. The life at a quantile over rate keys alone
is therefore the design's one nominal life times the quantile of the time factor s_0 / s,
exactly (to the life loop's tolerance). No life is run for the rate keys: the widest of
them (in log; K in practice) is integrated exactly through its CDF, P(L g(K) <= x) with
g = (K / K_0)^-1, and any other (H_v) at ``RATE_POINTS`` scrambled Sobol' points, over each of
which K is again exact (a conditional Monte Carlo: the life's CDF is a smooth mean, its
quantile found by root finding to 1e-12 in log).

Where it is not. A prior key that changes the geometry or the kinematics (fill, speed, sheet
thickness, bulk density; H_v with a hardfacing) needs its own life: ``life_samples`` Sobol'
points of those keys, one life each at the nominal rate keys, and the rate keys integrated
exactly over each of them (the lives L_j times every time factor f_i, all pairs weighted
equally: a conditional Monte Carlo, whose only sampling error is that of the geometry keys).

A life not reached within ``life.max_hours`` enters as that horizon, a lower bound; the
result is flagged a lower bound when such a value lies at or below it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..input.loader import Case

#: Sobol' points of the rate keys (module doc); a power of 2
RATE_POINTS = 4096
SEED = 0


@dataclass(frozen=True)
class LifeQuantile:
    life_hours: float
    lower_bound: bool
    method: str  # "time scaling" or "time scaling x N samples"
    lives: int  # lives run for it beyond the design's nominal one


def _prior(case: Case, keys: Sequence[str]):
    from ..input.distributions import parse_uncertainty

    prior = parse_uncertainty(dict(case.uncertainty), case.values)
    return [u for u in prior if not keys or u.key in keys]


def _exact_and_sampled(case: Case, rate):
    """The rate key integrated exactly (the widest in log, K in practice) with its exponent, and the
    time factors of the others at ``RATE_POINTS`` Sobol' points (one factor 1 if none)."""
    from .sampling import sobol_unit
    from .scaling import rate_exponents

    exps = rate_exponents(case)
    active = [u for u in rate if exps[u.key]]
    if not active:
        return None, 0.0, np.ones(1)
    spread = [abs(exps[u.key]) * float(np.log(u.ppf(0.975) / u.ppf(0.025))) for u in active]
    exact = active[int(np.argmax(spread))]
    others = [u for u in active if u is not exact]
    if not others:
        return exact, exps[exact.key], np.ones(1)
    unit = sobol_unit(len(others), RATE_POINTS, SEED)
    log_ratio = np.zeros(RATE_POINTS)
    for j, u in enumerate(others):
        log_ratio += exps[u.key] * np.log(u.ppf(unit[:, j]) / case[u.key])
    return exact, exps[exact.key], np.exp(-log_ratio)


def _quantile(case: Case, exact, e: float, a: np.ndarray, q: float) -> float:
    """x with P(a_j g(v) <= x) = q, a_j equally likely, g(v) = (v / v_0)^-e of the exact key v:
    g(v) <= y exactly where v >= v_0 y^(-1/e) (e > 0) or v <= v_0 y^(-1/e) (e < 0)."""
    if exact is None:
        return float(np.quantile(a, q))
    from wear.roots import bracketed_root

    # a life of 0 h (a design failing as new) stays 0 whatever the rate: it lies below every x
    zero = float(np.mean(a <= 0.0))
    if zero >= q:
        return 0.0
    a, n = a[a > 0.0], a.size
    v0 = case[exact.key]

    def cdf(log_x: float) -> float:
        v = v0 * np.exp(-(log_x - np.log(a)) / e)
        p = exact.cdf(v)
        return (zero * n + float(np.sum(1.0 - p if e > 0 else p))) / n - q

    g = (exact.ppf(np.array([1e-12, 1.0 - 1e-12])) / v0) ** -e
    lo, hi = np.log(a.min() * g.min()), np.log(a.max() * g.max())
    return float(np.exp(bracketed_root(cdf, lo, hi, xtol=1e-12)))


def sampled_keys(case: Case, keys: Sequence[str] = ()) -> tuple[str, ...]:
    """The prior keys (of ``keys``; all: empty) that need lives of their own (module doc, "Where it is
    not"); none: the quantile costs no life beyond the nominal one. ``cases.sweep.estimate`` reads it."""
    from .scaling import rate_exponents

    exps = rate_exponents(case)
    return tuple(u.key for u in _prior(case, keys) if u.key not in exps)


def life_at_quantile(
    case: Case,
    life_row: Mapping[str, Any],
    q: float,
    keys: Sequence[str] = (),
    samples: int = 8,
    runner: Callable[[Case], Mapping[str, Any]] | None = None,
) -> LifeQuantile:
    """The life of ``case`` at quantile ``q`` over its prior's ``keys`` (all: empty); ``life_row``:
    the nominal life's row (``life_hours``); ``runner``: Case -> row for the geometry samples
    (default ``cases.life.run_design``). See the module doc."""
    from .sampling import sobol_unit
    from .scaling import rate_exponents

    exps = rate_exponents(case)
    prior = _prior(case, keys)
    rate = [u for u in prior if u.key in exps]
    geo = [u for u in prior if u.key not in exps]
    exact, e, f = _exact_and_sampled(case, rate)
    horizon = case["life.max_hours"]
    if not geo:
        lives = [life_row.get("life_hours")]
        method, n_run = "time scaling", 0
    else:
        from ..life import run_design

        run = runner or run_design
        unit = sobol_unit(len(geo), samples, SEED + 1)
        base = case.deterministic()
        lives = [
            run(base.with_overrides({u.key: float(u.ppf(unit[j : j + 1, i])[0]) for i, u in enumerate(geo)})).get(
                "life_hours"
            )
            for j in range(samples)
        ]
        method, n_run = f"time scaling x {samples} samples", samples
    reached = np.array([v is not None and math.isfinite(float(v)) for v in lives])
    life = np.array([float(v) if v is not None and r else horizon for v, r in zip(lives, reached)])
    value = _quantile(case, exact, e, np.outer(life, f).ravel(), q)
    # a horizon standing in for a life counts where it could lie at or below the quantile
    g_min = 1.0 if exact is None else float(np.min((exact.ppf(np.array([1e-12, 1 - 1e-12])) / case[exact.key]) ** -e))
    lower = bool(np.any(~reached) and np.min(life[~reached]) * f.min() * g_min <= value * (1 + 1e-12))
    return LifeQuantile(life_hours=value, lower_bound=lower, method=method, lives=n_run)
