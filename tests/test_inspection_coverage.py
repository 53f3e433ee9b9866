"""Calibrated remaining-life intervals from partial gauge surveys (issue 23 item 2).

Synthetic flights drawn from the prior of K (the case's lognormal, factor 3 at 95 %), each read
by a gauge at six random radii in 25-90 mm (never at the outer edge, where the life is decided)
at 300 h and 700 h with gauge noise ``inspection.gauge_sigma_m``. The truth is the flight's own
remaining life, exact by the time scaling of the wear trajectory with K
(``cases.uncertainty.scaling``): L(K) = L(K0) K0 / K. The P5-P95 interval of
``remaining_life`` must cover it in about 90 % of the flights: 200 flights, seed 23, allowed
[0.84, 0.96] (3 binomial standard deviations, 0.021 each, about 0.90). The lives are the thickness
runner's (``tests/uncertainty_runners.py``; equal to the full loop where thickness governs, as it
does for the LX-200), so one flight costs one posterior and one life.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters
from cases.input.inspection import Inspection
from cases.input.loader import load_case
from cases.uncertainty.analysis import uncertain_keys
from uncertainty_runners import thickness_life
from cases.uncertainty.update import Inspections, posterior, remaining_life

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
RUNNER = "uncertainty_runners:thickness_life"



def survey(case, k, hours, radii_per_campaign, rng, sigma, span=(0.025, 0.090)):
    c = case.deterministic().with_overrides({"wear.coefficient": k})
    items = []
    for h in hours:
        r = np.sort(rng.uniform(*span, radii_per_campaign)) if rng is not None else np.linspace(*span,
                                                                                                 radii_per_campaign)
        wm, st = adapters.wear_setup(c, r)
        noise = rng.normal(0.0, sigma, r.size) if rng is not None else 0.0
        items.append(Inspection(r, wm.advance(st, h * 3600.0).thickness_left_m + noise, float(h)))
    return Inspections(tuple(items), sigma)


@pytest.mark.slow
def test_remaining_life_interval_covers_the_truth_in_90_percent(k_case, tmp_path):
    unc = uncertain_keys(k_case)
    sigma = k_case["inspection.gauge_sigma_m"]
    k0 = k_case["wear.coefficient"]
    l0 = thickness_life(k_case.deterministic())["life_hours"]
    rng = np.random.default_rng(23)
    flights, hits = 200, 0
    for s in range(flights):
        k = float(unc[0].ppf(rng.random()))
        while l0 * k0 / k <= 700.0:  # a flight inspected at 700 h has not failed before it
            k = float(unc[0].ppf(rng.random()))
        data = survey(k_case, k, (300.0, 700.0), 6, rng, sigma)
        post = posterior(k_case, unc, data, n=512, seed=s)
        rem = remaining_life(k_case, post, data, 200, seed=s, out_dir=tmp_path / f"f{s}", runner=RUNNER)["remaining"]
        truth = l0 * k0 / k - 700.0
        hits += rem["P5"] <= truth and (rem["P95"] is None or truth <= rem["P95"])
    assert 0.84 <= hits / flights <= 0.96, hits / flights


def test_edge_beyond_the_readings_comes_from_the_model(k_case, tmp_path):
    """The issue's case: noise-free readings up to 98 mm in three campaigns of a flight wearing at
    twice the case's K, the last at 70 % of its life (the issue's: 200, 350, 500 h of a 728.5 h life,
    228.5 h remaining, with the default before issue 22). The truth (the life at 2 K, L(K0) / 2,
    minus the last campaign's hours) lies inside P5-P95; before issue 23 it lay below the P5 (the
    edge extrapolated flat from 98 mm)."""
    unc = uncertain_keys(k_case)
    k0 = k_case["wear.coefficient"]
    l0 = thickness_life(k_case.deterministic())["life_hours"]
    l2 = l0 / 2
    hours = (round(0.27 * l2), round(0.48 * l2), round(0.70 * l2))
    data = survey(k_case, 2 * k0, hours, 8, None, k_case["inspection.gauge_sigma_m"], span=(0.025, 0.098))
    post = posterior(k_case, unc, data, n=512, seed=1)
    rem = remaining_life(k_case, post, data, 64, seed=1, out_dir=tmp_path, runner=RUNNER)["remaining"]
    truth = l2 - hours[-1]
    assert rem["P5"] <= truth <= rem["P95"], (rem, truth)
    # three noise-free campaigns pin K to about 1.5 % (90 %): about +-1.5 % of the life, far less than
    # the prior's factor 3
    assert rem["P95"] - rem["P5"] < 0.05 * l2


def test_a_second_campaign_narrows_the_interval(k_case, tmp_path):
    """Every campaign is in the likelihood: adding the 700 h campaign to the 300 h one narrows
    K's 90 % interval (gauge noise the same, more wear to read)."""
    unc = uncertain_keys(k_case)
    data = survey(k_case, 1.3 * k_case["wear.coefficient"], (300.0, 700.0), 6, np.random.default_rng(5),
                  k_case["inspection.gauge_sigma_m"])
    widths = []
    for m in (1, 2):
        lo, hi = posterior(k_case, unc, Inspections(data.items[:m], data.sigma_m), n=512, seed=m).quantile(
            0, [0.05, 0.95])
        widths.append(hi - lo)
    assert widths[1] < 0.7 * widths[0], widths
