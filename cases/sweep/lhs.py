"""Latin hypercube designs (scipy.stats.qmc), reproducible from a seed."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def latin_hypercube(bounds: Sequence[tuple[str, float, float]], samples: int, seed: int) -> list[dict[str, Any]]:
    """``samples`` points over the box ``bounds`` = [(key, lo, hi), ...].

    Each key's range is cut into ``samples`` equal strata and every stratum
    holds exactly one point (scipy's scrambled LatinHypercube, strength 1).
    The same seed and scipy version give the same points.
    """
    from scipy.stats import qmc

    unit = qmc.LatinHypercube(d=len(bounds), rng=seed).random(samples)
    lo = [b[1] for b in bounds]
    hi = [b[2] for b in bounds]
    pts = qmc.scale(unit, lo, hi)
    return [{k: float(pts[i, j]) for j, (k, _, _) in enumerate(bounds)} for i in range(samples)]
