"""The drive's operating torque and power, from the model's own traction field.

The bulk's traction on the carrying face (:func:`wear.carrying_face_traction`, Eqs. 9-10:
pressure ``p`` along the face normal into the flight, friction ``tau`` along the helix
tangent opposite to the flight's motion) is what the flight must push against. Its
moment about the screw axis, taken against the sense of rotation, is the torque the
flight transmits to the bulk. On the helicoid z = s c theta (c = H / 2 pi) with the
upward normal times area (s c sin theta, -s c cos theta, r) dr dtheta and the friction
direction (s r e_theta + c e_z) / sqrt(r^2 + c^2) with area sqrt(r^2 + c^2) dr dtheta,
the resisting moment of one full turn is

    T_turn = 2 pi int_{r_i}^{r_a} (p(r) c r + tau(r) r^2) dr          [N m]

(the pressure part lifts the bulk up the slope of the face, the friction part drags it
round). This is the moment of the finite-element load vector about the axis
(``tests/test_drive_torque.py`` checks both, and the clamp reaction). The traction
depends on radius only, so every turn of the screw carries the same torque, and the
screw of length L has L / H turns:

    T_operating = (L / H) T_turn,     P = T_operating omega              [W]

Assumptions (NOT in the paper): the whole length ``flight.length_m`` is filled at the
operating point (the paper's fill phi holds over the whole screw); the end turns (intake,
discharge) carry the same traction as the interior; bearing, seal and intake losses and
the drive's efficiency are not included (this is the power delivered to the bulk at the
flight, not the motor rating). The radial integral is Gauss-Legendre on panels between
the kinks of the traction (where sliding starts and where the free surface is clipped,
:mod:`wear.quadrature`), exact to rounding.

Compared with a standard method in docs/wear-model.md ("Drive torque and power").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .archard import break_radii
from .params import Bulk, FlightGeometry, G, InputError, Kinematics, OperatingPoint
from .quadrature import radial_nodes
from .traction import carrying_face_traction


@dataclass(frozen=True)
class DriveLoad:
    """Operating torque and power of the screw at one operating point (SI, power in kW)."""

    speed_rpm: float
    torque_per_turn_nm: float  # resisting moment of the traction on one full turn
    turns: float  # L / H
    torque_nm: float  # over the screw length
    power_kw: float  # torque_nm * omega / 1000
    pressure_torque_per_turn_nm: float  # the pressure's share of torque_per_turn_nm (lifting)
    friction_torque_per_turn_nm: float  # the friction's share (dragging the bulk round)

    def summary(self) -> dict:
        return dict(self.__dict__)


def traction_break_radii(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics = Kinematics(), g: float = G
) -> list[float]:
    """Radii inside the flight where the traction has a kink (sliding starts, free surface clipped)."""
    return sorted(b for b in break_radii(flight, bulk, op, kin, g) if flight.inner_radius_m < b < flight.outer_radius_m)


def torque_per_turn_nm(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics = Kinematics(), g: float = G
) -> tuple[float, float]:
    """(pressure part, friction part) of T_turn = 2 pi int (p c r + tau r^2) dr (module doc)."""
    x, w = radial_nodes(flight.inner_radius_m, flight.outer_radius_m, traction_break_radii(flight, bulk, op, kin, g))
    t = carrying_face_traction(x, flight, bulk, op, kin, g)
    c = flight.lead_per_rad_m
    return (
        float(2.0 * math.pi * np.sum(w * t.pressure_pa * c * x)),
        float(2.0 * math.pi * np.sum(w * t.shear_pa * x * x)),
    )


def operating_torque(
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint,
    length_m: float,
    kin: Kinematics = Kinematics(),
    g: float = G,
) -> DriveLoad:
    """Torque over the screw length ``length_m`` and the drive power at ``op`` (module doc)."""
    if not (isinstance(length_m, (int, float)) and math.isfinite(length_m) and length_m > 0.0):
        raise InputError(f"length_m = {length_m!r}: allowed (0, inf) (the screw length)")
    tp, tf = torque_per_turn_nm(flight, bulk, op, kin, g)
    turns = length_m / flight.pitch_m
    torque = turns * (tp + tf)
    return DriveLoad(
        speed_rpm=op.speed_rpm,
        torque_per_turn_nm=tp + tf,
        turns=turns,
        torque_nm=torque,
        power_kw=torque * op.omega_rad_per_s / 1e3,
        pressure_torque_per_turn_nm=tp,
        friction_torque_per_turn_nm=tf,
    )
