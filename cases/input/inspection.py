"""Measured thickness readings from inspections, as a gauge reads them.

The file is a CSV with a header: a radius column (``radius_m`` or ``radius_mm``), a
thickness column (``thickness_m`` or ``thickness_mm``: the unit is in the header),
``operating_hours`` (the hours the flight had run when it was read) and optionally
``date`` (the calendar date of the inspection, ISO ``YYYY-MM-DD``; the plan counts from
the latest, ``cases.life.plan``). The rows with one value of ``operating_hours`` are one
inspection (a campaign); a file may hold any number, each with any number of readings at
any radii on the flight, in any order, repeated radii included (readings at several
angles). ``#`` lines are comments; a UTF-8 byte-order mark is accepted (``cases.input.paths``).

The thickness is what a gauge reads: the sheet normal to the carrying face (an ultrasonic
gauge's back-wall echo), in the case's ``flight.thickness_basis`` like every thickness of
the case (``"normal"``, the default; ``"axial"`` for files measured along the screw axis).

Refused, with the rule in the message, is only what cannot be a reading:

- a radius off the flight (below ``flight.inner_radius_m`` or above
  ``flight.outer_radius_m``; a value 1,000 times too large is named as millimetres);
- a thickness below 0 or above the new flight's there plus 2 % plus 4
  ``inspection.gauge_sigma_m`` (a value 1,000 times too large: millimetres);
- hours below 0 or beyond the case's horizon ``life.max_hours`` (hours that fit the
  horizon once divided by 3,600 are named as seconds);
- a later inspection thicker than an earlier one beyond the gauge scatter, 4 sqrt(2)
  ``inspection.gauge_sigma_m``, where the earlier one was read (a flight does not grow);
- one inspection with two dates, or dates that go back while the hours go forward.

Whether the readings agree with the wear model (the implied wear rate, the residuals) is
checked where the rate is fitted (``cases.uncertainty.update.fit_rate``).
"""

from __future__ import annotations

import csv
import datetime as dt
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import adapters
from .errors import CaseError
from .loader import Case
from .paths import read_text

#: accepted radius and thickness columns and their factor to metres
RADIUS_COLUMNS = {"radius_m": 1.0, "radius_mm": 1e-3}
THICKNESS_COLUMNS = {"thickness_m": 1.0, "thickness_mm": 1e-3}
HOURS_COLUMN = "operating_hours"
DATE_COLUMN = "date"
COLUMNS = ("radius_m (or radius_mm)", "thickness_m (or thickness_mm)", HOURS_COLUMN)

#: Thickness may exceed nominal by this fraction (sheet tolerance), plus four gauge sigmas
#: (``inspection.gauge_sigma_m``), before it is refused.
THICKNESS_TOLERANCE = 0.02
SECONDS_PER_HOUR = 3600.0


@dataclass(frozen=True, eq=False)
class Inspection:
    """A measured state: thickness (in the case's ``flight.thickness_basis``) at radii (sorted),
    after ``operating_hours`` of service, read on ``date`` (None when the file gives none)."""

    radius_m: np.ndarray
    thickness_m: np.ndarray
    operating_hours: float
    source: str = ""
    date: dt.date | None = None


def _column(header: tuple[str, ...], options: dict[str, float], label: str) -> tuple[str, float]:
    found = [c for c in options if c in header]
    if len(found) > 1:
        raise CaseError(f"{label}: columns = {list(header)!r}: allowed one of {', '.join(options)} (found {found})")
    if not found:
        raise CaseError(
            f"{label}: columns = {list(header)!r}: allowed a header with {', '.join(COLUMNS)} "
            f"[, {DATE_COLUMN}] (missing {' or '.join(options)})"
        )
    return found[0], options[found[0]]


