"""Measures of a built mesh by scikit-fem quadrature: volume and the area of a tagged face."""

from __future__ import annotations

from skfem import Basis, ElementHex1, ElementTetP1, FacetBasis, Functional

from .flightmesh import FlightMesh

_ONE = Functional(lambda w: 1.0 + 0.0 * w.x[0])


def _element(fm: FlightMesh):
    return ElementHex1() if fm.mesh.t.shape[0] == 8 else ElementTetP1()


def mesh_volume_m3(fm: FlightMesh, subdomain: str | None = None) -> float:
    """Volume of the mesh (or of one subdomain)."""
    els = None if subdomain is None else fm.mesh.subdomains[subdomain]
    return float(_ONE.assemble(Basis(fm.mesh, _element(fm), elements=els, intorder=3)))


def face_area_m2(fm: FlightMesh, name: str) -> float:
    """Area of the boundary ``name`` (carrying, underside, shaft, outer, start, end)."""
    return float(_ONE.assemble(FacetBasis(fm.mesh, _element(fm), facets=fm.mesh.boundaries[name], intorder=3)))
