"""Fill height k(r): volume constraint, bounds, continuity, Eq. 17 and Table 1 (errata)."""

import math

import numpy as np
import pytest

from wear import FlightGeometry, G, eq17_printed, fill_case, fill_case_q, fill_height, fill_parameter

RPM = 2 * math.pi / 60
GL_X, GL_W = np.polynomial.legendre.leggauss(4)


def table1_printed_case(flight: FlightGeometry, fill: float, omega_rad_per_s: float, g: float = G) -> list[str]:
    """The cases whose PRINTED Table 1 range contains (omega, phi) (the errata test's reading).

    Case II's printed range is garbled beyond reading and is left out; case III
    is taken as printed, with min(1 - q, 1 - 1/(4q)). The test below shows
    that the printed ranges overlap (the corrected ones do not).
    """
    q = fill_parameter(omega_rad_per_s, flight, g)
    out = []
    if q <= fill <= 1.0 - q:
        out.append("I")
    if q > 0:
        inv = 1.0 / (4.0 * q)
        if fill >= min(1.0 - q, 1.0 - inv):
            out.append("III")
        if inv <= fill <= 1.0 - inv:
            out.append("IV")
    return out


def _kinks(f, flight, fill, omega):
    """Radii where k touches 0 or H, found by bisection on the black-box k(r)."""
    ri, ra, h = flight.inner_radius_m, flight.outer_radius_m, flight.pitch_m
    out = []
    for pred in (lambda k: k > 0.0, lambda k: k < h):
        a, b = ri, ra
        fa = pred(f(np.array([a]), flight, fill, omega)[0])
        fb = pred(f(np.array([b]), flight, fill, omega)[0])
        if fa == fb:
            continue
        for _ in range(200):
            m = 0.5 * (a + b)
            if pred(f(np.array([m]), flight, fill, omega)[0]) == fa:
                a = m
            else:
                b = m
        out.append(0.5 * (a + b))
    return sorted(out)


def _volume(flight, fill, omega):
    """2 pi int r k dr, split at the kinks: r k(r) is a cubic on each piece, so 4-point
    Gauss-Legendre is exact."""
    ri, ra = flight.inner_radius_m, flight.outer_radius_m
    edges = [ri, *_kinks(fill_height, flight, fill, omega), ra]
    v = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        x = 0.5 * (a + b) + 0.5 * (b - a) * GL_X
        v += 0.5 * (b - a) * np.sum(GL_W * x * fill_height(x, flight, fill, omega))
    return 2 * math.pi * v


def _states():
    for h in np.linspace(0.1, 0.4, 7):
        for rpm in np.linspace(0.0, 400.0, 12):
            for fill in np.linspace(0.01, 1.0, 13):
                yield FlightGeometry(0.02, 0.1, float(h)), float(rpm), float(fill)


STATES = list(_states())


def test_grid_has_at_least_1000_states():
    assert len(STATES) >= 1000


def test_volume_constraint_to_1e10_on_1000_states():
    worst = 0.0
    cases = set()
    for flight, rpm, fill in STATES:
        omega = rpm * RPM
        target = fill * (flight.outer_radius_m ** 2 - flight.inner_radius_m ** 2) * math.pi * flight.pitch_m  # Eq. 13
        v = _volume(flight, fill, omega)
        worst = max(worst, abs(v - target) / target)
        cases.add(fill_case(flight, fill, omega))
    assert worst < 1e-10
    assert cases == {"I", "II", "III", "IV"}  # the grid exercises all four fill types


def test_bounds_0_le_k_le_H_everywhere():
    r = np.linspace(0.02, 0.1, 101)
    for flight, rpm, fill in STATES:
        k = fill_height(r, flight, fill, rpm * RPM)
        assert np.all(np.isfinite(k))
        assert k.min() >= 0.0 and k.max() <= flight.pitch_m


def test_speed_zero_is_a_flat_layer():
    f = FlightGeometry(0.02, 0.1, 0.15)
    r = np.linspace(0.02, 0.1, 9)
    for fill in (0.01, 0.3, 0.8, 1.0):
        np.testing.assert_allclose(fill_height(r, f, fill, 0.0), fill * 0.15, rtol=0, atol=1e-15)
        assert fill_case(f, fill, 0.0) == "I"


@pytest.mark.parametrize("rpm", [0.0, 1e-6, 120.0, 400.0, 3000.0])
@pytest.mark.parametrize("fill", [1e-9, 1e-4, 0.5, 1 - 1e-9, 1.0])
def test_extreme_states_are_finite_and_conserve_volume(rpm, fill):
    f = FlightGeometry(0.02, 0.1, 0.15)
    omega = rpm * RPM
    k = fill_height(np.linspace(0.02, 0.1, 201), f, fill, omega)
    assert np.all(np.isfinite(k)) and k.min() >= 0 and k.max() <= 0.15
    target = fill * (0.1 ** 2 - 0.02 ** 2) * math.pi * 0.15
    assert abs(_volume(f, fill, omega) - target) <= 1e-9 * target
    if fill == 1.0:
        np.testing.assert_allclose(k, 0.15, rtol=1e-12)


def _boundaries(q):
    """Fill values where the corrected Table 1 changes case, for this q."""
    out = [q, 1 - q]
    if q > 0:
        out += [1 / (4 * q), 1 - 1 / (4 * q)]
    return [b for b in out if 0.0 < b < 1.0]


