"""A steep radial grading over many elements makes a sliver that breaks skfem's inverse
mapping; mesh.build_flight refuses it with the fix (MIN_RADIAL_FRACTION)."""

import pytest

import fem
import mesh
from mesh import build as mesh_build


def _build(n, grading):
    g = mesh.FlightGeometry(0.02, 0.10, 0.15, thickness_basis="axial")
    return mesh.build_flight(g, mesh.ThicknessProfile.constant(0.008), extent_deg=2.0, radial_elements=n,
                             radial_grading=grading, circumferential_elements=1, engine="numpy")


def test_sliver_grading_is_refused_with_the_fix():
    with pytest.raises(mesh.MeshError, match=r"radial_grading = 1.2: .*64 radial elements.*radial_grading = 1.03"):
        _build(64, 1.2)
    # the suggested grading builds, and its first element is ~0.56 % of the width
    fm = _build(64, 1.2 ** (10 / 64))
    assert fm.radii_m.size == 65


def test_without_the_guard_the_sliver_breaks_stock_skfem(monkeypatch):
    """The failure the guard prevents: at grading 1.2 and 64 elements the first element is
    0.14 um wide, and skfem's FacetBasis Newton iteration does not converge on it (any stock
    skfem tool opening the mesh would fail)."""
    from skfem import ElementHexS2, FacetBasis

    monkeypatch.setattr(mesh_build, "MIN_RADIAL_FRACTION", 0.0)
    fm = _build(64, 1.2)
    with pytest.raises(Exception) as info:
        FacetBasis(fm.mesh, ElementHexS2(), facets=fm.mesh.boundaries["carrying"], intorder=4)
    assert "Newton iteration" in str(info.value)


def test_fem_solve_needs_no_newton_and_solves_even_the_sliver(monkeypatch):
    """fem.facets places the facet points exactly (issue 13: no Newton pass), so fem.solve
    itself no longer fails on the sliver: its tip deflection and weld stress agree with the
    suggested grading's mesh (same problem, well-shaped elements) within 0.1 %."""
    good = fem.solve(_build(64, 1.2 ** (10 / 64)), fem.Material(), fem.Loads(uniform_pressure_pa=5e3))
    monkeypatch.setattr(mesh_build, "MIN_RADIAL_FRACTION", 0.0)
    sliver = fem.solve(_build(64, 1.2), fem.Material(), fem.Loads(uniform_pressure_pa=5e3))
    assert sliver.tip_deflection_m == pytest.approx(good.tip_deflection_m, rel=1e-3)
    assert sliver.weld_stress_pa == pytest.approx(good.weld_stress_pa, rel=1e-3)
