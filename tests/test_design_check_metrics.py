"""The quantities of a design check (cases.sweep.design_metrics, cases.uncertainty.quantile) against
independent computations: closed forms, the mass flux through a section, exact quantiles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, optimize, stats

from cases.sweep import design_metrics as dm
from cases.uncertainty.quantile import life_at_quantile
from cases.input.loader import load_case
from cases.input.requirements import parse_requirements

ROOT = Path(__file__).resolve().parents[1]


#: the tests' own prior (replacing the bundled case's, which may change): K lognormal about the
#: case's K, a factor 3 at 95 %; H_v normal, 5 % standard deviation
PRIOR = """
[wear]
coefficient = 3.685e-4
[uncertainty]
"wear.coefficient" = { dist = "lognormal", factor_95 = 3.0 }
"wear.hardness_pa" = { dist = "normal", sd = 1.165e8 }
"""


@pytest.fixture(scope="module")
def lx200(tmp_path_factory):
    p = tmp_path_factory.mktemp("case") / "lx200_prior.toml"
    p.write_text(f'base = "{(ROOT / "cases" / "lx200.toml").as_posix()}"\n' + PRIOR)
    case = load_case(p)
    assert case["wear.hardness_pa"] == 2.33e9  # the prior's sd is 5 % of it
    return case


def _helicoid_area_per_turn(ri, ra, c):
    """int_ri^ra 2 pi r sqrt(1 + (c / r)^2) dr = pi [r s + c^2 ln(r + s)], s = sqrt(r^2 + c^2)."""
    f = lambda r: r * math.hypot(r, c) + c * c * math.log(r + math.hypot(r, c))  # noqa: E731
    return math.pi * (f(ra) - f(ri))


def _curvature_integral_per_turn(ri, ra, c):
    """int K dA over one turn, K = -c^2 / (r^2 + c^2)^2: -2 pi [r / sqrt(r^2 + c^2)]."""
    return -2.0 * math.pi * (ra / math.hypot(ra, c) - ri / math.hypot(ri, c))


@pytest.mark.parametrize("pitch_m", [0.15, 0.40])
def test_flight_mass_is_density_times_the_helicoid_sheet(lx200, pitch_m):
    case = lx200.with_overrides({"flight.pitch_m": pitch_m})
    ri, ra, t, length = 0.020, 0.100, 0.008, 3.0
    c = pitch_m / (2 * math.pi)
    turns = length / pitch_m
    area = _helicoid_area_per_turn(ri, ra, c)
    volume = turns * (t * area + t ** 3 / 3.0 * _curvature_integral_per_turn(ri, ra, c))  # Steiner, H_mean = 0
    assert dm.flight_volume_m3(case) == pytest.approx(volume, rel=1e-12)
    assert dm.flight_mass_kg(case) == pytest.approx(7800.0 * volume, rel=1e-12)
    # the sheet times the area alone is within 0.2 % (the curvature term is small, not zero)
    assert 0.0 < turns * t * area / volume - 1.0 < 2e-3
    if pitch_m == 0.15:
        assert dm.flight_mass_kg(case) == pytest.approx(40.89, abs=0.01)  # the number the README quotes


def test_flight_mass_axial_basis_and_helicoid_form(lx200):
    axial = lx200.with_overrides({"flight.thickness_basis": "axial"})
    assert dm.flight_volume_m3(axial) == pytest.approx(20 * 0.008 * math.pi * (0.1 ** 2 - 0.02 ** 2), rel=1e-12)
    # a cold-rolled flight tapering 8 -> 4 mm: t(r) linear, int t 2 pi r dr in closed form (axial basis)
    taper = axial.with_overrides({"flight.form": "helicoid", "flight.edge_thickness_m": 0.004})
    ri, ra, t0, t1 = 0.02, 0.1, 0.008, 0.004
    b = (t1 - t0) / (ra - ri)
    exact = 2 * math.pi * ((t0 - b * ri) * (ra ** 2 - ri ** 2) / 2 + b * (ra ** 3 - ri ** 3) / 3)
    assert dm.flight_volume_m3(taper) == pytest.approx(20 * exact, rel=1e-12)


def test_mass_flow_equals_the_flux_through_a_horizontal_section(lx200):
    """Independent: rho int_ri^ra (k(r) / H) v_z(r) 2 pi r dr by adaptive quadrature, the bulk's
    mass crossing a horizontal plane per second (k / H of the annulus at r holds bulk)."""
    import wear
    from cases.input import adapters
    from wear.traction import bulk_motion

    for speed in (200.0, 400.0):
        case = lx200.with_overrides({"operation.speed_rpm": speed, "flight.pitch_m": 0.2})
        f, b, kin = adapters.flight_geometry(case), adapters.bulk(case), adapters.kinematics(case)
        op = wear.OperatingPoint(speed_rpm=speed, fill=0.8)

        def flux(r):
            m = bulk_motion(np.array([r]), f, b, op, kin)
            vz = m.sliding_speed_m_per_s[0] * math.sin(m.helix_angle_rad[0])
            return m.fill_height_m[0] / 0.2 * vz * 2 * math.pi * r

        q, _ = integrate.quad(flux, 0.02, 0.1, limit=200, epsabs=0, epsrel=1e-10)
        # measured 2e-16 and 1e-13: the fill height holds the pitch's bulk exactly (Eqs. 11-14's volume)
        assert dm.mass_flow_t_per_h(case) == pytest.approx(1500.0 * q * 3.6, rel=1e-8)


def test_standard_power_is_din15262_at_the_motor(lx200):
    reqs = parse_requirements({"motor_power_kw": 5.5, "drive_efficiency": 0.8})
    q = dm.mass_flow_t_per_h(lx200)
    # DIN 15262 in its own units: P [kW] = Q [t/h] (lambda L + H) / 367, L = H = 3 m, over eta
    assert dm.power_standard_kw(lx200, reqs) == pytest.approx(q * (6.0 * 3.0 + 3.0) / 367.0 / 0.8, rel=2e-3)


def _lognormal_k(case):
    sigma = math.log(3.0) / stats.norm.ppf(0.975)
    return stats.lognorm(s=sigma, scale=case["wear.coefficient"])


def test_life_at_a_quantile_of_k_is_the_nominal_life_time_scaled(lx200):
    row = {"life_hours": 1456.98}
    lq = life_at_quantile(lx200, row, 0.05, keys=("wear.coefficient",))
    # a 5 % life is the nominal one at the 95 % K: L K_0 / K_0.95 (closed form of the lognormal)
    exact = 1456.98 * lx200["wear.coefficient"] / _lognormal_k(lx200).ppf(0.95)
    assert lq.life_hours == pytest.approx(exact, rel=1e-9)  # K integrated exactly, no sampling
    assert (lq.method, lq.lives, lq.lower_bound) == ("time scaling", 0, False)


def _quantile_of_k_times_h(case, q, life):
    """P(life (K_0 / K)(H / H_0) <= x) = int phi_H(h) P(K >= K_0 h x_0 / (H_0 x)) dh, solved for x."""
    k, h = _lognormal_k(case), stats.norm(case["wear.hardness_pa"], 0.05 * case["wear.hardness_pa"])
    k0, h0 = case["wear.coefficient"], case["wear.hardness_pa"]

    def cdf(x):
        return integrate.quad(lambda hh: h.pdf(hh) * k.sf(k0 * life * hh / (h0 * x)), h0 * 0.6, h0 * 1.4)[0]

    return optimize.brentq(lambda x: cdf(x) - q, 1.0, 1e6, xtol=1e-9)


def test_life_quantile_over_k_and_hardness_without_hardfacing_costs_one_life(lx200):
    lq = life_at_quantile(lx200, {"life_hours": 1000.0}, 0.05, keys=("wear.coefficient", "wear.hardness_pa"))
    assert lq.lives == 0  # both only scale the wear rate: the one nominal life
    # measured 3e-7 (K exact, H_v at 4,096 Sobol' points); a plain 4,096-point sample of both was 0.5 % off
    assert lq.life_hours == pytest.approx(_quantile_of_k_times_h(lx200, 0.05, 1000.0), rel=1e-5)


def test_life_quantile_falls_back_to_samples_where_scaling_does_not_hold(lx200):
    """With a hardfacing, H_v is no rate key: its samples get their own lives (a stand-in runner
    with a known life in H_v), K is integrated exactly over each."""
    case = lx200.with_overrides({"hardfacing.enabled": True})
    seen = []

    def runner(c):
        seen.append(c["wear.hardness_pa"])
        return {"life_hours": 1000.0 * c["wear.hardness_pa"] / case["wear.hardness_pa"]}

    lq = life_at_quantile(case, {"life_hours": 1000.0}, 0.05, keys=("wear.coefficient", "wear.hardness_pa"),
                          samples=16, runner=runner)
    assert lq.lives == 16 and len(seen) == 16 and lq.method == "time scaling x 16 samples"
    assert np.std(seen) / np.mean(seen) == pytest.approx(0.05, rel=0.25)  # the prior's 5 % sd, sampled
    # the stand-in's life is proportional to H_v, as the scaled life without a hardfacing: same quantile
    # only H_v is sampled (16 points, K exact over each): measured 0.2 %
    assert lq.life_hours == pytest.approx(_quantile_of_k_times_h(case, 0.05, 1000.0), rel=5e-3)


def test_a_life_beyond_the_horizon_is_a_lower_bound(lx200):
    lq = life_at_quantile(lx200, {"life_hours": None}, 0.05, keys=("wear.coefficient",))
    horizon = lx200["life.max_hours"]
    assert lq.lower_bound and lq.life_hours == pytest.approx(
        horizon * lx200["wear.coefficient"] / _lognormal_k(lx200).ppf(0.95), rel=1e-9)


def test_a_design_failing_as_new_has_a_zero_life_at_every_quantile(lx200):
    """A life of 0 h (a margin below 0 on the new flight) scales to 0 at any rate: its quantile is 0,
    with no log(0) in the root; where only some geometry samples fail as new, the quantile lies in the
    mixture of zeros and scaled lives (half of 16 samples at 0 h: the 5 % quantile is 0, the 75 % one is
    the 50 % quantile of the other half)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lq = life_at_quantile(lx200, {"life_hours": 0.0}, 0.05, keys=("wear.coefficient",))
    assert lq.life_hours == 0.0
    case = lx200.with_overrides({"hardfacing.enabled": True})
    calls = []

    def runner(c):
        calls.append(c)
        return {"life_hours": 0.0 if len(calls) % 2 else 1000.0}

    keys = ("wear.coefficient", "wear.hardness_pa")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        low = life_at_quantile(case, {"life_hours": 1000.0}, 0.05, keys=keys, samples=16, runner=runner)
        calls.clear()
        high = life_at_quantile(case, {"life_hours": 1000.0}, 0.75, keys=keys, samples=16, runner=runner)
    assert low.life_hours == 0.0
    assert high.life_hours == pytest.approx(1000.0 * lx200["wear.coefficient"] / _lognormal_k(lx200).ppf(0.5), rel=1e-6)


def test_jam_margin_is_the_stress_commands_smaller_jam_margin(lx200, capsys):
    """The design check's jam margin of the new flight is what ``flightlife stress --scene jam``
    reports for the same case: the smaller of its two margins (under the lump, at the weld)."""
    import json

    from cases.cli import main

    assert main(["stress", str(ROOT / "cases" / "lx200.toml"), "--scene", "jam", "--json"]) == 0
    margins = json.loads(capsys.readouterr().out)["margins"]
    case = load_case(ROOT / "cases" / "lx200.toml")
    assert dm.jam_margin(case) == pytest.approx(min(margins.values()), rel=1e-9)
