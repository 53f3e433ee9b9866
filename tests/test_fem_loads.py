"""Load vectors: resultants and moments against closed forms, and the direction convention.

Carrying face of a flight z = s c theta + t, c = H / (2 pi): with X(r, theta), the
upward normal times dA is (s c sin(theta), -s c cos(theta), r) dr dtheta, so a normal
pressure q into the flight has the resultant F_z = -q (projected area), whatever the
pitch, and the axial moment M_z = s q c extent (ra^2 - ri^2) / 2. Friction tau along the
helix tangent (s r e_theta + c e_z)/sqrt(r^2 + c^2), dA = sqrt(r^2 + c^2) dr dtheta,
gives M_z = s tau extent (ra^3 - ri^3) / 3 and F_z = tau c extent (ra - ri).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from skfem import FacetBasis

import fem
from fem.elements import ELEMENTS
from fem.loads import Loads, body_load, facet_load
from fem import assembly
from test_fem_support import sector

RI, RA, H, T = 0.02, 0.10, 0.15, 0.008
EXT = 30.0


def _face_forces(sm, loads, name="HexS2"):
    spec = ELEMENTS[name]
    m = sm.mesh
    fb = FacetBasis(m, spec.make(), facets=m.boundaries["carrying"], intorder=spec.intorder)
    fe = facet_load(fb, loads, sm.geometry)
    d = assembly.vector_dofs(fb.element_dofs)
    f = np.zeros(3 * fb.N)
    np.add.at(f, d.ravel(), fe.ravel())
    f = f.reshape(-1, 3)
    x = fb.doflocs
    # sum of x_d f_d is exact for the moment: x is in the element space on this geometry
    moment_z = float(np.sum(x[0] * f[:, 1] - x[1] * f[:, 0]))
    return f.sum(axis=0), moment_z


@pytest.mark.parametrize("hand", ["right", "left"])
@pytest.mark.parametrize("name", ["HexS2", "TetP2"])
def test_normal_pressure_resultant_and_moment(hand, name):
    sm = sector(pitch=H, t=T, extent_deg=EXT, nr=6, nc=8, nl=1, handedness=hand, tet=name == "TetP2")
    q = 5e3
    f, mz = _face_forces(sm, Loads(uniform_pressure_pa=q), name)
    ext = math.radians(EXT)
    s = 1 if hand == "right" else -1
    proj = ext / 2 * (RA**2 - RI**2)
    c = H / (2 * math.pi)
    chord = 1 - (math.radians(EXT / 8)) ** 2 / 12  # straight-sided cells: area deficit of the chords
    assert f[2] == pytest.approx(-q * proj, rel=2e-3)
    assert f[2] / (-q * proj) == pytest.approx(chord, abs=5e-4)
    assert mz == pytest.approx(s * q * c * proj, rel=3e-3)


@pytest.mark.parametrize("hand", ["right", "left"])
def test_friction_opposes_the_flights_motion(hand):
    """The screw lifts the bulk: right-handed turns with omega along -z. The friction torque
    on the flight opposes omega; its axial force points up. Magnitudes as the closed form."""
    sm = sector(pitch=H, t=T, extent_deg=EXT, nr=6, nc=8, nl=1, handedness=hand)
    tau = 1e3
    f, mz = _face_forces(sm, Loads(traction=lambda r: (np.zeros_like(r), np.full_like(r, tau))))
    ext = math.radians(EXT)
    s = 1 if hand == "right" else -1
    omega_z = -s  # sense of rotation that lifts the bulk
    assert mz * omega_z < 0
    assert mz == pytest.approx(s * tau * ext * (RA**3 - RI**3) / 3, rel=3e-3)
    assert f[2] == pytest.approx(tau * H / (2 * math.pi) * ext * (RA - RI), rel=3e-3)


def test_traction_callable_is_evaluated_at_the_face_radius():
    """p(r) = p0 r / ra: F_z = -p0 ext (ra^3 - ri^3) / (3 ra) (the projected moment of r)."""
    sm = sector(pitch=H, t=T, extent_deg=EXT, nr=12, nc=8, nl=1)
    p0 = 4e3
    f, _ = _face_forces(sm, Loads(traction=lambda r: (p0 * r / RA, 0.0 * r)))
    ext = math.radians(EXT)
    assert f[2] == pytest.approx(-p0 * ext * (RA**3 - RI**3) / (3 * RA), rel=2e-3)


def test_body_loads_centrifugal_and_gravity():
    from skfem import Basis
    sm = sector(pitch=H, t=T, extent_deg=EXT, nr=6, nc=8, nl=1)
    spec = ELEMENTS["HexS2"]
    b = Basis(sm.mesh, spec.make(), intorder=spec.intorder)
    rho, om, g = 7800.0, 30.0, 9.81
    fe = body_load(b, Loads(angular_speed_rad_per_s=om, gravity_m_per_s2=g), rho)
    d = assembly.vector_dofs(b.element_dofs)
    f = np.zeros(3 * b.N)
    np.add.at(f, d.ravel(), fe.ravel())
    f = f.reshape(-1, 3).sum(axis=0)
    ext = math.radians(EXT)
    vol = b.dx.sum()
    assert f[2] == pytest.approx(-rho * g * vol, rel=1e-12)
    # closed form on the exact sector: int x dV = t (ra^3 - ri^3)/3 sin(ext)
    assert f[0] == pytest.approx(rho * om**2 * T * (RA**3 - RI**3) / 3 * math.sin(ext), rel=3e-3)
    assert f[1] == pytest.approx(rho * om**2 * T * (RA**3 - RI**3) / 3 * (1 - math.cos(ext)), rel=3e-3)


def test_load_factor_scales_the_response_linearly():
    sm = sector(pitch=H, t=T, extent_deg=2.0, nr=6, nc=1, nl=2)
    mat = fem.Material()
    base = Loads(uniform_pressure_pa=5e3, angular_speed_rad_per_s=29.3, gravity_m_per_s2=9.81)
    r1 = fem.solve(sm, mat, base)
    r2 = fem.solve(sm, mat, Loads(uniform_pressure_pa=5e3, angular_speed_rad_per_s=29.3,
                                  gravity_m_per_s2=9.81, load_factor=2.5))
    assert r2.tip_deflection_m == pytest.approx(2.5 * r1.tip_deflection_m, rel=1e-10)
    assert r2.weld_stress_pa == pytest.approx(2.5 * r1.weld_stress_pa, rel=1e-10)


def test_normal_versus_vertical_load_direction_matters():
    """Same q applied vertically (p n_z on the projection) instead of along the normal: on the
    helicoid the weld stress is about 28 % lower, so the direction is a decision (normal)."""
    sm = sector(pitch=H, t=T, extent_deg=2.0, nr=10, nc=1, nl=2, ratio=1.2)
    mat = fem.Material()
    normal = fem.solve(sm, mat, Loads(uniform_pressure_pa=5e3))
    # vertical load of the same magnitude per area: decompose -q e_z = -q n_z n + tangential part;
    # emulate with pressure q n_z plus the tangential (friction-direction) part q * (-n_t)
    c = H / (2 * math.pi)

    def vertical(r):
        nz = r / np.sqrt(r**2 + c**2)
        nt = c / np.sqrt(r**2 + c**2)  # |tangential part| of e_z along the helix tangent
        return 5e3 * nz, -5e3 * nt

    vert = fem.solve(sm, mat, Loads(traction=vertical))
    from mesh import helicoid_area_m2
    ext = math.radians(2.0)
    assert vert.applied_load_n[2] == pytest.approx(-5e3 * helicoid_area_m2(RI, RA, H, ext), rel=1e-3)
    assert normal.applied_load_n[2] == pytest.approx(-5e3 * ext / 2 * (RA**2 - RI**2), rel=1e-3)
    print("vertical/normal weld stress", vert.weld_stress_pa / normal.weld_stress_pa,
          "tip", vert.tip_deflection_m / normal.tip_deflection_m)
    # stack-notes measured 3.96 / 5.49 = 0.72 on a cut turn with another mesh and code
    assert 0.65 < vert.weld_stress_pa / normal.weld_stress_pa < 0.80


@pytest.mark.parametrize("field,kw", [("loads.load_factor", {"load_factor": 0.0}),
                                      ("loads.uniform_pressure_pa", {"uniform_pressure_pa": float("nan")}),
                                      ("loads.gravity_m_per_s2", {"gravity_m_per_s2": -1.0})])
def test_bad_loads_are_user_errors(field, kw):
    with pytest.raises(fem.FemError, match=field):
        Loads(**kw)
    assert fem.FemError.user_error is True


def test_resisting_torque_per_turn_matches_assembled_moment():
    """The closed-form torque integral against the moment of the assembled load vector, full turn."""
    from fem.loads import resisting_torque_per_turn_nm, drive_torque_factor
    sm = sector(pitch=H, t=T, extent_deg=360.0, nr=12, nc=120, nl=1)
    trac = lambda r: (2e3 + 3e4 * (r - RI), 800.0 * r / RA)  # noqa: E731
    _, mz = _face_forces(sm, Loads(traction=trac))
    t_turn = resisting_torque_per_turn_nm(trac, RI, RA, H)
    assert mz == pytest.approx(t_turn, rel=2e-3)  # right-handed: resisting torque is +z
    assert drive_torque_factor(10 * t_turn, 3.0, trac, RI, RA, H) == pytest.approx(10 * H / 3.0)


def test_cached_facet_values_equal_stock_facetbasis_on_a_morphed_mesh():
    """fem.facets reuses the reference points of the first geometry: on a morphed mesh
    (same topology, new nodes) it must give what a fresh skfem FacetBasis gives."""
    import mesh as meshpkg
    from skfem import ElementHexS2, FacetBasis

    from fem.facets import facet_values

    g = meshpkg.FlightGeometry(0.02, 0.1, 0.15)
    fm = meshpkg.build_flight(g, meshpkg.ThicknessProfile.constant(0.008), extent_deg=10.0,
                              radial_elements=4, circumferential_elements=2, engine="numpy")
    e = ElementHexS2()
    facet_values(fm.mesh, e, fm.mesh.boundaries["carrying"], 4)  # first geometry fills the cache
    worn = meshpkg.morph(fm, meshpkg.ThicknessProfile(np.linspace(0.02, 0.1, 9),
                                                      np.linspace(0.008, 0.003, 9) ** 1.2 / 0.008 ** 0.2))
    got = facet_values(worn.mesh, e, worn.mesh.boundaries["carrying"], 4)
    fb = FacetBasis(worn.mesh, e, facets=worn.mesh.boundaries["carrying"], intorder=4)
    np.testing.assert_allclose(got.global_coordinates(), np.asarray(fb.global_coordinates()), atol=1e-15)
    np.testing.assert_allclose(got.normals, np.asarray(fb.normals), atol=1e-12)
    np.testing.assert_allclose(got.dx, fb.dx, rtol=1e-12)
    for a in range(fb.Nbfun):
        np.testing.assert_allclose(got.basis[a][0], np.asarray(fb.basis[a][0]), atol=1e-13)
    np.testing.assert_array_equal(got.tind, fb.tind)


@pytest.mark.parametrize("kind", ["hex", "tet"])
def test_facet_areas_equal_the_facet_values_measure_on_a_morphed_mesh(kind):
    """fem.facets.facet_areas (the weld stations' shaft areas) from the facets' own maps equals the
    Nanson measure of fem.facets.facet_values on the vertex element, every boundary of a worn mesh."""
    import mesh as meshpkg
    from skfem import ElementHex1, ElementTetP1

    from fem.facets import facet_areas, facet_values

    g = meshpkg.FlightGeometry(0.02, 0.1, 0.15)
    fm = meshpkg.build_flight(g, meshpkg.ThicknessProfile.constant(0.008), extent_deg=30.0, kind=kind,
                              radial_elements=4, circumferential_elements=3, engine="numpy")
    worn = meshpkg.morph(fm, meshpkg.ThicknessProfile(np.linspace(0.02, 0.1, 9),
                                                      np.linspace(0.008, 0.003, 9) ** 1.2 / 0.008 ** 0.2))
    el = ElementHex1() if kind == "hex" else ElementTetP1()
    for b in ("shaft", "carrying", "outer", "start"):
        f = worn.mesh.boundaries[b]
        ref = facet_values(worn.mesh, el, f, 2).dx.sum(axis=1)
        np.testing.assert_allclose(facet_areas(worn.mesh, f), ref, rtol=1e-14, err_msg=b)
