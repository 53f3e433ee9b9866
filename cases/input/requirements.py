"""A design check: the ``[requirements]`` table, each design's verdict, the ranking.

::

    [requirements]
    mass_flow_t_per_h_min = 60.0      # each limit: its unit in the key, its sense (_min / _max)
    life_hours_min = 500.0
    life_quantile = 0.05              # ... at the 5 % quantile of the [uncertainty] prior
    life_quantile_keys = ["wear.coefficient", "wear.hardness_pa"]   # (default: the whole prior)
    power_kw_max = 4.0
    flight_mass_kg_max = 60.0
    objective = "flight_mass_kg"      # ranks the passing designs (lightest first)

The keys, their ranges and meanings are ``cases.input.schema.REQUIREMENT_KEYS``. A requirement
compares one *quantity* of the design (``cases.sweep.design_metrics``: the mass flow, the life at
the quantile, the drive power, the standard's power estimate, the operating torque, the new
flight's jam margin, the flight mass) with its limit. Its verdict is pass or fail with the
signed margin in the requirement's unit (value - limit for a ``_min``, limit - value for a
``_max``: negative fails) and as a fraction of the limit (margin / |limit|; the margin
itself for a limit of 0, the jam margin's natural zero). A design passes when every
requirement passes; its *first failing requirement* is the one it misses by the largest
fraction (ties: the table's order), the one to relax or design against first.

Unknown keys, a setting without the requirement it sets (``life_quantile`` without a life
requirement or objective, ``drive_efficiency`` without ``motor_power_kw``), a quantile key
not in the case's prior, and an empty table are one-line errors (:class:`CaseError`).
Nothing here computes physics: :func:`verdict` takes the quantities as numbers.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, overload

from .errors import CaseError, out_of_range
from .schema import REQUIREMENT_KEYS

#: requirement key -> (quantity compared, sense, unit as printed, what the quantity is)
LIMITS: dict[str, tuple[str, str, str, str]] = {
    "mass_flow_t_per_h_min": ("mass_flow_t_per_h", "min", "t/h", "mass flow"),
    "life_hours_min": ("design_life_hours", "min", "h", "life"),
    "power_kw_max": ("power_kw", "max", "kW", "drive power at the flight"),
    "motor_power_kw": ("power_standard_kw", "max", "kW", "DIN 15262 motor power"),
    "torque_nm_max": ("torque_nm", "max", "N m", "operating torque"),
    "jam_margin_min": ("jam_margin", "min", "", "jam margin of the new flight"),
    "flight_mass_kg_max": ("flight_mass_kg", "max", "kg", "flight mass"),
}
#: objective as written -> (the quantity it ranks by, True where larger is better)
OBJECTIVES: dict[str, tuple[str, bool]] = {
    "flight_mass_kg": ("flight_mass_kg", False),
    "power_kw": ("power_kw", False),
    "power_standard_kw": ("power_standard_kw", False),
    "torque_nm": ("torque_nm", False),
    "life_hours": ("design_life_hours", True),
    "mass_flow_t_per_h": ("mass_flow_t_per_h", True),
    "jam_margin": ("jam_margin", True),
}
#: the quantity ``design_life_hours``: the life at ``life_quantile`` of the prior, or the nominal life
SETTINGS = ("life_quantile", "life_quantile_keys", "life_samples", "drive_efficiency", "objective")
assert set(LIMITS) | set(SETTINGS) == set(REQUIREMENT_KEYS)


@dataclass(frozen=True)
class Requirement:
    """One limit: ``key`` as written, the quantity it compares, ``min`` or ``max``, the limit."""

    key: str
    quantity: str
    sense: str
    limit: float
    unit: str
    what: str

    def describe(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        return f"{self.what} {'>=' if self.sense == 'min' else '<='} {self.limit:,.4g}{unit}"


@dataclass(frozen=True)
class Requirements:
    """A parsed ``[requirements]`` table."""

    items: tuple[Requirement, ...]
    life_quantile: float | None = None
    life_quantile_keys: tuple[str, ...] = ()  # empty: the whole prior
    life_samples: int = 8
    drive_efficiency: float = 1.0
    objective: str = "flight_mass_kg"

    @property
    def quantities(self) -> tuple[str, ...]:
        """The quantities to compute: every requirement's and the objective's, in table order."""
        return tuple(dict.fromkeys([r.quantity for r in self.items] + [self.objective_quantity]))

    @property
    def objective_quantity(self) -> str:
        return OBJECTIVES[self.objective][0]

    @property
    def maximise(self) -> bool:
        return OBJECTIVES[self.objective][1]

    def objective_label(self) -> str:
        unit = {
            "flight_mass_kg": "kg",
            "power_kw": "kW",
            "power_standard_kw": "kW",
            "torque_nm": "N m",
            "life_hours": "h",
            "mass_flow_t_per_h": "t/h",
            "jam_margin": "",
        }[self.objective]
        name = self.objective + (
            f" at P{100 * self.life_quantile:g}"
            if self.objective == "life_hours" and self.life_quantile is not None
            else ""
        )
        return f"{name} ({'largest' if self.maximise else 'smallest'} first{', ' + unit if unit else ''})"

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {r.key: r.limit for r in self.items}
        if self.life_quantile is not None:
            out.update(life_quantile=self.life_quantile, life_samples=self.life_samples)
            if self.life_quantile_keys:
                out["life_quantile_keys"] = list(self.life_quantile_keys)
        if any(r.key == "motor_power_kw" for r in self.items) or self.objective == "power_standard_kw":
            out["drive_efficiency"] = self.drive_efficiency
        out["objective"] = self.objective
        return out


def _number(key: str, value: Any) -> float | int:
    spec = REQUIREMENT_KEYS[key]
    label = f"requirements.{key}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise out_of_range(label, value, f"a number in {spec.allowed()}")
    if spec.kind is int and not isinstance(value, int):
        raise out_of_range(label, value, f"a whole number in {spec.allowed()}")
    if not spec.in_range(float(value)):
        raise out_of_range(label, value, spec.allowed())
    return float(value) if spec.kind is float else value


@overload
def parse_requirements(raw: None, uncertain_keys: Iterable[str] = ()) -> None: ...


@overload
def parse_requirements(raw: Mapping[str, Any], uncertain_keys: Iterable[str] = ()) -> Requirements: ...


@overload
def parse_requirements(raw: Any, uncertain_keys: Iterable[str] = ()) -> Requirements | None: ...


def parse_requirements(raw: Any, uncertain_keys: Iterable[str] = ()) -> Requirements | None:
    """The ``[requirements]`` table (None: absent) -> :class:`Requirements`; ``uncertain_keys``:
    the keys of the case's ``[uncertainty]`` prior (what ``life_quantile`` draws on)."""
    if raw is None:
        return None
    if not isinstance(raw, Mapping):
        raise CaseError(
            f"requirements = {raw!r}: allowed a table [requirements] of limits, e.g. life_hours_min = 500.0"
        )
    for k, v in raw.items():
        if k not in REQUIREMENT_KEYS:
            raise CaseError(f"requirements.{k} = {v!r}: unknown key; allowed: {', '.join(REQUIREMENT_KEYS)}")
    items = _limits(raw)
    objective = raw.get("objective", REQUIREMENT_KEYS["objective"].default)
    if objective not in OBJECTIVES:
        raise out_of_range("requirements.objective", objective, REQUIREMENT_KEYS["objective"].allowed())
    q, keys, samples = _life_quantile(raw, objective, tuple(uncertain_keys))
    if q is not None:  # the life compared is the quantile's: say so wherever it is printed
        items = tuple(
            Requirement(r.key, r.quantity, r.sense, r.limit, r.unit, f"life at P{100 * q:g} of the prior")
            if r.key == "life_hours_min"
            else r
            for r in items
        )
    return Requirements(
        items=items,
        life_quantile=q,
        life_quantile_keys=keys,
        life_samples=samples,
        drive_efficiency=_drive_efficiency(raw, objective),
        objective=objective,
    )


