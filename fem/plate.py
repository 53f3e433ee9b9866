"""Closed-form annular plate: clamped at the inner edge r = b, free at r = a, uniform q.

Kirchhoff (thin plate). With D = E h^3 / (12 (1 - nu^2)) and w positive along q,
the axisymmetric plate equation D lap lap w = q has the general solution

    w(r) = q r^4 / (64 D) + A + B r^2 + C ln r + F r^2 ln r.

The transverse shear force is statically determinate: Q_r = -D d/dr(lap w)
= -q r / 2 - 4 D F / r, and the free edge (Q_r(a) = 0) gives F = -q a^2 / (8 D).
The other three conditions, w(b) = 0, w'(b) = 0 (clamped) and
M_r(a) = -D (w'' + nu w' / r) = 0 (free), are linear in A, B, C and are solved
exactly (a 3 x 3 system, in units of a). Tip deflection w(a) = k1 q a^4 / (E h^3),
root bending stress 6 |M_r(b)| / h^2 = k q a^2 / h^2 (Timoshenko and
Woinowsky-Krieger's notation; ``annular-plate-timoshenko.csv`` has rounded values).

Shear-corrected thick plate (Mindlin, shear factor kappa = 5/6). Q_r is the same
statically determinate field, so the rotation psi obeys Kirchhoff's equation for -w'
with the same edge conditions (psi(b) = 0, M_r(a) = 0): psi is Kirchhoff's slope and
the moments are unchanged. Only w gains the shear strain Q / (kappa G h):

    w_M(a) = w_K(a) + q [a^2 ln(a/b) - (a^2 - b^2) / 2] / (2 kappa G h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import out_of_range
from .material import Material

SHEAR_FACTOR = 5.0 / 6.0


@dataclass(frozen=True)
class PlateResult:
    """Closed-form annular plate result (SI); ``k``, ``k1`` are Timoshenko's coefficients."""

    tip_deflection_m: float  # shear-corrected (Mindlin), the model's answer
    tip_deflection_kirchhoff_m: float
    root_stress_pa: float  # 6 |M_r(b)| / h^2 (the same for both theories)
    k: float
    k1: float
    thickness_ratio: float  # h / (a - b)


def _kirchhoff_constants(a_over_b: float, nu: float, load: str = "pressure") -> tuple[float, float, float, float]:
    """A, B, C, F in units a = 1 and q / D = 1 (``load = "pressure"``: w_p = r^4 / 64,
    F = -1/8) or V / D = 1 (``"edge"``: a line load V at r = a, no particular part; the
    shear force Q_r = -4 D F / r carries the edge load, Q_r(r) 2 pi r = 2 pi a V, F = -1/4)."""
    b = 1.0 / a_over_b
    p = 1.0 if load == "pressure" else 0.0  # weight of the particular solution q r^4 / (64 D)
    f = -1.0 / 8.0 if load == "pressure" else -1.0 / 4.0

    def slope_terms(r):  # w'(r) = p r^3/16 + 2 B r + C / r + F (2 r ln r + r)
        return np.array([0.0, 2.0 * r, 1.0 / r]), p * r**3 / 16.0 + f * (2.0 * r * math.log(r) + r)

    def curv_terms(r):  # w''(r)
        return np.array([0.0, 2.0, -1.0 / r**2]), p * 3.0 * r**2 / 16.0 + f * (2.0 * math.log(r) + 3.0)

    rows, rhs = [], []
    rows.append([1.0, b**2, math.log(b)])
    rhs.append(-(p * b**4 / 64.0 + f * b**2 * math.log(b)))
    c, k0 = slope_terms(b)
    rows.append(c)
    rhs.append(-k0)
    c2, k2 = curv_terms(1.0)
    c1, k1 = slope_terms(1.0)
    rows.append(c2 + nu * c1)
    rhs.append(-(k2 + nu * k1))
    a_, b_, c_ = np.linalg.solve(np.array(rows, dtype=float), np.array(rhs))
    return float(a_), float(b_), float(c_), f


def kirchhoff_coefficients(a_over_b: float, nu: float = 0.3) -> tuple[float, float]:
    """Timoshenko's (k, k1): sigma_max = k q a^2 / h^2 at r = b, w(a) = k1 q a^4 / (E h^3)."""
    if not a_over_b > 1.0:
        raise out_of_range("a_over_b", a_over_b, "(1, inf)")
    a_, b_, c_, f = _kirchhoff_constants(a_over_b, nu)
    w_a = 1.0 / 64.0 + a_ + b_  # ln 1 = 0; in units q a^4 / D
    k1 = w_a * 12.0 * (1.0 - nu**2)
    b = 1.0 / a_over_b
    curv = 3.0 * b**2 / 16.0 + 2.0 * b_ - c_ / b**2 + f * (2.0 * math.log(b) + 3.0)  # w'(b) = 0
    k = 6.0 * abs(curv)  # 6 M_r / h^2 with M_r = -D w'' in units q a^2
    return float(k), float(k1)


