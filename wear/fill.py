"""Fill height k(r): the rotating-paraboloid free surface, clipped, with the volume constraint.

Eq. 11: k(r) = k* + omega^2 r^2 / (2 g) (Gabler's rotating-liquid surface).
Eqs. 12-14: k* follows from the volume of bulk in one pitch,
2 pi int_{r_i}^{r_a} r k(r) dr = phi pi (r_a^2 - r_i^2) H.

Errata decision (Eq. 17, Table 1): the physical height is the paraboloid
CLIPPED to [0, H] (no bulk below the flight, none above the next turn), and the
volume constraint is imposed on the clipped surface. The paper's four closed
forms (Eq. 17) are the unclipped parabolas of the four cases; they are kept
here as :func:`eq17_printed` and tested against :func:`fill_height`.

Derivation used here. Put u = r^2 and s(u) = k/H (normalised). The paraboloid
is linear in u, so with q = omega^2 (r_a^2 - r_i^2) / (4 g H) the normalised
surface runs linearly from s0 at r_i to s0 + 2q at r_a, and the volume
constraint is: the mean over u of clip(s, 0, 1) equals phi. With
G(x) = int clip(x, 0, 1) dx this is (G(s0 + 2q) - G(s0)) / (2q) = phi, and the
four cases (corrected Table 1) solve it in closed form:

  I   q <= phi <= 1 - q                          s0 = phi - q
  II  phi <= min(q, 1 / (4q))    (dry at r_i)     s0 = sqrt(4 q phi) - 2q
  III phi >= max(1 - q, 1 - 1/(4q)) (full at r_a) s0 = 1 - sqrt(4 q (1 - phi))
  IV  1/(4q) < phi < 1 - 1/(4q)  (both)           s0 = 1/2 - 2q (1 - phi)

The ranges cover every (q, phi) with no gap and no overlap (their boundaries
are where two neighbouring closed forms coincide), so k is continuous in phi
and omega. omega -> 0 gives q -> 0, case I, k = phi H (flat layer).
"""

from __future__ import annotations

import math

import numpy as np

from .params import FlightGeometry, G, InputError


def fill_parameter(omega_rad_per_s: float, flight: FlightGeometry, g: float = G) -> float:
    """q = omega^2 (r_a^2 - r_i^2) / (4 g H), the dimensionless paraboloid rise / 2."""
    ri, ra, h = flight.inner_radius_m, flight.outer_radius_m, flight.pitch_m
    return omega_rad_per_s**2 * (ra * ra - ri * ri) / (4.0 * g * h)


def fill_case_q(q: float, fill: float) -> str:
    """Corrected Table 1: the fill case for the parameter q and filling rate phi."""
    if not (0.0 < fill <= 1.0) or not math.isfinite(fill):
        raise InputError(f"fill = {fill!r}: allowed (0, 1]")
    if not (q >= 0.0 and math.isfinite(q)):
        raise InputError(f"fill parameter q = {q!r}: allowed [0, inf)")
    if q <= fill <= 1.0 - q:
        return "I"
    if q == 0.0:  # pragma: no cover - q = 0 is always case I
        return "I"
    inv = 1.0 / (4.0 * q)
    if fill <= min(q, inv):
        return "II"
    if fill >= max(1.0 - q, 1.0 - inv):
        return "III"
    return "IV"


def fill_case(flight: FlightGeometry, fill: float, omega_rad_per_s: float, g: float = G) -> str:
    """Which of the four fill types of Fig. 3 / Table 1 (corrected) applies: "I".."IV".

    I: the free surface touches neither the flight below (k > 0 at r_i) nor the
    next turn above (k < H at r_a); II: dry near the shaft; III: full to the
    next turn near the shell; IV: both.
    """
    return fill_case_q(fill_parameter(omega_rad_per_s, flight, g), fill)


def _s0(q: float, fill: float, case: str) -> float:
    if case == "I":
        return fill - q
    if case == "II":
        return math.sqrt(4.0 * q * fill) - 2.0 * q
    if case == "III":
        return 1.0 - math.sqrt(4.0 * q * (1.0 - fill))
    return 0.5 - 2.0 * q * (1.0 - fill)


def free_surface_normalised(
    r_m, flight: FlightGeometry, fill: float, omega_rad_per_s: float, g: float = G
) -> np.ndarray:
    """Unclipped normalised paraboloid s(r) = (k* + omega^2 r^2 / 2g) / H with k* from the
    volume constraint of the CLIPPED surface."""
    q = fill_parameter(omega_rad_per_s, flight, g)
    case = fill_case_q(q, fill)
    s0 = _s0(q, fill, case)
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    r = np.asarray(r_m, dtype=float)
    xi = (r * r - ri * ri) / (ra * ra - ri * ri)  # 0 at r_i, 1 at r_a
    return s0 + 2.0 * q * xi


def fill_height(r_m, flight: FlightGeometry, fill: float, omega_rad_per_s: float, g: float = G) -> np.ndarray:
    """k(r) in m: rotating paraboloid (Eq. 11) clipped to [0, H], volume of Eqs. 12-14.

    ``omega_rad_per_s`` is the angular speed that shapes the surface: the
    screw's (as printed) or the bulk's (``Kinematics.free_surface = "bulk"``);
    :func:`wear.traction.fill_height_for` picks it from the model options.
    """
    s = free_surface_normalised(r_m, flight, fill, omega_rad_per_s, g)
    return flight.pitch_m * np.clip(s, 0.0, 1.0)


def clip_radii(flight: FlightGeometry, fill: float, omega_rad_per_s: float, g: float = G) -> list[float]:
    """Radii strictly inside (r_i, r_a) where the clipped surface has a kink (k = 0 or k = H)."""
    q = fill_parameter(omega_rad_per_s, flight, g)
    if q == 0.0:
        return []
    s0 = _s0(q, fill, fill_case_q(q, fill))
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    out = []
    for level in (0.0, 1.0):
        xi = (level - s0) / (2.0 * q)
        if 0.0 < xi < 1.0:
            out.append(math.sqrt(ri * ri + xi * (ra * ra - ri * ri)))
    return sorted(out)


def eq17_printed(
    r_m, flight: FlightGeometry, fill: float, omega_rad_per_s: float, case: str, g: float = G
) -> np.ndarray:
    """The four closed forms of Eq. 17 exactly as printed (unclipped).

    Reading taken: r_w in case III is r_i (errata). These are a cross-check
    only; within the corrected Table 1 range of their case they equal
    :func:`fill_height` wherever 0 <= k <= H.
    """
    r = np.asarray(r_m, dtype=float)
    ri, ra, h, w, phi = flight.inner_radius_m, flight.outer_radius_m, flight.pitch_m, omega_rad_per_s, fill
    a = w * w / (2.0 * g)
    if case == "I":
        return phi * h - w * w / (4.0 * g) * (ra**2 + ri**2) + a * r**2
    if case == "II":
        return w * ra * math.sqrt(h * phi * (ra**2 - ri**2) / (g * ra**2)) - a * (ra**2 - r**2)
    if case == "III":
        rw = ri
        inner = h / g * (ra**2 * (1.0 - phi * (ra**2 - ri**2) / ra**2) - ri**2)
        return h - w * math.sqrt(max(inner, 0.0)) + a * (r**2 - rw**2)  # inner = 0 at phi = 1
    if case == "IV":
        return h + a * (r**2 - h * g / (w * w) - ra**2 * (1.0 - phi * (ra**2 - ri**2) / ra**2))
    raise InputError(f"case = {case!r}: allowed one of 'I', 'II', 'III', 'IV'")
