"""The built flight: an skfem mesh with named boundaries plus what morphing needs."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from .geometry import FlightGeometry, ThicknessProfile
from .grid import BuildSpec
from .quality import HexPlanTerms, Quality, hex_plan_terms, mesh_quality

BOUNDARIES = ("carrying", "underside", "shaft", "outer", "start", "end")


@dataclass(frozen=True, eq=False)
class FlightMesh:
    """A flight mesh.

    ``mesh`` is an ``skfem.MeshHex1`` or ``skfem.MeshTet1`` whose ``boundaries``
    are :data:`BOUNDARIES` (facet index arrays) and whose ``subdomains`` are
    ``base`` (+ ``hardfacing``). ``node_index`` holds the structured indices
    (i radial, j circumferential, k layer) of every node; ``radii_m`` the radii
    of the kept radial nodes.
    """

    mesh: Any  # skfem.MeshHex1 | skfem.MeshTet1 (skfem is untyped: Any to mypy)
    geometry: FlightGeometry
    profile: ThicknessProfile
    spec: BuildSpec
    radii_m: np.ndarray
    node_index: np.ndarray
    effective_outer_radius_m: float
    hardfacing_thickness_m: object = None  # float, ThicknessProfile or None
    origin: str = "built"  # "built", "morphed" or "regenerated"

    @property
    def extent_rad(self) -> float:
        return self.spec.extent_rad

    @property
    def start_rad(self) -> float:
        return self.spec.start_rad

    @property
    def kind(self) -> str:
        return self.spec.kind

    @cached_property
    def plan_terms(self) -> HexPlanTerms:
        """The hexahedra's plan-view terms of the axial quality check (``mesh.quality``), shared
        by every morphed mesh of the same plan (``mesh.morph``)."""
        return hex_plan_terms(self.mesh.p, self.mesh.t)

    @cached_property
    def quality(self) -> Quality:
        """Minimum scaled Jacobian (quadrature points), maximum aspect ratio."""
        return mesh_quality(self.mesh)

    def periodic_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """(start_nodes, end_nodes): end[n] is the image of start[n] under the helical map
        (rotation by the extent about +z, axial shift s H extent / (2 pi))."""
        i, j, k = self.node_index
        nc = self.spec.circumferential_elements
        start = np.nonzero(j == 0)[0]
        end = np.nonzero(j == nc)[0]
        key_s = i[start] * (self.spec.layers + 1) + k[start]
        key_e = i[end] * (self.spec.layers + 1) + k[end]
        return start[np.argsort(key_s, kind="stable")], end[np.argsort(key_e, kind="stable")]

    def helical_map(self, points: np.ndarray) -> np.ndarray:
        """Apply the sector's helical map to points (3, n)."""
        a = self.extent_rad
        c, s = np.cos(a), np.sin(a)
        x, y, z = points
        return np.vstack((c * x - s * y, s * x + c * y, z + self.geometry.sign * self.geometry.lead_per_rad_m * a))
