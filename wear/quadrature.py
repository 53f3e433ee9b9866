"""Radial quadrature that respects the kinks of the integrands.

The wear integrands are smooth between a few known radii (where the clipped
free surface touches 0 or H, where the sliding starts); Gauss-Legendre on
panels between those breakpoints integrates them to near machine precision.
"""

from __future__ import annotations

import numpy as np

_X, _W = np.polynomial.legendre.leggauss(10)


def radial_nodes(a: float, b: float, breaks=(), panels: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on [a, b], with panel edges at every break strictly inside."""
    edges = sorted({a, b, *[x for x in breaks if a < x < b]})
    nodes, weights = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        e = np.linspace(lo, hi, panels + 1)
        half = 0.5 * np.diff(e)
        mid = 0.5 * (e[:-1] + e[1:])
        nodes.append((mid[:, None] + half[:, None] * _X[None, :]).ravel())
        weights.append((half[:, None] * _W[None, :]).ravel())
    return np.concatenate(nodes), np.concatenate(weights)


def pole_breaks(a: float, b: float, pole: float, panels: int = 8) -> list[float]:
    """Breaks a + d 4^k (k = 0, 1, ...) inside (a, b) grading the panels towards ``a`` when an
    integrand has a pole at ``pole`` = a - d just outside, closer than one panel's width
    (b - a) / ``panels``: Gauss-Legendre on a panel converges slowly in the distance to a pole
    relative to its width (10 points lose 1e-6 of a torque at d = 0.04 r_i); on panels as wide
    as their distance to the pole it is exact to round-off again.
    None where the pole is farther (the integrands of a default case keep their nodes)."""
    d = a - pole
    if not 0.0 < d < (b - a) / panels:
        return []
    out, x = [], a + d
    while x < b:
        out.append(x)
        x = a + 4.0 * (x - a)
    return out
