"""The life distribution of a case: sample, run, statistics and Sobol' indices in one call.

All lives of one call (the sample A, the Saltelli matrices B and AB_i, and the nominal
case) are one sweep, so they share groups: a column AB_i of a rate key (K, H_v) has the
geometry of A and costs nothing. The Sobol' part uses ``n_sobol`` points (default: the
largest power of 2 <= N / (2 + g), g the number of geometry keys), so it costs less than
the distribution itself. Below ``statistics.MIN_SOBOL_POINTS`` points its lives are not run,
and indices whose intervals say nothing are not reported: ``Distribution.sensitivity_skipped``
says why and how many samples would do.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..input.distributions import Uncertain, parse_uncertainty
from ..input.loader import Case
from ..sweep import Backend
from .lives import choose, fitted_lives
from .run import run_samples
from .sampling import Design, make_design, marginal_error, pow2_floor
from .scaling import rate_exponents
from .statistics import (
    MIN_SOBOL_POINTS,
    QUANTILES,
    life_statistics,
    lives_array,
    points_for_interval,
    skip_reason,
    sobol,
    widest_interval,
)
from .surrogate import default_anchors

DEFAULT_RUNNER = "cases.life:run_design"


def uncertain_keys(case: Case) -> tuple[Uncertain, ...]:
    return parse_uncertainty(dict(case.uncertainty), case.values)


def geometry_keys(case: Case, uncertain: Sequence[Uncertain]) -> int:
    """g: the uncertain keys that are not rate keys (each AB_i column of one costs a life per point)."""
    rate = rate_exponents(case)
    return sum(1 for u in uncertain if u.key not in rate)


def default_n_sobol(case: Case, uncertain: Sequence[Uncertain], n: int) -> int:
    return pow2_floor(max(2, n // (2 + geometry_keys(case, uncertain))))


def _advice(points: int, g: int, pinned: bool) -> str:
    """How to get ``points`` Sobol' points (``--sobol-samples`` when the caller pinned it)."""
    if pinned:
        return f"--sobol-samples {points} (with --samples at least {points}) gives {points}"
    return (
        f"--samples {points * (2 + g):,} or more gives {points} (the indices take N / (2 + g) points, "
        f"g = {g} geometry keys)"
    )


@dataclass(frozen=True, eq=False)
class Distribution:
    design: Design
    uncertain: tuple[Uncertain, ...]
    rows: list  # one per sample of A
    nominal: dict  # the deterministic life's row
    statistics: dict
    sensitivity: dict | None
    cost: dict
    sensitivity_skipped: str | None = None  # why there are no indices (too few points, too wide)
    surrogate: dict | None = None  # the fit of the structural trips and its measured errors (``lives``)

    def lives(self) -> np.ndarray:
        return lives_array(self.rows)[0]

    def summary(self) -> dict[str, Any]:
        return {
            "samples": self.design.n,
            "seed": self.design.seed,
            "uncertain": {u.key: u.describe() for u in self.uncertain},
            "nominal_life_hours": self.nominal.get("life_hours"),
            "nominal_governing": self.nominal.get("governing_criterion"),
            "statistics": self.statistics,
            "sensitivity": self.sensitivity,
            "sensitivity_skipped": self.sensitivity_skipped,
            "qmc_marginal_error": marginal_error(self.design.a_unit),
            "cost": self.cost,
            "surrogate": self.surrogate,
        }


def life_distribution(
    case: Case,
    n: int,
    *,
    seed: int = 0,
    by_hours: Sequence[float] = (),
    out_dir: str | Path,
    backend: Backend = Backend("serial"),
    runner: Any = DEFAULT_RUNNER,
    resume: bool = False,
    progress: bool = False,
    n_sobol: int | None = None,
    lives: str = "auto",
    anchors: int | None = None,
) -> Distribution:
    """Sample the case's ``[uncertainty]``, run the lives (``lives``: ``cases.uncertainty.lives``), return
    the statistics."""
    unc = uncertain_keys(case)
    ns = default_n_sobol(case, unc, n) if n_sobol is None else n_sobol
    des = make_design(unc, n, seed, ns)
    skipped = _too_few_points(case, unc, des, n_sobol is not None)
    sobol_on = bool(unc) and skipped is None
    values = sample_table(case, unc, des, sobol_on)
    run = {"backend": backend, "runner": runner, "resume": resume, "progress": progress}
    if choose(case, des.keys, values, lives, anchors or default_anchors(geometry_keys(case, unc))):
        exact = None if lives == "fit-only" else (des.n, (*QUANTILES, case["plan.risk"]))
        out = fitted_lives(case, unc, values, out_dir, anchors=anchors, seed=seed, exact=exact, **run)
    else:
        out = run_samples(case, des.keys, values, out_dir, **run)
    rows = out["rows"]
    stats_ = life_statistics(rows[: des.n], by_hours, case["life.max_hours"])
    sens = None
    if sobol_on:
        sens, skipped = _indices(case, des, rows, seed, geometry_keys(case, unc), n_sobol is not None)
    cost = {
        "lives_run": out["run"],
        "lives_skipped": out["skipped"],
        "groups": out["groups"],
        "samples_total": len(rows),
        "seconds": out["seconds"],
    }
    return Distribution(
        design=des,
        uncertain=unc,
        rows=rows[: des.n],
        nominal=rows[-1],
        statistics=stats_,
        sensitivity=sens,
        cost=cost,
        sensitivity_skipped=skipped,
        surrogate=out.get("surrogate"),
    )


def sample_table(case: Case, unc: Sequence[Uncertain], des: Design, sobol_on: bool) -> np.ndarray:
    """Every row a life is needed for: A, (B and the AB_i with the indices), the nominal case last."""
    d = len(unc)
    nominal = np.array([[case[u.key] if case[u.key] is not None else u.ppf(0.5)[()] for u in unc]]).reshape(1, d)
    parts = [des.a]
    if sobol_on:
        parts += [des.b, des.ab.reshape(d * des.n_sobol, d)]
    parts.append(nominal)
    return np.vstack(parts)


def _too_few_points(case: Case, unc: Sequence[Uncertain], des: Design, pinned: bool) -> str | None:
    """Why the indices are skipped before any life (too few points: their lives are not run either)."""
    if unc and des.n_sobol < MIN_SOBOL_POINTS:
        return f"{skip_reason(des.n_sobol, None)}; {_advice(MIN_SOBOL_POINTS, geometry_keys(case, unc), pinned)}"
    return None


def _indices(case: Case, des: Design, rows: list, seed: int, g: int, pinned: bool) -> tuple[dict | None, str | None]:
    """The Sobol' indices from the rows of :func:`sample_table` (lives capped at the horizon), or why not."""
    d, n_a, n_s = len(des.keys), des.n, des.n_sobol
    life_all, ok_all = lives_array(rows)
    f = np.minimum(life_all, case["life.max_hours"])
    f_a, f_b = f[:n_s], f[n_a : n_a + n_s]
    f_ab = f[n_a + n_s : n_a + n_s + d * n_s].reshape(d, n_s)
    good = ok_all[:n_s].all() and ok_all[n_a : n_a + n_s * (d + 1)].all()
    sens = sobol(f_a, f_b, f_ab, des.keys, seed) if good else None
    why = skip_reason(n_s, sens)
    if why is None:
        return sens, None
    need = points_for_interval(n_s, widest_interval(sens)[0]) if sens is not None else MIN_SOBOL_POINTS
    return None, f"{why}; {_advice(need, g, pinned)} (the width falls about as 1 / sqrt(points))"
