"""How far a bulk model is from equilibrium: the axial force and moment balances per turn.

A check, not a model: it takes the traction of any ``Kinematics`` (``wear.traction``) and the
bulk's own motion, and sums the forces on the bulk in one pitch of a steady screw
(no acceleration), with c = H / 2 pi and the face geometry of ``wear.drive``:

- flight, axial:  F_z = 2 pi int (p r - tau c) dr        (p n_z dA = p r dr dtheta, friction down)
- flight, moment: T_f = 2 pi int (p c r + tau r^2) dr    (``wear.drive``'s torque per turn)
- weight:         W = 2 pi rho g int k r dr
- casing: the wall pressure of the bulk's own rotation, radial balance dp/dr = rho v_b^2 / r
  integrated over the wall height, N = 2 pi r_a rho int k v_b^2 / r dr (rho Omega^2 int k r dr
  for a rigid ring), plus K0 rho g k_a^2 / 2 per unit wall length with Janssen's pressure;
  kinetic friction mu_g N against the bulk's velocity at the casing (v_b(r_a) round,
  v_z = (omega r_a - v_b(r_a)) c / r_a up): drag torque T_w = mu_g N r_a cos(lambda), axial
  pull mu_g N sin(lambda) down, tan(lambda) = v_z / v_b(r_a).

Residuals: axial (F_z - W - mu_g N sin lambda) / W, moment (T_f - T_w) / max(T_f, T_w).
``Kinematics.pressure = "balance"`` closes both to rounding (``tests/test_bulk_balance.py``);
the paper's model and the Eq. 9 ring do not, and this is how much.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .archard import break_radii
from .bulk_balance import janssen_ratio
from .fill import fill_height
from .params import Bulk, FlightGeometry, G, Kinematics, OperatingPoint
from .quadrature import radial_nodes
from .traction import bulk_motion, traction_from_motion


@dataclass(frozen=True)
class Equilibrium:
    """The forces on the bulk in one pitch and the two residuals (module doc)."""

    weight_n: float
    flight_axial_n: float
    casing_axial_n: float  # mu_g N sin(lambda), downward on the bulk
    flight_torque_nm: float
    casing_torque_nm: float  # mu_g N r_a cos(lambda)
    casing_normal_n: float
    axial_residual: float  # (F_z - W - casing axial) / W
    moment_residual: float  # (T_f - T_w) / max(T_f, T_w)

    @property
    def support_ratio(self) -> float:
        """F_z / W: the issue's "axial support per turn / weight per turn"."""
        return self.flight_axial_n / self.weight_n

    def summary(self) -> dict:
        return {**self.__dict__, "support_ratio": self.support_ratio}


def equilibrium(
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint,
    kin: Kinematics = Kinematics(),
    g: float = G,
    panels: int = 16,
) -> Equilibrium:
    """The balances of the bulk of ``kin`` at ``op`` (module doc)."""
    ri, ra, c = flight.inner_radius_m, flight.outer_radius_m, flight.lead_per_rad_m
    x, wq = radial_nodes(ri, ra, break_radii(flight, bulk, op, kin, g), panels=panels)
    m = bulk_motion(x, flight, bulk, op, kin, g)
    t = traction_from_motion(m, bulk, g)
    rho, two_pi = bulk.density_kg_per_m3, 2.0 * math.pi
    k, vb = m.fill_height_m, m.bulk_speed_m_per_s
    weight = two_pi * rho * g * float(np.sum(wq * k * x))
    fz = two_pi * float(np.sum(wq * (t.pressure_pa * x - t.shear_pa * c)))
    tf = two_pi * float(np.sum(wq * (t.pressure_pa * c * x + t.shear_pa * x * x)))
    wall = rho * float(np.sum(wq * k * vb * vb / x))
    if kin.shell_pressure == "janssen":
        ka = float(fill_height(np.array([ra]), flight, op.fill, m.surface_omega_rad_per_s, g)[0])
        wall += janssen_ratio(bulk) * rho * g * ka * ka / 2.0
    normal = two_pi * ra * wall
    va = float(bulk_motion(np.array([ra]), flight, bulk, op, kin, g).bulk_speed_m_per_s[0])
    vz = max(op.omega_rad_per_s * ra - va, 0.0) * c / ra
    h = math.hypot(vz, va)
    sin_l, cos_l = (vz / h, va / h) if h > 0 else (0.0, 1.0)
    friction = bulk.shell_friction * normal
    tw, fwz = friction * ra * cos_l, friction * sin_l
    return Equilibrium(
        weight_n=weight,
        flight_axial_n=fz,
        casing_axial_n=fwz,
        flight_torque_nm=tf,
        casing_torque_nm=tw,
        casing_normal_n=normal,
        axial_residual=(fz - weight - fwz) / weight if weight > 0 else 0.0,
        moment_residual=(tf - tw) / max(tf, tw) if max(tf, tw) > 0 else 0.0,
    )
