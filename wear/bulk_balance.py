"""The steady bulk in equilibrium: one ring, its flight pressure from the axial balance.

NOT in the paper. The paper's pressure (Eq. 9, errata) and the ring's rotation of
``wear.traction`` come from two different force balances, so the bulk they describe is
not in equilibrium: the flight's axial support is 0.88 of the bulk's weight at the
default point and the flight torque is 11 % below the casing drag (``wear.equilibrium``
measures both for any model). ``Kinematics.pressure = "balance"`` replaces both by one
steady bulk. Frame, senses and symbols as in ``wear.kinematics``; c = H / 2 pi, the
geometric helix angle tan(alpha) = c / r (this reading needs ``helix_angle = "local"``).

The bulk in one pitch turns rigidly at Omega <= omega (the ring of Gabler 1981, as
``bulk_rotation = "ring"``) and slides along the flight at u = (omega - Omega) r / cos(alpha),
so it rises as a plug at v_z = (omega - Omega) c. Forces on it, per turn:

- weight W = 2 pi rho g int k r dr;
- the casing: normal force N = 2 pi r_a rho (int k v_b^2 / r dr [+ K0 g k_a^2 / 2]), v_b = Omega r
  (omega r for the columns no friction can lift, below) (the rotating continuum's centrifugal
  wall pressure, plus Janssen's lateral pressure with
  ``shell_pressure = "janssen"``, as in ``wear.traction``), kinetic friction mu_g N
  OPPOSITE TO THE BULK'S VELOCITY AT THE CASING (Omega r_a round, v_z up): its
  circumferential part mu_g N cos(lambda) holds the rotation back, its axial part
  mu_g N sin(lambda) pulls the bulk down, tan(lambda) = v_z / (Omega r_a);
- the flight: pressure p along the face normal, friction tau = mu p along the helix
  (mu = mu_p, or mu_p E[cos] with ``fluctuation = "shear"``, ``wear.fluctuation``).
  The flight's axial force on a column of unit plan area is p - tau tan(alpha),
  its push round the axis (p tan(alpha) + tau).

Assumption (the one closure): every column carries its own weight times one common
factor 1 + eps, eps = mu_g N sin(lambda) / W (the casing's downward pull shared in
proportion to the weight, no vertical shear between columns):

    p(r) = (1 + eps) rho g k(r) / (1 - mu tan(alpha))

so the axial balance  2 pi int (p - tau tan alpha) r dr = W + mu_g N sin(lambda)  holds
by construction, and the flight torque per turn is
T_f = 2 pi int (p c r + tau r^2) dr = (1 + eps) 2 pi rho g int k r^2 tan(alpha + beta_mu) dr
(beta_mu = atan(mu): Eq. 3's lifting push). Omega is the root of the moment balance

    T_f(Omega) = mu_g N(Omega) r_a cos(lambda(Omega))         (flight torque = casing drag)

in (0, omega) (``wear.roots.bracketed_root``; at Omega -> 0 the casing friction is all
axial, so the left side wins). Shaft friction is not modelled: the centrifugal pressure
of the bulk vanishes at its free surface, which at these speeds lies outside the shaft.

Where the drag at co-rotation cannot use up the flight's friction (T_f(omega) with mu at
zero slip >= mu_g N(omega) r_a) the mean flow co-rotates: no slip, no lift, the casing
friction is circumferential, and the flight's static friction tau = s p with one common
s in [-mu_p, mu] balances the moment: p = rho g k / (1 - s tan(alpha)). If even
s = -mu_p pushes harder than the casing holds (a bulk that would slide back down a nearly
stopped screw) no steady lift exists: ``balanced`` is False. Columns that no friction up
to mu_p can lift (alpha + beta >= 90 deg) co-rotate and rest on the flight without
friction (p = (1 + eps) rho g k, tau = 0, inside the friction cone). Where such columns exist
(alpha(r_i) + beta >= 90 deg: pitch >= 2 pi r_i / tan(beta), 0.315 m on the LX-200 shaft) the
sliding columns just outside the self-locking radius need a pressure growing like
1 / (1 - mu tan(alpha)), whose integral diverges logarithmically there: the balances are then
not resolved (their residual depends on the quadrature; percents on the LX-200 at 0.4 m) and
``balanced`` is False. (The life grid and the comfort warning for such pitches are unaffected;
the wear there is still largest at the outer edge.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .fill import clip_radii, fill_height
from .fluctuation import fluctuation_speed, mean_friction_fraction
from .params import Bulk, FlightGeometry, G, Kinematics, OperatingPoint
from .quadrature import pole_breaks, radial_nodes
from .roots import bracketed_root


def janssen_ratio(bulk: Bulk) -> float:
    """K0 = 1 - sin(phi_i), phi_i = atan(mu_s): lateral / vertical stress of the bulk at rest (Jaky)."""
    return 1.0 - math.sin(math.atan(bulk.internal_friction))


def push_pole_breaks(flight: FlightGeometry, bulk: Bulk, kin: Kinematics) -> list[float]:
    """Panel breaks for the near-pole of the lifting push tan(alpha + atan mu) = (tan a + mu) / (1 - mu tan a)
    (Eq. 3's; the balanced pressure's 1 / (1 - mu tan a) too): with the local tan(alpha) = c / r it is singular
    at r = mu c, inside the shaft for every friction used (mu <= mu_p) but close to it near self-locking
    (``wear.quadrature.pole_breaks`` at the nearest, mu_p c). None for a constant helix angle (no pole in r)."""
    if kin.helix_angle == "constant":
        return []
    return pole_breaks(flight.inner_radius_m, flight.outer_radius_m, flight.lead_per_rad_m * bulk.flight_friction)


def stuck_columns(tan_alpha: np.ndarray, bulk: Bulk) -> np.ndarray:
    """alpha + beta >= 90 deg: no friction up to mu_p lifts the column (as ``wear.traction``)."""
    return np.arctan(tan_alpha) + bulk.friction_angle_rad >= 0.5 * math.pi - 1e-12


@dataclass(frozen=True)
class BalancedBulk:
    """The balanced ring at one operating point (module doc)."""

    surface_omega_rad_per_s: float  # shapes the free surface (Omega, or omega with free_surface "screw")
    omega_rad_per_s: float  # the bulk's rotation Omega
    lifting: bool  # the mean flow slips and rises (False: co-rotating)
    support_factor: float  # 1 + eps: each column's flight support / its weight
    static_friction: float  # s of the co-rotating regime (nan while lifting)
    balanced: bool  # False only where no steady lift exists (module doc)


def _columns(om: float, w: float, flight: FlightGeometry, bulk: Bulk, fill: float, kin: Kinematics, g: float):
    """Nodes, weights, fill height, tan(alpha), stuck mask, wall normal force per turn at bulk speed ``om``."""
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    surface = om if kin.free_surface == "bulk" else w
    x, wq = radial_nodes(ri, ra, clip_radii(flight, fill, surface, g) + push_pole_breaks(flight, bulk, kin))
    k = fill_height(x, flight, fill, surface, g)
    ta = flight.lead_per_rad_m / x
    rho = bulk.density_kg_per_m3
    stuck = stuck_columns(ta, bulk)
    # the wall pressure of the bulk's own rotation, rho int k v_b^2 / r dr: the ring at Omega, the
    # columns no friction can lift co-rotating with the flight (as wear.traction.bulk_motion)
    spin = np.where(stuck, w, om)
    wall = float(np.sum(wq * k * spin * spin * x))
    if kin.shell_pressure == "janssen":
        ka = float(fill_height(np.array([ra]), flight, fill, surface, g)[0])
        wall += janssen_ratio(bulk) * g * ka * ka / 2.0
    return x, wq, k, ta, stuck, 2.0 * math.pi * ra * rho * wall, surface


def _mu(om: float, w: float, x, ta, flight: FlightGeometry, bulk: Bulk, kin: Kinematics) -> np.ndarray:
    """The flight's mean friction coefficient at slip u = (omega - Omega) r / cos(alpha)."""
    if kin.fluctuation == "shear":
        u = (w - om) * x * np.sqrt(1.0 + ta * ta)
        return bulk.flight_friction * mean_friction_fraction(u, fluctuation_speed(flight, bulk, w))
    return np.full_like(x, bulk.flight_friction)


