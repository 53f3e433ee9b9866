"""The lives of a distribution's samples: every group's full life, or full lives at anchors and the rest fitted.

``every``: each group of samples sharing its geometry keys runs one full life (``run.run_samples``;
the rate keys scaled exactly, ``scaling``). ``fitted``: full lives only at the surrogate's anchors
and the nominal case, each run on to locate every criterion's trip (``life.locate_all_trips``: a life
otherwise ends at its governing trip) (``surrogate``: the wear, the geometric criteria and the rate keys exact for
every sample, ``wear_trips``; the structural trip times fitted, their error measured and reported).
Then the reported quantiles (P5, P50, P95 and ``plan.risk``'s) are made the full lives' own: full lives
for the samples the fit cannot place on their side of each quantile within a measured bound (``bands``;
``surrogate.exact_quantiles`` says how many, the bound and the worst error seen); ``fit-only`` skips them.
``auto`` (the default) fits where that runs fewer lives: when the samples have more geometry groups
than the anchors and the nominal case. The fit's measured errors are in the summary (``surrogate``);
``every`` runs the full lives to compare (``bench/bench_uncertainty.py --verify``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..input.distributions import Uncertain
from ..input.errors import CaseError
from ..input.loader import Case
from .bands import SAFETY, Bounds, exact_quantiles
from .run import run_samples
from .scaling import group_samples
from .statistics import lives_array
from .surrogate import anchor_values, default_anchors, fit, geometry_columns
from .wear_trips import wear_trips

#: What ``lives`` allows.
LIVES = ("auto", "every", "fitted", "fit-only")


def choose(case: Case, keys: Sequence[str], values: np.ndarray, lives: str, anchors: int) -> bool:
    """Whether to fit (``lives``: one of :data:`LIVES`)."""
    if lives not in LIVES:
        raise CaseError(f"lives = {lives!r}: allowed one of {', '.join(LIVES)}")
    if lives != "auto":
        return lives != "every"
    return len(group_samples(case.deterministic(), keys, values)) > anchors + 1


def fitted_lives(
    case: Case,
    uncertain: Sequence[Uncertain],
    values: np.ndarray,
    out_dir: str | Path,
    *,
    anchors: int | None = None,
    seed: int = 0,
    exact: tuple[int, Sequence[float]] | None = None,
    **run: Any,
) -> dict[str, Any]:
    """``run.run_samples``' answer for ``values`` (n, d; its last row the nominal case, whose full life is its
    row) from full lives at the anchors only, plus ``surrogate``: the fit's summary (its measured errors).
    ``exact`` = (n_a, quantiles): those quantiles of the first n_a rows made the full lives' (``bands``: the
    band's full lives in their rows, ``surrogate.exact_quantiles`` says how many)."""
    base = case.deterministic()
    keys = tuple(u.key for u in uncertain)
    m = anchors or default_anchors(len(geometry_columns(base, keys)))
    anc = anchor_values(base, uncertain, m, seed)
    located = case.with_overrides({"life.locate_all_trips": True})  # every structural trip, for the fit
    out = run_samples(located, keys, np.vstack([anc, values[-1:]]), out_dir, **run)
    full = out["rows"]
    t0 = time.perf_counter()
    wear_all = wear_trips(base, keys, np.vstack([anc, values]))
    wear_anc, wear_rest = wear_all.take(slice(0, m)), wear_all.take(slice(m, None))
    sur = fit(base, keys, anc, full[:m], wear_anc, nominal=(values[-1:], full[-1], wear_rest.take(slice(-1, None))))
    summary = {**sur.summary(), "wear_models": wear_all.models, "wear_sharing_rel_error": wear_all.sharing_rel_error}
    rows = sur.rows(values[:-1], wear_rest.take(slice(0, -1))) + [full[-1]]
    ran = out["run"]
    if exact is not None:
        n_a, qs = exact
        got, summary["exact_quantiles"] = _band_lives(
            case, sur, values[:n_a], wear_rest.take(slice(0, n_a)), qs, Path(out_dir), run
        )
        for i, row in got.items():
            rows[i] = row
        ran += len(got)
    return {**out, "rows": rows, "run": ran, "seconds": out["seconds"] + time.perf_counter() - t0, "surrogate": summary}


def _band_lives(case: Case, sur, values: np.ndarray, wear, quantiles: Sequence[float], out_dir: Path, run: dict):
    """The full lives ``bands.exact_quantiles`` asks for ({row: its full row}) and its summary."""
    trips = sur.trips(values, wear)
    geo = [t for c, t in trips.items() if c in wear.trips]
    names = tuple(c for c in trips if c not in wear.trips)
    n = values.shape[0]
    struct = np.column_stack([trips[c] for c in names]) if names else np.full((n, 0), np.inf)
    bounds = Bounds(np.minimum.reduce(geo) if geo else np.full(n, np.inf), struct, case["life.max_hours"], names)
    got: dict[int, dict[str, Any]] = {}

    def run_full(idx: np.ndarray) -> np.ndarray:
        res = run_samples(case, sur.keys, values[idx], out_dir / f"band-{len(got)}", **run)
        got.update(zip(idx.tolist(), res["rows"]))
        return lives_array(res["rows"])[0]

    summary = exact_quantiles(bounds, error_bounds(sur, names), quantiles, run_full, case["life.tolerance_hours"])
    return got, summary


def error_bounds(sur, names: Sequence[str]) -> np.ndarray:
    """eps_c of ``bands`` for each structural criterion of ``names``: ``bands.SAFETY`` x its largest
    leave-one-out log error at the anchors, at least the nominal life's log error (0: a criterion that tripped
    at no anchor, taken as not tripping)."""
    nominal = float(sur.checks.get("nominal_rel_error", 0.0))
    floor = math.log1p(nominal) if math.isfinite(nominal) else math.inf
    loo = {f.criterion: float(np.max(np.abs(np.log1p(f.loo_rel)))) for f in sur.fits if f.loo_rel.size}
    return SAFETY * np.array([max(loo.get(c, 0.0), floor) for c in names])
