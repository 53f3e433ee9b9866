"""Kinematics (Eqs. 3-8) and the traction on the carrying face (Eqs. 9-10)."""

import math

import numpy as np
import pytest

from wear import (Bulk, FlightGeometry, G, Kinematics, OperatingPoint, bulk_motion, carrying_face_traction,
                  critical_radius, critical_speed_rpm, helix_angle, limit_speed, sliding_speed,
                  traction_function)

F = FlightGeometry(0.02, 0.1, 0.15)
B = Bulk()
R = np.linspace(0.02, 0.1, 81)
CONST = Kinematics(helix_angle="constant", helix_angle_deg=13.4)


def test_local_helix_angle_is_13_4_deg_at_ra_only_for_H_015():
    a = helix_angle(np.array([0.02, 0.1]), F)
    assert math.degrees(a[1]) == pytest.approx(13.4, abs=0.05)  # Table 2
    assert math.degrees(a[0]) == pytest.approx(50.0, abs=0.2)  # errata: ~50 deg at r_i
    a2 = helix_angle(np.array([0.1]), FlightGeometry(0.02, 0.1, 0.3))
    assert math.degrees(a2[0]) > 25  # depends on pitch
    np.testing.assert_allclose(helix_angle(R, F, CONST), math.radians(13.4))


def test_limit_speed_has_tan_inside_the_root_and_solves_eq3():
    """Errata, Eq. 5: Eq. 3 with mu_p = tan(beta) gives v_k^2 = r g tan(a + b) / mu_g."""
    a = helix_angle(R, F)
    vk = limit_speed(R, a, B)
    mu_p, mu_g = B.flight_friction, B.shell_friction
    lhs = G * (np.sin(a) + mu_p * np.cos(a))  # Eq. 3, per unit mass
    rhs = vk ** 2 / R * mu_g * (np.cos(a) - mu_p * np.sin(a))
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12)
    printed = np.sqrt(R * G / mu_g) * np.tan(a + B.friction_angle_rad)  # tan outside, as printed in Eq. 5
    assert not np.allclose(printed, vk, rtol=1e-3)


def test_limit_speed_is_infinite_where_lifting_is_impossible():
    steep = FlightGeometry(0.02, 0.1, 0.4)
    a = helix_angle(R, steep)
    vk = limit_speed(R, a, B)
    bad = a + B.friction_angle_rad >= math.pi / 2
    assert bad.any() and np.all(np.isinf(vk[bad])) and np.all(np.isfinite(vk[~bad]))


def test_critical_speeds_of_the_errata():
    assert critical_speed_rpm(np.array([0.1]), F, B, CONST)[0] == pytest.approx(125.6, abs=0.1)
    assert critical_speed_rpm(np.array([0.02]), F, B)[0] == pytest.approx(583, abs=1)
    # at 280 rpm only r > 38.6 mm slides (local angle)
    assert critical_radius(280 * 2 * math.pi / 60, F, B) == pytest.approx(0.0386, abs=2e-4)


def test_sliding_speed_is_along_the_helix_and_divides_by_cos_alpha():
    """Errata, Eq. 6: relative speed along the helix is (omega r - v_k) / cos(alpha)."""
    w = 280 * 2 * math.pi / 60
    a = helix_angle(R, F)
    vk = limit_speed(R, a, B)
    vs = sliding_speed(R, w, np.minimum(w * R, vk), a)
    dv = np.maximum(w * R - vk, 0)
    np.testing.assert_allclose(vs, dv / np.cos(a), rtol=1e-13)
    # the relative velocity (circumferential dv, axial dv tan a) has magnitude vs: it lies on the face
    np.testing.assert_allclose(np.hypot(dv, dv * np.tan(a)), vs, rtol=1e-13)


@pytest.mark.parametrize("frac", [0.0, 0.01, 0.5, 0.95, 0.999])
@pytest.mark.parametrize("kin", [Kinematics(), CONST, Kinematics(bulk_rotation="ring"),
                                 Kinematics(bulk_rotation="ring", free_surface="bulk"),
                                 Kinematics(bulk_rotation="ring", free_surface="bulk", shell_pressure="janssen")])
def test_below_critical_speed_is_static_finite_and_never_negative(frac, kin):
    from wear import ring_critical_rpm
    crit = (ring_critical_rpm(F, B, 0.8, kin) if kin.bulk_rotation == "ring"
            else critical_speed_rpm(np.array([0.1]), F, B, kin)[0])
    t = carrying_face_traction(R, F, B, OperatingPoint(frac * crit, 0.8), kin)
    for arr in (t.pressure_pa, t.shear_pa, t.sliding_speed_m_per_s):
        assert np.all(np.isfinite(arr))
    assert np.all(t.sliding_speed_m_per_s == 0.0)
    assert np.all(t.pressure_pa >= 0)
    assert set(t.regime) <= {"static", "empty"}
    assert np.all(np.abs(t.shear_pa) <= B.flight_friction * t.pressure_pa + 1e-12)


