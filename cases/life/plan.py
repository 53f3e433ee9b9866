"""From a life to a decision: the replace-by hour at a stated risk, its date, the next inspection.

The risk ``plan.risk`` = p is P(failure before the replacement). The replace-by hour is the
life's p quantile, in operating hours since new (the inspection file's clock), never before
the last inspection; the remaining hours are counted from there.

Where the quantile comes from (``Plan.basis``):

- **the rate** (``plan_from_rate``): only the wear rate is uncertain, a lognormal factor s on
  the rate key (``cases.uncertainty.update.rate_key``), either the fit to every inspection
  campaign (``RateFit``: ln s normal with the Laplace sd) or, for a flight without
  inspections, the case's ``[uncertainty]`` prior of that key. Every trip time of the life
  loop scales exactly as 1 / s (``cases.uncertainty.scaling``), so the life at the rate's
  upper (1 - p) quantile s_(1-p) is the p quantile of the life: L_p = L s / s_(1-p), with L
  the life at the rate s the run used. No further life is run.
- **the draws** (``plan_from_draws``): the empirical p quantile of a sample of lives (the
  ``--samples`` distribution, or the remaining lives of the posterior draws), every
  uncertain key included. With fewer than 1 / p draws the quantile is the smallest draw,
  an optimistic bound: said in ``notes``.

The next inspection (``RULE``): half the remaining hours to the replace-by hour, capped by
``plan.max_interval_hours`` (the half-life rule of API 510 / API 570 inspection intervals:
the interval at most half the remaining life, and a maximum interval). Its value, the
expected narrowing of the rate's uncertainty by a survey at that hour: ``cases.life.survey_value``.

Dates: from the last inspection's ``date`` (or ``plan.start_date`` for a flight without a
dated inspection: the day it entered service) at ``plan.hours_per_week`` operating hours per
week; without them the plan gives hours only and says which key gives the date.

Assumptions: the rate's lognormal (Laplace) shape about the fit; the gauge scatter the only
misfit; constant weekly hours.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from statistics import NormalDist
from typing import Any

import numpy as np

from ..input.errors import CaseError
from ..input.loader import Case
from .survey_value import expected_narrowing

RULE = (
    "half the remaining hours to the replace-by hour, capped by plan.max_interval_hours "
    "(API 510 / 570 half-life rule) and never past life.max_hours"
)
_N = NormalDist()


@dataclass(frozen=True)
class Plan:
    """A replacement and inspection plan at ``risk`` (module doc); hours since new."""

    risk: float
    basis: str
    last_hours: float
    replace_by_hours: float | None  # None: beyond the horizon (life.max_hours)
    median_life_hours: float | None
    next_inspection_hours: float | None
    last_date: dt.date | None = None
    hours_per_week: float | None = None
    max_interval_hours: float | None = None
    narrowing: dict[str, Any] | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)
    rate_sd_log: float | None = None  # the rate's ln spread (plan_from_rate), for the trend's band
    rate_centre_log: float = 0.0
    no_quantile: str | None = None  # why there is no replace-by hour when it is not the horizon

    @property
    def remaining_hours(self) -> float | None:
        return None if self.replace_by_hours is None else self.replace_by_hours - self.last_hours

    def date_at(self, hours: float | None) -> dt.date | None:
        if hours is None or self.last_date is None or not self.hours_per_week:
            return None
        return self.last_date + dt.timedelta(weeks=(hours - self.last_hours) / self.hours_per_week)

    @property
    def replace_by_date(self) -> dt.date | None:
        return self.date_at(self.replace_by_hours)

    @property
    def next_inspection_date(self) -> dt.date | None:
        return self.date_at(self.next_inspection_hours)

    def sentence(self) -> str:
        """The answer in one sentence."""
        if self.replace_by_hours is None and self.no_quantile:
            life = f" (life {self.median_life_hours:,.0f} h at the case's rate)" if self.median_life_hours else ""
            return (
                f"no replace-by hour at {_pct(self.risk)} risk: {self.no_quantile}{life}; next inspection by "
                f"{_when(self, self.next_inspection_hours)}"
            )
        if self.replace_by_hours is None:
            return (
                f"no replacement needed within the horizon (life.max_hours) at {_pct(self.risk)} risk; "
                f"next inspection by {_when(self, self.next_inspection_hours)}"
            )
        if self.replace_by_hours <= self.last_hours:  # no hours remain
            return f"replace now: the flight has reached its replace-by hour at {_pct(self.risk)} risk"
        return (
            f"replace by {_when(self, self.replace_by_hours)} at {_pct(self.risk)} risk; "
            f"next inspection by {_when(self, self.next_inspection_hours)}"
        )

    def lines(self) -> list[str]:
        """The plan as printed by ``flightlife life``."""
        out = [f"plan: {self.sentence()}"]
        rem = self.remaining_hours
        since = f", {rem:,.1f} h after the inspection at {self.last_hours:,.1f} h" if self.last_hours else ""
        out.append(
            "  replace-by hour: "
            + (
                f"{self.replace_by_hours:,.1f} h of operation since new{since}"
                if rem is not None
                else "beyond life.max_hours"
            )
            + f", the life's {_pct(self.risk)} quantile"
            + (f" (median {self.median_life_hours:,.1f} h)" if self.median_life_hours else "")
        )
        out.append(f"  from: {self.basis}")
        if self.next_inspection_hours is not None:
            cap = f" (plan.max_interval_hours = {self.max_interval_hours:,.0f} h)" if self.max_interval_hours else ""
            out.append(f"  next inspection: {self.next_inspection_hours:,.1f} h since new: {RULE}{cap}")
        nw = self.narrowing
        if nw:
            out.append(
                f"  expected value of it ({nw['survey']}): the rate's 90 % interval from x/{nw['factor90_now']:.3g} "
                f"to x/{nw['factor90_after']:.3g}, the replace-by hour to {nw['replace_by_after_hours']:,.1f} h "
                "if the rate is as estimated"
            )
        if self.last_date is None or not self.hours_per_week:
            missing = [
                k
                for k, ok in (
                    ("a date column in the inspection file or plan.start_date", self.last_date),
                    ("plan.hours_per_week", self.hours_per_week),
                )
                if not ok
            ]
            verb = "gives" if len(missing) == 1 else "give"
            out.append(f"  calendar dates: not given ({' and '.join(missing)} {verb} them)")
        out += [f"  note: {n}" for n in self.notes]
        return out

    def summary(self) -> dict[str, Any]:
        d = {
            "risk": self.risk,
            "basis": self.basis,
            "clock": "operating hours since new",
            "last_inspection_hours": self.last_hours,
            "replace_by_hours": self.replace_by_hours,
            "remaining_hours": self.remaining_hours,
            "median_life_hours": self.median_life_hours,
            "next_inspection_hours": self.next_inspection_hours,
            "next_inspection_rule": RULE,
            "max_interval_hours": self.max_interval_hours,
            "hours_per_week": self.hours_per_week,
            "last_date": _iso(self.last_date),
            "replace_by_date": _iso(self.replace_by_date),
            "next_inspection_date": _iso(self.next_inspection_date),
            "narrowing": self.narrowing,
            "sentence": self.sentence(),
            "notes": list(self.notes),
            "rate_sd_ln": self.rate_sd_log if self.rate_sd_log is None or math.isfinite(self.rate_sd_log) else None,
            "rate_centre_ln": self.rate_centre_log,
        }
        return d


def _pct(p: float) -> str:
    return f"{100 * p:.3g} %"


def _iso(d: dt.date | None) -> str | None:
    return None if d is None else d.isoformat()


def _when(plan: Plan, hours: float | None) -> str:
    if hours is None:
        return "-"
    d = plan.date_at(hours)
    return f"{d.isoformat()} ({hours:,.0f} h)" if d is not None else f"{hours:,.0f} h of operation"


def start_date(case: Case, last_date: dt.date | None) -> dt.date | None:
    """The date the plan counts from: the last inspection's, else ``plan.start_date``."""
    if last_date is not None:
        return last_date
    raw = case["plan.start_date"]
    if raw is None:
        return None
    try:
        return dt.date.fromisoformat(str(raw).strip())
    except ValueError:
        raise CaseError(
            f"plan.start_date = {raw!r}: allowed an ISO date YYYY-MM-DD (the day the flight entered service)"
        ) from None


