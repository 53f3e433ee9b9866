"""Flight geometry, thickness profiles and the analytic measures of a helicoid flight.

Frame (docs/architecture.md): the screw axis is +z. The underside of a
right-handed flight is the helicoid z = c theta with c = H / (2 pi); a
left-handed flight has z = -c theta. The thickness t(r) is read in the
geometry's ``thickness_basis``: ``"normal"`` (default) is the sheet thickness,
the distance from the carrying face to the underside along the face normal, as
a gauge reads it; ``"axial"`` is the axial height of the carrying face above
the underside, z = underside + t(r). :func:`axial_height_m` turns a normal
height into the axial one (docs/mesh.md, "Thickness normal to the face").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import bad

#: How a thickness is read: along the face normal (the sheet, as a gauge reads it) or axially.
THICKNESS_BASES = ("normal", "axial")


@dataclass(frozen=True)
class FlightGeometry:
    """The flight's helicoid between the shaft radius and the outer radius."""

    inner_radius_m: float
    outer_radius_m: float
    pitch_m: float
    handedness: str = "right"
    thickness_basis: str = "normal"

    def __post_init__(self) -> None:
        ri, ra, h = self.inner_radius_m, self.outer_radius_m, self.pitch_m
        if not (math.isfinite(ri) and ri > 0):
            raise bad("inner_radius_m", ri, "(0, outer_radius_m)")
        if not (math.isfinite(ra) and ra > ri):
            raise bad("outer_radius_m", ra, f"({ri:g}, inf)", "must exceed inner_radius_m")
        if not (math.isfinite(h) and h >= 0):
            raise bad("pitch_m", h, "[0, inf)", "0 is the flat annulus")
        if self.handedness not in ("right", "left"):
            raise bad("handedness", self.handedness, "one of 'right', 'left'")
        if self.thickness_basis not in THICKNESS_BASES:
            raise bad("thickness_basis", self.thickness_basis, "one of 'normal', 'axial'")

    @property
    def sign(self) -> int:
        """+1 for a right-handed flight, -1 for a left-handed one."""
        return 1 if self.handedness == "right" else -1

    @property
    def lead_per_rad_m(self) -> float:
        """c = H / (2 pi): axial rise of the helicoid per radian."""
        return self.pitch_m / (2.0 * math.pi)

    def axial_heights_m(self, r_m, height_m) -> np.ndarray:
        """Axial height above the underside of points at cylindrical radius ``r_m`` whose height
        in this geometry's thickness basis is ``height_m`` (identity for the axial basis)."""
        if self.thickness_basis == "axial":
            return np.asarray(height_m, dtype=float) + 0.0 * np.asarray(r_m, dtype=float)
        return axial_height_m(r_m, height_m, self.pitch_m)


