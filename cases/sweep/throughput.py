"""Volumetric throughput estimate of a vertical screw conveyor, for the Pareto view.

    Q [kg/s] = rho * fill * pi * (r_a^2 - r_i^2) * v_z

``rho`` is the bulk density (``bulk.density_kg_per_m3``), ``fill`` the filling
rate phi, ``r_a`` and ``r_i`` the flight and shaft radii, and ``v_z`` the axial
bulk speed. The axial speed is the flight's advance speed

    v_z = n * H / 60       (n in rpm, H the pitch in m)

that is, the bulk is taken not to co-rotate with the screw. This is an upper
bound: real vertical conveyors lose a share of it to the bulk's rotation (the
paper's v_k, Eq. 5). The estimate ranks designs; it is not a rated capacity.
With a duty schedule, Q is the time-weighted mean over the duty points.

Check with the LX-200 rated point: 1500 * 0.8 * pi * (0.1^2 - 0.02^2) * 280 * 0.15 / 60
= 25.33 kg/s = 91.2 t/h.
"""

from __future__ import annotations

import math

from ..loader import Case


def axial_speed_m_per_s(speed_rpm: float, pitch_m: float) -> float:
    """v_z = n H / 60: the flight's advance speed (bulk not co-rotating)."""
    return speed_rpm * pitch_m / 60.0


def throughput_kg_per_s(case: Case) -> float:
    """Time-weighted volumetric throughput estimate of ``case`` (formula in the module doc)."""
    ra, ri = case["flight.outer_radius_m"], case["flight.inner_radius_m"]
    area_m2 = math.pi * (ra * ra - ri * ri)
    rho = case["bulk.density_kg_per_m3"]
    pitch = case["flight.pitch_m"]
    return sum(d.share * rho * d.fill * area_m2 * axial_speed_m_per_s(d.speed_rpm, pitch)
               for d in case.duty)