def next_inspection(
    case: Case, last_hours: float, replace_by_hours: float | None, life_hours: float | None = None
) -> float:
    """``RULE``: half the hours to the replace-by hour (without one: to the life, where there is one),
    at most ``plan.max_interval_hours``, and never past ``life.max_hours``, the horizon the model was
    run to (a flight that outlives it is inspected at the horizon, not beyond what was simulated)."""
    cap = case["plan.max_interval_hours"]
    horizon = max(last_hours, case["life.max_hours"])
    if replace_by_hours is None:
        replace_by_hours = life_hours
    if replace_by_hours is None:
        return min(last_hours + cap, horizon)
    return min(last_hours + min(0.5 * max(0.0, replace_by_hours - last_hours), cap), horizon)


def prior_spread(u, run_value: float) -> tuple[float, float] | None:
    """(centre, sd) of ln(x / ``run_value``) under the prior ``u`` of the rate key: a lognormal's
    (its truncation to the key's range ignored: for K in (0, 1] it holds below 1e-12 of the mass);
    None for another distribution (the plan then needs ``--samples``)."""
    if u.dist != "lognormal":
        return None
    p = u.p
    return math.log(p["median"] / run_value), math.log(p["factor_95"]) / 1.959963984540054


def plan_from_rate(
    case: Case,
    *,
    life_hours: float | None,
    last_hours: float,
    sd_log: float | None,
    basis: str,
    rate_case: Case,
    last_radii_m: np.ndarray | None = None,
    last_date: dt.date | None = None,
    centre_log: float = 0.0,
) -> Plan:
    """The plan when only the rate is uncertain (module doc): ln s normal, mean ``centre_log``
    (relative to the rate the run used, 0 for a fit) and sd ``sd_log``; ``life_hours``: the life
    at the rate the run used (``rate_case``'s)."""
    risk = case["plan.risk"]
    notes: list[str] = []
    hpw, date0 = case["plan.hours_per_week"], start_date(case, last_date)
    z = _N.inv_cdf(1 - risk)
    sd = sd_log if sd_log is not None and math.isfinite(sd_log) else None  # None: no spread
    rb = median = None
    if life_hours is None:
        notes.append("the life at the estimated rate is beyond life.max_hours")
    else:
        median = life_hours * math.exp(-centre_log)
        if sd is None:
            notes.append(
                "the rate has no spread to take a quantile of (no inspection with wear, and the case "
                "gives the rate no lognormal prior); --samples for the other inputs"
            )
        else:
            rb = max(last_hours, median * math.exp(-z * sd))
            if rb > case["life.max_hours"]:
                rb = None
    nxt = next_inspection(case, last_hours, rb, median)
    narrowing = None
    if rb is not None and median is not None and sd is not None and nxt > last_hours:
        narrowing = expected_narrowing(case, rate_case, sd, last_radii_m, nxt, median)
    return Plan(
        risk=risk,
        basis=basis,
        last_hours=last_hours,
        replace_by_hours=rb,
        median_life_hours=median,
        next_inspection_hours=nxt,
        last_date=date0,
        hours_per_week=hpw,
        max_interval_hours=case["plan.max_interval_hours"],
        narrowing=narrowing,
        notes=tuple(notes),
        rate_sd_log=sd_log,
        rate_centre_log=centre_log,
        no_quantile=None if sd is not None or life_hours is None else "the wear rate has no stated spread",
    )