@dataclass(frozen=True, eq=False)
class ThicknessProfile:
    """Axial thickness t(r) in m, given as samples, linearly interpolated.

    One sample means a constant thickness. Two or more samples must have
    strictly increasing radii and cover the meshed radial range; thickness
    values may be anything non-negative (a worn flight).
    """

    radius_m: np.ndarray
    thickness_m: np.ndarray

    def __post_init__(self) -> None:
        r = np.atleast_1d(np.asarray(self.radius_m, dtype=float))
        t = np.atleast_1d(np.asarray(self.thickness_m, dtype=float))
        if r.ndim != 1 or r.shape != t.shape or r.size == 0:
            raise bad("radius_m", r.shape, "a 1-D array of the same length as thickness_m")
        if not np.all(np.isfinite(r)) or not np.all(np.isfinite(t)):
            raise bad("thickness_m", "non-finite sample", "finite numbers")
        if np.any(t < 0):
            raise bad("thickness_m", float(t.min()), "[0, inf)", "thickness samples must be non-negative")
        if r.size > 1 and np.any(np.diff(r) <= 0):
            raise bad("radius_m", "not increasing", "strictly increasing sample radii")
        r.setflags(write=False)
        t.setflags(write=False)
        object.__setattr__(self, "radius_m", r)
        object.__setattr__(self, "thickness_m", t)

    @classmethod
    def constant(cls, thickness_m: float) -> ThicknessProfile:
        """A new flight: the same thickness at every radius."""
        if not (math.isfinite(thickness_m) and thickness_m > 0):
            raise bad("thickness_m", thickness_m, "(0, inf)")
        return cls(radius_m=np.array([0.0]), thickness_m=np.array([float(thickness_m)]))

    @classmethod
    def linear(cls, r0_m: float, t0_m: float, r1_m: float, t1_m: float) -> ThicknessProfile:
        """A linear taper from t0 at r0 to t1 at r1."""
        return cls(radius_m=np.array([r0_m, r1_m]), thickness_m=np.array([t0_m, t1_m]))

    @property
    def is_constant(self) -> bool:
        return self.radius_m.size == 1

    def __call__(self, r_m) -> np.ndarray:
        """t(r) in m (linear interpolation between samples)."""
        r = np.asarray(r_m, dtype=float)
        if self.is_constant:
            return np.full(r.shape, self.thickness_m[0])
        return np.interp(r, self.radius_m, self.thickness_m)

    def covers(self, r_in_m: float, r_out_m: float, tol_m: float = 1e-12) -> bool:
        """True if the samples span [r_in, r_out]."""
        return self.is_constant or (self.radius_m[0] <= r_in_m + tol_m and self.radius_m[-1] >= r_out_m - tol_m)

    def first_below(self, floor_m: float, r_in_m: float, r_out_m: float) -> float:
        """Smallest r in [r_in, r_out] where t(r) = floor and t < floor just beyond; r_out if none.

        Exact for the linear interpolant: the crossing is found on the segment
        where t first drops below the floor.
        """
        if self.is_constant:
            return r_in_m if self.thickness_m[0] < floor_m else r_out_m
        inside = (self.radius_m > r_in_m) & (self.radius_m < r_out_m)
        r = np.concatenate(([r_in_m], self.radius_m[inside], [r_out_m]))
        t = self(r)
        below = np.nonzero(t < floor_m)[0]
        if below.size == 0:
            return r_out_m
        k = int(below[0])
        if k == 0:
            return r_in_m
        r0, r1, t0, t1 = r[k - 1], r[k], t[k - 1], t[k]
        return float(r0 + (t0 - floor_m) / (t0 - t1) * (r1 - r0))


def helicoid_form_profile(
    r_in_m: float, root_thickness_m: float, r_out_m: float, edge_thickness_m: float
) -> ThicknessProfile:
    """The thickness of a continuous cold-rolled (helicoid) flight: linear in radius from the root
    to the edge.

    The law: the strip is rolled between two conical rolls whose gap is linear along their
    axis, so the section it leaves is a wedge, thickest at the inner edge (docs/mesh.md,
    "Manufactured forms", for the catalogue pair it is checked against).
    """
    if not (math.isfinite(edge_thickness_m) and 0 < edge_thickness_m <= root_thickness_m):
        raise bad("edge_thickness_m", edge_thickness_m, f"(0, {root_thickness_m:g}] (thickest at the root)")
    return ThicknessProfile.linear(r_in_m, root_thickness_m, r_out_m, edge_thickness_m)


# ---- analytic measures ---------------------------------------------------------------


def face_normal_z(r_m, pitch_m: float) -> np.ndarray:
    """z component of the unit normal of the helicoid z = +-c theta: r / sqrt(r^2 + c^2)."""
    r = np.asarray(r_m, dtype=float)
    c = pitch_m / (2.0 * math.pi)
    return r / np.sqrt(r * r + c * c)