def read_inspections(path: str | Path, case: Case) -> tuple[Inspection, ...]:
    """Every inspection of a CSV (the rows of one ``operating_hours`` each), oldest first.

    Readings are kept as measured (not capped at nominal: the likelihood of
    ``cases.uncertainty.update`` needs them); see the module doc for what is refused.
    """
    p = Path(path)
    label = f"inspection {p.name}"
    if not p.is_file():
        raise CaseError(f"--inspection = {str(p)!r}: allowed an existing CSV file with columns {', '.join(COLUMNS)}")
    text = read_text(p, "--inspection").lstrip("\ufeff")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    header = tuple(h.strip() for h in next(csv.reader(lines[:1]), []))
    rcol, rf = _column(header, RADIUS_COLUMNS, label)
    tcol, tf = _column(header, THICKNESS_COLUMNS, label)
    if HOURS_COLUMN not in header:
        raise CaseError(
            f"{label}: columns = {list(header)!r}: allowed a header with {', '.join(COLUMNS)} "
            f"[, {DATE_COLUMN}] (missing {HOURS_COLUMN})"
        )
    rows = [dict(zip(header, (v.strip() for v in row))) for row in csv.reader(lines[1:]) if any(v.strip() for v in row)]
    if not rows:
        raise CaseError(f"{label}: rows = 0: allowed at least 1 reading")

    def num(i: int, col: str) -> float:
        raw = rows[i].get(col)  # None: a row shorter than the header
        try:
            v = math.nan if raw is None else float(raw)
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            raise CaseError(f"{label} row {i + 1}: {col} = {raw!r}: allowed a finite number")
        return v

    n = len(rows)
    r = np.array([num(i, rcol) for i in range(n)]) * rf
    t = np.array([num(i, tcol) for i in range(n)]) * tf
    hours = np.array([num(i, HOURS_COLUMN) for i in range(n)])
    dates = [_date(label, i, rows[i].get(DATE_COLUMN)) for i in range(n)] if DATE_COLUMN in header else [None] * n

    r = _checked_radii(label, case, r, rf, rcol)
    _check_thickness(label, case, r, t, tf, tcol)
    _check_hours(label, case, hours)
    out = _campaigns(label, p, r, t, hours, dates)
    _check_no_growth(label, out, case["inspection.gauge_sigma_m"])
    return tuple(out)


def _checked_radii(label: str, case: Case, r: np.ndarray, rf: float, rcol: str) -> np.ndarray:
    """The readings' radii (m), each on the flight (to 1e-6 of r_a), clipped to it."""
    ri, ra = case["flight.inner_radius_m"], case["flight.outer_radius_m"]
    tol = 1e-6 * ra
    for i, v in enumerate(r):
        if not ri - tol <= v <= ra + tol:
            raise CaseError(
                f"{label} row {i + 1}: {rcol} = {v / rf:g}: allowed [{ri / rf:g}, {ra / rf:g}] "
                f"(a reading on the flight, flight.inner_radius_m to flight.outer_radius_m"
                f"{_units_hint(v, ri, ra, rcol)})"
            )
    return np.clip(r, ri, ra)


def _check_thickness(label: str, case: Case, r: np.ndarray, t: np.ndarray, tf: float, tcol: str) -> None:
    """Each reading between 0 and the new flight's thickness there plus tolerance and 4 gauge sigmas."""
    t0 = adapters.nominal_thickness(case, r)
    basis = case["flight.thickness_basis"]
    reading = "the gauge reading normal to the carrying face" if basis == "normal" else "the axial thickness"
    gauge = 4 * case["inspection.gauge_sigma_m"]
    t_max = t0 * (1 + THICKNESS_TOLERANCE) + gauge
    for i, v in enumerate(t):
        if v < 0 or v > t_max[i]:
            hint = (
                f"; {v / tf:g} looks like millimetres: name the column thickness_mm"
                if tcol == "thickness_m" and 0 <= v * 1e-3 <= t_max[i]
                else ""
            )
            raise CaseError(
                f"{label} row {i + 1}: {tcol} = {v / tf:g}: allowed [0, {t_max[i] / tf:g}] "
                f"({reading}, flight.thickness_basis = {basis!r}; the new flight's {t0[i] / tf:g} + "
                f"{THICKNESS_TOLERANCE:.0%} + 4 inspection.gauge_sigma_m{hint})"
            )