def _push(mu, ta, stuck) -> np.ndarray:
    """(tan a + mu) / (1 - mu tan a) = tan(alpha + atan mu); tan a for stuck columns (no friction)."""
    return np.where(stuck, ta, (ta + mu) / np.where(stuck, 1.0, 1.0 - mu * ta))


def _lift_terms(om: float, w: float, flight, bulk, fill, kin, g):
    """(casing drag torque, support factor, flight torque at that factor) per turn at bulk speed ``om``."""
    x, wq, k, ta, stuck, normal, _ = _columns(om, w, flight, bulk, fill, kin, g)
    rho = bulk.density_kg_per_m3
    weight = 2.0 * math.pi * rho * g * float(np.sum(wq * k * x))
    demand = (
        2.0 * math.pi * rho * g * float(np.sum(wq * k * x * x * _push(_mu(om, w, x, ta, flight, bulk, kin), ta, stuck)))
    )
    vz, vc = (w - om) * flight.lead_per_rad_m, om * flight.outer_radius_m
    h = math.hypot(vz, vc)
    sin_l, cos_l = (vz / h, vc / h) if h > 0 else (0.0, 1.0)
    friction = bulk.shell_friction * normal
    support = 1.0 + (friction * sin_l / weight if weight > 0 else 0.0)
    return friction * flight.outer_radius_m * cos_l, support, support * demand


