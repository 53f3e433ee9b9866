"""The bulk's motion and the traction it puts on the carrying face (Eqs. 9-10).

:func:`carrying_face_traction` is THE load function: the wear rate and the FEM
load (via :func:`traction_function`) both call it, so there is one formula.

Pressure (errata decision, Eqs. 9-10). As printed, M = rho g k (pi/4) D_p^2 is
a weight called a mass, and Eq. 9 multiplies it by g again. Read consistently,
M = rho k (pi/4) D_p^2 is the mass of the particle column of cross-section
(pi/4) D_p^2 above the point, F_n of Eq. 9 is a force on that column's
footprint, and the pressure on the face is F_n / ((pi/4) D_p^2):

    p_n(r) = rho k(r) (g cos(alpha) + mu_s v_b^2 / r sin(alpha))    [Pa]

D_p cancels. v_b is the bulk's actual circumferential speed: v_k where the
bulk slides (the paper's v_k, Eq. 9), omega r where it co-rotates with the
flight below its lifting limit (the paper's v_k would exceed the speed at
which the flight can carry it round). Both agree at the critical radius, so
p_n is continuous.

Shear (the friction the bulk exerts on the flight, along the helix tangent t,
positive opposite to the flight's motion; docs/architecture.md):
- sliding: kinetic Coulomb friction, tau = mu_p p_n (mu_p = tan beta, Eq. 4);
- static (below the lifting limit, the bulk co-rotates): the friction needed
  for equilibrium of the single particle of Eq. 3 with v = v_b = omega r:
  tau / p_n = (mu_g v_b^2 / r cos(a) - g sin(a)) / (g cos(a) + mu_g v_b^2 / r sin(a)),
  capped to [-mu_p, mu_p]. At the lifting limit (v_b = v_k) the ratio is
  exactly mu_p (that is Eq. 3), so tau is continuous across the critical
  radius. It is negative (along -t, in the flight's direction of motion) at
  low speed, where the flight holds the bulk against sliding down the slope.
  At rest on a slope steeper than beta the cap applies (the bulk would slip
  back; a stopped screw is not a wear state).
- empty (k = 0): no bulk, p = tau = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .bulk_balance import balanced_bulk, critical_omega_rad_per_s, janssen_ratio, push_pole_breaks, stuck_columns
from .fill import clip_radii, fill_height
from .fluctuation import fluctuation_speed, mean_friction_fraction, mean_slip_speed
from .kinematics import helix_angle, limit_speed, sliding_speed
from .params import Bulk, FlightGeometry, G, InputError, Kinematics, OperatingPoint, rad_per_s_to_rpm
from .quadrature import radial_nodes
from .roots import bracketed_root

SLIDING, STATIC, EMPTY = "sliding", "static", "empty"


@dataclass(frozen=True, eq=False)
class BulkMotion:
    """How the bulk moves at each radius (arrays over r_m)."""

    r_m: np.ndarray
    fill_height_m: np.ndarray
    helix_angle_rad: np.ndarray
    bulk_speed_m_per_s: np.ndarray  # circumferential, same sense as the flight
    sliding_speed_m_per_s: np.ndarray  # relative to the flight, along the helix tangent
    regime: np.ndarray  # "sliding" | "static" | "empty"
    surface_omega_rad_per_s: float  # angular speed that shapes the free surface (Eq. 11)
    ring_omega_rad_per_s: float  # bulk angular speed of the "ring" model (nan for "particle")
    fluctuation_speed_m_per_s: float  # sigma of wear.fluctuation (0 without fluctuations)
    archard_speed_m_per_s: np.ndarray  # mean instantaneous slip speed: what Archard's law integrates
    pressure_model: str = "eq9"  # Kinematics.pressure
    support_factor: float = 1.0  # "balance": each column's flight support / its weight (wear.bulk_balance)
    static_friction: float = math.nan  # "balance", co-rotating: the common static friction ratio s


@dataclass(frozen=True, eq=False)
class Traction:
    """Traction on the carrying face, arrays over r (see the module docstring)."""

    pressure_pa: np.ndarray
    shear_pa: np.ndarray
    sliding_speed_m_per_s: np.ndarray
    regime: np.ndarray
    fill_height_m: np.ndarray
    helix_angle_rad: np.ndarray
    bulk_speed_m_per_s: np.ndarray
    archard_speed_m_per_s: np.ndarray  # = sliding speed without fluctuations (wear.fluctuation)


def _check_r(r, flight: FlightGeometry) -> np.ndarray:
    r = np.atleast_1d(np.asarray(r, dtype=float))
    lo, hi = flight.inner_radius_m, flight.outer_radius_m
    tol = 1e-12 * hi
    if not np.all(np.isfinite(r)) or r.min() < lo - tol or r.max() > hi + tol:
        raise InputError(f"r_m = [{r.min():g}, {r.max():g}]: allowed within [{lo:g}, {hi:g}] (the flight)")
    return np.clip(r, lo, hi)


# ---------------------------------------------------------------- ring model
def _ring_lift_omega(
    flight: FlightGeometry, bulk: Bulk, fill: float, surface_omega: float, kin: Kinematics, g: float = G
) -> float:
    """Bulk angular speed at which shell drag balances the lifting demand of the whole bulk.

    Torque balance per radian of the bulk in one pitch (rigid bulk rotation Omega):
    drag = mu_g * N_wall * r_a, where the wall force of a rotating continuum is
    N_wall = rho Omega^2 r_a int r k dr (fluid-like centrifugal wall pressure
    rho Omega^2 (r_a^2 - r_0(z)^2) / 2 integrated over the wall height);
    demand = int rho k r dr * g tan(alpha + beta) * r (Eq. 3's circumferential
    force per unit mass at the lifting limit, at its lever arm). Columns with
    alpha + beta >= 90 deg cannot be lifted and carry no demand.
    With ``shell_pressure = "janssen"`` the wall also carries the lateral
    pressure of the bulk's weight, K0 rho g (k_a - z), i.e. K0 rho g k_a^2 / 2
    per unit wall length (k_a: fill height at the shell), whose drag helps to
    hold the bulk back; if that alone exceeds the demand, Omega = 0.
    """
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    x, w = radial_nodes(ri, ra, clip_radii(flight, fill, surface_omega, g) + push_pole_breaks(flight, bulk, kin))
    k = fill_height(x, flight, fill, surface_omega, g)
    ab = helix_angle(x, flight, kin) + bulk.friction_angle_rad
    ok = ab < 0.5 * math.pi - 1e-12
    t = np.where(ok, np.tan(np.where(ok, ab, 0.0)), 0.0)
    demand = g * np.sum(w * k * x * x * t) / (bulk.shell_friction * ra * ra)
    if kin.shell_pressure == "janssen":
        ka = float(fill_height(np.array([ra]), flight, fill, surface_omega, g)[0])
        demand -= janssen_ratio(bulk) * g * ka * ka / 2.0
    return math.sqrt(max(demand, 0.0) / np.sum(w * k * x))


def _ring_residual(
    om: float, w: float, fill: float, flight: FlightGeometry, bulk: Bulk, kin: Kinematics, g: float = G
) -> float:
    """Shell drag minus lifting demand (torque per radian / rho) at bulk speed ``om``, with fluctuations.

    As :func:`_ring_lift_omega`, but the flight's friction on a column is the
    MEAN Coulomb friction of the fluctuating slip, mu_p * E[cos] (``wear.fluctuation``),
    so the circumferential push per unit mass is g (sin a + mu cos a) / (cos a - mu sin a)
    (Eq. 3's balance with mu in place of mu_p; mu = mu_p gives g tan(a + b)).
    Columns with alpha + beta >= 90 deg cannot be lifted (static friction) and carry no demand.
    """
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    surface = om if kin.free_surface == "bulk" else w
    x, wq = radial_nodes(ri, ra, clip_radii(flight, fill, surface, g) + push_pole_breaks(flight, bulk, kin))
    k = fill_height(x, flight, fill, surface, g)
    a = helix_angle(x, flight, kin)
    stuck = a + bulk.friction_angle_rad >= 0.5 * math.pi - 1e-12
    u = (w - om) * x / np.cos(a)
    mu = bulk.flight_friction * mean_friction_fraction(u, fluctuation_speed(flight, bulk, w))
    push = np.where(stuck, 0.0, (np.sin(a) + mu * np.cos(a)) / (np.cos(a) - mu * np.sin(a)))
    demand = g * float(np.sum(wq * k * x * x * push))
    wall = om * om * float(np.sum(wq * k * x))
    if kin.shell_pressure == "janssen":
        ka = float(fill_height(np.array([ra]), flight, fill, surface, g)[0])
        wall += janssen_ratio(bulk) * g * ka * ka / 2.0
    return bulk.shell_friction * ra * ra * wall - demand


def _ring_fluctuating(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics, g: float = G
) -> tuple[float, float, bool]:
    """:func:`ring_bulk_omega` with fluctuating friction: the root of :func:`_ring_residual` in [0, omega]."""
    w = op.omega_rad_per_s
    f = lambda om: _ring_residual(om, w, op.fill, flight, bulk, kin, g)  # noqa: E731
    surf = (lambda om: om) if kin.free_surface == "bulk" else (lambda om: w)  # noqa: E731
    if f(w) <= 0.0:  # the mean flow co-rotates (no mean slip; the fluctuations still slide)
        return w, w, False
    if f(0.0) >= 0.0:
        return surf(0.0), 0.0, True
    om = bracketed_root(f, 0.0, w, xtol=1e-13 * w)  # f(0) < 0 < f(w) here
    return surf(om), om, True


def ring_bulk_omega(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics, g: float = G
) -> tuple[float, float, bool]:
    """(surface omega, bulk omega, lifting?) of the ring model at one operating point.

    A pure function of frozen values, so it is remembered (the last 64 operating points): a
    life asks for the same root several times."""
    try:
        return _ring_bulk_omega_cached(flight, bulk, op, kin, g)
    except TypeError:  # an unhashable argument (not one of wear.params' frozen dataclasses)
        return _ring_bulk_omega(flight, bulk, op, kin, g)


@lru_cache(maxsize=64)
def _ring_bulk_omega_cached(flight, bulk, op, kin, g):
    return _ring_bulk_omega(flight, bulk, op, kin, g)


def _ring_bulk_omega(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics, g: float = G
) -> tuple[float, float, bool]:
    w = op.omega_rad_per_s
    if w == 0.0:
        return 0.0, 0.0, False
    if kin.pressure == "balance":
        b = balanced_bulk(flight, bulk, op, kin, g)
        return b.surface_omega_rad_per_s, b.omega_rad_per_s, b.lifting
    if kin.fluctuation == "shear":
        return _ring_fluctuating(flight, bulk, op, kin, g)
    lift_corot = _ring_lift_omega(flight, bulk, op.fill, w, kin, g)
    if lift_corot >= w:  # co-rotating is self-consistent: no lifting, no sliding
        return w, w, False
    if kin.free_surface == "screw":
        return w, lift_corot, True
    f = lambda om: om - _ring_lift_omega(flight, bulk, op.fill, om, kin, g)  # noqa: E731
    if f(0.0) >= 0.0:
        return 0.0, 0.0, True
    from scipy.optimize import brentq  # deferred: scipy.optimize costs ~0.15 s of every start

    om = brentq(f, 0.0, w, xtol=1e-14, rtol=1e-13)
    return om, om, True


def ring_critical_rpm(flight: FlightGeometry, bulk: Bulk, fill: float, kin: Kinematics, g: float = G) -> float:
    """Screw speed (rpm) at which the ring model's mean flow starts to lift (and slide).

    With fluctuations the wear rate has no threshold there; the mean lift does.
    """
    if kin.pressure == "balance":
        return rad_per_s_to_rpm(critical_omega_rad_per_s(flight, bulk, fill, kin, g))
    if kin.fluctuation == "shear":
        f = lambda om: _ring_residual(om, om, fill, flight, bulk, kin, g)  # noqa: E731
    else:
        f = lambda om: om - _ring_lift_omega(flight, bulk, fill, om, kin, g)  # noqa: E731
    if f(1e-9) >= 0:
        return 0.0
    hi = 1.0
    while f(hi) < 0:
        hi *= 2.0
        if hi > 1e5:  # pragma: no cover
            return math.inf
    from scipy.optimize import brentq  # deferred: scipy.optimize costs ~0.15 s of every start

    return rad_per_s_to_rpm(brentq(f, 1e-9, hi, xtol=1e-12))


# ---------------------------------------------------------------- bulk motion
def bulk_motion(
    r_m,
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint,
    kin: Kinematics = Kinematics(),
    g: float = G,
    ring_solution=None,
) -> BulkMotion:
    """Fill height, bulk speed, sliding speed and regime at each radius.

    ``ring_solution``: a precomputed :func:`ring_bulk_omega` result (saves the
    root solve when the same operating point is evaluated many times).
    """
    r = _check_r(r_m, flight)
    w = op.omega_rad_per_s
    alpha = helix_angle(r, flight, kin)
    balance = balanced_bulk(flight, bulk, op, kin, g) if kin.pressure == "balance" else None
    if kin.bulk_rotation == "particle":
        surface = w
        ring = math.nan
        vk = limit_speed(r, alpha, bulk, g)
        vb = np.minimum(w * r, vk)
    else:
        surface, ring, lifting = ring_solution or ring_bulk_omega(flight, bulk, op, kin, g)
        vb = (ring if lifting else w) * r
        # columns that cannot be lifted (alpha + beta >= 90 deg) co-rotate
        stuck = alpha + bulk.friction_angle_rad >= 0.5 * math.pi - 1e-12
        vb = np.where(stuck, w * r, vb)
    k = fill_height(r, flight, op.fill, surface, g)
    vs = sliding_speed(r, w, vb, alpha)
    empty = k <= 0.0
    vs = np.where(empty, 0.0, vs)
    regime = np.where(empty, EMPTY, np.where(vs > 0.0, SLIDING, STATIC))
    sigma = fluctuation_speed(flight, bulk, w) if kin.fluctuation == "shear" else 0.0
    archard = np.where(empty, 0.0, mean_slip_speed(vs, sigma)) if sigma > 0.0 else vs
    motion = BulkMotion(
        r_m=r,
        fill_height_m=k,
        helix_angle_rad=alpha,
        bulk_speed_m_per_s=vb,
        sliding_speed_m_per_s=vs,
        regime=regime,
        surface_omega_rad_per_s=surface,
        ring_omega_rad_per_s=ring,
        fluctuation_speed_m_per_s=sigma,
        archard_speed_m_per_s=archard,
    )
    if balance is None:
        return motion
    return replace(
        motion, pressure_model="balance", support_factor=balance.support_factor, static_friction=balance.static_friction
    )


def _balanced_traction(m: BulkMotion, bulk: Bulk, g: float) -> tuple[np.ndarray, np.ndarray]:
    """(p, tau) of the balanced bulk (``wear.bulk_balance``): p = F rho g k / (1 - mu tan a), tau = mu p."""
    ta, k = np.tan(m.helix_angle_rad), m.fill_height_m
    stuck = stuck_columns(ta, bulk)
    if math.isnan(m.static_friction):  # lifting: the flight's (mean) kinetic friction
        mu = np.full_like(ta, bulk.flight_friction)
        if m.fluctuation_speed_m_per_s > 0.0:
            mu = mu * mean_friction_fraction(m.sliding_speed_m_per_s, m.fluctuation_speed_m_per_s)
        factor = m.support_factor
    else:  # the mean flow co-rotates: the common static friction ratio s
        mu, factor = np.full_like(ta, m.static_friction), 1.0
    mu = np.where(stuck | (m.regime == EMPTY), 0.0, mu)
    p = factor * bulk.density_kg_per_m3 * g * k / (1.0 - mu * ta)
    return p, mu * p


def traction_from_motion(m: BulkMotion, bulk: Bulk, g: float = G) -> Traction:
    """Pressure and shear on the carrying face for a given bulk motion."""
    a, k, vb = m.helix_angle_rad, m.fill_height_m, m.bulk_speed_m_per_s
    if m.pressure_model == "balance":
        p, tau = _balanced_traction(m, bulk, g)
    else:
        p, tau = _eq9_traction(m, bulk, g)
    return Traction(
        pressure_pa=p,
        shear_pa=tau,
        sliding_speed_m_per_s=m.sliding_speed_m_per_s,
        regime=m.regime,
        fill_height_m=k,
        helix_angle_rad=a,
        bulk_speed_m_per_s=vb,
        archard_speed_m_per_s=m.archard_speed_m_per_s,
    )


def _eq9_traction(m: BulkMotion, bulk: Bulk, g: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 9's pressure and the shear of the sliding or sticking bulk (the paper's model)."""
    r, a, k, vb = m.r_m, m.helix_angle_rad, m.fill_height_m, m.bulk_speed_m_per_s
    ca, sa = np.cos(a), np.sin(a)
    cent = vb * vb / r  # centripetal acceleration of the bulk, m/s^2
    p = bulk.density_kg_per_m3 * k * (g * ca + bulk.internal_friction * cent * sa)
    mu_p = bulk.flight_friction
    ratio = (bulk.shell_friction * cent * ca - g * sa) / (g * ca + bulk.shell_friction * cent * sa)
    ratio = np.clip(ratio, -mu_p, mu_p)
    if m.fluctuation_speed_m_per_s > 0.0:  # mean friction of the fluctuating slip (wear.fluctuation)
        mu_p = mu_p * mean_friction_fraction(m.sliding_speed_m_per_s, m.fluctuation_speed_m_per_s)
    tau = np.where(m.regime == SLIDING, mu_p * p, ratio * p)
    tau = np.where(m.regime == EMPTY, 0.0, tau)
    return p, tau


def carrying_face_traction(
    r_m,
    flight: FlightGeometry,
    bulk: Bulk,
    op: OperatingPoint,
    kin: Kinematics = Kinematics(),
    g: float = G,
    ring_solution=None,
) -> Traction:
    """Traction of the bulk on the carrying face at radii ``r_m`` (arrays over r).

    ``pressure_pa`` acts along the face normal, into the flight; ``shear_pa``
    is the friction on the flight along the helix tangent, positive opposite
    to the flight's motion. See the module docstring for the static regime.
    """
    return traction_from_motion(bulk_motion(r_m, flight, bulk, op, kin, g, ring_solution), bulk, g)


def traction_function(
    flight: FlightGeometry, bulk: Bulk, op: OperatingPoint, kin: Kinematics = Kinematics(), g: float = G
):
    """``r -> (pressure_pa, shear_pa)``: the FEM load, the very same formula.

    Radii are clipped to [r_i, r_a] (a mesh node may sit a rounding error
    outside); the ring model's bulk speed is solved once, not per call.
    """
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    ring = ring_bulk_omega(flight, bulk, op, kin, g) if kin.bulk_rotation == "ring" else None

    def load(r):
        r = np.asarray(r, dtype=float)
        shape = r.shape
        t = carrying_face_traction(np.clip(r.ravel(), ri, ra), flight, bulk, op, kin, g, ring)
        return t.pressure_pa.reshape(shape), t.shear_pa.reshape(shape)

    return load
