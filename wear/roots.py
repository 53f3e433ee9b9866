"""A bracketed root finder in plain Python: regula falsi (Illinois) with inverse quadratic steps.

Written here rather than imported: importing ``scipy.optimize`` is a large part of a start
(docs/benchmarks.md, "Measurements behind the code"), and its uses on the default paths (the
ring model's bulk speed, the life loop's structural trips) are roots in a known bracket,
where every evaluation may be a structural solve. The method, from three textbook parts:

- the bracket [lo, hi] with f(lo) < 0 < f(hi) is kept at every step (the root never escapes);
- the step is the inverse quadratic through the bracket's ends and the point dropped last,
  when that lies inside the bracket, else the secant through the ends with the Illinois
  modification (Dowell and Jarratt 1971, BIT 11:168: an end kept twice in a row has its
  value halved, so both ends converge instead of one staying put);
- an estimate within half the tolerance of the end moved last steps that far past it, so
  the bracket closes on the root at once instead of creeping up to it.

It stops when the bracket is at most ``xtol + rtol |x|`` wide and returns the end with the
smaller |f|: a point where f was evaluated (the life loop keeps its evaluations, structural
solves, so the trip's snapshot costs nothing more), within the tolerance of the root.
Measured against scipy.optimize.brentq (tests/test_screening_jam.py): the same roots within
the tolerance, in at most a few more evaluations (equal on the life loop's nearly linear margins).
"""

from __future__ import annotations

from collections.abc import Callable

_Pair = tuple[float, float]  # (x, f(x))


def bracketed_root(
    f: Callable[[float], float], a: float, b: float, xtol: float, rtol: float = 0.0, max_iter: int = 200
) -> float:
    """A root of ``f`` in [a, b], where f(a) and f(b) have opposite signs (or one is 0).

    Returns the end with the smaller |f| of a bracket at most ``xtol + rtol |x|`` wide, or a
    point where f is exactly 0; after ``max_iter`` steps the last point. Raises ValueError
    when f(a) and f(b) have the same sign.
    """
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa < 0.0) == (fb < 0.0):
        raise ValueError(f"bracketed_root: f(a) = {fa!r} and f(b) = {fb!r}: allowed opposite signs")
    sign = -1.0 if fa > 0.0 else 1.0  # the steps run on sign * f: negative at lo
    return _solve(lambda x: sign * f(x), a, b, sign * fa, sign * fb, xtol, rtol, max_iter)


def _inverse_quadratic(p0: _Pair, p1: _Pair, p2: _Pair) -> float | None:
    """x where the quadratic in f through three (x, f) points is 0 (None if two f are equal)."""
    (x0, f0), (x1, f1), (x2, f2) = p0, p1, p2
    if f0 == f1 or f0 == f2 or f1 == f2:
        return None
    return (
        x0 * f1 * f2 / ((f0 - f1) * (f0 - f2))
        + x1 * f0 * f2 / ((f1 - f0) * (f1 - f2))
        + x2 * f0 * f1 / ((f2 - f0) * (f2 - f1))
    )


def _solve(
    f: Callable[[float], float], lo: float, hi: float, flo: float, fhi: float, xtol: float, rtol: float, max_iter: int
) -> float:
    ends = [(lo, flo), (hi, fhi)]  # the true values at the ends (flo, fhi are Illinois-scaled)
    dropped: _Pair | None = None  # the end replaced last
    side = 0  # -1: lo moved last, +1: hi moved last
    x = lo
    for _ in range(max_iter):
        tol = xtol + rtol * max(abs(lo), abs(hi))
        guess = _inverse_quadratic(ends[0], ends[1], dropped) if dropped is not None else None
        x = guess if guess is not None and lo < guess < hi else (lo * fhi - hi * flo) / (fhi - flo)
        if side:
            last, other = (lo, hi) if side < 0 else (hi, lo)
            if abs(x - last) < 0.5 * tol:  # past the root by half the tolerance: the bracket closes
                x = last + (0.5 * tol if other > last else -0.5 * tol)
        d = tol / 3.0
        x = min(max(x, lo + d), hi - d)
        fx = f(x)
        if fx == 0.0:
            return x
        if fx < 0.0:
            dropped, ends[0] = ends[0], (x, fx)
            lo, flo = x, fx
            if side < 0:
                fhi *= 0.5
            side = -1
        else:
            dropped, ends[1] = ends[1], (x, fx)
            hi, fhi = x, fx
            if side > 0:
                flo *= 0.5
            side = 1
        if hi - lo <= xtol + rtol * abs(x):
            return min(ends, key=lambda e: abs(e[1]))[0]
    return x
