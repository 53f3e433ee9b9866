"""Each sample's wear alone, exactly: its wear time scale and the trip times of the geometric criteria.

The wear state of a case at any time is exact without a structural solve (``wear.evolution``: the
rates do not depend on the thickness, so t(r, time) is piecewise linear in time), and the geometric
criteria (thickness, edge recession: ``cases.scenes.Criterion.structural`` False) read the wear state
alone. So every sample's geometric trip times are found here as the life loop finds them (bisection
on the wear state to ``life.tolerance_hours`` x ``cases.scenes.screening.GEOMETRIC_XTOL``, the same
margins), at a few milliseconds a sample and no solve. Samples with the same values of every key but
the rate keys (``scaling.rate_exponents``) share one wear model, scaled in time.

The wear time scale tau of a sample: the time in which its fastest-wearing radius would wear through
the thinnest sheet of the new flight, t_0 / max_r(thinning rate). It carries K, H_v, the density and
every kink of the wear intensity over fill and speed exactly (the intensity's maximum moves from one
regime of the fill height to another near fill 0.82 at the LX-200), so a structural trip time divided
by it is a smooth function of the geometry keys (``surrogate``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from wear.evolution import BASE, GONE, initial_state
from wear.roots import bracketed_root

from ..input import adapters
from ..input.loader import Case
from ..life.results import SECONDS_PER_HOUR
from ..scenes import registry, screening
from ..scenes.limits import Limits
from ..scenes.operating import margins as operating_margins
from .scaling import group_samples, rate_exponents, reference_case

#: Keys whose value enters the wear intensity as a power and nowhere else in the wear: the pressure, and so p v
#: (Eq. 2), is proportional to the bulk density (every force on the bulk is: its weight, its centrifugal and
#: friction forces); the sheet thickness sets the new flight's state only. Checked once per call (below).
INTENSITY_POWERS = {"bulk.density_kg_per_m3": 1.0, "flight.thickness_m": 0.0}
#: The largest relative difference of a shared intensity from its own at which one is shared.
SHARING_TOLERANCE = 1e-12


@dataclass(frozen=True)
class WearTrips:
    """Per sample: the wear time scale (h) and every geometric criterion's trip hours (inf: beyond the horizon)."""

    tau_hours: np.ndarray
    trips: dict[str, np.ndarray]
    models: int = 0  # the wear intensities computed for them
    sharing_rel_error: float | None = None  # a shared intensity against its own (None: none shared)

    def take(self, rows: slice) -> WearTrips:
        return replace(self, tau_hours=self.tau_hours[rows], trips={c: t[rows] for c, t in self.trips.items()})


def geometric_criteria(case: Case) -> tuple[str, ...]:
    return tuple(c.name for s in registry.active(case) for c in s.criteria if not c.structural)


def _margins(case: Case, limits: Limits, state) -> dict:
    left = state.thickness_left_m
    return operating_margins(
        limits,
        limits.thickness_used(state.nominal_m, left),
        state.effective_outer_radius_m,
        case["flight.outer_radius_m"],
        0.0,
        0.0,
        0.0,
    )


def _segment(wm, a):
    """The state at any time of the wear segment that starts at ``a`` (to its next event): depth linear in
    time at the segment's rates, as ``wear.evolution.WearModel.advance`` moves it there (virtual past
    wear-through at the base rate)."""
    rate = wm.depth_rate(a) + np.where(a.layer == GONE, wm.rate_in_layer(BASE), 0.0)
    return lambda t_s: replace(a, depth_m=a.depth_m + rate * (t_s - a.time_s), time_s=t_s)


def _margin_on(case: Case, limits: Limits, at, name: str):
    """The criterion's margin at time t_s of the segment ``at`` (:func:`_segment`)."""
    return lambda t_s: _margins(case, limits, at(t_s))[name]


def _trip_s(case: Case, limits: Limits, wm, st0, name: str, t_max_s: float) -> float:
    """The criterion's trip time (s) from the new state ``st0`` (inf: not by ``t_max_s``): segment by segment
    between wear events (exact event states, ``WearModel.advance``), the root inside the segment where the
    margin crosses zero to ``life.tolerance_hours`` x ``cases.scenes.screening.GEOMETRIC_XTOL``, as the loop."""
    xtol = case["life.tolerance_hours"] * SECONDS_PER_HOUR * screening.GEOMETRIC_XTOL
    a = st0
    if _margins(case, limits, a)[name] <= 0.0:
        return a.time_s
    one = not np.any(st0.hardfacing_m)  # no layer: the depth grows at the base rate for ever (virtual past
    for _ in range(10 * st0.r_m.size + 10):  # wear-through), one segment; a doubling bracket from tau
        t_b = min(a.time_s + wm.time_to_next_event(a), t_max_s)
        margin = _margin_on(case, limits, _segment(wm, a), name)
        while one and t_b < t_max_s and margin(t_b) > 0.0:
            t_b = min(2.0 * t_b, t_max_s)
        if margin(t_b) <= 0.0:
            return bracketed_root(margin, a.time_s, t_b, xtol)
        if t_b >= t_max_s:
            return math.inf
        a = wm.advance(a, t_b - a.time_s)
    raise RuntimeError("wear_trips: too many wear events")  # pragma: no cover


