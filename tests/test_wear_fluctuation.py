"""Granular velocity fluctuations (wear.fluctuation) and the default "granular" kinematics (issue 14)."""

import math
from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters
from cases import load_case
from cases.commands.calibrate import calibrate, read_data
from cases.sweep.throughput import throughput_kg_per_s
from wear import (G, Archard, Bulk, FlightGeometry, Kinematics, OperatingPoint, average_rates, bulk_motion,
                  fluctuation_speed, helix_angle, mean_friction_fraction, mean_slip_speed, ring_bulk_omega,
                  ring_critical_rpm)
from wear.traction import janssen_ratio

ROOT = Path(__file__).resolve().parents[1]
LX200 = str(ROOT / "cases" / "lx200.toml")
DATA = str(ROOT / "cases" / "edem_table7.csv")
F = FlightGeometry(0.02, 0.1, 0.15)
B = Bulk()
A = Archard()
GRANULAR = Kinematics(bulk_rotation="ring", free_surface="bulk", shell_pressure="janssen", fluctuation="shear")
GABLER = Kinematics(bulk_rotation="ring", free_surface="bulk", shell_pressure="janssen")


def _avg(rpm, fill, kin=GRANULAR, flight=F):
    return average_rates(flight, B, OperatingPoint(rpm, fill), A, kin).area_weighted_m_per_s


def test_rice_mean_and_mean_friction_match_monte_carlo():
    """E|u e1 + delta| and E[(u + delta_1) / |.|] for delta ~ N(0, sigma^2 I2), against sampling."""
    rng = np.random.default_rng(14)
    d = rng.standard_normal((2, 400_000))
    for u in (0.0, 0.2, 0.7, 1.5, 4.0, 25.0):
        v = np.hypot(u + d[0], d[1])
        assert mean_slip_speed(u, 1.0) == pytest.approx(v.mean(), rel=3e-3)
        assert mean_friction_fraction(u, 1.0) == pytest.approx(((u + d[0]) / v).mean(), abs=3e-3)
    # limits: no fluctuation -> the mean slip and full Coulomb friction; no mean slip -> sigma sqrt(pi/2), 0
    np.testing.assert_allclose(mean_slip_speed(np.array([0.0, 2.0]), 0.0), [0.0, 2.0], rtol=0, atol=0)
    np.testing.assert_allclose(mean_friction_fraction(np.array([0.0, 2.0]), 0.0), [0.0, 1.0], rtol=0, atol=0)
    assert mean_slip_speed(0.0, 0.3) == pytest.approx(0.3 * math.sqrt(math.pi / 2), rel=1e-14)
    assert mean_slip_speed(1e4, 1.0) == pytest.approx(1e4 + 0.5e-4, rel=1e-15)  # u + sigma^2 / 2u


def test_fluctuation_speed_is_grain_diameter_times_channel_shear():
    w = 280 * math.pi / 30
    assert fluctuation_speed(F, B, w) == pytest.approx(0.016 * w * 0.1 / 0.08, rel=1e-15)  # 0.586 m/s


def test_default_model_puts_all_12_table7_rows_within_20_percent():
    """The acceptance test of issue 14: its model (the default before issue 22: granular with Eq. 9's
    pressure, model.pressure = "eq9"), K calibrated on row 3 ONLY."""
    case = load_case(LX200, ["model.pressure=eq9"])
    kin = adapters.kinematics(case)
    assert (case["model.kinematics"], kin.bulk_rotation, kin.fluctuation) == ("granular", "ring", "shear")
    out = calibrate(case, read_data(DATA), [2])
    errors = [r["relative_error"] for r in out["rows"]]
    print("\n" + " ".join(f"{e * 100:+.1f}" for e in errors), f"K = {out['coefficient']:.4g}")
    assert out["rows_within_20_percent"] == 12
    assert max(abs(e) for e in errors) <= 0.20
    assert out["coefficient"] == pytest.approx(7.06e-4, rel=0.01)  # docs/wear-model.md


def test_reduces_to_the_coulomb_ring_at_high_speed():
    """Where the mean slip dominates, the model is its Coulomb base (attempt D) plus sigma^2 / 2u^2:
    within 7 % at 400 rpm, 4.5 % at 1000 rpm, and the excess falls with speed (docs/wear-model.md)."""
    ratios = [_avg(n, 0.8) / _avg(n, 0.8, GABLER) for n in (400, 1000, 3000)]
    assert 1.0 < ratios[2] < ratios[1] < ratios[0] < 1.07 and ratios[1] < 1.045
    # per radius: the Archard speed is Eq. 6's slip u times 1 + sigma^2 / 2u^2 + O(sigma^4 / u^4)
    m = bulk_motion(np.linspace(0.02, 0.1, 9), F, B, OperatingPoint(3000, 0.8), GRANULAR)
    u, s = m.sliding_speed_m_per_s, m.fluctuation_speed_m_per_s
    np.testing.assert_allclose(m.archard_speed_m_per_s / u - 1, s * s / (2 * u * u), rtol=0.25)


def test_finite_non_negative_wear_at_every_speed_from_zero():
    for fill, pitch in ((0.8, 0.15), (0.1, 0.15), (0.5, 0.4)):
        fl = FlightGeometry(0.02, 0.1, pitch)
        rates = [_avg(n, fill, flight=fl) for n in (0.0, 1e-3, 0.1, 1.0, 10.0, 50.0, 100.0, 1000.0, 3000.0)]
        assert all(math.isfinite(x) for x in rates)
        assert rates[0] == 0.0 and all(x > 0.0 for x in rates[1:])  # no threshold: wear at any speed > 0


