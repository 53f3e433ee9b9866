"""Many samples' lives from a few full lives: what the physics gives exactly, and a measured fit of the rest.

Exact (``wear_trips``). The wear of every sample and the trip times of the geometric criteria
(thickness, edge recession) come from the wear model alone, as the life loop finds them: no solve.
So do the rate keys (``scaling.rate_exponents``: K, H_v), which move the time axis only.

Fitted. A structural criterion's trip time t_c needs solves on the worn states. Divided by the
sample's wear time scale tau (``wear_trips``: t_0 / the fastest thinning rate, which carries K, H_v,
the density's share of the intensity and every kink of the intensity over fill and speed exactly),
log(t_c / tau) is a smooth function of the *geometry keys* (the uncertain keys that are not rate
keys: fill, speed, sheet thickness, density; they change the loads and the stiffness): it is fitted
per criterion by least squares on a full quadratic in z = log(x / x_0) (each column scaled by its
anchors' spread), from full lives (``cases.life.run_design``) at ``anchors`` scrambled Sobol' points
of the geometry keys' prior, the rate keys at the case's values.

Its error is measured, never assumed: the leave-one-out residual of every anchor (exact for least
squares, e_i / (1 - h_ii)) per criterion, and the largest as the life's error estimate: if every
sample's life is within a relative e of its full life, so is every quantile of the sample (the order
statistics move by at most e). The nominal life (run besides) is a further check; the geometric trips
of every anchor against its full life another. ``tests/test_uncertainty_surrogate.py`` measures the
quantiles against full lives of the same samples.

A sample's row: every criterion's trip time, the first the governing one; the others as the loop
reports them, up to where it stops (``life.horizon_factor`` x the governing life, a criterion that
ends the run, ``life.max_hours``). A structural criterion that tripped at no anchor is taken as not
tripping (its smallest final margin over the anchors is reported); one that tripped at some anchors
only is fitted on those (``tripped_at_anchors`` says so).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..input.distributions import Uncertain
from ..input.loader import Case
from ..scenes import registry
from .sampling import sobol_unit
from .scaling import rate_exponents
from .wear_trips import WearTrips

#: The method, as the output states it.
METHOD = (
    "exact: the wear, the geometric criteria and the rate keys; fitted: log(structural trip time / wear "
    "time scale), quadratic in the log geometry keys, least squares on full lives at Sobol' anchors"
)


def quadratic_terms(z: np.ndarray) -> np.ndarray:
    """(n, g) -> (n, 1 + g + g (g + 1) / 2): 1, z_i, z_i z_j (i <= j)."""
    n, g = z.shape
    cols = [np.ones(n)] + [z[:, i] for i in range(g)]
    cols += [z[:, i] * z[:, j] for i in range(g) for j in range(i, g)]
    return np.column_stack(cols)


def n_terms(g: int) -> int:
    return 1 + g + g * (g + 1) // 2


def default_anchors(g: int) -> int:
    """Anchors for ``g`` geometry keys: the power of 2 at or above twice the quadratic's terms, at least 16."""
    need = max(16, 2 * n_terms(g))
    return 1 << (need - 1).bit_length()


def nominal_value(case: Case, u: Uncertain) -> float:
    return float(case[u.key]) if case[u.key] is not None else float(u.ppf(0.5)[()])


def geometry_columns(case: Case, keys: Sequence[str]) -> tuple[int, ...]:
    """The columns of the geometry keys (the uncertain keys that are not rate keys)."""
    rate = rate_exponents(case)
    return tuple(j for j, k in enumerate(keys) if k not in rate)


def anchor_values(case: Case, uncertain: Sequence[Uncertain], n: int, seed: int) -> np.ndarray:
    """(n, d): the geometry keys at ``n`` scrambled Sobol' points of their prior (the stream ``seed`` + 1,
    apart from the sample's), every rate key at the case's value."""
    geo = geometry_columns(case, [u.key for u in uncertain])
    unit = sobol_unit(max(len(geo), 1), n, seed + 1)
    out = np.tile(np.array([nominal_value(case, u) for u in uncertain], dtype=float), (n, 1))
    for i, j in enumerate(geo):
        out[:, j] = uncertain[j].ppf(unit[:, i])
    return out


@dataclass(frozen=True, eq=False)
class TripFit:
    """One structural criterion's fitted log(t_c / tau) (``coef`` None: it tripped at no anchor)."""

    criterion: str
    coef: np.ndarray | None
    tripped: int  # anchors where it tripped
    loo_rel: np.ndarray  # relative leave-one-out error of the trip time at those anchors

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {"tripped_at_anchors": self.tripped}
        if self.coef is not None and self.loo_rel.size:
            out["loo_max_rel_error"] = float(np.max(np.abs(self.loo_rel)))
            out["loo_rms_rel_error"] = float(np.sqrt(np.mean(self.loo_rel**2)))
        return out


