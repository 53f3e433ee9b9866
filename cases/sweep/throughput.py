"""Volumetric throughput estimate of a vertical screw conveyor, for the Pareto view.

    Q [kg/s] = rho * fill * pi * (r_a^2 - r_i^2) * v_z

``rho`` is the bulk density (``bulk.density_kg_per_m3``), ``fill`` the filling
rate phi, ``r_a`` and ``r_i`` the flight and shaft radii, and ``v_z`` the mean
axial speed of the bulk, taken from the wear model's kinematics
(:func:`wear.traction.bulk_motion`, the case's ``model.*`` choices): at radius
r the bulk slides along the helix tangent at ``v_s(r)`` relative to the flight
(Eq. 6 as corrected in ``wear.kinematics``), so it rises at

    v_z(r) = v_s(r) sin(alpha(r)) = (omega r - v_b(r)) tan(alpha(r))

and ``v_z`` is its mean weighted by the bulk present at each radius,
k(r) r dr (k the fill height, Eqs. 11-14):

    v_z = int k v_z(r) r dr / int k r dr        over [r_i, r_a]

Where the bulk co-rotates with the flight (below the critical speed) it does
not rise, so a slow screw has Q = 0. :func:`upper_bound_kg_per_s` is the same
formula with the flight's advance speed ``n H / 60`` (bulk not rotating at all).
With a duty schedule, Q is the time-weighted mean over the duty points. The
estimate ranks designs; it is not a rated capacity.
"""

from __future__ import annotations

import math

from ..loader import Case


def _annulus_m2(case: Case) -> float:
    ra, ri = case["flight.outer_radius_m"], case["flight.inner_radius_m"]
    return math.pi * (ra * ra - ri * ri)


def mean_axial_speed_m_per_s(case: Case, speed_rpm: float, fill: float) -> float:
    """Bulk-weighted mean axial bulk speed v_z at one operating point (module doc)."""
    import numpy as np

    import wear
    from wear.fill import clip_radii
    from wear.kinematics import critical_radius
    from wear.quadrature import radial_nodes
    from wear.traction import bulk_motion

    from .. import adapters

    if case["flight.pitch_m"] <= 0 or speed_rpm <= 0:
        return 0.0
    flight, bulk, kin = adapters.flight_geometry(case), adapters.bulk(case), adapters.kinematics(case)
    op = wear.OperatingPoint(speed_rpm=speed_rpm, fill=fill)
    w = op.omega_rad_per_s
    breaks = [*clip_radii(flight, fill, w), critical_radius(w, flight, bulk, kin)]
    r, wq = radial_nodes(flight.inner_radius_m, flight.outer_radius_m, breaks, panels=16)
    m = bulk_motion(r, flight, bulk, op, kin)
    vz = m.sliding_speed_m_per_s * np.sin(m.helix_angle_rad)
    mass = wq * m.fill_height_m * r
    total = float(np.sum(mass))
    return float(np.sum(mass * vz)) / total if total > 0 else 0.0


def throughput_kg_per_s(case: Case) -> float:
    """Time-weighted throughput estimate rho fill pi (r_a^2 - r_i^2) v_z (module doc)."""
    rho, area = case["bulk.density_kg_per_m3"], _annulus_m2(case)
    return sum(d.share * rho * d.fill * area * mean_axial_speed_m_per_s(case, d.speed_rpm, d.fill)
               for d in case.duty)


def upper_bound_kg_per_s(case: Case) -> float:
    """The same with v_z = n H / 60: the bulk does not rotate (an upper bound)."""
    rho, area, pitch = case["bulk.density_kg_per_m3"], _annulus_m2(case), case["flight.pitch_m"]
    return sum(d.share * rho * d.fill * area * d.speed_rpm * pitch / 60.0 for d in case.duty)
