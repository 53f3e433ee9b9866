"""Helicoid flight geometry and meshes (Gmsh, morphing, export). Knows nothing of wear or stress.

See docs/mesh.md for the geometry decisions (axial thickness, how worn material
is removed, tags, morph limits).
"""

from .build import build_flight
from .errors import MeshError
from .export import to_meshio, write_mesh
from .flightmesh import BOUNDARIES, FlightMesh
from .geometry import (FlightGeometry, ThicknessProfile, axial_from_normal_depth, cylinder_face_area_m2,
                       face_normal_z, helicoid_area_m2, profile_volume_m3)
from .gmsh_session import gmsh_session
from .measure import face_area_m2, mesh_volume_m3
from .morph import morph
from .quality import Quality, QualityLimits, mesh_quality

__all__ = [
    "BOUNDARIES", "FlightGeometry", "FlightMesh", "MeshError", "Quality", "QualityLimits",
    "ThicknessProfile", "axial_from_normal_depth", "build_flight", "cylinder_face_area_m2",
    "face_area_m2", "face_normal_z", "gmsh_session", "helicoid_area_m2", "mesh_quality",
    "mesh_volume_m3", "morph", "profile_volume_m3", "to_meshio", "write_mesh",
]