def moment_residual(om: float, w: float, flight, bulk, fill, kin, g=G) -> float:
    """Casing drag minus flight torque per turn (N m) at bulk speed ``om`` of a lifting bulk."""
    drag, _, torque = _lift_terms(om, w, flight, bulk, fill, kin, g)
    return drag - torque


def _static_friction(w: float, flight, bulk, fill, kin, g) -> tuple[float, bool]:
    """s of the co-rotating bulk: 2 pi rho g int k r^2 (tan a + s) / (1 - s tan a) dr = casing drag."""
    x, wq, k, ta, stuck, normal, _ = _columns(w, w, flight, bulk, fill, kin, g)
    rho, mu_p = bulk.density_kg_per_m3, bulk.flight_friction
    drag = bulk.shell_friction * normal * flight.outer_radius_m
    top = float(_mu(w, w, x, ta, flight, bulk, kin)[0])  # mu at zero slip: mu_p, or 0 with fluctuations

    def f(s):
        return 2.0 * math.pi * rho * g * float(np.sum(wq * k * x * x * _push(np.full_like(x, s), ta, stuck))) - drag

    if f(-mu_p) > 0.0:
        return -mu_p, False
    if f(top) <= 0.0:
        return top, True
    return bracketed_root(f, -mu_p, top, xtol=1e-15), True


def balanced_bulk(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics, g: float = G
) -> BalancedBulk:
    """The balanced ring at ``op`` (module doc); remembered for the last 64 points (frozen inputs)."""
    try:
        return _balanced_cached(flight, bulk, op, kin, g)
    except TypeError:  # an unhashable argument
        return _balanced(flight, bulk, op, kin, g)


@lru_cache(maxsize=64)
def _balanced_cached(flight, bulk, op, kin, g):
    return _balanced(flight, bulk, op, kin, g)


def self_locking(flight: FlightGeometry, bulk: Bulk) -> bool:
    """Whether columns at the shaft cannot be lifted: alpha(r_i) + beta >= 90 deg (module doc)."""
    return bool(stuck_columns(np.array([flight.lead_per_rad_m / flight.inner_radius_m]), bulk)[0])


def _balanced(flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics, g: float = G) -> BalancedBulk:
    w = op.omega_rad_per_s
    surf = (lambda om: om) if kin.free_surface == "bulk" else (lambda om: w)  # noqa: E731
    if w == 0.0:
        return BalancedBulk(0.0, 0.0, False, 1.0, 0.0, False)
    resolved = not self_locking(flight, bulk)
    f = lambda om: moment_residual(om, w, flight, bulk, op.fill, kin, g)  # noqa: E731
    if f(w) <= 0.0:  # the casing cannot hold the bulk back against the flight: it co-rotates
        s, ok = _static_friction(w, flight, bulk, op.fill, kin, g)
        return BalancedBulk(surf(w), w, False, 1.0, s, ok and resolved)
    om = bracketed_root(f, 0.0, w, xtol=1e-14 * w)  # f(0) < 0 < f(w) (module doc)
    _, support, _ = _lift_terms(om, w, flight, bulk, op.fill, kin, g)
    return BalancedBulk(surf(om), om, True, support, math.nan, resolved)


def critical_omega_rad_per_s(flight: FlightGeometry, bulk: Bulk, fill: float, kin: Kinematics, g: float = G) -> float:
    """Screw speed (rad/s) above which the balanced ring's mean flow lifts (0 if always, inf if never)."""
    f = lambda w: moment_residual(w, w, flight, bulk, fill, kin, g)  # noqa: E731
    if f(1e-9) > 0:
        return 0.0
    hi = 1.0
    while f(hi) <= 0:
        hi *= 2.0
        if hi > 1e5:  # pragma: no cover
            return math.inf
    return bracketed_root(f, 1e-9, hi, xtol=1e-12)