@dataclass(frozen=True, eq=False)
class Surrogate:
    """The fitted structural trip times over a sample's keys and the rows of any sample (module doc)."""

    keys: tuple[str, ...]
    geo: tuple[int, ...]  # columns of the geometry keys
    x0: np.ndarray  # the case's values of every key
    scale: np.ndarray  # spread of log(x / x0) over the anchors, per geometry key
    fits: tuple[TripFit, ...] = ()
    order: tuple[str, ...] = ()  # every criterion, in the rows' order
    max_hours: float = math.inf
    horizon_factor: float = math.inf
    ends_run: frozenset = frozenset()
    anchors: int = 0
    checks: dict = field(default_factory=dict)  # the measured errors beyond the fit's own (module doc)

    def features(self, values: np.ndarray) -> np.ndarray:
        z = np.log(values[:, list(self.geo)] / self.x0[list(self.geo)]) / self.scale
        return quadratic_terms(z)

    def trips(self, values: np.ndarray, wear: WearTrips) -> dict[str, np.ndarray]:
        """Every criterion's trip hours (inf: none) at the rows of ``values`` (n, d): the geometric ones from
        ``wear`` (exact), the structural ones fitted."""
        phi = self.features(values)
        out = dict(wear.trips)
        for f in self.fits:
            out[f.criterion] = (
                np.full(values.shape[0], np.inf) if f.coef is None else wear.tau_hours * np.exp(phi @ f.coef)
            )
        return {c: out[c] for c in self.order}

    def rows(self, values: np.ndarray, wear: WearTrips) -> list[dict[str, Any]]:
        """Each sample's row, as ``scaling.scale_row`` gives a full life's (module doc)."""
        return rows_from_trips(
            self.trips(values, wear), values.shape[0], self.max_hours, self.horizon_factor, self.ends_run
        )

    def error_estimate(self) -> float:
        """The relative life error the fit is stated with: the RMS over the anchors of a life whose fitted trips
        are each left out of their own fit (``life_loo_rms_rel_error``), or a larger geometric or nominal error
        measured. An estimate, not a bound: errors that are not systematic move the quantiles less (the default
        case with the jam scene, 100 samples: P50 0.16 % against 0.52 %), errors gathered in a tail more (P5
        there 0.85 %; a steep tip deflection limit, tests/test_uncertainty_surrogate.py: 3 % against 2 %)."""
        keys = ("life_loo_rms_rel_error", "geometric_max_rel_error_at_anchors", "nominal_rel_error")
        return max([float(self.checks[k]) for k in keys if k in self.checks] + [0.0])

    def summary(self) -> dict[str, Any]:
        return {
            "method": METHOD,
            "anchors": self.anchors,
            "terms": n_terms(len(self.geo)),
            "geometry_keys": [self.keys[j] for j in self.geo],
            "structural_criteria": {f.criterion: f.summary() for f in self.fits},
            **self.checks,
            "life_error_estimate_rel": self.error_estimate(),
        }


def rows_from_trips(
    trips: Mapping[str, np.ndarray], n: int, max_hours: float, horizon_factor: float, ends_run: frozenset
) -> list[dict[str, Any]]:
    """Rows from every criterion's trip hours (inf: none): the life, its criterion, each trip up to the stop."""
    names = list(trips)
    t = np.column_stack([trips[c] for c in names]) if names else np.full((n, 0), np.inf)
    life = t.min(axis=1) if names else np.full(n, np.inf)
    gov = t.argmin(axis=1) if names else np.zeros(n, dtype=int)
    stop = np.minimum(max_hours, horizon_factor * life)
    ends = [i for i, c in enumerate(names) if c in ends_run]
    if ends:
        stop = np.minimum(stop, t[:, ends].min(axis=1))
    rows = []
    for i in range(n):
        reached = bool(math.isfinite(life[i]) and life[i] <= max_hours * (1 + 1e-12))
        row: dict[str, Any] = {
            "life_hours": float(life[i]) if reached else None,
            "governing_criterion": names[gov[i]] if reached else None,
        }
        row["remaining_hours"] = row["life_hours"]
        for j, c in enumerate(names):
            v = float(t[i, j])
            row[f"trip_hours.{c}"] = v if reached and v <= stop[i] * (1 + 1e-12) else None
        row.update(status="ok", error=None, group=-1)
        rows.append(row)
    return rows


