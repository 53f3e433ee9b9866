"""``morph``: move the nodes of a structured flight mesh to a new thickness profile, no Gmsh."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .build import build_with_spec, mesh_subdomains
from .errors import MeshError
from .flightmesh import FlightMesh
from .geometry import ThicknessProfile
from .grid import layer_heights, node_coordinates, radial_grid, thetas
from .quality import QualityLimits, hex_quality_axial, mesh_quality

KEEP = object()

#: skfem's cached topology (functions of ``t`` only) carried over to the morphed mesh; never the
#: cached mapping, which depends on the node positions.
_TOPOLOGY_CACHE = ("_facets", "_t2f", "_f2t", "_f2e", "_edges", "_t2e")


def _acceptable(q, limits: QualityLimits) -> bool:
    return (
        q.min_jacobian > 0
        and q.min_scaled_jacobian >= limits.min_scaled_jacobian
        and q.max_aspect_ratio <= limits.max_aspect_ratio
    )


def morph(
    fm: FlightMesh,
    new_profile: ThicknessProfile,
    *,
    hardfacing_thickness_m=KEEP,
    limits: QualityLimits = QualityLimits(),
    regenerate: bool = True,
) -> FlightMesh:
    """The mesh of ``fm`` with its nodes moved to ``new_profile``: same topology and tags.

    Node positions come from the same formula as the builders
    (``grid.node_coordinates`` on the stored structured indices), so a morph
    equals a regeneration to rounding. The result's ``origin`` is "morphed".
    ``hardfacing_thickness_m`` is the remaining hardfacing (float or profile,
    0 where worn off); by default the mesh's own value is kept.

    It regenerates (``origin`` "regenerated", new topology, ``build_with_spec``)
    when the morph cannot keep the topology: the receding edge drops or adds
    radial nodes (wear-through with a floor), or a kept node's thickness would
    be non-positive (which the regeneration then reports). With
    ``regenerate=False`` those cases raise :class:`MeshError`.

    The morphed elements are checked against ``limits`` (positive Jacobian at
    every quadrature point, minimum scaled Jacobian, maximum aspect ratio). A
    breach with unchanged topology raises :class:`MeshError` at once: a
    regeneration with the same parameters would place the very same nodes. A
    regenerated mesh is checked against the same limits.
    """
    hf = fm.hardfacing_thickness_m if hardfacing_thickness_m is KEEP else hardfacing_thickness_m
    _check_inputs(fm, new_profile, hf)
    geom, spec = fm.geometry, fm.spec
    reason = ""
    try:
        radii, r_eff = radial_grid(geom, spec, new_profile)
        if radii.size != fm.radii_m.size:
            reason = f"receding edge changed the radial nodes ({fm.radii_m.size} -> {radii.size})"
        else:
            heights = layer_heights(geom, spec, new_profile, radii, hf)
    except MeshError as exc:
        reason = str(exc)
    if not reason:
        return _moved(fm, new_profile, radii, heights, r_eff, hf, limits)
    if not regenerate:
        raise MeshError(f"morph: {reason}; allowed only with regenerate=True")
    return _regenerated(fm, new_profile, hf, limits, reason)


def _check_inputs(fm: FlightMesh, new_profile: ThicknessProfile, hf) -> None:
    """The hardfacing given exactly when the mesh has its layer; the profile covering the flight."""
    if (hf is None) != (fm.hardfacing_thickness_m is None):
        raise MeshError(
            f"hardfacing_thickness_m = {hf!r}: allowed only when the mesh has a hardfacing layer "
            "(and required when it has one); regenerate with build_flight to change the layers"
        )
    geom = fm.geometry
    if not new_profile.covers(geom.inner_radius_m, geom.outer_radius_m):
        raise MeshError(
            f"ThicknessProfile.radius_m = {new_profile.radius_m[[0, -1]].tolist()!r}: "
            f"allowed samples spanning [{geom.inner_radius_m:g}, {geom.outer_radius_m:g}] m"
        )


def _regenerated(fm: FlightMesh, new_profile: ThicknessProfile, hf, limits: QualityLimits, reason: str) -> FlightMesh:
    """A new mesh of ``fm``'s build parameters on ``new_profile`` (the morph could not keep the topology:
    ``reason``), checked against ``limits``."""
    new = build_with_spec(fm.geometry, new_profile, fm.spec, hf, origin="regenerated")
    if not _acceptable(new.quality, limits):
        raise MeshError(
            f"mesh quality: min scaled Jacobian = {new.quality.min_scaled_jacobian:.3g}, max aspect ratio = "
            f"{new.quality.max_aspect_ratio:.3g}: allowed >= {limits.min_scaled_jacobian:g} and "
            f"<= {limits.max_aspect_ratio:g} (after regeneration; {reason})"
        )
    return new


def _moved(
    fm: FlightMesh, new_profile: ThicknessProfile, radii, heights, r_eff, hf, limits: QualityLimits
) -> FlightMesh:
    """The mesh with its nodes moved (topology and tags kept), checked against ``limits``; a breach raises:
    a regeneration with the same parameters would place the very same nodes."""
    geom, spec = fm.geometry, fm.spec
    same_plan = np.array_equal(radii, fm.radii_m)
    if same_plan:  # only z moves: keep x, y and the planar parts of the Jacobians
        i, j, k = fm.node_index
        p = fm.mesh.p.copy()
        p[2] = geom.sign * geom.lead_per_rad_m * thetas(spec)[j] + heights[i, k]
    else:
        p = node_coordinates(geom, spec, radii, heights, fm.node_index)
    m = replace(fm.mesh, doflocs=p)
    if spec.hardfacing_layers:  # where the hardfacing wears off, band elements become base metal
        m = replace(m, _subdomains=mesh_subdomains(spec, new_profile, radii, hf, m.t, fm.node_index))
    for name in _TOPOLOGY_CACHE:
        if name in fm.mesh.__dict__:
            m.__dict__[name] = fm.mesh.__dict__[name]
    terms = None
    if m.t.shape[0] == 8 and same_plan:
        terms = fm.plan_terms
        q = hex_quality_axial(p[2], m.t, terms)
    else:
        q = mesh_quality(m)
    if _acceptable(q, limits):
        out = FlightMesh(
            mesh=m,
            geometry=geom,
            profile=new_profile,
            spec=spec,
            radii_m=radii,
            node_index=fm.node_index,
            effective_outer_radius_m=r_eff,
            hardfacing_thickness_m=hf,
            origin="morphed",
        )
        out.__dict__["quality"] = q
        if terms is not None:
            out.__dict__["plan_terms"] = terms
        return out
    # same spec and profile regenerate the very same nodes: nothing to gain from Gmsh
    raise MeshError(
        f"mesh quality: min scaled Jacobian = {q.min_scaled_jacobian:.3g}, max aspect ratio = "
        f"{q.max_aspect_ratio:.3g}: allowed >= {limits.min_scaled_jacobian:g} and "
        f"<= {limits.max_aspect_ratio:g} (refine radially or circumferentially, or use fewer layers)"
    )