@pytest.mark.slow
def test_continuous_in_speed_and_fill_across_every_regime_boundary():
    """A jump does not shrink when the grid is refined; a continuous (Lipschitz) curve's largest
    step halves. The speed grid crosses the mean flow's lifting speed (39.5 rpm at fill 0.5) and
    the fill grid the clipping of the free surface at 0 and H."""
    assert 30.0 < ring_critical_rpm(F, B, 0.5, GRANULAR) < 50.0

    def biggest_step(xs, f):
        v = np.array([f(x) for x in xs])
        return np.abs(np.diff(v)).max() / np.abs(v).max()

    speed = lambda h: np.arange(0.0, 200.0 + h / 2, h)  # noqa: E731
    coarse, fine = (biggest_step(speed(h), lambda n: _avg(n, 0.5)) for h in (2.0, 1.0))
    assert fine < 0.6 * coarse
    fills = lambda h: np.arange(0.02, 1.0 + h / 2, h)  # noqa: E731
    for rpm in (40.0, 280.0):
        coarse, fine = (biggest_step(fills(h), lambda f: _avg(rpm, f)) for h in (0.02, 0.01))
        assert fine < 0.6 * coarse


def test_fill_volume_is_conserved():
    """2 pi int r k dr = phi pi (r_a^2 - r_i^2) H on the surface the model uses (bulk speed Omega)."""
    r = np.linspace(0.02, 0.1, 40001)
    for pitch in (0.1, 0.15, 0.3):
        fl = FlightGeometry(0.02, 0.1, pitch)
        for rpm in (20.0, 120.0, 280.0, 400.0):
            for fill in (0.05, 0.4, 0.8, 1.0):
                k = bulk_motion(r, fl, B, OperatingPoint(rpm, fill), GRANULAR).fill_height_m
                v = 2 * math.pi * np.trapezoid(r * k, r)
                assert v == pytest.approx(fill * math.pi * (0.1**2 - 0.02**2) * pitch, rel=1e-7)


def test_ring_balance_with_the_mean_fluctuating_friction():
    """Recompute drag = demand at the returned Omega independently (trapezoid, 200,001 points)."""
    for rpm, fill in ((120.0, 0.8), (280.0, 0.2), (360.0, 0.8)):
        op = OperatingPoint(rpm, fill)
        surf, om, lifting = ring_bulk_omega(F, B, op, GRANULAR)
        w = op.omega_rad_per_s
        assert lifting and 0 < om < w and surf == om
        r = np.linspace(0.02, 0.1, 200001)
        k = bulk_motion(r, F, B, op, GRANULAR).fill_height_m
        a = helix_angle(r, F)
        u = (w - om) * r / np.cos(a)
        sigma = 0.016 * w * 0.1 / 0.08
        mu = B.flight_friction * mean_friction_fraction(u, sigma)
        demand = G * np.trapezoid(k * r * r * (np.sin(a) + mu * np.cos(a)) / (np.cos(a) - mu * np.sin(a)), r)
        wall = om**2 * np.trapezoid(r * k, r) + janssen_ratio(B) * G * k[-1] ** 2 / 2
        assert B.shell_friction * 0.1**2 * wall == pytest.approx(demand, rel=1e-6)


def test_throughput_is_the_plug_lift_of_the_ring():
    """The ring lifts as a plug: v_z = (omega - Omega) r tan(alpha) = (omega - Omega) H / 2 pi at
    every radius, so Q = rho phi pi (r_a^2 - r_i^2) (omega - Omega) H / 2 pi (issue 14's Eq. 9 ring)."""
    case = load_case(LX200, ["model.pressure=eq9"])
    op = OperatingPoint(280.0, 0.8)
    om = ring_bulk_omega(F, B, op, GRANULAR)[1]
    q = 1500 * 0.8 * math.pi * (0.1**2 - 0.02**2) * (op.omega_rad_per_s - om) * 0.15 / (2 * math.pi)
    assert throughput_kg_per_s(case) == pytest.approx(q, rel=1e-9)


def test_scaled_bessel_functions_equal_scipy_and_their_limits():
    """wear.fluctuation.ive (written to spare the start-up scipy.special's import, issue 13):
    equal to scipy.special.ive over y = 1e-200 .. 1e6, both sides of the series/expansion
    switch at y = 25, and exact at the closed-form limits I0e(0) = 1, I1e(0) = 0,
    I1e(y) = y/2 (1 - y + ...) for tiny y."""
    import scipy.special

    from wear.fluctuation import _Y_SERIES, ive

    short = np.concatenate((np.logspace(-200, 6, 2001), _Y_SERIES + np.linspace(-1e-9, 1e-9, 11)))
    long = np.concatenate((np.logspace(-200, np.log10(_Y_SERIES), 5001), np.linspace(_Y_SERIES, 1e6, 5001)))
    for y in (short, long):  # both ways of summing (short and long arrays), both sides of y = 25
        for n in (0, 1):
            np.testing.assert_allclose(ive(n, y), scipy.special.ive(n, y), rtol=5e-14, atol=0)
    assert ive(0, np.zeros(1))[0] == 1.0 and ive(1, np.zeros(1))[0] == 0.0
    assert ive(1, np.array([1e-100]))[0] == pytest.approx(0.5e-100, rel=1e-15)
