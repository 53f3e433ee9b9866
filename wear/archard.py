"""Archard wear on the carrying face (Eqs. 1-2, 15-16, 23 made consistent).

Local depth rate, normal to the carrying face (errata decision, Eqs. 10/16):

    hdot(r) = K / H_v * p_n(r) * v_slide(r)      [m/s]

(Archard: volume = K / H_v * F_n * S; per unit area and time, depth rate =
K / H_v * pressure * sliding speed). With a duty schedule the rates mix by
time share: hdot = sum_i share_i hdot_i.

Averages (errata decision, Eq. 23). Eq. 23 pulls v_k, v_s and alpha out of
the radial integral and averages k alone; here the local rate is averaged:
- ``area_weighted_m_per_s``: over the flight face within one pitch, weighted
  by the helicoid's area element sqrt(r^2 + (H / 2 pi)^2) dr dtheta. This is
  what EDEM reports ("average wear of the screw flight within one pitch").
- ``line1_m_per_s``: the paper's radial Line-1 mean, (1 / (r_a - r_i)) int hdot dr.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bulk_balance import push_pole_breaks
from .fill import clip_radii
from .kinematics import critical_radius, face_area_weight, face_normal_z
from .params import Archard, Bulk, DutySchedule, FlightGeometry, G, Kinematics, OperatingPoint
from .quadrature import radial_nodes
from .traction import bulk_motion, ring_bulk_omega, traction_from_motion


def _schedule(op: OperatingPoint | DutySchedule) -> DutySchedule:
    return op if isinstance(op, DutySchedule) else DutySchedule.single(op)


def wear_intensity(
    r_m,
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint | DutySchedule,
    kin: Kinematics = Kinematics(),
    g: float = G,
) -> np.ndarray:
    """Duty-mixed sliding power per face area, sum_i share_i p_n,i v_slide,i (W/m^2 = Pa m/s).

    v_slide is the Archard sliding speed: the mean slip of Eq. 6, or with
    ``kin.fluctuation = "shear"`` the mean of the fluctuating slip speed (``wear.fluctuation``).

    The depth rate is K / H_v times this; the evolution keeps it and changes
    only H_v when a layer wears through.
    """
    sched = _schedule(op)
    out = 0.0
    for point, share in zip(sched.points, sched.shares):
        t = traction_from_motion(bulk_motion(r_m, flight, bulk, point, kin, g), bulk, g)
        out = out + share * t.pressure_pa * t.archard_speed_m_per_s
    return np.asarray(out, dtype=float)


def depth_rate(
    r_m,
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint | DutySchedule,
    archard: Archard,
    kin: Kinematics = Kinematics(),
    g: float = G,
) -> np.ndarray:
    """Archard depth rate hdot(r) in m/s, normal to the carrying face, duty-mixed."""
    return archard.wear_factor_per_pa * wear_intensity(r_m, flight, bulk, op, kin, g)


def axial_thinning_rate(depth_rate_m_per_s, r_m, pitch_m: float) -> np.ndarray:
    """Axial plate-thickness loss rate from the depth rate normal to the face.

    Used where the flight's thickness is read axially (``thickness_basis =
    "axial"``; a normal-basis thickness wears one to one); wear removes
    material normal to the carrying face. At fixed r the plate is a strip
    between two parallel helices, so a normal recession d is an axial one of
    d / n_z, with n_z = r / sqrt(r^2 + (H / 2 pi)^2) = cos(local alpha)
    (flat-topped plate; the radial gradient of the wear is neglected).
    This is the one place that conversion is made.
    """
    return np.asarray(depth_rate_m_per_s, dtype=float) / face_normal_z(r_m, pitch_m)


@dataclass(frozen=True)
class AverageRates:
    """The two averages of hdot over the face (m/s)."""

    area_weighted_m_per_s: float
    line1_m_per_s: float


def break_radii(flight, bulk, point, kin, g=G):
    """Radii where the wear integrands have kinks: where sliding starts, where the free surface is clipped."""
    br = []
    if kin.bulk_rotation == "particle":
        surface = point.omega_rad_per_s
        br.append(critical_radius(point.omega_rad_per_s, flight, bulk, kin, g))
    else:
        surface = ring_bulk_omega(flight, bulk, point, kin, g)[0]
    br += clip_radii(flight, point.fill, surface, g)
    return br + push_pole_breaks(flight, bulk, kin)


def average_rates(
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint | DutySchedule,
    archard: Archard,
    kin: Kinematics = Kinematics(),
    g: float = G,
) -> AverageRates:
    """Area-weighted (within one pitch, what EDEM averages) and Line-1 (radial) means of hdot."""
    sched = _schedule(op)
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    area = line = 0.0
    for point, share in zip(sched.points, sched.shares):
        x, w = radial_nodes(ri, ra, break_radii(flight, bulk, point, kin, g))
        h = depth_rate(x, flight, bulk, point, archard, kin, g)
        aw = face_area_weight(x, flight.pitch_m)
        area += share * float(np.sum(w * aw * h) / np.sum(w * aw))
        line += share * float(np.sum(w * h) / (ra - ri))
    return AverageRates(area_weighted_m_per_s=area, line1_m_per_s=line)