@pytest.mark.parametrize("h", [0.1, 0.15, 0.25, 0.4])
@pytest.mark.parametrize("rpm", [0.0, 150.0, 280.0, 400.0, 3000.0])
@pytest.mark.parametrize("fill", [1e-6, 0.2, 0.8, 1.0])
def test_traction_is_finite_everywhere(h, rpm, fill):
    f = FlightGeometry(0.02, 0.1, h)
    for kin in (Kinematics(), Kinematics(bulk_rotation="ring", free_surface="bulk"),
                Kinematics(bulk_rotation="ring", free_surface="bulk", shell_pressure="janssen")):
        t = carrying_face_traction(R, f, B, OperatingPoint(rpm, fill), kin)
        for arr in (t.pressure_pa, t.shear_pa, t.sliding_speed_m_per_s):
            assert np.all(np.isfinite(arr)) and arr.shape == R.shape
        assert np.all(t.pressure_pa >= 0) and np.all(t.sliding_speed_m_per_s >= 0)


def test_pressure_is_dimensionally_consistent_and_independent_of_particle_size():
    """Errata, Eqs. 9-10: p_n = rho k (g cos a + mu_s v_b^2 / r sin a) in Pa; D_p cancels."""
    op = OperatingPoint(280, 0.8)
    t = carrying_face_traction(R, F, B, op)
    m = bulk_motion(R, F, B, op)
    a, k, vb = m.helix_angle_rad, m.fill_height_m, m.bulk_speed_m_per_s
    expect = B.density_kg_per_m3 * k * (G * np.cos(a) + B.internal_friction * vb ** 2 / R * np.sin(a))
    np.testing.assert_allclose(t.pressure_pa, expect, rtol=1e-13)
    t2 = carrying_face_traction(R, F, Bulk(particle_diameter_m=0.002), op)
    np.testing.assert_array_equal(t.pressure_pa, t2.pressure_pa)
    # order of magnitude: a 0.15 m coal column weighs about 2.2 kPa
    assert 1e2 < t.pressure_pa.max() < 1e4


def test_pressure_and_shear_continuous_at_the_critical_radius():
    w = 280 * 2 * math.pi / 60
    rc = critical_radius(w, F, B)
    eps = 1e-9
    t = carrying_face_traction(np.array([rc - eps, rc + eps]), F, B, OperatingPoint(280, 0.8))
    assert list(t.regime) == ["static", "sliding"]
    assert t.pressure_pa[1] == pytest.approx(t.pressure_pa[0], rel=1e-6)
    assert t.shear_pa[1] == pytest.approx(t.shear_pa[0], rel=1e-6)
    assert t.shear_pa[1] == pytest.approx(B.flight_friction * t.pressure_pa[1], rel=1e-12)


def test_static_shear_holds_the_bulk_against_gravity_at_rest():
    t = carrying_face_traction(R, F, B, OperatingPoint(0.0, 0.5))
    a = helix_angle(R, F)
    # at rest: friction on the flight is the downslope weight component, along -t, capped at mu_p p
    expect = -np.minimum(np.tan(a), B.flight_friction) * t.pressure_pa
    np.testing.assert_allclose(t.shear_pa, expect, rtol=1e-12)


def test_traction_function_is_the_same_formula():
    op = OperatingPoint(280, 0.8)
    for kin in (Kinematics(), Kinematics(bulk_rotation="ring")):
        load = traction_function(F, B, op, kin)
        rr = np.linspace(0.02, 0.1, 12).reshape(3, 4)
        p, s = load(rr)
        t = carrying_face_traction(rr.ravel(), F, B, op, kin)
        np.testing.assert_array_equal(p.ravel(), t.pressure_pa)
        np.testing.assert_array_equal(s.ravel(), t.shear_pa)
        assert p.shape == (3, 4)


def test_radius_outside_the_flight_is_an_input_error():
    from wear import InputError
    with pytest.raises(InputError, match="r_m"):
        carrying_face_traction(np.array([0.2]), F, B, OperatingPoint(280, 0.8))


def test_ring_model_slides_just_above_its_critical_speed():
    from wear import ring_critical_rpm
    kin = Kinematics(bulk_rotation="ring")
    crit = ring_critical_rpm(F, B, 0.8, kin)
    assert 100 < crit < 125.6  # the whole bulk annulus presses on the shell: lower than one particle at r_a
    t = carrying_face_traction(R, F, B, OperatingPoint(crit * 1.01, 0.8), kin)
    assert np.all(t.regime == "sliding") and np.all(t.sliding_speed_m_per_s > 0)
