"""Mass flow of a vertical screw conveyor from the wear model's kinematics.

    m_dot [kg/s] = rho * fill * pi * (r_a^2 - r_i^2) * v_z

``rho`` is the bulk density, ``fill`` the filling rate phi, ``r_a`` and ``r_i``
the flight and shaft radii, and ``v_z`` the mean axial speed of the bulk from
:func:`wear.traction.bulk_motion` (the kinematics options): at radius r the bulk
slides along the helix tangent at ``v_s(r)`` relative to the flight (Eq. 6 as
corrected in ``wear.kinematics``), so it rises at

    v_z(r) = v_s(r) sin(alpha(r)) = (omega r - v_b(r)) tan(alpha(r))

and ``v_z`` is its mean weighted by the bulk present at each radius, k(r) r dr
(k the fill height, Eqs. 11-14):

    v_z = int k v_z(r) r dr / int k r dr        over [r_i, r_a]

so that ``m_dot = rho 2 pi int k v_z r dr / H`` (the bulk in one pitch is
``phi pi (r_a^2 - r_i^2) H``, Eqs. 11-14's volume constancy). Where the bulk
co-rotates with the flight it does not rise: a slow screw has m_dot = 0.
:func:`upper_bound_kg_per_s` is the same with v_z = n H / 60 (a bulk that does not
rotate at all). ``cases.sweep.throughput`` evaluates it for a case.
"""

from __future__ import annotations

import math

import numpy as np

from .fill import clip_radii
from .kinematics import critical_radius
from .params import Bulk, FlightGeometry, G, Kinematics, OperatingPoint
from .quadrature import radial_nodes
from .traction import bulk_motion, ring_bulk_omega


def annulus_m2(flight: FlightGeometry) -> float:
    """pi (r_a^2 - r_i^2)."""
    ra, ri = flight.outer_radius_m, flight.inner_radius_m
    return math.pi * (ra * ra - ri * ri)


def mean_axial_speed_m_per_s(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics = Kinematics(), g: float = G
) -> float:
    """Bulk-weighted mean axial bulk speed v_z at one operating point (module doc)."""
    w = op.omega_rad_per_s
    if w <= 0.0:
        return 0.0
    breaks = [*clip_radii(flight, op.fill, w, g), critical_radius(w, flight, bulk, kin, g)]
    if kin.bulk_rotation == "ring":
        surface = ring_bulk_omega(flight, bulk, op, kin, g)[0]
        breaks += clip_radii(flight, op.fill, surface, g)
    r, wq = radial_nodes(flight.inner_radius_m, flight.outer_radius_m, breaks, panels=16)
    m = bulk_motion(r, flight, bulk, op, kin, g)
    vz = m.sliding_speed_m_per_s * np.sin(m.helix_angle_rad)
    mass = wq * m.fill_height_m * r
    total = float(np.sum(mass))
    return float(np.sum(mass * vz)) / total if total > 0 else 0.0


def mass_flow_kg_per_s(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics = Kinematics(), g: float = G
) -> float:
    """rho phi pi (r_a^2 - r_i^2) v_z at one operating point (module doc)."""
    return bulk.density_kg_per_m3 * op.fill * annulus_m2(flight) * mean_axial_speed_m_per_s(flight, bulk, op, kin, g)


def upper_bound_kg_per_s(flight: FlightGeometry, bulk: Bulk, op: OperatingPoint) -> float:
    """The same with v_z = n H / 60: the bulk does not rotate (an upper bound)."""
    return bulk.density_kg_per_m3 * op.fill * annulus_m2(flight) * op.speed_rpm * flight.pitch_m / 60.0