def one_sample(case: Case, names: Sequence[str], model=None) -> tuple[float, dict[str, float]]:
    """(tau hours, {criterion: trip hours}) of one case (module doc); ``model``: its (wear model, new state)."""
    wm, st0 = model or adapters.wear_setup(case, adapters.radial_grid(case))
    fastest = float(np.max(wm.thinning_rate(st0)))
    tau_s = float(np.min(st0.nominal_m)) / fastest if fastest > 0 else math.inf
    limits = Limits.from_case(case)
    t_max = case["life.max_hours"] * SECONDS_PER_HOUR
    trips = {n: _trip_s(case, limits, wm, st0, n, t_max) / SECONDS_PER_HOUR for n in names}
    return tau_s / SECONDS_PER_HOUR, trips


def _shape(case: Case, group) -> tuple:
    """What a group's wear intensity depends on beyond :data:`INTENSITY_POWERS` and the rate keys."""
    rate = rate_exponents(case)
    return tuple((k, v) for k, v in group.overrides if k not in INTENSITY_POWERS and k not in rate)


def _derived(shared, case: Case):
    """The wear model and new state of ``case`` from ``shared`` = (its case, wear model) of one shape: the
    intensity times prod (x / x_shared)^p (:data:`INTENSITY_POWERS`), the rate keys and the new flight's
    thickness ``case``'s, as ``adapters.wear_setup`` and ``wear.evolution.wear_model`` set them."""
    ref, wm = shared
    scale = math.prod((case[k] / ref[k]) ** p for k, p in INTENSITY_POWERS.items() if p)
    wc = adapters.wear_case(case)
    hf = wc.layers.hardfacing
    r = wm.r_m
    wm = replace(
        wm,
        intensity_w_per_m2=wm.intensity_w_per_m2 * scale,
        coefficient=wc.archard.coefficient,
        base_hardness_pa=wc.layers.base_hardness_pa,
        hardfacing_hardness_pa=hf.hardness_pa if hf is not None else wc.layers.base_hardness_pa,
    )
    t0 = adapters.nominal_thickness(case, r) if case["flight.form"] != "sectional" else None
    return wm, initial_state(wc, r, t0)


def _sharing_error(shared, case: Case) -> float:
    """The largest relative difference of a derived wear model's rates from ``case``'s own (measured once)."""
    wm, _ = _derived(shared, case)
    own, _ = adapters.wear_setup(case, wm.r_m)
    r1, r0 = wm.rate_in_layer(BASE), own.rate_in_layer(BASE)
    return float(np.max(np.abs(r1 - r0) / np.maximum(np.abs(r0), 1e-300)))


def wear_trips(case: Case, keys: Sequence[str], values: np.ndarray) -> WearTrips:
    """Every row of ``values`` (n, d) of ``keys``: the rows sharing their non-rate keys scaled in time from one
    (their slowest, run to the horizon it needs), and one wear intensity per shape (:func:`_shape`), checked
    once against a wear model of its own (``sharing_rel_error``; above :data:`SHARING_TOLERANCE` none is shared)."""
    base = case.deterministic()
    names = geometric_criteria(base)
    n = values.shape[0]
    tau, trips = np.empty(n), {c: np.empty(n) for c in names}
    share = base["life.uniform_wear_rate_m_per_s"] is None
    shapes: dict[tuple, tuple] = {}
    check, computed = None, 0
    for g in group_samples(base, keys, values):
        ref = reference_case(base, g)
        shape = _shape(base, g)
        if shape in shapes and check is None:
            check = _sharing_error(shapes[shape], ref)
            share = check <= SHARING_TOLERANCE
        if share and shape in shapes:
            model = _derived(shapes[shape], ref)
        else:
            model = adapters.wear_setup(ref, adapters.radial_grid(ref))
            computed += 1
            if share:
                shapes[shape] = (ref, model[0])
        ref_tau, ref_trips = one_sample(ref, names, model)
        for i, f in zip(g.members, g.factors):
            tau[i] = ref_tau * f
            for c in names:
                t = ref_trips[c] * f
                trips[c][i] = t if t <= base["life.max_hours"] * (1 + 1e-12) else math.inf
    return WearTrips(tau, trips, computed, check)
