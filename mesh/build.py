"""``build_flight``: the structured helicoid flight mesh, hexahedra or tetrahedra."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import skfem

from .errors import MeshError, bad
from .flightmesh import FlightMesh
from .geometry import FlightGeometry, ThicknessProfile
from .grid import (
    BuildSpec,
    graded_radii,
    hardfacing_nodes,
    hex_connectivity,
    layer_heights,
    node_coordinates,
    radial_grid,
    resolve_circumferential,
    structured_index,
    subdomains,
)

KINDS = ("hex", "tet")
ENGINES = ("gmsh", "numpy")
MAX_EXTENT_DEG = 360.0 * 1000
#: Largest circumferential element angle accepted (a chord of 90 degrees is no helicoid).
MAX_ELEMENT_DEG = 90.0


#: Kuhn split of a hexahedron (skfem corner numbering, see grid.HEX_CORNERS) into six
#: positively oriented tetrahedra along the (0,0,0)-(1,1,1) diagonal. Every face is cut
#: along its own min-max diagonal, so neighbouring hexes and the start/end faces match.
def _kuhn() -> np.ndarray:
    from itertools import permutations

    from .grid import HEX_CORNERS

    lookup = {tuple(c): n for n, c in enumerate(HEX_CORNERS.tolist())}
    tets = []
    for perm in permutations(range(3)):
        v = [np.zeros(3, int)]
        for ax in perm:
            nxt = v[-1].copy()
            nxt[ax] = 1
            v.append(nxt)
        ids = [lookup[tuple(x)] for x in v]
        inversions = sum(1 for a in range(3) for b in range(a + 1, 3) if perm[a] > perm[b])
        if inversions % 2:
            ids[1], ids[2] = ids[2], ids[1]
        tets.append(ids)
    return np.array(tets)


KUHN_TETS = _kuhn()


#: Smallest radial element allowed, as a fraction of the flight width r_a - r_i.
MIN_RADIAL_FRACTION = 1e-4


def _check_int(name: str, v, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
        raise bad(name, v, f"a whole number in [{lo}, {hi}]")
    return int(v)


def make_spec(
    geom: FlightGeometry,
    profile: ThicknessProfile,
    *,
    extent_deg,
    turns,
    start_deg,
    kind,
    radial_elements,
    circumferential_elements,
    thickness_layers,
    hardfacing_layers,
    radial_grading,
    thickness_floor_m,
    hardfacing_thickness_m,
    engine,
    circumferential_nodes=None,
) -> BuildSpec:
    """Validate the build parameters (one-line MeshError naming the field) and resolve defaults."""
    extent_deg = _extent_deg(extent_deg, turns)
    _check_options(start_deg, kind, engine, radial_grading, thickness_floor_m, hardfacing_thickness_m)
    _check_extent(geom, profile, extent_deg, circumferential_elements)
    ri, ra = geom.inner_radius_m, geom.outer_radius_m
    extent = math.radians(extent_deg)
    n_rad = _check_int("radial_elements", radial_elements, 1, 10000)
    _check_grading(ri, ra, n_rad, radial_grading)
    circumferential_elements, nodes = _nodes(
        circumferential_nodes, circumferential_elements, engine, extent, extent_deg
    )
    return BuildSpec(
        kind=kind,
        extent_rad=extent,
        start_rad=math.radians(start_deg),
        radial_elements=n_rad,
        circumferential_nodes=nodes,
        circumferential_elements=resolve_circumferential(extent, circumferential_elements),
        thickness_layers=_check_int("thickness_layers", thickness_layers, 1, 1000),
        hardfacing_layers=(
            0 if hardfacing_thickness_m is None else _check_int("hardfacing_layers", hardfacing_layers, 1, 1000)
        ),
        radial_grading=float(radial_grading),
        thickness_floor_m=None if thickness_floor_m is None else float(thickness_floor_m),
        engine=engine,
    )


def _extent_deg(extent_deg, turns) -> float:
    """The extent in degrees: ``extent_deg``, or 360 ``turns`` (exactly one of them given)."""
    if (extent_deg is None) == (turns is None):
        raise bad("extent_deg", extent_deg, "exactly one of extent_deg or turns", f"turns = {turns!r}")
    if turns is not None:
        if isinstance(turns, bool) or not isinstance(turns, (int, float)) or not 0 < turns <= 1000:
            raise bad("turns", turns, "(0, 1000]")
        extent_deg = 360.0 * turns
    if (
        isinstance(extent_deg, bool)
        or not isinstance(extent_deg, (int, float))
        or not (math.isfinite(extent_deg) and 0 < extent_deg <= MAX_EXTENT_DEG)
    ):
        raise bad("extent_deg", extent_deg, f"(0, {MAX_EXTENT_DEG:g}]")
    return extent_deg


def _check_options(start_deg, kind, engine, radial_grading, thickness_floor_m, hardfacing_thickness_m) -> None:
    """The start angle, kind, engine, grading, floor and hardfacing thickness each in its range."""
    if not (isinstance(start_deg, (int, float)) and math.isfinite(start_deg)):
        raise bad("start_deg", start_deg, "a finite angle in degrees")
    if kind not in KINDS:
        raise bad("kind", kind, "one of 'hex', 'tet'")
    if engine not in ENGINES:
        raise bad("engine", engine, "one of 'gmsh', 'numpy'")
    if not (isinstance(radial_grading, (int, float)) and 0.1 <= radial_grading <= 10):
        raise bad("radial_grading", radial_grading, "[0.1, 10] (ratio of neighbouring radial element widths)")
    if thickness_floor_m is not None and not (math.isfinite(thickness_floor_m) and thickness_floor_m > 0):
        raise bad("thickness_floor_m", thickness_floor_m, "(0, inf) or None")
    if hardfacing_thickness_m is not None and not isinstance(hardfacing_thickness_m, ThicknessProfile):
        if (
            isinstance(hardfacing_thickness_m, bool)
            or not isinstance(hardfacing_thickness_m, (int, float))
            or not (math.isfinite(hardfacing_thickness_m) and hardfacing_thickness_m >= 0)
        ):
            raise bad("hardfacing_thickness_m", hardfacing_thickness_m, "[0, thickness), a profile, or None")


def _check_extent(geom: FlightGeometry, profile: ThicknessProfile, extent_deg: float, circumferential_elements):
    """The profile covers the flight, no element is wider than :data:`MAX_ELEMENT_DEG`, and turns do not overlap."""
    ri, ra = geom.inner_radius_m, geom.outer_radius_m
    if not profile.covers(ri, ra):
        raise bad(
            "ThicknessProfile.radius_m",
            (float(profile.radius_m[0]), float(profile.radius_m[-1])),
            f"samples spanning [{ri:g}, {ra:g}] m",
        )
    if (
        circumferential_elements is not None
        and not isinstance(circumferential_elements, bool)
        and isinstance(circumferential_elements, (int, np.integer))
        and circumferential_elements >= 1
        and extent_deg / circumferential_elements > MAX_ELEMENT_DEG
    ):
        need = math.ceil(extent_deg / MAX_ELEMENT_DEG)
        raise bad(
            "circumferential_elements",
            circumferential_elements,
            f"[{need}, inf) for extent_deg = {extent_deg:g} (at most {MAX_ELEMENT_DEG:g} deg per element)",
        )
    if extent_deg > 360.0 + 1e-9:
        if geom.pitch_m == 0.0:
            raise bad("extent_deg", extent_deg, "(0, 360] when pitch_m = 0 (flat turns would overlap)")
        tmax = float(profile.thickness_m.max())  # the linear interpolant peaks at a sample
        if float(geom.axial_heights_m(geom.inner_radius_m, tmax)) >= geom.pitch_m:  # axially tallest at r_i
            raise bad(
                "thickness_m",
                tmax,
                f"(0, {geom.pitch_m:g}) below the pitch when the flight has more than one turn (turns would overlap)",
            )


def _check_grading(ri: float, ra: float, n_rad: int, radial_grading) -> None:
    """Refuse a radial grading whose smallest element is a sliver (with the gentler grading that fixes it)."""
    # a steep grading over many elements makes a sliver at one end: at grading 1.2 and 64
    # elements the first is 0.14 um wide and skfem's inverse mapping stops converging
    # (stack-notes / docs/fem.md); refuse it with the fix instead
    g = float(radial_grading)
    smallest = float(np.diff(graded_radii(ri, ra, n_rad, g)).min())
    if smallest < MIN_RADIAL_FRACTION * (ra - ri):
        raise bad(
            "radial_grading",
            radial_grading,
            f"a grading whose smallest of {n_rad} radial elements is at least {MIN_RADIAL_FRACTION:g} of the "
            f"flight width (it is {smallest / (ra - ri):.2g})",
            f"e.g. radial_grading = {_gentler_grading(g, n_rad):.3g} for {n_rad} elements, or fewer radial elements",
        )


def _nodes(circumferential_nodes, circumferential_elements, engine: str, extent: float, extent_deg: float):
    """(circumferential elements, node fractions or None): the given node fractions checked (numpy engine
    only; increasing from 0 to 1, at most MAX_ELEMENT_DEG apart)."""
    nodes = None
    if circumferential_nodes is not None:
        if engine != "numpy":
            raise bad("engine", engine, "'numpy' with circumferential_nodes (Gmsh's twist is uniform)")
        nodes = np.asarray(circumferential_nodes, dtype=float)
        nc = resolve_circumferential(extent, circumferential_elements)
        if (
            nodes.ndim != 1
            or nodes.size != nc + 1
            or not np.all(np.isfinite(nodes))
            or nodes[0] != 0.0
            or nodes[-1] != 1.0
            or not np.all(np.diff(nodes) > 0)
            or np.diff(nodes).max() * extent_deg > MAX_ELEMENT_DEG
        ):
            raise bad(
                "circumferential_nodes",
                f"{nodes.size} values",
                f"{nc + 1} increasing fractions of the extent from 0 to 1, at most {MAX_ELEMENT_DEG:g} deg apart",
            )
        return nc, tuple(float(v) for v in nodes)
    return circumferential_elements, None


def _gentler_grading(g: float, n: int) -> float:
    """An allowed grading for ``n`` elements, never the refused ``g`` itself: g^(10/n), the same
    overall size ratio as 10 elements at ``g``, when that is allowed and differs from ``g``; else
    the steepest grading that makes no sliver, rounded towards 1."""

    def ok(x: float) -> bool:
        return float(np.diff(graded_radii(0.0, 1.0, n, x)).min()) >= MIN_RADIAL_FRACTION

    same_ratio = g ** (10.0 / n)
    if ok(same_ratio) and abs(same_ratio - g) > 1e-3 * abs(g):
        return same_ratio

    lo, hi = 1.0, g  # ok(1) always; not ok(g)
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    x = math.floor(lo * 100.0) / 100.0 if g > 1.0 else math.ceil(lo * 1000.0) / 1000.0  # towards 1
    return x if ok(x) and x != g else lo


def _boundaries(facets: np.ndarray, index: np.ndarray, n_radial_nodes: int, spec: BuildSpec) -> dict:
    i, j, k = (a[facets] for a in index)
    tests = {
        "carrying": k == spec.layers,
        "underside": k == 0,
        "shaft": i == 0,
        "outer": i == n_radial_nodes - 1,
        "start": j == 0,
        "end": j == spec.circumferential_elements,
    }
    return {name: np.nonzero(np.all(m, axis=0))[0].astype(np.int64) for name, m in tests.items()}


def assemble_mesh(spec: BuildSpec, p: np.ndarray, hexes: np.ndarray, index: np.ndarray, n_radial_nodes: int, sub: dict):
    """skfem mesh with the named boundaries from structured indices and the given subdomains."""
    if spec.kind == "tet":
        m = skfem.MeshTet1(p, split_hexes(hexes), validate=False)
    else:
        m = skfem.MeshHex1(p, hexes, validate=False)
    return replace(m, _boundaries=_boundaries(m.facets, index, n_radial_nodes, spec), _subdomains=sub)


def split_hexes(hexes: np.ndarray) -> np.ndarray:
    """(4, 6 n_el) Kuhn tetrahedra; tetrahedron 6 e + m comes from hexahedron e."""
    t = hexes[KUHN_TETS.T.reshape(4, 6, 1), np.arange(hexes.shape[1])[None, None, :]]  # (4, 6, n_el)
    return t.transpose(0, 2, 1).reshape(4, -1)


def element_index(t: np.ndarray, node_index: np.ndarray) -> np.ndarray:
    """(i, j, k) of each element's lowest corner (every Kuhn tetrahedron contains its hexahedron's)."""
    return node_index[:, t].min(axis=1)


def mesh_subdomains(
    spec: BuildSpec, profile: ThicknessProfile, radii: np.ndarray, hardfacing, t: np.ndarray, node_index: np.ndarray
) -> dict:
    tn = profile(radii)
    h, band = hardfacing_nodes(spec, tn, radii, hardfacing)
    return subdomains(spec, element_index(t, node_index), h, band)


def build_with_spec(
    geom: FlightGeometry, profile: ThicknessProfile, spec: BuildSpec, hardfacing_thickness_m=None, origin: str = "built"
) -> FlightMesh:
    """Build from a resolved :class:`BuildSpec` (used by ``build_flight`` and ``morph``)."""
    radii, r_eff = radial_grid(geom, spec, profile)
    heights = layer_heights(geom, spec, profile, radii, hardfacing_thickness_m)
    if spec.engine == "gmsh":
        from .gmsh_engine import gmsh_topology

        try:
            index, hexes, layer = gmsh_topology(geom, spec, radii, heights)
        except Exception as exc:  # gmsh raises a bare Exception; the engine's own checks RuntimeError
            if isinstance(exc, MeshError):
                raise
            raise MeshError(
                f"mesh (gmsh engine): {str(exc).splitlines()[0]}: allowed a geometry Gmsh can "
                f"mesh; try another mesh size (mesh.radial_elements, mesh.thickness_layers) or "
                f"a thicker plate (thinnest "
                f"{float(heights[:, -1].min()):g} m)"
            ) from None
    else:
        index = structured_index(radii.size, spec)
        hexes, layer = hex_connectivity(radii.size, spec)
    p = node_coordinates(geom, spec, radii, heights, index)
    cells = split_hexes(hexes) if spec.kind == "tet" else hexes
    sub = mesh_subdomains(spec, profile, radii, hardfacing_thickness_m, cells, index)
    m = assemble_mesh(spec, p, hexes, index, radii.size, sub)
    fm = FlightMesh(
        mesh=m,
        geometry=geom,
        profile=profile,
        spec=spec,
        radii_m=radii,
        node_index=index,
        effective_outer_radius_m=r_eff,
        hardfacing_thickness_m=hardfacing_thickness_m,
        origin=origin,
    )
    if fm.quality.min_jacobian <= 0:
        raise MeshError(f"mesh: min Jacobian = {fm.quality.min_jacobian:g}: allowed > 0 (inverted element)")
    return fm


def build_flight(
    geom: FlightGeometry,
    profile: ThicknessProfile,
    extent_deg: float | None = None,
    start_deg: float = 0.0,
    kind: str = "hex",
    radial_elements: int = 10,
    circumferential_elements: int | None = None,
    thickness_layers: int = 2,
    radial_grading: float = 1.2,
    hardfacing_thickness_m=None,
    thickness_floor_m: float | None = None,
    *,
    turns: float | None = None,
    hardfacing_layers: int = 1,
    engine: str = "gmsh",
    circumferential_nodes=None,
) -> FlightMesh:
    """Mesh the flight over ``extent_deg`` (or ``turns``) from ``start_deg``.

    Structured: ``radial_elements`` graded toward the shaft (each element
    ``radial_grading`` times wider than its inner neighbour), circumferential
    elements (None: at most 3 degrees each), ``thickness_layers`` base layers
    plus ``hardfacing_layers`` under the carrying face when
    ``hardfacing_thickness_m`` (the remaining hardfacing: float or profile, 0
    where worn off) is given. ``circumferential_nodes``: the node angles as
    increasing fractions of the extent, 0 to 1 (refined where a local load
    sits; default uniform). ``kind="tet"`` splits
    each hexahedron into six tetrahedra. With ``thickness_floor_m`` the edge
    worn below the floor is cut off (``effective_outer_radius_m``).
    """
    spec = make_spec(
        geom,
        profile,
        extent_deg=extent_deg,
        turns=turns,
        start_deg=start_deg,
        kind=kind,
        radial_elements=radial_elements,
        circumferential_elements=circumferential_elements,
        thickness_layers=thickness_layers,
        hardfacing_layers=hardfacing_layers,
        radial_grading=radial_grading,
        thickness_floor_m=thickness_floor_m,
        hardfacing_thickness_m=hardfacing_thickness_m,
        engine=engine,
        circumferential_nodes=circumferential_nodes,
    )
    return build_with_spec(geom, profile, spec, hardfacing_thickness_m)
