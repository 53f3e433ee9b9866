"""Granular velocity fluctuations at the carrying face (``Kinematics.fluctuation = "shear"``).

NOT in the paper. Why: the paper's Eq. 3 and every rigid-body Coulomb
reading of it (the particle limit, the ring of Gabler 1981) let the bulk slip
on the flight only above a lifting threshold, so the wear rate has a hard
zero below a critical speed; the paper's own EDEM column has wear at every
speed (Table 7, 120 rpm). A sheared granular bulk is not a rigid body: its
grains move with random velocities about the mean flow (the granular
temperature), and Archard's sliding distance (Eqs. 1-2, 7) is the integral
of the INSTANTANEOUS slip speed of the grains on the face, not of the mean.

Model. The in-plane slip velocity of a grain on the face is the mean slip
u (Eq. 6 corrected, along the helix tangent) plus an isotropic Gaussian
fluctuation with standard deviation ``sigma`` per in-plane component.

- Sliding speed seen by Archard's law: the mean of |u e_t + delta|, the mean
  of a Rice distribution,
  E|v| = sigma sqrt(pi/2) L_1/2(-u^2 / 2 sigma^2)
       = sigma sqrt(pi/2) [(1 + 2y) I0e(y) + 2y I1e(y)],  y = u^2 / (4 sigma^2)
  (I0e, I1e: exponentially scaled Bessel functions). It is |u| for
  sigma = 0, u (1 + sigma^2 / 2u^2 + ...) for u >> sigma, and
  sigma sqrt(pi/2) > 0 at u = 0: grains slide below the lifting limit.
- Mean friction on the face: Coulomb friction acts along the instantaneous
  slip, so its mean along t is mu_p p E[(u + delta_t) / |v|], with
  E[cos] = sqrt(pi y / 2) [I0e(y) + I1e(y)] (0 at u = 0, 1 - sigma^2 / 2u^2 for
  u >> sigma). The ring model's torque balance uses this mean friction.

Closure for sigma (assumption, prefactor 1, order of magnitude): the
fluctuation speed of a dense sheared granular flow is of the order of the
shear rate times the grain diameter, delta_v ~ gamma_dot d (GDR MiDi 2004,
Eur. Phys. J. E 14:341; Losert et al. 2000, Phys. Rev. Lett. 85:1428:
"local RMS velocity fluctuations scale with the local velocity gradient").
The channel between shaft and casing (r_a - r_i = 80 mm = 5 D_p for the
LX-200) is no wider than a granular shear band (five to ten grain
diameters, Fenistein and van Hecke 2003, Nature 425:256), so the velocity
jump between the flight's edge (omega r_a) and the stationary casing is
sheared across the whole channel: gamma_dot = omega r_a / (r_a - r_i) and

    sigma = D_p omega r_a / (r_a - r_i)         [m/s]

D_p is the paper's particle diameter (Table 4, 16 mm); nothing is taken
from Table 7. docs/wear-model.md records the other closures tried.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .params import Bulk, FlightGeometry

#: Beyond this y = u^2 / (4 sigma^2) the two-term asymptotic forms are used (relative error < 1e-9).
_Y_ASYMPTOTIC = 1e6
#: Below this y the scaled Bessel functions are summed from their power series, above it
#: from their large-argument expansion (both to round-off there; tests/test_wear_fluctuation.py).
_Y_SERIES = 25.0
#: Terms of each: the series' terms beyond 45 are below 1e-26 of the sum for y <= 25; the
#: expansion's 25th term is below 1e-17 of the first for y >= 25 (it diverges only past k ~ 2y).
_SERIES_TERMS, _EXPANSION_TERMS = 45, 25


def ive(n: int, y) -> np.ndarray:
    """exp(-y) I_n(y) for n = 0 or 1 and y >= 0: the exponentially scaled modified Bessel function.

    Written here instead of importing ``scipy.special.ive``: scipy.special's import was the
    largest of a default ``flightlife life`` outside the floor ``numpy, scipy.sparse, skfem``
    (docs/benchmarks.md, "Measurements behind the code"). Equal to scipy's to 5e-14 relative
    from y = 1e-200 to 1e6 (tested; about 1e-15 except at tiny y, where y/2 here is the exact
    limit), at about scipy's cost per call.

    - y <= 25: I_n(y) = sum_k (y/2)^(2k+n) / (k! (k+n)!) (Abramowitz and Stegun 9.6.10),
      all terms positive, so no cancellation; times exp(-y).
    - y > 25: exp(-y) I_n(y) ~ (2 pi y)^(-1/2) sum_k a_k, a_0 = 1,
      a_k = -a_(k-1) (4 n^2 - (2k - 1)^2) / (8 k y) (A and S 9.7.1).
    """
    y = np.asarray(y, dtype=float)
    out = np.empty(y.shape)
    low = y <= _Y_SERIES
    x = y[low]
    out[low] = (1.0 + _sum_of_products(0.25 * x * x, "series", n, _SERIES_TERMS)) * (0.5 * x) ** n * np.exp(-x)
    x = y[~low]
    out[~low] = (1.0 + _sum_of_products(1.0 / x, "expansion", n, _EXPANSION_TERMS)) / np.sqrt(2.0 * np.pi * x)
    return out


def _series_ratio(n: int):
    return lambda k: 1.0 / (k * (k + n))


def _expansion_ratio(n: int):
    return lambda k: -(4.0 * n * n - (2.0 * k - 1.0) ** 2) / (8.0 * k)


@lru_cache(maxsize=8)
def _ratios(kind: str, n: int, terms: int) -> np.ndarray:
    """The ratios c(k), k = 1 .. terms, as a (terms, 1) column: the same for every call (issue 24)."""
    c = _series_ratio(n) if kind == "series" else _expansion_ratio(n)
    out = c(np.arange(1, terms + 1, dtype=float)[:, None])
    out.setflags(write=False)
    return out


def _sum_of_products(z: np.ndarray, kind: str, n: int, terms: int) -> np.ndarray:
    """sum_(k=1..terms) prod_(j=1..k) c(j) z: the series' terms from their ratios c(j) z (``kind``
    "series" or "expansion" of I_n).

    Short arrays (the wear model's 81 radii) take the terms in one (terms, n) product along
    k, a few array operations whatever the number of terms (the ratios computed once per
    series, :func:`_ratios`); long ones (FEM loads at every quadrature point) a running term,
    which keeps the memory to a few arrays."""
    if z.size <= 4096:
        return np.cumprod(_ratios(kind, n, terms) * z, axis=0).sum(axis=0)
    c = _series_ratio(n) if kind == "series" else _expansion_ratio(n)
    term = np.ones_like(z)
    total = np.zeros_like(z)
    for j in range(1, terms + 1):
        term = term * (c(float(j)) * z)
        total += term
    return total


def fluctuation_speed(flight: FlightGeometry, bulk: Bulk, omega_rad_per_s: float) -> float:
    """sigma = D_p omega r_a / (r_a - r_i), m/s per in-plane component (module docstring)."""
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    return bulk.particle_diameter_m * abs(omega_rad_per_s) * ra / (ra - ri)


def _y(u, sigma):
    u = np.abs(np.asarray(u, dtype=float))
    s = np.broadcast_to(np.asarray(sigma, dtype=float), u.shape)
    pos = s > 0.0
    y = np.where(pos, (u / np.where(pos, 2.0 * s, 1.0)) ** 2, np.inf)
    return u, s, y


def mean_slip_speed(u_m_per_s, sigma_m_per_s) -> np.ndarray:
    """E|u e_t + delta|, delta ~ N(0, sigma^2 I_2): the mean speed of the Rice distribution (m/s)."""
    u, s, y = _y(u_m_per_s, sigma_m_per_s)
    small = y <= _Y_ASYMPTOTIC
    ys = np.where(small, y, 0.0)
    exact = s * np.sqrt(np.pi / 2.0) * ((1.0 + 2.0 * ys) * ive(0, ys) + 2.0 * ys * ive(1, ys))
    safe_u = np.where(u > 0.0, u, 1.0)
    asym = u + s * s / (2.0 * safe_u)
    return np.where(small, exact, np.where(np.isfinite(y), asym, u))


def mean_friction_fraction(u_m_per_s, sigma_m_per_s) -> np.ndarray:
    """E[(u + delta_t) / |v|] in [0, 1] for u >= 0: the mean Coulomb friction as a fraction of mu_p p."""
    u, s, y = _y(u_m_per_s, sigma_m_per_s)
    small = y <= _Y_ASYMPTOTIC
    ys = np.where(small, y, 0.0)
    exact = np.sqrt(0.5 * np.pi * ys) * (ive(0, ys) + ive(1, ys))
    asym = 1.0 - 1.0 / (8.0 * np.where(small, 1.0, y))
    out = np.where(small, exact, np.where(np.isfinite(y), asym, np.where(u > 0.0, 1.0, 0.0)))
    return np.sign(np.asarray(u_m_per_s, dtype=float)) * out