def _least_squares(phi: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients and the leave-one-out residuals e_i / (1 - h_ii) (h the hat matrix's diagonal)."""
    coef, *_ = np.linalg.lstsq(phi, y, rcond=None)
    h = np.einsum("ij,ji->i", phi, np.linalg.pinv(phi))
    resid = y - phi @ coef
    with np.errstate(divide="ignore", invalid="ignore"):
        loo = np.where(h < 1 - 1e-9, resid / (1 - h), np.inf)
    return coef, loo


def _trip(row: Mapping[str, Any], c: str) -> float:
    v = row.get(f"trip_hours.{c}")
    return math.nan if v is None else float(v)


def fit(
    case: Case,
    keys: Sequence[str],
    anchors: np.ndarray,
    rows: Sequence[Mapping[str, Any]],
    wear: WearTrips,
    nominal: tuple[np.ndarray, Mapping[str, Any], WearTrips] | None = None,
) -> Surrogate:
    """The surrogate from the full-life ``rows`` at ``anchors`` (n, d) of ``keys``, ``wear`` their wear
    (``wear_trips.wear_trips``); ``nominal``: (values (1, d), its full life's row, its wear), checked."""
    geo = geometry_columns(case, keys)
    x0 = np.array([float(case[k]) for k in keys])
    z = np.log(anchors[:, list(geo)] / x0[list(geo)])
    sd = np.std(z, axis=0)
    scale = np.where(sd > 0, sd, 1.0)
    order = tuple(k[len("trip_hours.") :] for k in rows[0] if k.startswith("trip_hours."))
    sur = Surrogate(
        tuple(keys),
        geo,
        x0,
        scale,
        order=order,
        max_hours=case["life.max_hours"],
        horizon_factor=case["life.horizon_factor"],
        ends_run=frozenset(c for c in order if registry.criterion(c).ends_run),
        anchors=anchors.shape[0],
    )
    phi = sur.features(anchors)
    fits, never = [], {}
    for c in order:
        if c in wear.trips:
            continue
        t = np.array([_trip(r, c) for r in rows])
        ok = np.isfinite(t) & (t > 0)
        if not ok.any():
            fits.append(TripFit(c, None, 0, np.zeros(0)))
            never[c] = float(min(r.get(f"margin.{c}", math.nan) for r in rows))
            continue
        coef, loo = _least_squares(phi[ok], np.log(t[ok] / wear.tau_hours[ok]))
        fits.append(TripFit(c, coef, int(ok.sum()), np.expm1(loo)))
    checks: dict[str, Any] = {
        "never_tripped_min_final_margin": never,
        "geometric_max_rel_error_at_anchors": _geometric_error(rows, wear),
        **_life_loo(sur, fits, rows, wear),
    }
    sur = replace(sur, fits=tuple(fits), checks=checks)
    if nominal is not None:
        values, row, w = nominal
        got, want = sur.rows(values, w)[0]["life_hours"], row.get("life_hours")
        err = abs(got / want - 1.0) if got is not None and want else (0.0 if got == want else math.inf)
        sur = replace(sur, checks={**checks, "nominal_rel_error": err})
    return sur


def _life_loo(
    sur: Surrogate, fits: Sequence[TripFit], rows: Sequence[Mapping[str, Any]], wear: WearTrips
) -> dict[str, float]:
    """Each anchor's life with every fitted trip time its leave-one-out prediction (t_c / (1 + e_c)), the
    geometric ones exact: the largest and the RMS relative error against the anchor's full life."""
    n = len(rows)
    trips = dict(wear.trips)
    for f in fits:
        t = np.full(n, np.inf)
        if f.coef is not None:
            full = np.array([_trip(r, f.criterion) for r in rows])
            ok = np.isfinite(full) & (full > 0)
            t[ok] = full[ok] / (1.0 + f.loo_rel)
        trips[f.criterion] = t
    got = rows_from_trips({c: trips[c] for c in sur.order}, n, sur.max_hours, sur.horizon_factor, sur.ends_run)
    pairs = [(g["life_hours"], r.get("life_hours")) for g, r in zip(got, rows)]
    rel = np.array([abs(a / b - 1.0) if a is not None and b else (0.0 if a == b else np.inf) for a, b in pairs])
    return {"life_loo_max_rel_error": float(np.max(rel)), "life_loo_rms_rel_error": float(np.sqrt(np.mean(rel**2)))}


def _geometric_error(rows: Sequence[Mapping[str, Any]], wear: WearTrips) -> float:
    """The largest relative difference of a geometric trip found from the wear alone against the full
    life's, over the anchors (where the full life reports it)."""
    worst = 0.0
    for c, t in wear.trips.items():
        full = np.array([_trip(r, c) for r in rows])
        both = np.isfinite(full) & np.isfinite(t)
        if both.any():
            worst = max(worst, float(np.max(np.abs(t[both] / full[both] - 1.0))))
    return worst
