"""The drive of a case: operating torque and power (``wear.drive``), the torque limit, the standard's estimate.

The operating torque is the resisting moment of the wear model's own traction over the
screw length ``flight.length_m`` (``wear.drive.operating_torque``: r x traction on the
carrying face, every turn). The torque limit is the torque limiter's setting,
``drive.torque_limit_nm``, or ``drive.torque_limit_factor`` x the operating torque (NOT in
the paper; the schema gives the sources of the defaults). The drive pushes up to that
limit on whatever stops the flight: the jam scene. A limit below the operating torque
would slip in normal operation: refused with one line (exit 2).

Beside the model's power at the rated point: the mass flow of the same kinematics
(``wear.mass_flow``), the DIN 15262 / CEMA estimate for that mass flow over the vertical
screw (L = H = ``flight.length_m``, lambda = ``drive.progress_resistance``;
``wear.standard``), the ratio model / standard, the lambda that reproduces the model, and
how far the model's bulk is from equilibrium (``wear.equilibrium``; 0 to rounding with
``model.pressure = "balance"``). Both powers are at the flight: no no-load power (bearings,
seals), no intake, no drive efficiency.
"""

from __future__ import annotations

from dataclasses import dataclass

import wear
from wear.drive import DriveLoad, operating_torque
from wear.equilibrium import equilibrium
from wear.mass_flow import mass_flow_kg_per_s
from wear.standard import din15262_power_w, equivalent_progress_resistance

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case

#: where the default ``drive.progress_resistance`` comes from (the schema's doc, shortened)
PROGRESS_RESISTANCE_SOURCE = (
    "DIN 15262 / CEMA progress resistance; default 6.0, the middle of 4-8 for vertical "
    "screws (CE Schneckenfluegel, 'Calculations for conveying screws')"
)


@dataclass(frozen=True)
class Standard:
    """The model's power at the rated point against DIN 15262 / CEMA for the same mass flow."""

    mass_flow_kg_per_s: float
    progress_resistance: float  # lambda used (drive.progress_resistance)
    power_kw: float  # m_dot g (lambda L + H), L = H = flight.length_m
    power_ratio: float  # model power / standard power (nan without mass flow)
    equivalent_progress_resistance: float  # the lambda at which the standard gives the model's power

    def summary(self) -> dict:
        return {
            "mass_flow_kg_per_s": self.mass_flow_kg_per_s,
            "mass_flow_t_per_h": self.mass_flow_kg_per_s * 3.6,
            "din15262_progress_resistance": self.progress_resistance,
            "din15262_progress_resistance_source": PROGRESS_RESISTANCE_SOURCE,
            "din15262_power_kw": self.power_kw,
            "power_ratio_to_din15262": self.power_ratio,
            "equivalent_progress_resistance": self.equivalent_progress_resistance,
            "din15262_includes": "material progress resistance (flight, casing, internal friction) and lift, "
            "at the shaft; excludes no-load power, intake and drive efficiency",
            "model_includes": "flight pressure and friction of the model's bulk over the filled length, at "
            "the flight; excludes bearings, seals, intake and drive efficiency",
        }


@dataclass(frozen=True)
class Drive:
    """Operating torque and power at the rated point and per duty point, and the torque limit."""

    rated: DriveLoad
    duty: tuple[DriveLoad, ...]  # one per distinct duty point (the rated point alone without [[duty]])
    torque_limit_nm: float
    torque_limit_source: str  # "drive.torque_limit_nm" or "drive.torque_limit_factor x operating torque"
    standard: Standard | None = None
    balance: dict | None = None  # wear.equilibrium at the rated point (residuals, support ratio)

    def summary(self) -> dict:
        out = {
            "operating_torque_nm": self.rated.torque_nm,
            "power_kw": self.rated.power_kw,
            "speed_rpm": self.rated.speed_rpm,
            "torque_per_turn_nm": self.rated.torque_per_turn_nm,
            "turns": self.rated.turns,
            "pressure_torque_per_turn_nm": self.rated.pressure_torque_per_turn_nm,
            "friction_torque_per_turn_nm": self.rated.friction_torque_per_turn_nm,
            "duty": [d.summary() for d in self.duty],
            "torque_limit_nm": self.torque_limit_nm,
            "torque_limit_source": self.torque_limit_source,
        }
        if self.standard is not None:
            out.update(self.standard.summary())
        if self.balance is not None:
            out["bulk_balance"] = self.balance
        return out


def standard(case: Case, rated: DriveLoad) -> Standard:
    """DIN 15262 / CEMA for the case's mass flow at the rated point (vertical: L = H)."""
    f, b, kin = adapters.flight_geometry(case), adapters.bulk(case), adapters.kinematics(case)
    m = mass_flow_kg_per_s(f, b, adapters.operating_point(case), kin)
    length, lam = case["flight.length_m"], case["drive.progress_resistance"]
    p = din15262_power_w(m, length, length, lam)
    return Standard(
        mass_flow_kg_per_s=m,
        progress_resistance=lam,
        power_kw=p / 1e3,
        power_ratio=rated.power_kw * 1e3 / p if p > 0 else float("nan"),
        equivalent_progress_resistance=equivalent_progress_resistance(rated.power_kw * 1e3, m, length, length),
    )


def balance(case: Case) -> dict:
    """How far the case's bulk is from equilibrium at the rated point (``wear.equilibrium``)."""
    f, b, kin = adapters.flight_geometry(case), adapters.bulk(case), adapters.kinematics(case)
    e = equilibrium(f, b, adapters.operating_point(case), kin)
    return {
        "pressure_model": kin.pressure,
        "support_ratio": e.support_ratio,
        "axial_residual": e.axial_residual,
        "moment_residual": e.moment_residual,
        "weight_per_turn_n": e.weight_n,
        "casing_torque_per_turn_nm": e.casing_torque_nm,
        "casing_axial_per_turn_n": e.casing_axial_n,
    }


def drive(case: Case) -> Drive:
    """The case's :class:`Drive` (needs the wear model's traction: pitch > 0)."""
    f, b, kin = adapters.flight_geometry(case), adapters.bulk(case), adapters.kinematics(case)
    length = case["flight.length_m"]
    rated = operating_torque(f, b, adapters.operating_point(case), length, kin)
    points = dict.fromkeys((d.speed_rpm, d.fill) for d in case.duty)
    duty = tuple(operating_torque(f, b, wear.OperatingPoint(speed_rpm=s, fill=phi), length, kin) for s, phi in points)
    top = max([rated.torque_nm, *(d.torque_nm for d in duty)])
    limit = case["drive.torque_limit_nm"]
    if limit is None:
        limit, source = case["drive.torque_limit_factor"] * top, "drive.torque_limit_factor x operating torque"
    else:
        source = "drive.torque_limit_nm"
        if limit < top:
            raise CaseError(
                f"drive.torque_limit_nm = {limit!r}: allowed at least the operating torque "
                f"{top:.4g} N m (a lower limiter slips in normal operation)"
            )
    return Drive(
        rated=rated,
        duty=duty,
        torque_limit_nm=float(limit),
        torque_limit_source=source,
        standard=standard(case, rated),
        balance=balance(case),
    )
