"""A converging stress measure at the shaft weld: the linearised through-thickness stress.

The stress at the clamped inner corner is singular (it grew from 2.8 to 5.1 MPa with
refinement in stack-notes), so the failure stress at the weld is the linearised
membrane plus bending stress of the section the weld carries, as in the stress
classification of pressure-vessel codes. The section is the flight's shaft face r = r_i:
an axial line of length t (the axial thickness) at each angle. Its resultants per unit
weld length come from element nodal forces (K_e u_e - f_e at the shaft DOFs: the
consistent reactions, which sum to the global reaction exactly and converge at the rate
of the energy), in the radial direction e_r, which lies in the flight surface and is
normal to the weld line:

    N = -sum F_r / L,  M = -sum F_r (zeta - zeta_mid) / L,
    sigma_m = N / t,   sigma_b = 6 M / t^2,
    weld stress = max(|sigma_m + sigma_b|, |sigma_m - sigma_b|),

with zeta the axial height above the underside helicoid and L the weld length of the
station (its shaft-face area over t). On a flat closed annulus sigma_b is Kirchhoff's
root stress 6 M_r(b) / t^2. A periodic model is helically uniform and uses the whole weld
as one station; open ends use stations about t long and report the largest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WeldStress:
    stress_pa: float
    membrane_pa: float
    bending_pa: float
    station_stress_pa: np.ndarray  # per station
    station_angle_rad: np.ndarray  # station centres (unwrapped, from the start face)


def linearised(
    forces: np.ndarray,
    points: np.ndarray,
    zeta: np.ndarray,
    station: np.ndarray,
    area: np.ndarray,
    station_angle: np.ndarray,
) -> WeldStress:
    """Linearised stress from nodal forces (k, 3) at shaft DOF points (3, k) of station ``station``.

    ``area`` is the shaft-face area of each station, ``zeta`` the axial height of each
    point above the underside; the section of a station spans its lowest to highest DOF.
    """
    n_st = area.size
    e_r = points[:2] / np.hypot(points[0], points[1])
    f_r = forces[:, 0] * e_r[0] + forces[:, 1] * e_r[1]
    lo = np.full(n_st, np.inf)
    hi = np.full(n_st, -np.inf)
    np.minimum.at(lo, station, zeta)
    np.maximum.at(hi, station, zeta)
    t = hi - lo
    zmid = 0.5 * (lo + hi)
    length = area / t
    n = -np.bincount(station, weights=f_r, minlength=n_st) / length
    m = -np.bincount(station, weights=f_r * (zeta - zmid[station]), minlength=n_st) / length
    sm, sb = n / t, 6.0 * m / t**2
    st = np.maximum(np.abs(sm + sb), np.abs(sm - sb))
    i = int(np.argmax(st))
    return WeldStress(float(st[i]), float(sm[i]), float(sb[i]), st, station_angle)
