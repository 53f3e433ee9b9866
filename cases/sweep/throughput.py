"""Throughput estimate of a vertical screw conveyor for the Pareto view: the case-level wrappers.

The physics (m_dot = rho phi pi (r_a^2 - r_i^2) v_z, v_z the bulk-weighted mean axial
speed of the wear model's kinematics) lives in :mod:`wear.mass_flow`; this
module evaluates it for a :class:`cases.Case`. With a duty
schedule, Q is the time-weighted mean over the duty points. The estimate ranks designs;
it is not a rated capacity.
"""

from __future__ import annotations

import wear
from wear import mass_flow

from ..input.loader import Case


def _parts(case: Case):
    from ..input import adapters

    return adapters.flight_geometry(case), adapters.bulk(case), adapters.kinematics(case)


def mean_axial_speed_m_per_s(case: Case, speed_rpm: float, fill: float) -> float:
    """Bulk-weighted mean axial bulk speed v_z at one operating point (``wear.mass_flow``)."""
    if case["flight.pitch_m"] <= 0 or speed_rpm <= 0:
        return 0.0
    f, b, kin = _parts(case)
    return mass_flow.mean_axial_speed_m_per_s(f, b, wear.OperatingPoint(speed_rpm=speed_rpm, fill=fill), kin)


def throughput_kg_per_s(case: Case) -> float:
    """Time-weighted mass flow rho fill pi (r_a^2 - r_i^2) v_z (``wear.mass_flow``)."""
    if case["flight.pitch_m"] <= 0:
        return 0.0
    f, b, kin = _parts(case)
    return sum(
        d.share * mass_flow.mass_flow_kg_per_s(f, b, wear.OperatingPoint(speed_rpm=d.speed_rpm, fill=d.fill), kin)
        for d in case.duty
        if d.speed_rpm > 0
    )


def upper_bound_kg_per_s(case: Case) -> float:
    """The same with v_z = n H / 60: the bulk does not rotate (an upper bound; ``wear.mass_flow``)."""
    f, b, _ = _parts(case)
    return sum(
        d.share * mass_flow.upper_bound_kg_per_s(f, b, wear.OperatingPoint(speed_rpm=d.speed_rpm, fill=d.fill))
        for d in case.duty
    )
