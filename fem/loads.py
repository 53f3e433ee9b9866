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

* ``edge_line_load_n_per_m``: a line load V per unit length of the outer edge (the helix
  at the outer radius), along the carrying face's normal into the flight, like the
  pressure (verification: the closed-form annular plate under an edge load). It is applied
  as the statically equivalent uniform traction over the outer face: -V rho / (r t) n,
  rho = sqrt(r^2 + c^2), t the face's axial height, so that each unit of edge length
  carries exactly V.
* ``patch`` (:class:`PatchLoad`): a contact patch on the carrying face (a lump jammed at
  the edge, cases' jam scene). Normal part along -n, friction part along the helix
  tangent (opposing the flight's motion), tangential / normal = the flight friction. The
  pressure has a smooth bell shape over the patch (below), scaled so that the moment it
  exerts against the rotation is exactly ``torque_nm`` on the discrete face.

``load_factor`` multiplies every load (the design load case, see docs/fem.md).
``uniform_pressure_pa``, when given, replaces the traction callable (verification).
All forces are assembled in batched numpy on skfem's facet and cell bases.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import out_of_range
from .meshlike import HelicoidGeometry

Traction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class PatchLoad:
    """A contact patch on the carrying face: a lump pressed on the flight at the edge.

    The patch covers ``inner_radius_m <= r <= outer_radius_m`` and the angular window
    ``|theta - centre_angle_rad| <= half_angle_rad`` (theta unwrapped along the helicoid,
    so on a multi-turn mesh the patch is on the turn whose underside z = s c theta passes
    through the centre). Pressure shape (assumption, NOT in the paper: a Hertz-like bell
    that vanishes on the patch boundary, so the load has no jump):
    w = (1 - u^2)(1 - v^2), u, v in [-1, 1] the patch's radial and angular coordinates.
    The normal traction is -A w n, the friction +A mu w d (d the helix tangent of the face,
    opposing the flight's motion); A is set so that the moment against the rotation,
    s (x x t)_z integrated over the discrete face, equals ``torque_nm``.
    """

    centre_angle_rad: float
    half_angle_rad: float
    inner_radius_m: float
    outer_radius_m: float
    torque_nm: float
    friction: float = 0.0  # tangential / normal traction (mu_p of the flight)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.half_angle_rad) and 0.0 < self.half_angle_rad < math.pi):
            raise out_of_range("patch.half_angle_rad", self.half_angle_rad, "(0, pi)")
        if not (math.isfinite(self.inner_radius_m) and 0.0 < self.inner_radius_m < self.outer_radius_m):
            raise out_of_range("patch.inner_radius_m", self.inner_radius_m, f"(0, {self.outer_radius_m:g})")
        if not (math.isfinite(self.torque_nm) and 0.0 < self.torque_nm <= 1e8):
            raise out_of_range("patch.torque_nm", self.torque_nm, "(0, 1e8]")
        if not (math.isfinite(self.friction) and 0.0 <= self.friction <= 10.0):
            raise out_of_range("patch.friction", self.friction, "[0, 10]")
        if not math.isfinite(self.centre_angle_rad):
            raise out_of_range("patch.centre_angle_rad", self.centre_angle_rad, "a finite angle")

    @property
    def centre_radius_m(self) -> float:
        return 0.5 * (self.inner_radius_m + self.outer_radius_m)


@dataclass(frozen=True)
class Loads:
    """What loads the flight. ``traction(r_m) -> (pressure_pa, shear_pa)`` is ``wear``'s function."""

    traction: Traction | None = None
    uniform_pressure_pa: float | None = None
    angular_speed_rad_per_s: float = 0.0
    gravity_m_per_s2: float = 0.0
    load_factor: float = 1.0
    edge_line_load_n_per_m: float | None = None
    patch: PatchLoad | None = None

    def __post_init__(self) -> None:
        if self.edge_line_load_n_per_m is not None and not (
            math.isfinite(self.edge_line_load_n_per_m) and abs(self.edge_line_load_n_per_m) <= 1e9
        ):
            raise out_of_range("loads.edge_line_load_n_per_m", self.edge_line_load_n_per_m, "[-1e9, 1e9]")
        if not (math.isfinite(self.load_factor) and 0.0 < self.load_factor <= 100.0):
            raise out_of_range("loads.load_factor", self.load_factor, "(0, 100]")
        if self.uniform_pressure_pa is not None and not (
            math.isfinite(self.uniform_pressure_pa) and abs(self.uniform_pressure_pa) <= 1e9
        ):
            raise out_of_range("loads.uniform_pressure_pa", self.uniform_pressure_pa, "[-1e9, 1e9]")
        if not (math.isfinite(self.gravity_m_per_s2) and 0.0 <= self.gravity_m_per_s2 <= 100.0):
            raise out_of_range("loads.gravity_m_per_s2", self.gravity_m_per_s2, "[0, 100]")
        if not (math.isfinite(self.angular_speed_rad_per_s) and abs(self.angular_speed_rad_per_s) <= 1e3):
            raise out_of_range("loads.angular_speed_rad_per_s", self.angular_speed_rad_per_s, "[-1000, 1000]")


def face_traction_vectors(x: np.ndarray, n_out: np.ndarray, loads: Loads, geometry: HelicoidGeometry) -> np.ndarray:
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
    # s r e_theta + H/(2 pi) e_z, with r e_theta = (-y, x, 0)
    return loads.load_factor * (-p * n_out + tau * helix_tangent(x, geometry))


def helix_tangent(x: np.ndarray, geometry: HelicoidGeometry) -> np.ndarray:
    """Unit helix tangent (s r e_theta + c e_z) / sqrt(r^2 + c^2) at points x (3, ...)."""
    s = geometry.sign
    d = np.stack([-s * x[1], s * x[0], np.full_like(x[0], geometry.lead_per_rad_m)])
    return d / np.linalg.norm(d, axis=0)


def resisting_moment(x: np.ndarray, t: np.ndarray, dx: np.ndarray, geometry: HelicoidGeometry) -> float:
    """Moment against the rotation, s int (x x t)_z dA, of tractions t (3, ...) at x with weights dx."""
    return float(geometry.sign * np.sum((x[0] * t[1] - x[1] * t[0]) * dx))


def unwrapped_offset(x: np.ndarray, centre_angle_rad: float, geometry: HelicoidGeometry) -> np.ndarray:
    """Angle of points x (3, ...) from ``centre_angle_rad`` along the helicoid, unwrapped by z."""
    d = np.mod(np.arctan2(x[1], x[0]) - centre_angle_rad + math.pi, 2.0 * math.pi) - math.pi
    if geometry.pitch_m > 0.0:
        k = np.round((geometry.sign * x[2] / geometry.lead_per_rad_m - centre_angle_rad - d) / (2.0 * math.pi))
        d = d + 2.0 * math.pi * k
    return d


def patch_weight(x: np.ndarray, patch: PatchLoad, geometry: HelicoidGeometry) -> np.ndarray:
    """The patch's bell w = (1 - u^2)(1 - v^2) at points x (3, ...), 0 outside it (:class:`PatchLoad`)."""
    r = np.hypot(x[0], x[1])
    half_r = 0.5 * (patch.outer_radius_m - patch.inner_radius_m)
    u = (r - patch.centre_radius_m) / half_r
    v = unwrapped_offset(x, patch.centre_angle_rad, geometry) / patch.half_angle_rad
    return np.clip(1.0 - u * u, 0.0, None) * np.clip(1.0 - v * v, 0.0, None)


def patch_facets(x: np.ndarray, patch: PatchLoad, geometry: HelicoidGeometry) -> np.ndarray:
    """Which facets (quadrature points x (3, nf, nq)) the patch loads: a point with w > 0 (bool (nf,)).
    The others' traction is exactly zero, so a load of the patch alone needs only these."""
    return np.any(patch_weight(x, patch, geometry) > 0.0, axis=1)


def patch_traction(
    x: np.ndarray, n_out: np.ndarray, dx: np.ndarray, patch: PatchLoad, geometry: HelicoidGeometry
) -> np.ndarray:
    """Traction vectors (3, ...) of the contact patch (see :class:`PatchLoad`) at face points x."""
    unit = patch_weight(x, patch, geometry) * (-n_out + patch.friction * helix_tangent(x, geometry))
    m = resisting_moment(x, unit, dx, geometry)
    if not m > 0.0:
        raise out_of_range(
            "patch",
            f"{patch.inner_radius_m:g}-{patch.outer_radius_m:g} m at {patch.centre_angle_rad:g} rad",
            "a patch on the meshed carrying face that resists the rotation (no face quadrature point inside it)",
        )
    return (patch.torque_nm / m) * unit


def facet_load(fbasis, loads: Loads, geometry: HelicoidGeometry) -> np.ndarray:
    """Consistent nodal forces (nf, 3 nb) of the carrying-face traction, per facet."""
    x = np.asarray(fbasis.global_coordinates())
    n = np.asarray(fbasis.normals)
    tr = face_traction_vectors(x, n, loads, geometry)  # (3, nf, nq)
    if loads.patch is not None:
        tr = tr + loads.load_factor * patch_traction(x, n, fbasis.dx, loads.patch, geometry)
    return _consistent(fbasis, tr)


def edge_traction(
    x: np.ndarray, dx: np.ndarray, line_load_n_per_m: float, extent_rad: float, geometry: HelicoidGeometry
) -> np.ndarray:
    """Traction (3, ...) on the outer face equivalent to the edge line load (module doc).

    The face's axial height t comes from the face itself: a helically uniform flight's
    outer face has area extent * r * t, so t = area / (extent * r)."""
    r = np.hypot(x[0], x[1])
    t_edge = float(dx.sum()) / (extent_rad * float(np.sum(r * dx) / dx.sum()))
    s, c = geometry.sign, geometry.lead_per_rad_m
    th = np.arctan2(x[1], x[0])
    up = np.stack([s * c * np.sin(th), -s * c * np.cos(th), r])  # rho n of the carrying face
    return -line_load_n_per_m / (r * t_edge) * up


def edge_load(fbasis, loads: Loads, extent_rad: float, geometry: HelicoidGeometry) -> np.ndarray:
    """Consistent nodal forces (nf, 3 nb) of ``loads.edge_line_load_n_per_m`` on the outer face."""
    line_load = loads.edge_line_load_n_per_m
    assert line_load is not None, "edge_load of loads without an edge line load"
    x = np.asarray(fbasis.global_coordinates())
    tr = edge_traction(x, fbasis.dx, line_load, extent_rad, geometry)
    return _consistent(fbasis, loads.load_factor * tr)


def _consistent(fbasis, tr: np.ndarray) -> np.ndarray:
    """int phi_a t_i dA per facet: (nf, 3 nb)."""
    phi = getattr(fbasis, "values", None)  # (nb, nf, nq): fem.facets.FacetValues holds them stacked
    if phi is None:
        phi = np.stack([np.asarray(fbasis.basis[a][0]) for a in range(fbasis.Nbfun)])
    fe = np.einsum("afq,ifq,fq->fai", phi, tr, fbasis.dx)
    return fe.reshape(fe.shape[0], -1)


def body_load(basis, loads: Loads, density_kg_per_m3: float) -> np.ndarray | None:
    """Element load vectors (nel, 3 nb) of centrifugal and gravity body forces, or None."""
    om2, g = loads.angular_speed_rad_per_s**2, loads.gravity_m_per_s2
    if om2 == 0.0 and g == 0.0:
        return None
    x = np.asarray(basis.global_coordinates())  # (3, nel, nq)
    b = density_kg_per_m3 * loads.load_factor * np.stack([om2 * x[0], om2 * x[1], np.full_like(x[2], -g)])
    phi = np.stack([np.asarray(basis.basis[a][0]) for a in range(basis.Nbfun)])
    fe = np.einsum("aeq,ieq,eq->eai", phi, b, basis.dx)
    return fe.reshape(fe.shape[0], -1)


def resisting_torque_per_turn_nm(
    traction: Traction, inner_radius_m: float, outer_radius_m: float, pitch_m: float, points: int = 64
) -> float:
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


def drive_torque_factor(
    drive_torque_nm: float,
    length_m: float,
    traction: Traction,
    inner_radius_m: float,
    outer_radius_m: float,
    pitch_m: float,
) -> float:
    """Design load factor from the drive torque: the screw of length L has L / H turns, and
    the design case lets each turn resist T_drive H / L with the operating traction's shape:
    factor = T_drive H / (L T_turn). Conservative when the drive torque also covers losses
    elsewhere (bearings, the intake), which a rated motor torque does."""
    t_turn = resisting_torque_per_turn_nm(traction, inner_radius_m, outer_radius_m, pitch_m)
    if not t_turn > 0.0:
        raise out_of_range(
            "loads.drive_torque_nm",
            drive_torque_nm,
            "only with an operating traction that resists the rotation (torque per turn > 0)",
        )
    return drive_torque_nm * pitch_m / (length_m * t_turn)
