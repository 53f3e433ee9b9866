"""The lives of a distribution's samples: every group's full life, or full lives at anchors and the rest fitted.

``every``: each group of samples sharing its geometry keys runs one full life (``run.run_samples``;
the rate keys scaled exactly, ``scaling``). ``fitted``: full lives only at the surrogate's anchors
and the nominal case (``surrogate``: the wear, the geometric criteria and the rate keys exact for
every sample, ``wear_trips``; the structural trip times fitted, their error measured and reported).
``auto`` (the default) fits where that runs fewer lives: when the samples have more geometry groups
than the anchors and the nominal case. The fit's measured errors are in the summary (``surrogate``);
``every`` runs the full lives to compare (``bench/bench_uncertainty.py --verify``).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..input.distributions import Uncertain
from ..input.errors import CaseError
from ..input.loader import Case
from .run import run_samples
from .scaling import group_samples
from .surrogate import anchor_values, default_anchors, fit, geometry_columns
from .wear_trips import wear_trips

#: What ``lives`` allows.
LIVES = ("auto", "every", "fitted")


def choose(case: Case, keys: Sequence[str], values: np.ndarray, lives: str, anchors: int) -> bool:
    """Whether to fit (``lives``: one of :data:`LIVES`)."""
    if lives not in LIVES:
        raise CaseError(f"lives = {lives!r}: allowed one of {', '.join(LIVES)}")
    if lives != "auto":
        return lives == "fitted"
    return len(group_samples(case.deterministic(), keys, values)) > anchors + 1


def fitted_lives(
    case: Case,
    uncertain: Sequence[Uncertain],
    values: np.ndarray,
    out_dir: str | Path,
    *,
    anchors: int | None = None,
    seed: int = 0,
    **run: Any,
) -> dict[str, Any]:
    """``run.run_samples``' answer for ``values`` (n, d; its last row the nominal case, whose full life is its
    row) from full lives at the anchors only, plus ``surrogate``: the fit's summary (its measured errors)."""
    base = case.deterministic()
    keys = tuple(u.key for u in uncertain)
    m = anchors or default_anchors(len(geometry_columns(base, keys)))
    anc = anchor_values(base, uncertain, m, seed)
    out = run_samples(case, keys, np.vstack([anc, values[-1:]]), out_dir, **run)
    full = out["rows"]
    t0 = time.perf_counter()
    wear_all = wear_trips(base, keys, np.vstack([anc, values]))
    wear_anc, wear_rest = wear_all.take(slice(0, m)), wear_all.take(slice(m, None))
    sur = fit(base, keys, anc, full[:m], wear_anc, nominal=(values[-1:], full[-1], wear_rest.take(slice(-1, None))))
    summary = {**sur.summary(), "wear_models": wear_all.models, "wear_sharing_rel_error": wear_all.sharing_rel_error}
    rows = sur.rows(values[:-1], wear_rest.take(slice(0, -1))) + [full[-1]]
    return {**out, "rows": rows, "seconds": out["seconds"] + time.perf_counter() - t0, "surrogate": summary}