def kirchhoff_edge_coefficients(a_over_b: float, nu: float = 0.3) -> tuple[float, float]:
    """(k, k1) of the edge load P = 2 pi a V: sigma_max = k P / h^2 at r = b,
    w(a) = k1 P a^2 / (E h^3) (Timoshenko and Woinowsky-Krieger's notation for the plate
    built in at the inner edge, free at the outer edge, loaded along the outer edge)."""
    if not a_over_b > 1.0:
        raise out_of_range("a_over_b", a_over_b, "(1, inf)")
    a_, b_, c_, f = _kirchhoff_constants(a_over_b, nu, "edge")
    w_a = a_ + b_  # in units V a^3 / D
    b = 1.0 / a_over_b
    curv = 2.0 * b_ - c_ / b**2 + f * (2.0 * math.log(b) + 3.0)  # w''(b), units V a / D
    # sigma = 6 V a |w''| / h^2 = k 2 pi a V / h^2; w = w_a V a^3 12 (1 - nu^2) / (E h^3)
    return float(3.0 * abs(curv) / math.pi), float(6.0 * (1.0 - nu**2) * w_a / math.pi)


def _check_plate(b: float, a: float, h: float, material: Material) -> tuple[float, float]:
    """Refuse a bad annulus (one line); return (E, nu)."""
    if not 0.0 < b < a:
        raise out_of_range("flight.inner_radius_m", b, f"(0, {a:g}) (below the outer radius)")
    if not 0.0 < h < a - b:
        raise out_of_range("flight.thickness_m", h, f"(0, {a - b:g}) (below the flight width)")
    return material.youngs_modulus_pa, material.poisson_ratio


def annular_plate_edge_load(
    inner_radius_m: float,
    outer_radius_m: float,
    thickness_m: float,
    line_load_n_per_m: float,
    material: Material = Material(),
) -> PlateResult:
    """Tip deflection and root stress of the clamped-free annular plate under a line load V
    (N per m of the outer edge), Kirchhoff, plus the shear deflection of the Mindlin plate:
    Q_r = a V / r, so w_s(a) = a V ln(a / b) / (kappa G h)."""
    b, a, h, v = inner_radius_m, outer_radius_m, thickness_m, line_load_n_per_m
    e, nu = _check_plate(b, a, h, material)
    k, k1 = kirchhoff_edge_coefficients(a / b, nu)
    p = 2.0 * math.pi * a * v
    w_k = k1 * p * a**2 / (e * h**3)
    w_s = a * v * math.log(a / b) / (SHEAR_FACTOR * material.shear_modulus_pa * h)
    return PlateResult(
        tip_deflection_m=w_k + w_s,
        tip_deflection_kirchhoff_m=w_k,
        root_stress_pa=k * p / h**2,
        k=k,
        k1=k1,
        thickness_ratio=h / (a - b),
    )


def annular_plate(
    inner_radius_m: float,
    outer_radius_m: float,
    thickness_m: float,
    pressure_pa: float,
    material: Material = Material(),
) -> PlateResult:
    """Tip deflection and root stress of the clamped-free annular plate under uniform q."""
    b, a, h, q = inner_radius_m, outer_radius_m, thickness_m, pressure_pa
    e, nu = _check_plate(b, a, h, material)
    k, k1 = kirchhoff_coefficients(a / b, nu)
    w_k = k1 * q * a**4 / (e * h**3)
    g = material.shear_modulus_pa
    w_s = q * (a**2 * math.log(a / b) - 0.5 * (a**2 - b**2)) / (2.0 * SHEAR_FACTOR * g * h)
    return PlateResult(
        tip_deflection_m=w_k + w_s,
        tip_deflection_kirchhoff_m=w_k,
        root_stress_pa=k * q * a**2 / h**2,
        k=k,
        k1=k1,
        thickness_ratio=h / (a - b),
    )


def plate_validity_warnings(
    pitch_m: float, inner_radius_m: float, outer_radius_m: float, thickness_m: float, ends: str = "periodic"
) -> list[str]:
    """Why the flat closed annulus may misrepresent this flight (empty list: within validity)."""
    out = []
    if pitch_m > 0.0:
        tan_a = pitch_m / (2.0 * math.pi * outer_radius_m)
        out.append(
            f"plate model ignores the pitch: helix angle {math.degrees(math.atan(tan_a)):.1f} deg at "
            f"r_a (valid for pitch 0); a cut helicoid of H = 0.15 m deflected +78 % and had +91 % "
            f"root stress over the closed annulus; use --model sector"
        )
    if thickness_m / (outer_radius_m - inner_radius_m) > 0.2:
        out.append("plate model: thickness above 0.2 of the flight width, plate theory is rough")
    return out
