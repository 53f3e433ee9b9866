"""fem.cells (cell quadrature data recomputing only the geometry) against a fresh stock skfem
CellBasis on a morphed mesh, for every element, to round-off."""

from __future__ import annotations

import numpy as np
import pytest
from skfem import Basis, ElementHex1, ElementTetP1

import mesh as meshpkg
from fem.cells import cell_values
from fem.elements import ELEMENTS


def _morphed(kind: str):
    g = meshpkg.FlightGeometry(0.02, 0.1, 0.15)
    fm = meshpkg.build_flight(g, meshpkg.ThicknessProfile.constant(0.008), extent_deg=10.0, kind=kind,
                              radial_elements=4, circumferential_elements=2, radial_grading=1.3, engine="numpy")
    worn = meshpkg.morph(fm, meshpkg.ThicknessProfile(np.linspace(0.02, 0.1, 9),
                                                      np.linspace(0.008, 0.003, 9) ** 1.2 / 0.008 ** 0.2))
    return fm.mesh, worn.mesh


def _assert_equal_to_stock(got, stock):
    np.testing.assert_allclose(got.dx, stock.dx, rtol=1e-12, atol=0)
    for a in range(stock.Nbfun):
        ref = stock.basis[a][0]
        scale = np.abs(ref.grad).max()
        np.testing.assert_allclose(got.basis[a][0].grad, ref.grad, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(np.asarray(got.basis[a][0]), np.asarray(ref), rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.global_coordinates(), np.asarray(stock.global_coordinates()), rtol=0, atol=1e-15)
    np.testing.assert_allclose(got.doflocs, stock.doflocs, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(got.element_dofs, stock.element_dofs)
    assert got.N == stock.N and got.Nbfun == stock.Nbfun


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_cell_values_equal_a_fresh_cellbasis_on_a_morphed_mesh(name):
    spec = ELEMENTS[name]
    new, worn = _morphed(spec.mesh_kind)
    first = Basis(new, spec.make(), intorder=spec.intorder)
    cell_values(new, spec.make(), first.element_dofs, first.N, intorder=spec.intorder)  # fills the cache
    got = cell_values(worn, spec.make(), first.element_dofs, first.N, intorder=spec.intorder)
    stock = Basis(worn, spec.make(), intorder=spec.intorder)
    # the morph moved the nodes: the cached reference data must not carry the old geometry
    assert np.abs(stock.dx - first.dx).max() > 0.1 * np.abs(first.dx).max()
    _assert_equal_to_stock(got, stock)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_cell_values_at_the_vertices_equal_a_stock_cellbasis(name):
    """The recovery's quadrature at the element's reference vertices (weights 1)."""
    spec = ELEMENTS[name]
    _, worn = _morphed(spec.mesh_kind)
    ref = (ElementHex1() if spec.mesh_kind == "hex" else ElementTetP1()).doflocs.T
    quad = (ref, np.ones(ref.shape[1]))
    stock = Basis(worn, spec.make(), quadrature=quad)
    got = cell_values(worn, spec.make(), stock.element_dofs, stock.N, quadrature=quad)
    _assert_equal_to_stock(got, stock)
    # sum of dx at the vertices with unit weights is |det J| summed: positive on a valid mesh
    assert np.all(got.dx > 0)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_facet_values_by_nanson_equal_a_fresh_facetbasis_on_a_morphed_mesh(name):
    """fem.facets computes the facet geometry with the parent's vectorised Jacobian (normals
    from J^-T, area by Nanson's formula): equal to a stock FacetBasis, hexes and tetrahedra."""
    from skfem import FacetBasis

    from fem.facets import facet_values

    spec = ELEMENTS[name]
    new, worn = _morphed(spec.mesh_kind)
    for facets in ("carrying", "shaft", "outer"):
        facet_values(new, spec.make(), new.boundaries[facets], spec.intorder)  # first geometry fills the cache
        got = facet_values(worn, spec.make(), worn.boundaries[facets], spec.intorder)
        fb = FacetBasis(worn, spec.make(), facets=worn.boundaries[facets], intorder=spec.intorder)
        np.testing.assert_allclose(got.global_coordinates(), np.asarray(fb.global_coordinates()), rtol=0, atol=1e-15)
        np.testing.assert_allclose(got.normals, np.asarray(fb.normals), rtol=0, atol=1e-12)
        np.testing.assert_allclose(got.dx, fb.dx, rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_a_cold_facet_reference_equals_a_stock_facetbasis_without_its_newton(name):
    """Built straight on a morphed mesh (cache empty), with no FacetBasis: the parents, the
    DOF numbering, the rule and the basis values at the facet points are skfem's own."""
    from skfem import FacetBasis

    from fem import facets

    spec = ELEMENTS[name]
    _, worn = _morphed(spec.mesh_kind)
    for name_f in ("carrying", "shaft", "outer"):
        facets.FACET_REFERENCES.clear()
        got = facets.facet_values(worn, spec.make(), worn.boundaries[name_f], spec.intorder)
        fb = FacetBasis(worn, spec.make(), facets=worn.boundaries[name_f], intorder=spec.intorder)
        np.testing.assert_array_equal(got.tind, fb.tind)
        np.testing.assert_array_equal(got.element_dofs, fb.element_dofs)
        np.testing.assert_array_equal(got.ref.W, fb.W)
        assert got.Nbfun == fb.Nbfun
        for a in range(fb.Nbfun):
            np.testing.assert_allclose(got.basis[a][0], np.asarray(fb.basis[a][0]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(got.dx, fb.dx, rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_the_cached_reference_does_not_depend_on_the_geometry_that_filled_it(name):
    """Bit for bit: the same geometry gives the same facet and cell values whichever geometry
    filled the caches (a sweep's serial and parallel runs must give identical rows)."""
    from fem import cells, facets
    from fem.facets import facet_values

    spec = ELEMENTS[name]
    new, worn = _morphed(spec.mesh_kind)
    b = Basis(new, spec.make(), intorder=spec.intorder)
    out = []
    for first in (new, worn):
        facets.FACET_REFERENCES.clear()
        cells.CELL_REFERENCES.clear()
        facet_values(first, spec.make(), first.boundaries["carrying"], spec.intorder)
        cell_values(first, spec.make(), b.element_dofs, b.N, intorder=spec.intorder)
        fv = facet_values(worn, spec.make(), worn.boundaries["carrying"], spec.intorder)
        cv = cell_values(worn, spec.make(), b.element_dofs, b.N, intorder=spec.intorder)
        out.append((fv.dx, fv.normals, fv.ref.phi, cv.dx, cv.grads))
    for a, c in zip(*out):
        np.testing.assert_array_equal(a, c)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_numbering_without_a_basis_equals_a_stock_basis(name):
    """fem.cells.Numbering (the topology's DOF numbering, no CellBasis): the same element
    DOFs and boundary DOFs as a stock Basis, DOF locations to round-off."""
    from fem.cells import Numbering

    spec = ELEMENTS[name]
    _, worn = _morphed(spec.mesh_kind)
    b = Basis(worn, spec.make(), intorder=spec.intorder)
    got = Numbering(worn, spec.make())
    assert got.N == b.N
    np.testing.assert_array_equal(got.element_dofs, b.element_dofs)
    np.testing.assert_allclose(got.doflocs, b.doflocs, rtol=0, atol=1e-15)
    for f in ("shaft", "outer", "carrying"):
        np.testing.assert_array_equal(got.get_dofs(worn.boundaries[f]).all(), b.get_dofs(worn.boundaries[f]).all())


@pytest.mark.parametrize("name,per_facet", [("HexS2", 8), ("Hex2", 9), ("TetP2", 6)])
def test_facet_dofs_from_the_parents_equal_skfems_facet_dofs(name, per_facet):
    """fem.cells.Numbering.facet_dofs (each facet's parent and its local DOFs on that facet) gives
    skfem's ``get_facet_dofs(...).all()`` on every boundary; the local DOFs per facet are the
    element's count (HexS2: 4 vertices + 4 edges; Hex2: + the facet's centre; TetP2: 3 + 3)."""
    from fem.cells import Numbering, local_facet_dofs

    spec = ELEMENTS[name]
    _, worn = _morphed(spec.mesh_kind)
    got = Numbering(worn, spec.make())
    on = local_facet_dofs(worn, spec.make())
    assert on.shape == (worn.t2f.shape[0], spec.make().doflocs.shape[0])
    np.testing.assert_array_equal(on.sum(axis=1), per_facet)
    for f in worn.boundaries:
        np.testing.assert_array_equal(got.facet_dofs(worn.boundaries[f]),
                                      Basis(worn, spec.make()).get_dofs(worn.boundaries[f]).all())


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_facet_bases_at_one_facet_of_each_kind_equal_every_facets_own(name):
    """The facet reference evaluates the bases at one facet of each kind (the same parent-vertex
    correspondence): bit for bit what skfem's lbasis gives at every facet's own points."""
    from fem import facets

    spec = ELEMENTS[name]
    _, worn = _morphed(spec.mesh_kind)
    elem, vel = spec.make(), worn.elem()
    for f in ("carrying", "shaft", "outer", "start"):
        facets.FACET_REFERENCES.clear()
        ref = facets.facet_reference(worn, elem, worn.boundaries[f], spec.intorder)
        y = ref.Y
        for a in range(elem.doflocs.shape[0]):
            np.testing.assert_array_equal(ref.phi[a], np.broadcast_to(elem.lbasis(y, a)[0], y.shape[1:]))
        for k in range(worn.t.shape[0]):
            n, dn = vel.lbasis(y, k)
            np.testing.assert_array_equal(ref.geo_n[k], n)
            np.testing.assert_array_equal(ref.geo_dn[k], dn)
