"""The quantiles made exact by full lives in the fit's band (cases.uncertainty.bands), against the full lives.

- synthetic lives (the full life a known function, the fit that function with a scatter): the band's
  quantiles are the full lives' order statistics exactly, with fewer lives than samples; samples whose
  geometric trip comes first by more than the bound need none; a fit worse than its stated bound is caught
  on the band's lives and the bound widened (still exact);
- the default case with a steep structural criterion (tip deflection, its fit several per cent off): the
  distribution's P1 / P5 / P50 / P95 equal the full lives' of the same samples, where the fit alone misses.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cases.input.loader import load_case
from cases.uncertainty.analysis import life_distribution
from cases.uncertainty.bands import SAFETY, Bounds, exact_quantiles
from cases.uncertainty.run import run_samples

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
QS = (0.01, 0.05, 0.5, 0.95)


def _case(n: int, scatter: float, seed: int = 0):
    """Full lives (geometric g, structural s_true) and a fit s with a log scatter uniform in +-``scatter``."""
    rng = np.random.default_rng(seed)
    s_true = np.exp(rng.normal(np.log(600.0), 0.3, n))
    g = np.exp(rng.normal(np.log(900.0), 0.2, n))
    s_fit = s_true * np.exp(rng.uniform(-scatter, scatter, n))
    return g, s_true, s_fit


def _run(g, s_true, s_fit, eps, max_hours=1e5):
    full = np.minimum(g, s_true)
    ran: list[int] = []

    def run_full(idx):
        ran.extend(idx.tolist())
        return full[idx]

    summary = exact_quantiles(Bounds(g, s_fit[:, None], max_hours, ("s",)), np.array([eps]), QS, run_full, 0.0)
    mixed = np.minimum(g, s_fit)
    mixed[ran] = full[ran]
    return full, mixed, ran, summary


def _quantiles(x):
    return [float(np.quantile(x, p, method="inverted_cdf")) for p in QS]


def test_band_quantiles_are_the_full_lives_order_statistics():
    g, s_true, s_fit = _case(1000, 0.01)
    full, mixed, ran, summary = _run(g, s_true, s_fit, SAFETY * 0.01)
    assert _quantiles(mixed) == _quantiles(full)
    assert len(set(ran)) == len(ran) == summary["band_lives"] < 300  # a band, not every sample
    assert summary["bound_widened_to_log"] is None and summary["unresolved"] == 0
    # the geometric trip first by more than the bound: exact without a life
    assert summary["exact_without_life"] == int(np.sum(g <= s_fit * np.exp(-SAFETY * 0.01)))
    # the fitted lives alone miss the order statistics (the test can fail)
    assert _quantiles(np.minimum(g, s_fit)) != _quantiles(full)


def test_a_fit_worse_than_its_bound_is_caught_and_widened():
    g, s_true, s_fit = _case(1000, 0.05, seed=3)  # scatter 5 %, stated bound 1.5 %
    full, mixed, ran, summary = _run(g, s_true, s_fit, 0.015)
    assert summary["bound_widened_to_log"]["s"] > 0.015 and summary["rounds"] >= 2
    assert _quantiles(mixed) == _quantiles(full)


@pytest.mark.slow
def test_steep_structural_criterion_quantiles_equal_full_lives(tmp_path):
    """Tip deflection governs (limit 3 um), its fit several per cent off (tests/test_uncertainty_surrogate.py):
    with the band's full lives the quantiles are the full lives', and the output says how many ran."""
    case = load_case(LX200, ["jam.enabled=false", "failure.max_tip_deflection_m=3e-6"])  # the operating scene
    exact = life_distribution(case, 48, seed=1, out_dir=tmp_path / "fit", lives="fitted")
    plain = life_distribution(case, 48, seed=1, out_dir=tmp_path / "fit", lives="fit-only", resume=True)
    out = run_samples(case, exact.design.keys, exact.design.a, tmp_path / "every")
    full = np.array([np.inf if r["life_hours"] is None else r["life_hours"] for r in out["rows"]])
    tol = case["life.tolerance_hours"]
    assert np.max(np.abs(np.array(_quantiles(exact.lives())) - _quantiles(full))) <= tol
    assert max(abs(a / b - 1.0) for a, b in zip(_quantiles(plain.lives()), _quantiles(full))) > 5e-3
    eq = exact.summary()["surrogate"]["exact_quantiles"]
    assert exact.cost["lives_run"] == eq["band_lives"] + exact.summary()["surrogate"]["anchors"] + 1
    assert eq["quantiles"][-1] == case["plan.risk"] and eq["unresolved"] == 0