def _limits(raw: Mapping[str, Any]) -> tuple[Requirement, ...]:
    """The table's limits, in table order (at least one)."""
    items = tuple(
        Requirement(k, *LIMITS[k][:2], float(_number(k, v)), *LIMITS[k][2:]) for k, v in raw.items() if k in LIMITS
    )
    if not items:
        raise CaseError(f"requirements = {dict(raw)!r}: no requirement; allowed at least one of {', '.join(LIMITS)}")
    return items


def _life_quantile(
    raw: Mapping[str, Any], objective: str, prior: tuple[str, ...]
) -> tuple[float | None, tuple[str, ...], int]:
    """(``life_quantile``, the prior's keys it draws on, the draws per quantile): the quantile only for
    a life that is compared or ranked, and only over a prior the case has."""
    q = raw.get("life_quantile")
    q = None if q is None else float(_number("life_quantile", q))
    wants_life = "life_hours_min" in raw or objective == "life_hours"
    if q is not None and not wants_life:
        raise CaseError(
            f"requirements.life_quantile = {q!r}: allowed only with life_hours_min or "
            "objective = 'life_hours' (the quantile of which life?)"
        )
    if q is not None and not prior:
        raise CaseError(
            f"requirements.life_quantile = {q!r}: the case has no [uncertainty] prior to take it "
            "over; allowed with an [uncertainty] table, or drop life_quantile (the nominal life)"
        )
    for k in ("life_quantile_keys", "life_samples"):
        if k in raw and q is None:
            raise CaseError(f"requirements.{k} = {raw[k]!r}: allowed only with requirements.life_quantile")
    keys = raw.get("life_quantile_keys", [])
    if (
        not isinstance(keys, (list, tuple))
        or not keys
        and "life_quantile_keys" in raw
        or not all(isinstance(k, str) for k in keys)
    ):
        raise CaseError(
            f"requirements.life_quantile_keys = {keys!r}: allowed a non-empty list of keys of the "
            f"[uncertainty] prior: {', '.join(prior) or '(none)'}"
        )
    for k in keys:
        if k not in prior:
            raise CaseError(
                f"requirements.life_quantile_keys = {keys!r}: {k!r} is not in the [uncertainty] "
                f"prior; allowed: {', '.join(prior)}"
            )
    if len(set(keys)) != len(keys):
        raise CaseError(f"requirements.life_quantile_keys = {keys!r}: allowed distinct keys")
    samples = (
        _number("life_samples", raw["life_samples"])
        if "life_samples" in raw
        else REQUIREMENT_KEYS["life_samples"].default
    )
    return q, tuple(keys), int(samples)


