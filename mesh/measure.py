"""Measures of a built mesh by scikit-fem quadrature: volume and the area of a tagged face."""

from __future__ import annotations

import numpy as np
from skfem import Basis, ElementHex1, ElementTetP1, Functional
from skfem.quadrature import get_quadrature

from .flightmesh import FlightMesh

_ONE = Functional(lambda w: 1.0 + 0.0 * w.x[0])


def _element(fm: FlightMesh):
    return ElementHex1() if fm.mesh.t.shape[0] == 8 else ElementTetP1()


def mesh_volume_m3(fm: FlightMesh, subdomain: str | None = None) -> float:
    """Volume of the mesh (or of one subdomain)."""
    els = None if subdomain is None else fm.mesh.subdomains[subdomain]
    return float(_ONE.assemble(Basis(fm.mesh, _element(fm), elements=els, intorder=3)))


def face_area_m2(fm: FlightMesh, name: str) -> float:
    """Area of the boundary ``name`` (carrying, underside, shaft, outer, start, end).

    The surface Jacobian of each facet's own map, integrated by quadrature on the
    reference facet. (skfem's FacetBasis would also locate every quadrature point in
    the parent element by Newton iterations, which an area does not need and which stop
    converging on films thinner than about 0.1 mm.)
    """
    m = fm.mesh
    x, w = get_quadrature(m.brefdom, 3)
    jac = m.mapping().detDG(x, find=m.boundaries[name])
    return float((np.abs(jac) * w[None, :]).sum())
