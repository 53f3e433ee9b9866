"""Helicoid flight geometry and meshes (Gmsh, morphing, export). Knows nothing of wear or stress.

``geometry`` (:class:`FlightGeometry`, :class:`ThicknessProfile`, the analytic measures of a helicoid and
the normal-to-axial conversion), ``grid`` (the structured parameterisation: radial grid, layers, exact node
positions), ``build`` (:func:`build_flight`: hexahedra or tetrahedra, Gmsh or numpy engine),
``gmsh_engine`` and ``gmsh_session`` (the twisted extrusion; Gmsh's global state), ``flightmesh``
(:class:`FlightMesh`: the skfem mesh with named boundaries and what morphing needs), ``morph`` (a new
thickness profile without Gmsh), ``quality`` (scaled Jacobian, aspect ratio), ``measure`` (volume and
tagged areas by quadrature), ``export`` (:func:`write_mesh` with meshio), ``errors`` (:class:`MeshError`).

See docs/mesh.md for the geometry decisions (thickness normal to the face or axial,
how worn material is removed, tags, morph limits).
"""

from .build import build_flight
from .errors import MeshError
from .export import to_meshio, vtk_cells, write_mesh
from .flightmesh import BOUNDARIES, FlightMesh
from .geometry import (
    THICKNESS_BASES,
    FlightGeometry,
    ThicknessProfile,
    axial_from_normal_depth,
    axial_height_m,
    cylinder_face_area_m2,
    face_normal_z,
    footpoint_radius_m,
    helicoid_area_m2,
    helicoid_form_profile,
    profile_volume_m3,
)
from .gmsh_session import gmsh_session
from .measure import face_area_m2, mesh_volume_m3
from .morph import morph
from .quality import Quality, QualityLimits, mesh_quality

__all__ = [
    "BOUNDARIES",
    "FlightGeometry",
    "FlightMesh",
    "MeshError",
    "Quality",
    "QualityLimits",
    "THICKNESS_BASES",
    "ThicknessProfile",
    "axial_from_normal_depth",
    "axial_height_m",
    "build_flight",
    "cylinder_face_area_m2",
    "face_area_m2",
    "face_normal_z",
    "footpoint_radius_m",
    "gmsh_session",
    "helicoid_area_m2",
    "helicoid_form_profile",
    "mesh_quality",
    "mesh_volume_m3",
    "morph",
    "profile_volume_m3",
    "to_meshio",
    "vtk_cells",
    "write_mesh",
]
