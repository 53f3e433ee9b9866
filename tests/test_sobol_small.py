"""Sobol' indices below the size at which they mean anything are skipped with the reason, and the
indices' bootstrap intervals are drawn from ``--seed`` (issue 26 item 3; issue 24 item 5).

Before: ``--samples 2`` printed a first-order index of 1.23 (interval [-2.9, 2.6]) as a result, and
scipy's ``SobolResult.bootstrap`` drew from numpy's global random state (a different interval each run).
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from cases.cli import main
from cases.input.distributions import Uncertain
from cases.uncertainty.sampling import make_design
from cases.uncertainty.statistics import (MAX_INDEX_INTERVAL, MIN_SOBOL_POINTS, N_RESAMPLES, points_for_interval,
                                          saltelli_2010, skip_reason, sobol, widest_interval)

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"


def _uniform(name, lo=0.0, hi=1.0):
    return Uncertain(key=name, dist="uniform", params=(("lo", lo), ("hi", hi)), lo=-math.inf, hi=math.inf)


def _indices(f, unc, n, seed=1):
    des = make_design(tuple(unc), n, seed, n)
    return sobol(f(des.a), f(des.b), np.stack([f(des.ab[i]) for i in range(len(unc))]), des.keys, seed)


def _linear(x):
    return x @ np.array([1.0, 2.0, 3.0])


LINEAR = [_uniform(f"x{i}") for i in range(3)]


def test_the_fewest_points_is_the_first_power_of_2_with_as_many_distinct_resamples_as_drawn():
    # n points have C(2n - 1, n) distinct bootstrap resamples (multisets of size n from n)
    distinct = {n: math.comb(2 * n - 1, n) for n in range(1, 17)}
    assert distinct[2] == 3 and distinct[4] == 35 and distinct[6] == 462 < N_RESAMPLES <= distinct[7]
    assert MIN_SOBOL_POINTS == min(2 ** k for k in range(1, 5) if distinct[2 ** k] >= N_RESAMPLES) == 8


@pytest.mark.parametrize("n", [2, 4])
def test_too_few_points_are_skipped_naming_the_count(n):
    why = skip_reason(n, None)
    assert why.startswith(f"{n} points are below 8") and f"{math.comb(2 * n - 1, n)} distinct resamples" in why


def _sens(first_ci, total_ci=(0.0, 0.1)):
    return {"indices": {"k": {"first_ci": list(first_ci), "total_ci": list(total_ci)},
                        "j": {"first_ci": [0.0, 0.05], "total_ci": [0.0, 0.05]}}}


def test_an_interval_is_judged_on_the_part_inside_the_range_of_an_index():
    assert widest_interval(_sens((-2.929, 2.644))) == (1.0, "k", "first")  # the probe's --samples 2: all of [0, 1]
    assert widest_interval(_sens((0.35, 1.64)))[0] == pytest.approx(0.65)  # the default case at 16 points
    assert skip_reason(16, _sens((0.35, 1.64))).startswith("with 16 points the 95 % bootstrap interval of k's first")
    assert skip_reason(32, _sens((0.61, 1.27))) is None                    # ... at 32: 0.39, reported
    assert skip_reason(32, _sens((0.1, 0.2), (0.2, 0.2 + MAX_INDEX_INTERVAL + 0.01))) is not None


def test_a_well_resolved_model_is_reported():
    res = _indices(_linear, LINEAR, 1024)
    assert widest_interval(res)[0] < 0.2 and skip_reason(1024, res) is None


def test_the_width_falls_about_as_one_over_sqrt_points_as_the_advice_assumes():
    w16 = widest_interval(_indices(_linear, LINEAR, 16))[0]
    w256 = widest_interval(_indices(_linear, LINEAR, 256))[0]
    assert 0.15 < w256 / w16 < 0.45  # 1 / sqrt(16) = 0.25
    assert 64 <= points_for_interval(16, w16, w256) <= 1024  # 256, within a factor 4


def test_the_bootstrap_statistic_is_scipys_estimator():
    rng = np.random.default_rng(3)
    f_a, f_b, f_ab = rng.normal(3, 1, 32), rng.normal(3, 1, 32), rng.normal(3, 1, (3, 32))
    res = stats.sobol_indices(func={"f_A": f_a[None], "f_B": f_b[None], "f_AB": f_ab[:, None, :]}, n=32)
    m = np.mean(np.concatenate([f_a, f_b]))
    s1, st = saltelli_2010(f_a - m, f_b - m, f_ab - m)
    np.testing.assert_allclose(s1, np.ravel(res.first_order), rtol=1e-12)
    np.testing.assert_allclose(st, np.ravel(res.total_order), rtol=1e-12)


def test_reruns_are_bit_identical_whatever_the_global_random_state():
    np.random.seed(1)
    a = _indices(_linear, LINEAR, 64, seed=5)
    np.random.seed(2)
    np.random.random(100)
    b = _indices(_linear, LINEAR, 64, seed=5)
    assert a == b
    des = make_design(tuple(LINEAR), 64, 5, 64)
    c = sobol(_linear(des.a), _linear(des.b), np.stack([_linear(des.ab[i]) for i in range(3)]), des.keys, 6)
    assert c["indices"]["x0"]["first"] == a["indices"]["x0"]["first"]  # same lives ...
    assert c["indices"]["x0"]["first_ci"] != a["indices"]["x0"]["first_ci"]  # ... another seed's resamples


def test_samples_2_prints_the_distribution_and_why_there_are_no_indices(capsys):
    argv = ["life", str(LX200), "--samples", "2", "--no-output", "--executor", "serial"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "P5 " in out and "P50 " in out and "mean " in out
    assert "Sobol' indices skipped: 2 points are below 8" in out and "--samples 48 or more gives 8" in out
    assert " first " not in out
    assert main(argv + ["--json"]) == 0
    body = json.loads(capsys.readouterr().out)
    assert body["sensitivity"] is None and body["sensitivity_skipped"].startswith("2 points are below 8")
    assert body["cost"]["samples_total"] == 3  # the 2 samples and the nominal: no Saltelli lives run


def test_every_output_of_a_distribution_run_is_identical_for_the_same_seed(tmp_path, capsys):
    """Issue 24 item 5: two runs with one --seed give the same summary, intervals included (only the
    wall time differs); the case has K uncertain alone, so every sample is one life (fast)."""
    case = tmp_path / "k.toml"
    case.write_text(f'base = "{LX200.as_posix()}"\n[uncertainty]\n'
                    '"wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }\n', encoding="utf-8")
    bodies = []
    for run in range(2):
        argv = ["life", str(case), "--samples", "16", "--seed", "0", "--no-output", "--executor", "serial", "--json"]
        assert main(argv) == 0
        body = json.loads(capsys.readouterr().out)
        body["cost"].pop("seconds")
        bodies.append(body)
    assert bodies[0]["sensitivity"] is not None  # 8 points, K alone: reported (0.48 of [0, 1]), intervals and all
    assert bodies[0] == bodies[1]