def footpoint_radius_m(r_m, normal_height_m, pitch_m: float) -> np.ndarray:
    """Radius rho of the underside point whose normal passes through a point at cylindrical
    radius r and distance h from the underside (closed form).

    The underside X(rho, theta) = (rho cos theta, rho sin theta, c theta) has the unit normal
    n = (rho e_z - c e_theta) / sqrt(rho^2 + c^2), with no radial component, so the point
    X + h n lies at radius r with r^2 = rho^2 + c^2 h^2 / (rho^2 + c^2): a quadratic in
    u = rho^2, u^2 + (c^2 - r^2) u - c^2 (r^2 - h^2) = 0, whose positive root is taken in the
    form without cancellation. Needs h < r.
    """
    r = np.asarray(r_m, dtype=float)
    h = np.asarray(normal_height_m, dtype=float)
    c2 = (pitch_m / (2.0 * math.pi)) ** 2
    b = c2 - r * r
    q = c2 * (r * r - h * h)  # = -(product of the roots) >= 0
    disc = np.sqrt(b * b + 4.0 * q)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(b > 0.0, 2.0 * q / (b + disc), 0.5 * (disc - b))
    return np.sqrt(u)


def axial_height_m(r_m, normal_height_m, pitch_m: float) -> np.ndarray:
    """Axial height above the underside, at cylindrical radius r and the same polar angle, of
    the point at distance h from the underside along its normal (the normal-offset helicoid).

    With the footpoint rho (:func:`footpoint_radius_m`), rho~ = sqrt(rho^2 + c^2) and the
    polar angle of X + h n behind the footpoint's by delta = atan(c h / (rho~ rho)), the
    height is a = c delta + h rho / rho~ (exact; a = h / n_z(rho) + O(h^2) to first order, and
    a = h for pitch 0). Vectorised; needs h < r.
    """
    r = np.asarray(r_m, dtype=float)
    h = np.asarray(normal_height_m, dtype=float)
    c = pitch_m / (2.0 * math.pi)
    if c == 0.0:
        return h + 0.0 * r
    rho = footpoint_radius_m(r, h, pitch_m)
    rt = np.sqrt(rho * rho + c * c)
    return c * np.arctan2(c * h, rt * rho) + h * rho / rt


def axial_from_normal_depth(depth_normal_m, r_m, pitch_m: float) -> np.ndarray:
    """Axial thickness loss for a wear depth measured along the carrying face's normal
    (the ``"axial"`` thickness basis; a normal basis needs no conversion).

    For a helicoidal face z = c theta + t with t'(r) = 0 an offset by w along
    the normal is again helicoidal, lowered axially by w / n_z (exact; to first
    order in t' otherwise).
    """
    return np.asarray(depth_normal_m, dtype=float) / face_normal_z(r_m, pitch_m)


def _helicoid_primitive(r: float, c: float) -> float:
    s = math.sqrt(r * r + c * c)
    if c == 0.0:
        return 0.5 * r * r
    return 0.5 * (r * s + c * c * math.log(r + s))


def helicoid_area_m2(r_in_m: float, r_out_m: float, pitch_m: float, extent_rad: float) -> float:
    """Area of the helicoid z = c theta: extent * int_{r_in}^{r_out} sqrt(r^2 + c^2) dr."""
    c = pitch_m / (2.0 * math.pi)
    return extent_rad * (_helicoid_primitive(r_out_m, c) - _helicoid_primitive(r_in_m, c))


def cylinder_face_area_m2(r_m: float, thickness_m: float, extent_rad: float) -> float:
    """Area of the flight's face on the cylinder of radius r: r * extent * t(r) (the strip unrolls flat)."""
    return r_m * extent_rad * thickness_m


def profile_volume_m3(profile: ThicknessProfile, r_in_m: float, r_out_m: float, extent_rad: float) -> float:
    """extent * int t(r) r dr, exact for the linear interpolant of the samples.

    The helical shear does not change the volume: it equals the flat annulus'.
    """
    if profile.is_constant:
        r = np.array([r_in_m, r_out_m])
    else:
        inside = (profile.radius_m > r_in_m) & (profile.radius_m < r_out_m)
        r = np.concatenate(([r_in_m], profile.radius_m[inside], [r_out_m]))
    t = profile(r)
    r0, r1, t0, t1 = r[:-1], r[1:], t[:-1], t[1:]
    b = (t1 - t0) / (r1 - r0)
    a = t0 - b * r0
    seg = a * (r1**2 - r0**2) / 2.0 + b * (r1**3 - r0**3) / 3.0
    return float(extent_rad * seg.sum())