def _drive_efficiency(raw: Mapping[str, Any], objective: str) -> float:
    """``drive_efficiency`` (default 1), only where the standard's motor power is compared or ranked."""
    wants_std = "motor_power_kw" in raw or objective == "power_standard_kw"
    if "drive_efficiency" in raw and not wants_std:
        raise CaseError(
            f"requirements.drive_efficiency = {raw['drive_efficiency']!r}: allowed only with "
            "motor_power_kw or objective = 'power_standard_kw' (it sets the motor power the standard "
            "asks for)"
        )
    return float(_number("drive_efficiency", raw["drive_efficiency"])) if "drive_efficiency" in raw else 1.0


@dataclass(frozen=True)
class Check:
    """One requirement's verdict for one design."""

    requirement: Requirement
    value: float | None  # the design's quantity (None: could not be computed)
    margin: float | None  # signed, in the requirement's unit; < 0 fails
    fraction: float | None  # margin / |limit| (the margin itself for a limit of 0)
    passed: bool
    lower_bound: bool = False  # the value is a lower bound (a life beyond the horizon)

    def line(self) -> str:
        r = self.requirement
        unit = f" {r.unit}" if r.unit else ""
        if self.value is None:
            return f"{r.key:22s} FAIL  not computed  [{r.describe()}]"
        value = f"{'>= ' if self.lower_bound else ''}{self.value:,.4g}{unit}"
        return (
            f"{r.key:22s} {'pass' if self.passed else 'FAIL'}  {value:>16s}  margin {self.margin:+,.4g}{unit} "
            f"({self.fraction:+.1%})  [{r.describe()}]"
        )


