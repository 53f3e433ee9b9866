"""Gmsh engine: the twisted extrusion of the meridional section, read back as structured indices.

The section at theta = start is built from the exact node positions of
``grid``: one polyline per band boundary (underside, base/hardfacing interface,
carrying face) through the graded radial nodes, straight sides at the shaft and
the outer edge, each band a transfinite, recombined surface with uniform layers
on its sides. Its transfinite (Coons) interpolation then puts every interior
node at z = (1 - v) bottom + v top, which is the parameterisation of ``grid``.
``geo.twist`` needs angles strictly below pi (stack-notes), so the extrusion is
chained in chunks of at most 120 degrees, each with a whole number of
element layers. With pitch 0 Gmsh merges the end face of a full turn into its
start face (stack-notes), also when the pitch is merely tiny; below a pitch of
twice the thickness the model is therefore built with an auxiliary lead (4 t
per turn) and the structured indices are recovered before the real positions
are set.

Gmsh gives the topology (which nodes form each hexahedron, the node numbering);
each node's structured index (i, j, k) is recovered from its coordinates and
checked against the analytic position (``MAX_GMSH_DEVIATION_M``). The caller
sets the final positions from the indices, so ``morph`` equals regenerating.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import MeshError
from .geometry import FlightGeometry
from .gmsh_session import gmsh_session
from .grid import HEX_CORNERS, BuildSpec, node_coordinates

#: Largest angle of one chained twist (geo.twist needs < pi).
MAX_TWIST_RAD = 2.0 * math.pi / 3.0
#: Gmsh's node positions must agree with the analytic parameterisation to this.
MAX_GMSH_DEVIATION_M = 1e-9


def twist_chunks(n_elements: int, element_rad: float, max_rad: float = MAX_TWIST_RAD) -> list[int]:
    """Element layers per chained twist: each twist spans at most ``max_rad`` (< pi)."""
    if not max_rad < math.pi:
        raise MeshError(f"max_rad = {max_rad!r}: allowed below pi (geo.twist fails at or beyond pi)")
    q = max(1, int(math.floor(max_rad / element_rad + 1e-9)))
    if q * element_rad >= math.pi:
        raise MeshError(f"circumferential element angle = {math.degrees(element_rad):g} deg: allowed below 180")
    full, rem = divmod(n_elements, q)
    return [q] * full + ([rem] if rem else [])


def _section(g, geom: FlightGeometry, spec: BuildSpec, radii: np.ndarray, heights: np.ndarray, lead: float):
    geo = g.model.geo
    th0 = spec.start_rad
    c0, s0 = math.cos(th0), math.sin(th0)
    z0 = lead * th0
    rows = [0, spec.thickness_layers] + ([spec.layers] if spec.hardfacing_layers else [])
    pts = {
        (i, k): geo.addPoint(radii[i] * c0, radii[i] * s0, z0 + heights[i, k]) for k in rows for i in range(radii.size)
    }
    poly = {}
    for k in rows:
        segs = [geo.addLine(pts[(i, k)], pts[(i + 1, k)]) for i in range(radii.size - 1)]
        poly[k] = segs
    surfaces = []
    for kb, kt in zip(rows[:-1], rows[1:]):
        n_layers = kt - kb
        left = geo.addLine(pts[(0, kb)], pts[(0, kt)])
        right = geo.addLine(pts[(radii.size - 1, kb)], pts[(radii.size - 1, kt)])
        loop = geo.addCurveLoop(poly[kb] + [right] + [-s for s in reversed(poly[kt])] + [-left])
        surf = geo.addPlaneSurface([loop])
        for s in poly[kb] + poly[kt]:
            geo.mesh.setTransfiniteCurve(s, 2)
        geo.mesh.setTransfiniteCurve(left, n_layers + 1)
        geo.mesh.setTransfiniteCurve(right, n_layers + 1)
        geo.mesh.setTransfiniteSurface(
            surf, "Left", [pts[(0, kb)], pts[(radii.size - 1, kb)], pts[(radii.size - 1, kt)], pts[(0, kt)]]
        )
        geo.mesh.setRecombine(2, surf)
        surfaces.append(surf)
    return surfaces


def _build(geom, spec, radii, heights, lead):
    with gmsh_session("flight") as g:
        g.option.setNumber("Geometry.AutoCoherence", 1)
        g.option.setNumber("Mesh.Smoothing", 0)
        surfaces = _section(g, geom, spec, radii, heights, lead)
        dth = spec.extent_rad / spec.circumferential_elements
        current = [(2, s) for s in surfaces]
        for n in twist_chunks(spec.circumferential_elements, dth):
            a = n * dth
            out = g.model.geo.twist(current, 0, 0, 0, 0, 0, lead * a, 0, 0, 1, a, numElements=[n], recombine=True)
            # for each input surface: [top surface, volume, lateral surfaces...]
            per = len(out) // len(current)
            current = [out[m * per] for m in range(len(current))]
        g.model.geo.synchronize()
        g.model.mesh.generate(3)
        tags, xyz, _ = g.model.mesh.getNodes()
        etags, enodes = g.model.mesh.getElementsByType(5)  # 8-node hexahedra
    return tags, xyz.reshape(-1, 3).T, enodes.reshape(-1, 8).T


#: Gmsh's topologies by everything they depend on: (key, (node_index, hexes, layer)), newest last.
_TOPOLOGIES: list = []
#: How many are kept (a sweep or a life distribution meshes the same grid again and again).
KEEP_TOPOLOGIES = 16


def gmsh_topology(geom: FlightGeometry, spec: BuildSpec, radii: np.ndarray, heights: np.ndarray):
    """(node_index (3, N), hexes (8, n_el) in skfem order, element layer) from a Gmsh twisted extrusion.

    What Gmsh returns here is a structured grid's topology: which structured index (i, j, k)
    every node has and which nodes form each hexahedron. It depends on the grid's counts, the
    extent and the twist's sense, not on the radii, pitch or thickness (the caller sets every
    position from the indices), so it is kept by those and a new geometry on the same grid
    (a sweep's next design, a life distribution's next sample, a worn flight's regeneration at
    the same radial count) reuses it without a Gmsh run. tests/test_mesh_gmsh.py
    checks that a kept topology equals a fresh Gmsh build of another geometry exactly.
    """
    c = geom.lead_per_rad_m
    t_max = float(heights[:, -1].max())
    # pitch -> 0: Gmsh glues a full turn's end face onto its start face, and below H = 2 t the
    # axial recovery of theta is ambiguous; build with an auxiliary lead of 4 t_max per turn then
    aux = not c * 2.0 * math.pi >= 2.0 * t_max
    key = (
        radii.size,
        spec.kind,
        spec.extent_rad,
        spec.start_rad,
        spec.circumferential_elements,
        spec.thickness_layers,
        spec.hardfacing_layers,
        spec.circumferential_nodes,
        geom.sign,
        aux,
    )
    for k, value in _TOPOLOGIES:
        if k == key:
            return tuple(a.copy() for a in value)
    value = _gmsh_topology(geom, spec, radii, heights)
    _TOPOLOGIES.append((key, value))
    del _TOPOLOGIES[:-KEEP_TOPOLOGIES]
    return tuple(a.copy() for a in value)


def _gmsh_topology(geom: FlightGeometry, spec: BuildSpec, radii: np.ndarray, heights: np.ndarray):
    s = geom.sign
    c = geom.lead_per_rad_m
    t_max = float(heights[:, -1].max())
    c_build = c if c * 2.0 * math.pi >= 2.0 * t_max else 4.0 * t_max / (2.0 * math.pi)
    tags, p, hexes = _build(geom, spec, radii, heights, s * c_build)
    expected = (radii.size - 1) * spec.circumferential_elements * spec.layers
    if hexes.shape[1] != expected:
        raise RuntimeError(f"gmsh engine: {hexes.shape[1]} hexahedra, expected {expected} (recombination failed)")
    used = np.unique(hexes)
    pos = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    pos[tags.astype(np.int64)] = np.arange(tags.size)
    p = p[:, pos[used]]
    # structured index from the coordinates
    r = np.hypot(p[0], p[1])
    i = np.clip(np.searchsorted(radii, r), 1, radii.size - 1)
    i = np.where(np.abs(radii[i - 1] - r) < np.abs(radii[i] - r), i - 1, i)
    phi = np.arctan2(p[1], p[0])
    t_node = heights[i, -1]
    theta_mid = s * (p[2] - 0.5 * t_node) / c_build
    theta = phi + 2.0 * math.pi * np.round((theta_mid - phi) / (2.0 * math.pi))
    j = np.rint((theta - spec.start_rad) / (spec.extent_rad / spec.circumferential_elements)).astype(np.int64)
    h = p[2] - s * c_build * theta
    k = np.argmin(np.abs(heights[i] - h[:, None]), axis=1)
    index = np.vstack((i, j, k)).astype(np.int64)
    if j.min() < 0 or j.max() > spec.circumferential_elements:
        raise RuntimeError("gmsh engine: circumferential index out of range")
    # Gmsh's positions must be the analytic ones (with the build lead)
    ref = node_coordinates(
        FlightGeometry(geom.inner_radius_m, geom.outer_radius_m, 2 * math.pi * c_build, geom.handedness),
        spec,
        radii,
        heights,
        index,
    )
    dev = float(np.abs(ref - p).max())
    if dev > MAX_GMSH_DEVIATION_M:
        raise RuntimeError(f"gmsh engine: node positions deviate {dev:.3g} m from the parameterisation")
    nk = spec.layers + 1
    key = (index[1] * radii.size + index[0]) * nk + index[2]
    if np.unique(key).size != key.size or key.size != radii.size * (spec.circumferential_elements + 1) * nk:
        raise RuntimeError("gmsh engine: nodes are not one structured grid (merged or missing nodes)")
    # element nodes -> skfem corner order by their structured offsets
    local = np.searchsorted(used, hexes)  # (8, n_el) indices into the compacted node list
    ijk = index[:, local]  # (3, 8, n_el)
    base = ijk.min(axis=1)
    off = ijk - base[:, None, :]
    code = off[0] * 4 + off[1] * 2 + off[2]
    corner_of_code = np.empty(8, dtype=np.int64)
    corner_of_code[HEX_CORNERS[:, 0] * 4 + HEX_CORNERS[:, 1] * 2 + HEX_CORNERS[:, 2]] = np.arange(8)
    slot = corner_of_code[code]
    if not np.all(np.sort(slot, axis=0) == np.arange(8)[:, None]):
        raise RuntimeError("gmsh engine: an element is not a structured hexahedron")
    t = np.empty_like(local)
    np.put_along_axis(t, slot, local, axis=0)
    return index, t, base[2]
