"""Bayesian updating from inspections (issue 12).

Synthetic inspections of the default flight from a known K (drawn from its prior, so that a
calibrated 90 % interval covers it in 90 % of the seeds in expectation) with gauge noise of
``inspection.gauge_sigma_m``; the forward model's closed form against ``WearModel.advance``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import wear.evolution as we
from cases.input import adapters
from cases.input.errors import CaseError
from cases.input.inspection import Inspection, read_inspections
from cases.input.loader import load_case
from cases.uncertainty.analysis import uncertain_keys
from cases.uncertainty.update import Inspections, posterior, remaining_life, thickness_at

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
RADII = np.linspace(0.02, 0.10, 9)



def synthetic(case, k_true, hours, rng):
    c = case.deterministic().with_overrides({"wear.coefficient": k_true})
    wm, st = adapters.wear_setup(c, RADII)
    sigma = case["inspection.gauge_sigma_m"]
    return Inspections(tuple(Inspection(RADII, wm.advance(st, h * 3600.0).thickness_left_m
                                        + rng.normal(0.0, sigma, RADII.size), float(h)) for h in hours), sigma)


@pytest.mark.parametrize("name", ["lx200.toml", "lx200_hardfaced.toml"])
def test_closed_form_thickness_equals_advance(name):
    case = load_case(ROOT / "cases" / name)
    wm, st = adapters.wear_setup(case, adapters.radial_grid(case))
    times = np.array([0.0, 3.6e5, 3.6e6, 1.2e7, 4e7])  # through the hardfacing and past wear-through
    got = thickness_at(wm, st, times)
    for t, row in zip(times, got):
        np.testing.assert_allclose(row, wm.advance(st, t).thickness_left_m, rtol=0, atol=1e-15)
    assert got[-1].min() == 0.0 and got[0].min() == case["flight.thickness_m"]


@pytest.mark.slow
def test_posterior_interval_of_k_covers_the_true_k(k_case):
    unc = uncertain_keys(k_case)
    rng = np.random.default_rng(2026)
    seeds, hits = 120, 0
    for seed in range(seeds):
        k_true = float(unc[0].ppf(rng.random()))
        post = posterior(k_case, unc, synthetic(k_case, k_true, [400.0, 800.0], rng), n=512, seed=seed)
        lo, hi = post.quantile(0, [0.05, 0.95])
        hits += lo <= k_true <= hi
        assert post.ess > 100
    assert 0.85 <= hits / seeds <= 0.95, hits / seeds


def test_remaining_life_interval_narrows_as_inspections_are_added(k_case, tmp_path):
    unc = uncertain_keys(k_case)
    rng = np.random.default_rng(7)
    # inspections inside the life at K = 5e-4 (814 h: the balanced bulk of issue 22 wears 1.34x faster per K
    # than the Eq. 9 ring these hours were first chosen for, 300 / 600 / 900 h)
    data = synthetic(k_case, 5.0e-4, [200.0, 400.0, 600.0], rng)
    widths, k_widths = [], []
    for m in (1, 2, 3):
        sub = Inspections(data.items[:m], data.sigma_m)
        post = posterior(k_case, unc, sub, n=512, seed=m)
        lo, hi = post.quantile(0, [0.05, 0.95])
        k_widths.append(hi - lo)
        st = remaining_life(k_case, post, sub, 64, seed=m, out_dir=tmp_path / f"m{m}")
        assert st["cost"]["lives_run"] == 1
        widths.append(st["remaining"]["P95"] - st["remaining"]["P5"])
    assert widths[0] > widths[1] > widths[2] > 0
    assert k_widths[0] > k_widths[1] > k_widths[2]


def _csv(tmp_path, rows):
    p = tmp_path / "insp.csv"
    p.write_text("radius_m,thickness_m,operating_hours\n" + "".join(f"{r},{t},{h}\n" for r, t, h in rows))
    return p


def test_several_inspections_in_one_file(tmp_path):
    case = load_case(LX200)
    p = _csv(tmp_path, [(0.02, 0.008, 700), (0.1, 0.0062, 700), (0.02, 0.008, 300), (0.1, 0.0072, 300)])
    items = read_inspections(p, case)
    assert [i.operating_hours for i in items] == [300.0, 700.0]
    np.testing.assert_allclose(items[1].thickness_m, [0.008, 0.0062])


def test_later_inspection_thicker_beyond_gauge_scatter_refused(tmp_path):
    case = load_case(LX200)
    sigma = case["inspection.gauge_sigma_m"]
    ok = 0.0072 + 3 * sigma  # within 4 sqrt(2) sigma of the earlier reading
    read_inspections(_csv(tmp_path, [(0.02, 0.008, 300), (0.1, 0.0072, 300), (0.02, 0.008, 700), (0.1, ok, 700)]), case)
    bad = _csv(tmp_path, [(0.02, 0.008, 300), (0.1, 0.0072, 300), (0.02, 0.008, 700), (0.1, 0.0075, 700)])
    with pytest.raises(CaseError, match=r"thickness_m = 0.0075 at radius_m = 0.1 after 700 h: allowed at most 0.0072"):
        read_inspections(bad, case)


def test_cli_inspection_history_updates_k(tmp_path, capsys, k_case):
    import json

    from cases.cli import main

    data = synthetic(k_case, 4.0e-4, [300.0, 600.0], np.random.default_rng(3))
    p = tmp_path / "history.csv"
    p.write_text("radius_m,thickness_m,operating_hours\n" + "".join(
        f"{r:.4f},{t:.6f},{i.operating_hours:g}\n" for i in data.items for r, t in zip(i.radius_m, i.thickness_m)))
    case = tmp_path / "k.toml"
    case.write_text(f'base = "{LX200.as_posix()}"\n[wear]\ncoefficient = 3.685e-4\n[uncertainty]\n'
                    '"wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }\n')
    out = tmp_path / "out"
    assert main(["life", str(case), "--samples", "16", "--inspection", str(p), "--out", str(out), "--json",
                 "--by", "1500"]) == 0
    body = json.loads(capsys.readouterr().out)
    k = body["posterior"]["wear.coefficient"]
    assert body["inspections_hours"] == [300.0, 600.0]
    assert k["posterior"]["P95"] - k["posterior"]["P5"] < 0.1 * (k["prior"]["P95"] - k["prior"]["P5"])
    assert abs(k["posterior"]["P50"] / 4.0e-4 - 1) < 0.05
    rem = body["remaining"]["remaining"]
    assert rem["P5"] < body["nominal_remaining_hours"] * 4.0 / 3.685 * 1.2 and rem["P5"] < rem["P50"] < rem["P95"]
    assert (out / "remaining_cdf.png").is_file() and (out / "uncertainty.json").is_file()
