"""Samples that share a geometry share their structural responses: time scaling of a life.

In the wear model every depth rate is K / H_v(layer) times a sliding power that does not
depend on K or H_v (Eqs. 1-2; ``wear.evolution``), and neither the loads nor the
structure depend on them. So with only the *rate keys* changed, the thickness profile at
time t under rate factor s' is the profile at time t s' / s under s: the whole trajectory,
every margin and every trip time scale by s / s' exactly. Rate keys and their exponents
(rate proportional to the product of key^exponent, ``rate_exponents``):

- ``wear.coefficient``: +1;
- ``wear.hardness_pa``: -1 without a hardfacing (with one, the two layers' rates change
  differently and H_v is a geometry key);
- the ``hardfacing.*`` numbers: 0 (no effect) without a hardfacing;
- in the verification mode ``life.uniform_wear_rate_m_per_s`` the rate is given, K has
  no effect, nor has H_v without a hardfacing.

Samples are grouped by the values of their other uncertain keys (the *geometry keys*).
Each group runs one life, its *reference*, at the slowest rate of its members
(s_ref = min s); member j's trip times are the reference's times f_j = s_ref / s_j <= 1.
The life loop's trip times are exact to ``life.tolerance_hours`` (Brent), so a member's
error is at most f_j times the reference's: never above the life tolerance. The
reference runs to ``life.max_hours / min f_j`` (so every member's own horizon is covered);
a member's trip beyond its ``life.max_hours`` is "not reached", as in the plain loop.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..input.loader import Case
from ..input.schema import KEYS
from ..life import CRITERIA


def rate_exponents(case: Case) -> dict[str, float]:
    """Rate keys of ``case`` and their exponents (module doc)."""
    hf = bool(case["hardfacing.enabled"])
    out: dict[str, float] = {} if hf else {"hardfacing.hardness_pa": 0.0, "hardfacing.thickness_m": 0.0}
    if case["life.uniform_wear_rate_m_per_s"] is not None:
        out["wear.coefficient"] = 0.0
        if not hf:
            out["wear.hardness_pa"] = 0.0
        return out
    out["wear.coefficient"] = 1.0
    if not hf:
        out["wear.hardness_pa"] = -1.0
    return out


@dataclass(frozen=True)
class Group:
    """Samples sharing their geometry keys: one reference life, each member a time factor."""

    overrides: tuple[tuple[str, Any], ...]  # of the reference case (every uncertain key)
    members: tuple[int, ...]  # rows of the flattened sample table
    factors: tuple[float, ...]  # f_j = s_ref / s_j, in (0, 1]


def group_samples(case: Case, keys: Sequence[str], values: np.ndarray) -> list[Group]:
    """Group the rows of ``values`` (n, d) by their geometry keys; see the module doc."""
    exps = rate_exponents(case)
    rate_cols = [j for j, k in enumerate(keys) if k in exps]
    geo_cols = [j for j, k in enumerate(keys) if k not in exps]
    s = np.ones(values.shape[0])
    for j in rate_cols:
        e = exps[keys[j]]
        if e:
            s = s * values[:, j] ** e
    by_geo: dict[tuple, list[int]] = {}
    for i in range(values.shape[0]):
        by_geo.setdefault(tuple(values[i, geo_cols].tolist()), []).append(i)
    groups = []
    for rows in by_geo.values():
        ref = min(rows, key=lambda i: s[i])
        over = tuple((keys[j], float(values[ref, j])) for j in range(len(keys)))
        groups.append(Group(overrides=over, members=tuple(rows), factors=tuple(float(s[ref] / s[i]) for i in rows)))
    return groups


def reference_case(case: Case, group: Group) -> Case:
    """The group's reference: its overrides, and a horizon covering every member's."""
    over = dict(group.overrides)
    f_min = min(group.factors)
    if f_min < 1.0:
        hi = KEYS["life.max_hours"].hi
        over["life.max_hours"] = min(math.inf if hi is None else hi, case["life.max_hours"] / f_min)
    return case.with_overrides(over) if over else case


def scale_row(ref: Mapping[str, Any], factor: float, max_hours: float, start_hours: float = 0.0) -> dict[str, Any]:
    """A member's life from its reference's row: every trip time from the start times ``factor`` (every
    criterion the reference's row has, the jam scene's too), and each final margin as it is (the member
    ends in the reference's final state, later or sooner)."""
    trips: dict[str, float | None] = {}
    names = [k[len("trip_hours.") :] for k in ref if k.startswith("trip_hours.")] or list(CRITERIA)
    for c in names:
        t = ref.get(f"trip_hours.{c}")
        if t is None or (isinstance(t, float) and math.isnan(t)):
            trips[c] = None
            continue
        t = start_hours + (float(t) - start_hours) * factor
        trips[c] = t if t <= max_hours * (1 + 1e-12) else None
    done = {c: t for c, t in trips.items() if t is not None}
    gov = min(done, key=done.__getitem__) if done else None
    life = done[gov] if gov else None
    return {
        "life_hours": life,
        "governing_criterion": gov,
        "remaining_hours": None if life is None else life - start_hours,
        **{f"trip_hours.{c}": t for c, t in trips.items()},
        **{k: v for k, v in ref.items() if k.startswith("margin.")},
    }