def plan_from_draws(
    case: Case,
    lives_hours: Sequence[float | None],
    *,
    last_hours: float,
    basis: str,
    last_date: dt.date | None = None,
    narrowing: dict | None = None,
) -> Plan:
    """The plan from a sample of lives (hours since new; None: beyond the horizon)."""
    risk = case["plan.risk"]
    x = np.sort(np.array([np.inf if v is None else float(v) for v in lives_hours]))
    notes = []
    if x.size * risk < 1:
        notes.append(
            f"{x.size} draws resolve no quantile below {1 / x.size:.3g}: the replace-by hour is the "
            f"smallest draw, an optimistic bound at risk {risk:g}; run --samples {math.ceil(10 / risk)} "
            "for about ten draws below it"
        )
    q = float(np.quantile(x, risk, method="inverted_cdf"))
    med = float(np.quantile(x, 0.5, method="inverted_cdf"))
    rb = max(last_hours, q) if math.isfinite(q) else None
    return Plan(
        risk=risk,
        basis=basis,
        last_hours=last_hours,
        replace_by_hours=rb,
        median_life_hours=med if math.isfinite(med) else None,
        next_inspection_hours=next_inspection(case, last_hours, rb),
        last_date=start_date(case, last_date),
        hours_per_week=case["plan.hours_per_week"],
        max_interval_hours=case["plan.max_interval_hours"],
        narrowing=narrowing,
        notes=tuple(notes),
    )


def rate_key(case: Case) -> str:
    """The key a rate factor scales (``cases.uncertainty.scaling``): K, or the verification
    mode's uniform rate (where K has no effect)."""
    return "wear.coefficient" if case["life.uniform_wear_rate_m_per_s"] is None else "life.uniform_wear_rate_m_per_s"


def life_plan(case: Case, pred, restart=None) -> Plan:
    """The plan of a plain ``flightlife life`` run (``pred``, a ``LifePrediction``): from the rate
    fitted to the inspections (``restart``, ``cases.uncertainty.update.Restart``), else from the
    case's prior of the rate key."""
    if restart is not None:
        fit, last = restart.fit, restart.items[-1]
        n = len(restart.items)
        basis = (
            f"the rate fitted to {n} inspection{'s' if n != 1 else ''} ({fit.method}, sd of ln {fit.key} "
            f"{fit.sd_log:.3g}); every trip scales as 1 / rate"
        )
        return plan_from_rate(
            case,
            life_hours=pred.life_hours,
            last_hours=last.operating_hours,
            sd_log=fit.sd_log,
            basis=basis,
            rate_case=restart.case,
            last_radii_m=last.radius_m,
            last_date=last.date,
        )
    from ..input.distributions import parse_uncertainty

    key = rate_key(case)
    prior = next((u for u in parse_uncertainty(dict(case.uncertainty), case.values) if u.key == key), None)
    spread = prior_spread(prior, case[key]) if prior is not None else None
    if prior is None or spread is None:
        basis = (
            f"no spread: the case's [uncertainty] gives {key} no lognormal prior and there is no inspection "
            "(--samples for the other inputs)"
        )
        centre, sd = 0.0, None
    else:
        centre, sd = spread
        basis = (
            f"{key}'s prior only ({prior.describe()}), no inspection yet; every trip scales as 1 / rate; "
            "--samples adds the other uncertain inputs"
        )
    return plan_from_rate(
        case,
        life_hours=pred.life_hours,
        last_hours=pred.start_hours or 0.0,
        sd_log=sd,
        basis=basis,
        rate_case=case.deterministic(),
        centre_log=centre,
    )
