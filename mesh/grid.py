"""The structured parameterisation of the flight: radial grid, layers, exact node positions.

A node has structured indices (i, j, k): radial node i, circumferential node j,
layer node k. Its position is, with c = H / (2 pi) and s = +1 (right) / -1 (left):

    r = r_i-th graded radius,   theta = start + extent * j / n_c,
    z = s c theta + h_k(r_i),   x = r cos theta,  y = r sin theta,

where h_k is the axial height above the underside of layer node k: the base
layers split t - h_f evenly, the hardfacing layers split h_f evenly (h_f =
hardfacing band height: the remaining hardfacing, at least MIN_HARDFACING_SHARE
t; 0 without a layer), all in the geometry's thickness basis; a normal height
is converted to the axial height of the exact normal offset
(``FlightGeometry.axial_heights_m``). This is the twisted extrusion of the meridional
section whose top edge is the polyline through (r_i, t(r_i)). Every builder and
``morph`` compute positions with :func:`node_coordinates`, so morphing equals
regenerating to rounding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import MeshError, bad
from .geometry import FlightGeometry, ThicknessProfile

#: Largest circumferential element angle chosen automatically (chord error of the
#: volume about dtheta^2 / 6 = 4.6e-4 at 3 degrees).
AUTO_ELEMENT_DEG = 3.0


@dataclass(frozen=True)
class BuildSpec:
    """Every parameter of a build except the thickness profile (what morph keeps)."""

    kind: str
    extent_rad: float
    start_rad: float
    radial_elements: int
    circumferential_elements: int
    thickness_layers: int
    hardfacing_layers: int
    radial_grading: float
    thickness_floor_m: float | None
    engine: str
    #: node angles as fractions of the extent, 0 ... 1, one per circumferential node (None: uniform)
    circumferential_nodes: tuple[float, ...] | None = None

    @property
    def layers(self) -> int:
        return self.thickness_layers + self.hardfacing_layers


def graded_radii(r_in_m: float, r_out_m: float, n: int, grading: float) -> np.ndarray:
    """n + 1 radii from r_in to r_out; each element is ``grading`` times wider than its inner neighbour."""
    sizes = grading ** np.arange(n, dtype=float)
    edges = np.concatenate(([0.0], np.cumsum(sizes))) / sizes.sum()
    r = r_in_m + (r_out_m - r_in_m) * edges
    r[0], r[-1] = r_in_m, r_out_m
    return r


def radial_grid(geom: FlightGeometry, spec: BuildSpec, profile: ThicknessProfile) -> tuple[np.ndarray, float]:
    """Radii of the kept radial nodes and the effective outer radius.

    Without a floor every node is kept. With ``thickness_floor_m`` the flight
    ends at the receding edge r_e, the first radius where t(r) drops below the
    floor: nodes at or beyond r_e are dropped and the last kept node is moved
    to r_e; if that leaves a last element narrower than half its graded width,
    it is merged with its inner neighbour.
    """
    ri, ra = geom.inner_radius_m, geom.outer_radius_m
    full = graded_radii(ri, ra, spec.radial_elements, spec.radial_grading)
    floor = spec.thickness_floor_m
    if floor is None:
        return full, ra
    re = profile.first_below(floor, ri, ra)
    if re >= ra:
        return full, ra
    width0 = full[1] - full[0]
    if re - ri < width0:
        raise MeshError(
            f"thickness_floor_m = {floor!r}: the flight is worn through at r = {re:.6g} m, "
            f"less than one element width ({width0:.3g} m) beyond the shaft at {ri:.6g} m; "
            f"allowed: at least r_i + {width0:.3g} m of flight above the floor"
        )
    m = int(np.searchsorted(full, re, side="left"))  # full[m-1] < re <= full[m]
    kept = full[:m].copy()
    if m >= 2 and re - kept[-1] < 0.5 * (full[m] - full[m - 1]):
        kept = kept[:-1]
    return np.concatenate((kept, [re])), re


#: Where the hardfacing is thinner than this share of the local thickness (worn off, or nearly),
#: its band of element layers keeps this height so that no element collapses; such band elements
#: are base metal when less than half of their band is hardfacing (see :func:`subdomains`).
MIN_HARDFACING_SHARE = 0.05


def _thickness_at(value, r: np.ndarray) -> np.ndarray:
    if isinstance(value, ThicknessProfile):
        return value(r)
    return np.full(r.shape, float(value))


def hardfacing_nodes(spec: BuildSpec, t: np.ndarray, radii: np.ndarray, hardfacing) -> tuple[np.ndarray, np.ndarray]:
    """(remaining hardfacing h, height of the hardfacing band) at the radial nodes; zeros without a layer.

    ``hardfacing`` is the remaining hardfacing thickness (float or profile), 0 where worn off; the
    base metal under it (t - h) must stay positive.
    """
    if not spec.hardfacing_layers:
        z = np.zeros_like(t)
        return z, z
    h = _thickness_at(hardfacing, radii)
    bad_h = (h < 0) | (h >= t)
    if np.any(bad_h):
        k = int(np.argmax(bad_h))
        raise MeshError(
            f"hardfacing_thickness_m = {float(h[k])!r} at r = {radii[k]:.6g} m: "
            f"allowed [0, {float(t[k]):.6g}) (the remaining hardfacing, below the thickness there)"
        )
    return h, np.maximum(h, MIN_HARDFACING_SHARE * t)


def layer_heights(
    geom: FlightGeometry, spec: BuildSpec, profile: ThicknessProfile, radii: np.ndarray, hardfacing
) -> np.ndarray:
    """Axial heights above the underside, shape (n_radial_nodes, layers + 1).

    The band boundaries (underside, base/hardfacing interface, carrying face) are read in the
    geometry's thickness basis; a normal height h at radius r becomes the axial height of the
    normal-offset helicoid (:meth:`FlightGeometry.axial_heights_m`), so the carrying face and
    the interface lie, at every node's radius and polar angle, at exactly the prescribed
    distance from the underside along the underside's normal. Inside a band the layer nodes
    split the band's axial height evenly (what Gmsh's transfinite section does too).
    """
    t = profile(radii)
    if np.any(t <= 0):
        k = int(np.argmax(t <= 0))
        raise MeshError(
            f"thickness_m = {float(t[k])!r} at r = {radii[k]:.6g} m: allowed > 0 at every kept radius "
            f"(set thickness_floor_m to drop a worn-through edge)"
        )
    nb, nh = spec.thickness_layers, spec.hardfacing_layers
    _, band = hardfacing_nodes(spec, t, radii, hardfacing)
    base = t - band
    top = t
    if geom.thickness_basis == "normal":
        if geom.pitch_m > 0 and np.any(t >= radii):
            k = int(np.argmax(t >= radii))
            raise MeshError(
                f"thickness_m = {float(t[k])!r} at r = {radii[k]:.6g} m: allowed below the radius "
                "(a normal offset of the helicoid reaches past the axis)"
            )
        top = geom.axial_heights_m(radii, t)
        base = geom.axial_heights_m(radii, base) if nh else top
        band = top - base
    frac_b = np.arange(nb + 1, dtype=float) / nb
    cols = [base[:, None] * frac_b[None, :]]
    if nh:
        frac_h = np.arange(1, nh + 1, dtype=float) / nh
        cols.append(base[:, None] + band[:, None] * frac_h[None, :])
    heights = np.concatenate(cols, axis=1)
    heights[:, -1] = top  # exact carrying face
    return heights


def subdomains(spec: BuildSpec, element_index: np.ndarray, h: np.ndarray, band: np.ndarray) -> dict:
    """``base`` and (with a layer) ``hardfacing`` element index arrays.

    ``element_index`` is the (i, j, k) of each element's lowest corner. A band element is
    hardfacing when at least half of its band height is hardfacing (mean over its radial nodes);
    where h >= MIN_HARDFACING_SHARE t everywhere that is every band element.
    """
    i, _, k = element_index
    in_band = k >= spec.thickness_layers
    if not spec.hardfacing_layers:
        return {"base": np.arange(i.size, dtype=np.int64)}
    hf = in_band & (h[i] + h[i + 1] >= 0.5 * (band[i] + band[i + 1]))
    return {"base": np.nonzero(~hf)[0].astype(np.int64), "hardfacing": np.nonzero(hf)[0].astype(np.int64)}


def thetas(spec: BuildSpec) -> np.ndarray:
    """Circumferential node angles; the last one is start + extent exactly."""
    n = spec.circumferential_elements
    if spec.circumferential_nodes is not None:
        return spec.start_rad + spec.extent_rad * np.asarray(spec.circumferential_nodes, dtype=float)
    return spec.start_rad + spec.extent_rad * (np.arange(n + 1, dtype=float) / n)


def node_coordinates(
    geom: FlightGeometry, spec: BuildSpec, radii: np.ndarray, heights: np.ndarray, index: np.ndarray
) -> np.ndarray:
    """Positions (3, N) of nodes with structured indices ``index`` = (i, j, k), shape (3, N)."""
    i, j, k = index
    th = thetas(spec)[j]
    r = radii[i]
    z = geom.sign * geom.lead_per_rad_m * th + heights[i, k]
    return np.vstack((r * np.cos(th), r * np.sin(th), z))


def structured_index(n_radial_nodes: int, spec: BuildSpec) -> np.ndarray:
    """(i, j, k) of every node, numbered with k fastest, then i, then j (start face first)."""
    nc, nk = spec.circumferential_elements + 1, spec.layers + 1
    j, i, k = np.meshgrid(np.arange(nc), np.arange(n_radial_nodes), np.arange(nk), indexing="ij")
    return np.vstack((i.ravel(), j.ravel(), k.ravel()))


#: skfem MeshHex1 local node order as (di, dj, dk) offsets: xi -> radial, eta ->
#: circumferential, zeta -> thickness (a right-handed, positively oriented map).
HEX_CORNERS = np.array([(0, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 1, 1), (1, 0, 1), (1, 1, 0), (1, 1, 1)])


def hex_connectivity(n_radial_nodes: int, spec: BuildSpec) -> tuple[np.ndarray, np.ndarray]:
    """Element-to-node array (8, n_el) in skfem order for the numbering of :func:`structured_index`,
    and the layer index of each element."""
    nr, nc, nk = n_radial_nodes, spec.circumferential_elements + 1, spec.layers + 1
    jg, ig, kg = np.meshgrid(np.arange(nc - 1), np.arange(nr - 1), np.arange(nk - 1), indexing="ij")
    je, ie, ke = jg.ravel(), ig.ravel(), kg.ravel()
    di, dj, dk = HEX_CORNERS.T
    node = ((je[None, :] + dj[:, None]) * nr + (ie[None, :] + di[:, None])) * nk + (ke[None, :] + dk[:, None])
    return node, ke


def resolve_circumferential(extent_rad: float, n: int | None) -> int:
    if n is None:
        return max(1, int(math.ceil(math.degrees(extent_rad) / AUTO_ELEMENT_DEG - 1e-9)))
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise bad("circumferential_elements", n, "a whole number >= 1, or None (automatic)")
    return int(n)
