"""Loads on the flight: carrying-face traction, centrifugal and gravity body forces.

Direction convention (docs/architecture.md, tested in tests/test_fem_loads.py):

* ``pressure_pa`` acts along the carrying face's normal, into the flight:
  t = -p n, with n the outward unit normal of the carrying face. Not vertical: on the
  helicoid the normal is tilted by the local helix angle (about 50 deg at the shaft of
  the LX-200), and the vertical reading changed the root stress by 40 % (stack-notes).
  The fill pressure of a granular column acts on the face it rests on, so normal it is.
* ``shear_pa`` is the bulk's friction on the flight, along the helix tangent of the
  carrying face (r e_theta + s H/(2 pi) e_z, s = +1 right-handed, -1 left-handed),
  opposite to the flight's motion. The screw turns to lift the bulk: right-handed with
  angular velocity along -z, so the flight moves along -s e_theta and the friction on it
  points along s r e_theta + H/(2 pi) e_z (it always has an upward component).
* Centrifugal self-load rho omega^2 (x, y, 0); gravity -rho g e_z.

``load_factor`` multiplies every load (the design load case, see docs/fem.md).
``uniform_pressure_pa``, when given, replaces the traction callable (verification).
All forces are assembled in batched numpy on skfem's facet and cell bases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import out_of_range

Traction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Loads:
    """What loads the flight. ``traction(r_m) -> (pressure_pa, shear_pa)`` is ``wear``'s function."""

    traction: Traction | None = None
    uniform_pressure_pa: float | None = None
    angular_speed_rad_per_s: float = 0.0
    gravity_m_per_s2: float = 0.0
    load_factor: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.load_factor) and 0.0 < self.load_factor <= 100.0):
            raise out_of_range("loads.load_factor", self.load_factor, "(0, 100]")
        if self.uniform_pressure_pa is not None and not (
                math.isfinite(self.uniform_pressure_pa) and abs(self.uniform_pressure_pa) <= 1e9):
            raise out_of_range("loads.uniform_pressure_pa", self.uniform_pressure_pa, "[-1e9, 1e9]")
        if not (math.isfinite(self.gravity_m_per_s2) and 0.0 <= self.gravity_m_per_s2 <= 100.0):
            raise out_of_range("loads.gravity_m_per_s2", self.gravity_m_per_s2, "[0, 100]")
        if not (math.isfinite(self.angular_speed_rad_per_s) and abs(self.angular_speed_rad_per_s) <= 1e3):
            raise out_of_range("loads.angular_speed_rad_per_s", self.angular_speed_rad_per_s, "[-1000, 1000]")

    @staticmethod
    def from_speed_rpm(speed_rpm: float, **kw) -> "Loads":
        return Loads(angular_speed_rad_per_s=speed_rpm * 2.0 * math.pi / 60.0, **kw)


def face_traction_vectors(x: np.ndarray, n_out: np.ndarray, loads: Loads, pitch_m: float,
                          handedness: str) -> np.ndarray:
    """Traction vectors (3, ...) at points ``x`` (3, ...) of the carrying face, outward normal ``n_out``."""
    r = np.hypot(x[0], x[1])
    if loads.uniform_pressure_pa is not None:
        p, tau = np.full_like(r, loads.uniform_pressure_pa), np.zeros_like(r)
    elif loads.traction is not None:
        p, tau = loads.traction(r)
        p = np.broadcast_to(np.asarray(p, dtype=float), r.shape)
        tau = np.broadcast_to(np.asarray(tau, dtype=float), r.shape)
    else:
        return np.zeros_like(x)
    s = 1.0 if handedness == "right" else -1.0
    # s r e_theta + H/(2 pi) e_z, with r e_theta = (-y, x, 0)
    d = np.stack([-s * x[1], s * x[0], np.full_like(r, pitch_m / (2.0 * math.pi))])
    d = d / np.linalg.norm(d, axis=0)
    return loads.load_factor * (-p * n_out + tau * d)


def facet_load(fbasis, loads: Loads, pitch_m: float, handedness: str) -> tuple[np.ndarray, np.ndarray]:
    """Consistent nodal forces of the carrying-face traction: (element dofs (nf, 3 nb), values)."""
    x = np.asarray(fbasis.global_coordinates())
    n = np.asarray(fbasis.normals)
    tr = face_traction_vectors(x, n, loads, pitch_m, handedness)  # (3, nf, nq)
    phi = np.stack([np.asarray(fbasis.basis[a][0]) for a in range(fbasis.Nbfun)])  # (nb, nf, nq)
    fe = np.einsum("afq,ifq,fq->fai", phi, tr, fbasis.dx)
    return fe.reshape(fe.shape[0], -1)


def body_load(basis, loads: Loads, density_kg_per_m3: float) -> np.ndarray | None:
    """Element load vectors (nel, 3 nb) of centrifugal and gravity body forces, or None."""
    om2, g = loads.angular_speed_rad_per_s**2, loads.gravity_m_per_s2
    if om2 == 0.0 and g == 0.0:
        return None
    x = np.asarray(basis.global_coordinates())  # (3, nel, nq)
    b = density_kg_per_m3 * loads.load_factor * np.stack(
        [om2 * x[0], om2 * x[1], np.full_like(x[2], -g)])
    phi = np.stack([np.asarray(basis.basis[a][0]) for a in range(basis.Nbfun)])
    fe = np.einsum("aeq,ieq,eq->eai", phi, b, basis.dx)
    return fe.reshape(fe.shape[0], -1)


def resisting_torque_per_turn_nm(traction: Traction, inner_radius_m: float, outer_radius_m: float,
                                 pitch_m: float, points: int = 64) -> float:
    """Axial torque the carrying-face traction of one full turn exerts against the rotation.

    On the face z = s c theta + t (c = H / 2 pi) the normal pressure contributes
    p c r dr dtheta and the helix-tangent friction tau r^2 dr dtheta to the moment about
    the axis (tests/test_fem_loads.py checks both against the assembled load vector), so
    T_turn = 2 pi int_{r_i}^{r_a} (p c r + tau r^2) dr, by Gauss-Legendre quadrature.
    """
    x, w = np.polynomial.legendre.leggauss(points)
    r = 0.5 * (outer_radius_m - inner_radius_m) * (x + 1.0) + inner_radius_m
    p, tau = traction(r)
    c = pitch_m / (2.0 * math.pi)
    integrand = np.asarray(p) * c * r + np.asarray(tau) * r**2
    return float(2.0 * math.pi * 0.5 * (outer_radius_m - inner_radius_m) * np.dot(w, integrand))


def drive_torque_factor(drive_torque_nm: float, length_m: float, traction: Traction,
                        inner_radius_m: float, outer_radius_m: float, pitch_m: float) -> float:
    """Design load factor from the drive torque: the screw of length L has L / H turns, and
    the design case lets each turn resist T_drive H / L with the operating traction's shape:
    factor = T_drive H / (L T_turn). Conservative when the drive torque also covers losses
    elsewhere (bearings, the intake), which a rated motor torque does."""
    t_turn = resisting_torque_per_turn_nm(traction, inner_radius_m, outer_radius_m, pitch_m)
    if not t_turn > 0.0:
        raise out_of_range("loads.drive_torque_nm", drive_torque_nm,
                           "only with an operating traction that resists the rotation (torque per turn > 0)")
    return drive_torque_nm * pitch_m / (length_m * t_turn)