def test_k_continuous_across_case_boundaries_in_fill():
    r = np.linspace(0.02, 0.1, 401)
    eps = 1e-9
    n = 0
    for h in (0.1, 0.15, 0.25, 0.4):
        f = FlightGeometry(0.02, 0.1, h)
        for rpm in (60, 120, 200, 280, 360, 400):
            omega = rpm * RPM
            for b in _boundaries(fill_parameter(omega, f)):
                lo, hi = fill_height(r, f, b - eps, omega), fill_height(r, f, b + eps, omega)
                # k depends on phi with slope of order H / sqrt(eps) at worst near case II/III onset
                assert np.max(np.abs(hi - lo)) < 1e-3 * h
                n += fill_case(f, b - eps, omega) != fill_case(f, b + eps, omega)
    assert n > 20  # real case changes among the candidate boundaries


def test_k_continuous_across_case_boundaries_in_speed():
    r = np.linspace(0.02, 0.1, 401)
    f = FlightGeometry(0.02, 0.1, 0.15)
    du = 0.1 ** 2 - 0.02 ** 2
    n = 0
    for fill in (0.1, 0.2, 0.4, 0.6, 0.8, 0.95):
        # q = omega^2 du / (4 g H): the q of each boundary, then its omega
        for qb in (fill, 1 - fill, 1 / (4 * fill), 1 / (4 * (1 - fill))):
            omega = math.sqrt(qb * 4 * G * 0.15 / du)
            cases = {fill_case(f, fill, omega * (1 - 1e-9)), fill_case(f, fill, omega * (1 + 1e-9))}
            lo = fill_height(r, f, fill, omega * (1 - 1e-9))
            hi = fill_height(r, f, fill, omega * (1 + 1e-9))
            assert np.max(np.abs(hi - lo)) < 1e-6 * 0.15
            n += len(cases) > 1
    assert n >= 12  # each of these is a real case change


def _corrected(q, phi):
    """Corrected Table 1, written independently of wear.fill."""
    hits = []
    if q <= phi <= 1 - q:
        hits.append("I")
    if q > 0 and phi <= min(q, 1 / (4 * q)):
        hits.append("II")
    if q > 0 and phi >= max(1 - q, 1 - 1 / (4 * q)):
        hits.append("III")
    if q > 0 and 1 / (4 * q) <= phi <= 1 - 1 / (4 * q):
        hits.append("IV")
    return hits


def test_corrected_table1_has_no_gaps_and_no_overlaps():
    rng = np.random.default_rng(1)
    for q, phi in zip(rng.uniform(0, 5, 20000), rng.uniform(1e-6, 1, 20000)):
        hits = _corrected(q, phi)
        assert len(hits) == 1, (q, phi, hits)
        assert fill_case_q(q, phi) == hits[0]


def test_printed_table1_case_III_with_min_overlaps_case_IV():
    """Errata, Table 1: printed with min, case III claims the case-IV states of Table 7."""
    f = FlightGeometry(0.02, 0.1, 0.15)
    for rpm, fill in ((280, 0.8), (360, 0.8), (280, 0.6)):
        omega = rpm * RPM
        printed = table1_printed_case(f, fill, omega)
        assert "III" in printed and "IV" in printed
        assert fill_case(f, fill, omega) == "IV"


def test_eq17_printed_forms_equal_unified_inside_corrected_ranges():
    r = np.linspace(0.02, 0.1, 161)
    n = {c: 0 for c in ("I", "II", "III", "IV")}
    for flight, rpm, fill in STATES:
        if rpm == 0:
            continue
        omega = rpm * RPM
        case = fill_case(flight, fill, omega)
        k = fill_height(r, flight, fill, omega)
        printed = eq17_printed(r, flight, fill, omega, case)
        inside = (printed >= 0) & (printed <= flight.pitch_m)
        assert inside.any()
        assert np.max(np.abs(printed[inside] - k[inside])) <= 1e-12 * flight.pitch_m
        assert np.max(np.abs(np.clip(printed, 0, flight.pitch_m) - k)) <= 1e-12 * flight.pitch_m
        n[case] += 1
    assert min(n.values()) > 10


def test_eq17_printed_forms_leave_0_H_unclipped():
    """Errata, Eq. 17: unclipped, case II goes negative, III exceeds H, IV does both."""
    f = FlightGeometry(0.02, 0.1, 0.15)
    r = np.linspace(0.02, 0.1, 401)
    om = 400 * RPM
    q = fill_parameter(om, f)
    phi2 = 0.5 * min(q, 1 / (4 * q))
    assert fill_case(f, phi2, om) == "II" and eq17_printed(r, f, phi2, om, "II").min() < 0
    phi3 = 1 - 0.5 * (1 - max(1 - q, 1 - 1 / (4 * q)))
    assert fill_case(f, phi3, om) == "III" and eq17_printed(r, f, phi3, om, "III").max() > 0.15
    k4 = eq17_printed(r, f, 0.5, om, "IV")
    assert fill_case(f, 0.5, om) == "IV" and k4.min() < 0 and k4.max() > 0.15
    # At 280 rpm, phi 0.2 the printed case-IV form has a negative radial mean
    om = 280 * RPM
    assert eq17_printed(r, f, 0.2, om, "IV").mean() < 0