def check(req: Requirement, value: float | None, lower_bound: bool = False) -> Check:
    """The verdict of one requirement on one value (module doc)."""
    if value is None or not math.isfinite(value):
        if value is not None and value > 0 and req.sense == "min":  # an infinite life passes any minimum
            return Check(req, value, math.inf, math.inf, True, lower_bound)
        return Check(req, None, None, None, False, lower_bound)
    margin = value - req.limit if req.sense == "min" else req.limit - value
    fraction = margin / abs(req.limit) if req.limit != 0.0 else margin
    return Check(req, float(value), float(margin), float(fraction), margin >= 0.0, lower_bound)


@dataclass(frozen=True)
class Verdict:
    """Every requirement's :class:`Check` for one design."""

    checks: tuple[Check, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failing(self) -> tuple[Check, ...]:
        """The failing checks, the largest miss (smallest fraction) first; not computed first of all."""
        bad = [c for c in self.checks if not c.passed]
        return tuple(sorted(bad, key=lambda c: -math.inf if c.fraction is None else c.fraction))

    @property
    def first_failing(self) -> str | None:
        f = self.failing
        return f[0].requirement.key if f else None

    def columns(self) -> dict[str, Any]:
        """Flat columns of a results row: ``verdict``, ``failing_requirement``, ``n_failing`` and
        ``req.<key>.value`` / ``.margin`` / ``.margin_fraction`` / ``.pass`` per requirement."""
        out: dict[str, Any] = {
            "verdict": "pass" if self.passed else "fail",
            "failing_requirement": self.first_failing,
            "n_failing": len(self.failing),
        }
        for c in self.checks:
            k = f"req.{c.requirement.key}"
            out.update(
                {
                    f"{k}.value": c.value,
                    f"{k}.margin": c.margin,
                    f"{k}.margin_fraction": c.fraction,
                    f"{k}.pass": int(c.passed),
                    f"{k}.lower_bound": int(c.lower_bound),
                }
            )
        return out

    def lines(self) -> list[str]:
        n = len(self.checks)
        head = (
            f"requirements: PASS, all {n} met"
            if self.passed
            else f"requirements: FAIL, {len(self.failing)} of {n} missed; first: {self.first_failing}"
        )
        return [head, *("  " + c.line() for c in self.checks)]

    def summary(self) -> dict[str, Any]:
        return {
            "passed": self.passed,
            "first_failing": self.first_failing,
            "checks": [
                {
                    "requirement": c.requirement.key,
                    "quantity": c.requirement.quantity,
                    "sense": c.requirement.sense,
                    "limit": c.requirement.limit,
                    "unit": c.requirement.unit,
                    "value": c.value,
                    "margin": c.margin,
                    "margin_fraction": c.fraction,
                    "passed": c.passed,
                    "lower_bound": c.lower_bound,
                }
                for c in self.checks
            ],
        }


def verdict(reqs: Requirements, quantities: Mapping[str, Any], bounds: Iterable[str] = ()) -> Verdict:
    """Each requirement of ``reqs`` against ``quantities`` (quantity name -> number); ``bounds``:
    the quantities that are lower bounds only."""
    bounds = set(bounds)
    return Verdict(tuple(check(r, _float(quantities.get(r.quantity)), r.quantity in bounds) for r in reqs.items))


def _float(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return None if math.isnan(v) else v


def ranked(rows, reqs: Requirements):
    """The passing rows (a DataFrame of results with the verdict columns), best first by the
    objective; ties in sweep order."""
    ok = (
        rows[(rows["status"] == "ok") & (rows.get("verdict") == "pass")]
        if "verdict" in rows.columns
        else rows.iloc[0:0]
    )
    return ok.sort_values([reqs.objective_quantity, "seq"], ascending=[not reqs.maximise, True], kind="mergesort")
