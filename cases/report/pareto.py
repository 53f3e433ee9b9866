"""The Pareto front: the points no other point beats in both of two quantities."""

from __future__ import annotations

import numpy as np


def pareto_front(cost, error) -> list[int]:
    """Indices of the points no other point beats in both cost and error (both smaller is
    better; ties kept; non-finite points left out), ordered by cost. To maximise a quantity,
    pass its negative (``cases.report.sweep_plots``: throughput and life)."""
    cost, error = np.asarray(cost, float), np.asarray(error, float)
    ok = np.isfinite(cost) & np.isfinite(error)
    out = []
    for i in np.flatnonzero(ok):
        dominated = ok & (cost <= cost[i]) & (error <= error[i]) & ((cost < cost[i]) | (error < error[i]))
        if not dominated.any():
            out.append(int(i))
    return sorted(out, key=lambda i: cost[i])