def _check_hours(label: str, case: Case, hours: np.ndarray) -> None:
    """Each inspection's hours within [0, life.max_hours] (seconds named where they fit as hours)."""
    max_h = case["life.max_hours"]
    for i, h in enumerate(hours):
        if h < 0 or h > max_h:
            hint = (
                f"; {h:g} looks like seconds: {h / SECONDS_PER_HOUR:,.1f} h"
                if 0 < h / SECONDS_PER_HOUR <= max_h
                else ""
            )
            raise CaseError(
                f"{label} row {i + 1}: {HOURS_COLUMN} = {h:g}: allowed [0, {max_h:g}] (the hours the "
                f"flight had run, within the case's horizon life.max_hours{hint})"
            )


def _campaigns(label: str, p: Path, r, t, hours, dates) -> list[Inspection]:
    """The readings grouped by their hours (one inspection each, radii ascending), oldest first; dated
    campaigns go forward in time."""
    out = []
    for h in sorted(set(hours.tolist())):
        idx = np.flatnonzero(hours == h)
        ds = {dates[i] for i in idx}
        if len(ds) > 1:
            raise CaseError(
                f"{label}: {DATE_COLUMN} = {sorted(str(d) for d in ds)} at {HOURS_COLUMN} = {h:g}: "
                "allowed one date per inspection (the rows with one value of operating_hours)"
            )
        order = idx[np.argsort(r[idx], kind="stable")]
        out.append(
            Inspection(radius_m=r[order], thickness_m=t[order], operating_hours=float(h), source=str(p), date=ds.pop())
        )
    dated = [(i.date, i.operating_hours) for i in out if i.date is not None]
    for (date_a, hours_a), (date_b, hours_b) in zip(dated, dated[1:]):
        if date_b <= date_a:
            raise CaseError(
                f"{label}: {DATE_COLUMN} = {date_b} at {hours_b:g} h: allowed after "
                f"{date_a} (the {hours_a:g} h inspection; dates go forward with the hours)"
            )
    return out


def _units_hint(v: float, ri: float, ra: float, col: str) -> str:
    if col == "radius_m" and ri <= v * 1e-3 <= ra:
        return f"; {v:g} looks like millimetres: name the column radius_mm"
    if col == "radius_mm" and ri <= v <= ra:
        return f"; {v:g} looks like metres: name the column radius_m"
    return ""


def _date(label: str, i: int, raw: str | None) -> dt.date | None:
    if raw is None or not raw.strip():
        return None
    try:
        return dt.date.fromisoformat(raw.strip())
    except ValueError:
        raise CaseError(
            f"{label} row {i + 1}: {DATE_COLUMN} = {raw!r}: allowed an ISO date YYYY-MM-DD (or empty)"
        ) from None


def _check_no_growth(label: str, items: list[Inspection], sigma: float) -> None:
    """A later inspection may not be thicker than an earlier one beyond the gauge scatter
    (the earlier profile interpolated at the later's radii inside the earlier's span)."""
    lim = 4 * math.sqrt(2) * sigma
    for a, b in zip(items, items[1:]):
        inside = (b.radius_m >= a.radius_m[0]) & (b.radius_m <= a.radius_m[-1])
        if not inside.any():
            continue
        before = np.interp(b.radius_m, a.radius_m, a.thickness_m)
        excess = np.where(inside, b.thickness_m - before, -np.inf)
        j = int(np.argmax(excess))
        if excess[j] > lim:
            raise CaseError(
                f"{label}: thickness_m = {b.thickness_m[j]:g} at radius_m = {b.radius_m[j]:g} after "
                f"{b.operating_hours:g} h: allowed at most {before[j]:g} (the {a.operating_hours:g} h inspection) "
                f"+ {lim:g} (4 sqrt(2) inspection.gauge_sigma_m; a flight does not grow)"
            )
