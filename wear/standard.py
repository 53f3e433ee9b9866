"""The drive power of a screw conveyor by the standard's method (DIN 15262 / CEMA form).

DIN 15262 (Continuous mechanical handling equipment; screw conveyors; design
principles) and the CEMA screw-conveyor method give the drive power of a loaded
screw conveyor, at the screw shaft, as the power to push the mass flow along the
trough against an empirical "progress resistance" plus the power to lift it:

    P [kW] = Q [t/h] (lambda L + H) / 367          (367 = 3600 / 9.81)

i.e. in SI ``P = m_dot g (lambda L + H)`` [W], with ``m_dot`` the mass flow (kg/s),
``L`` the conveying length, ``H`` the lift (both m; for a vertical screw L = H) and
``lambda`` the dimensionless progress-resistance coefficient (an artificial
friction coefficient of the material and the screw type: 2-4 for horizontal
screws, 4-8 for vertical ones on CE Schneckenfluegel's "Calculations for conveying
screws"; 1.2 flour ... 4 cement, ash, lime in Alexandrov's *Materials Handling
Equipment*). The worked example this module is tested against
(``tests/test_standard_power.py``) is the Mathcad sheet "Book-II Chapter 5,
Conveying Systems: Screw Conveyor" after M. P. Alexandrov (Q = 25.447 t/h, L = 5 m,
H = 0.3 m, lambda = 4: 1.387 kW horizontal, 1.408 kW with the lift).

What it includes: the material's progress resistance (flight and trough/casing
friction, internal friction of the bulk, all lumped into lambda) and the lift.
What it excludes: the no-load power of the empty screw (DIN's P_N = D L / 20 kW,
bearings and seals), the intake, and the drive's efficiency (divide by eta,
about 0.8, for a motor rating). The tool's own power (``wear.drive``) is also at
the flight, without losses, so the two compare like with like.
"""

from __future__ import annotations

import math

from .params import InputError


def _check(name: str, value, lo: float, closed_lo: bool = True) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value >= lo if closed_lo else value > lo)
    if not ok:
        bracket = "[" if closed_lo else "("
        raise InputError(f"{name} = {value!r}: allowed {bracket}{lo:g}, inf)")
    return float(value)


def din15262_power_w(
    mass_flow_kg_per_s: float, length_m: float, lift_m: float, progress_resistance: float, g_m_per_s2: float = 9.81
) -> float:
    """P = m_dot g (lambda L + H) in W: DIN 15262 / CEMA's P[kW] = Q[t/h] (lambda L + H) / 367 (module doc).

    ``g_m_per_s2 = 9.81`` is the standard's own rounding (3600 / 9.81 = 367).
    Power at the screw shaft for the material only: no no-load power, no drive efficiency.
    """
    m = _check("mass_flow_kg_per_s", mass_flow_kg_per_s, 0.0)
    length = _check("length_m", length_m, 0.0)
    lam = _check("progress_resistance", progress_resistance, 0.0)
    g = _check("g_m_per_s2", g_m_per_s2, 0.0, closed_lo=False)
    if not (isinstance(lift_m, (int, float)) and math.isfinite(lift_m)):
        raise InputError(f"lift_m = {lift_m!r}: allowed a finite number (negative for a descending screw)")
    return m * g * (lam * length + float(lift_m))


def equivalent_progress_resistance(
    power_w: float, mass_flow_kg_per_s: float, length_m: float, lift_m: float, g_m_per_s2: float = 9.81
) -> float:
    """The lambda at which :func:`din15262_power_w` gives ``power_w`` (nan without mass flow)."""
    if mass_flow_kg_per_s <= 0.0 or length_m <= 0.0:
        return math.nan
    return (power_w / (mass_flow_kg_per_s * g_m_per_s2) - lift_m) / length_m
