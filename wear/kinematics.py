"""Kinematics: helix angle, limit speed, critical speed, sliding speed (Eqs. 3-8).

Frame and senses (docs/architecture.md): the screw axis is +z, up. The flight
turns in the sense that lifts the bulk. At radius r the helix tangent of the
carrying face is t = cos(alpha) e_c + sin(alpha) e_z, where e_c is the
circumferential direction opposite to the flight's motion, and the face normal
is n = -sin(alpha) e_c + cos(alpha) e_z, with tan(alpha) = H / (2 pi r).

Errata decisions
- Eq. 5 (and 8, 16, 23): the limit speed is v_k = sqrt(r g tan(alpha + beta) / mu_g),
  tan INSIDE the root. From Eq. 3 with mu_p = tan(beta) (Eq. 4):
  sin a + mu_p cos a = sin(a + b) / cos b and cos a - mu_p sin a = cos(a + b) / cos b,
  so v_k^2 / r * mu_g = g tan(a + b). Where alpha + beta >= 90 deg no circumferential
  speed can lift the bulk: v_k = inf (the bulk co-rotates there, no sliding).
- Eq. 6: the bulk moves circumferentially at v_b <= omega r and must stay on
  the face, so relative to the flight it moves along t with speed
  (omega r - v_b) / cos(alpha) (its axial part (omega r - v_b) tan(alpha) is the
  lifting speed). The paper's "(v_s - v_k) cos(alpha)" multiplies instead of
  divides; its symbol list also swaps v_s and v_k (v_s is the flight speed omega r).
- Table 2's alpha = 13.4 deg is atan(H / 2 pi r_a) for H = 0.15 m only; the default
  is the local angle, the constant one is an option (``Kinematics.helix_angle``).
"""

from __future__ import annotations

import math

import numpy as np

from .params import Bulk, FlightGeometry, G, Kinematics, rad_per_s_to_rpm


def helix_angle(r_m, flight: FlightGeometry, kin: Kinematics = Kinematics()) -> np.ndarray:
    """alpha(r) in rad: atan(H / (2 pi r)) ("local") or the constant of Table 2."""
    r = np.asarray(r_m, dtype=float)
    if kin.helix_angle == "constant":
        return np.full_like(r, math.radians(kin.helix_angle_deg))
    return np.arctan2(flight.pitch_m, 2.0 * math.pi * r)


def face_normal_z(r_m, pitch_m: float) -> np.ndarray:
    """n_z of the helicoid's unit normal: r / sqrt(r^2 + (H / 2 pi)^2) = cos(local alpha).

    Pure geometry: always the local helix angle, whatever the kinematics option.
    """
    r = np.asarray(r_m, dtype=float)
    c = pitch_m / (2.0 * math.pi)
    return r / np.sqrt(r * r + c * c)


def face_area_weight(r_m, pitch_m: float) -> np.ndarray:
    """dA / (d theta dr) of the helicoid: sqrt(r^2 + (H / 2 pi)^2) = r / cos(alpha)."""
    r = np.asarray(r_m, dtype=float)
    c = pitch_m / (2.0 * math.pi)
    return np.sqrt(r * r + c * c)


def limit_speed(r_m, alpha_rad, bulk: Bulk, g: float = G) -> np.ndarray:
    """v_k(r) = sqrt(r g tan(alpha + beta) / mu_g) in m/s (Eq. 5, tan inside the root).

    inf where alpha + beta >= 90 deg (the bulk cannot be lifted there).
    """
    r = np.asarray(r_m, dtype=float)
    ab = np.asarray(alpha_rad, dtype=float) + bulk.friction_angle_rad
    ok = ab < 0.5 * math.pi - 1e-12
    t = np.where(ok, np.tan(np.where(ok, ab, 0.0)), np.inf)
    with np.errstate(invalid="ignore"):
        v = np.sqrt(r * g * t / bulk.shell_friction)
    return np.where(ok, v, np.inf)


def critical_omega(r_m, flight: FlightGeometry, bulk: Bulk, kin: Kinematics = Kinematics(), g: float = G) -> np.ndarray:
    """Angular speed (rad/s) above which radius r slides (single-particle limit): v_k(r) / r."""
    r = np.asarray(r_m, dtype=float)
    return limit_speed(r, helix_angle(r, flight, kin), bulk, g) / r


def critical_speed_rpm(
    r_m, flight: FlightGeometry, bulk: Bulk, kin: Kinematics = Kinematics(), g: float = G
) -> np.ndarray:
    """Critical screw speed in rpm at radius r (omega r = v_k). 125.6 rpm at r_a for
    alpha = 13.4 deg, H = 0.15 m; 583 rpm at r_i = 20 mm with the local angle."""
    return rad_per_s_to_rpm(critical_omega(r_m, flight, bulk, kin, g))


def critical_radius(
    omega_rad_per_s: float, flight: FlightGeometry, bulk: Bulk, kin: Kinematics = Kinematics(), g: float = G
) -> float:
    """Radius above which the bulk slides at screw speed omega (single-particle model).

    v_k(r) / r decreases with r, so there is one crossing: returns r_i if all
    of the flight slides, r_a if none does, else the root in between.
    """
    ri, ra = flight.inner_radius_m, flight.outer_radius_m

    def f(r):
        return omega_rad_per_s - float(critical_omega(r, flight, bulk, kin, g))

    if f(ri) >= 0:
        return ri
    if f(ra) <= 0:
        return ra
    lo, hi = ri, ra
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-15 * ra:
            break
    return 0.5 * (lo + hi)


def sliding_speed(r_m, omega_rad_per_s: float, bulk_speed_m_per_s, alpha_rad) -> np.ndarray:
    """Speed of the bulk relative to the flight along the helix tangent (Eq. 6 corrected):
    (omega r - v_b) / cos(alpha) where positive, else 0 (no sliding, never negative)."""
    r = np.asarray(r_m, dtype=float)
    dv = omega_rad_per_s * r - np.asarray(bulk_speed_m_per_s, dtype=float)
    dv = np.where(np.isfinite(dv), dv, 0.0)
    return np.maximum(dv, 0.0) / np.cos(np.asarray(alpha_rad, dtype=float))
