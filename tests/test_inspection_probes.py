"""Implausible inspection files (issue 26 item 3) and gauge readings as an inspector takes them
(issue 23 item 1): refused with the rule, or warned with the likely cause.

References: the wear model's time scaling (``cases.uncertainty.scaling``: the state at T under
rate factor s is the state at T s under the case's rate), so readings generated at T and
labelled T x 3,600 must fit a rate factor of exactly 1 / 3,600.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters
from cases import load_case
from cases.cli import main
from cases.input.errors import CaseError
from cases.input.inspection import read_inspections
from cases.uncertainty.update import Inspections, fit_rate, fit_warnings, inspection_restart, rate_factor_limit

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"


@pytest.fixture(scope="module")
def case():
    return load_case(LX200)


def model_rows(case, radii_m, hours, k_factor=1.0, label_hours=None):
    c = case.deterministic().with_overrides({"wear.coefficient": case["wear.coefficient"] * k_factor})
    wm, st = adapters.wear_setup(c, np.asarray(radii_m))
    t = wm.advance(st, hours * 3600.0).thickness_left_m
    h = hours if label_hours is None else label_hours
    return [(r, float(v), h) for r, v in zip(radii_m, t)]


def write(tmp_path, rows, header="radius_m,thickness_m,operating_hours", scale=(1.0, 1.0), name="i.csv",
          prefix=b""):
    p = tmp_path / name
    body = header + "\n" + "".join(f"{r * scale[0]:.9g},{t * scale[1]:.9g},{h:.9g}\n" for r, t, h in rows)
    p.write_bytes(prefix + body.encode())
    return p


def test_utf8_bom_is_accepted(tmp_path, case):
    rows = model_rows(case, [0.03, 0.06, 0.09], 700.0)
    plain = read_inspections(write(tmp_path, rows), case)
    bom = read_inspections(write(tmp_path, rows, name="bom.csv", prefix=b"\xef\xbb\xbf"), case)
    np.testing.assert_array_equal(bom[0].thickness_m, plain[0].thickness_m)
    assert bom[0].operating_hours == 700.0


def test_millimetre_headers_read_as_metres(tmp_path, case):
    rows = model_rows(case, [0.025, 0.05, 0.09], 700.0)
    m = read_inspections(write(tmp_path, rows), case)[0]
    mm = read_inspections(write(tmp_path, rows, "radius_mm,thickness_mm,operating_hours", (1e3, 1e3), "mm.csv"),
                          case)[0]
    np.testing.assert_allclose(mm.radius_m, m.radius_m, rtol=1e-12)
    np.testing.assert_allclose(mm.thickness_m, m.thickness_m, rtol=1e-12)


@pytest.mark.parametrize("hours, match", [
    (2520000.0, r"operating_hours = 2.52e\+06: allowed \[0, 200000\].*looks like seconds: 700.0 h"),
    (1e12, r"operating_hours = 1e\+12: allowed \[0, 200000\] \(the hours the flight had run, within the case's "
           r"horizon life.max_hours\)$"),
    (-5.0, r"operating_hours = -5: allowed \[0, 200000\]"),
])
def test_hours_beyond_the_horizon_are_refused_with_the_cause(tmp_path, case, hours, match):
    rows = model_rows(case, [0.03, 0.09], 700.0, label_hours=hours)
    with pytest.raises(CaseError, match=match):
        read_inspections(write(tmp_path, rows), case)


def test_hours_in_seconds_within_the_horizon_are_warned(tmp_path, case):
    """50 h written as 180,000 s fits the 200,000 h horizon: the fitted rate is 1 / 3,600 of the
    case's (time scaling, exact) and the warning names seconds."""
    rows = model_rows(case, np.linspace(0.025, 0.09, 6), 50.0, label_hours=180000.0)
    items = read_inspections(write(tmp_path, rows), case)
    fit = fit_rate(case, Inspections(items, case["inspection.gauge_sigma_m"]))
    assert fit.factor == pytest.approx(1 / 3600, rel=2e-3)
    w = fit_warnings(fit, *rate_factor_limit(case, None))
    assert len(w) == 1 and "written in seconds" in w[0] and "180000 s = 50.0 h" in w[0]


def test_consistent_readings_fit_the_true_rate_and_do_not_warn(tmp_path, case):
    """Noise-free readings of a flight wearing at 2 K, two campaigns, a gauge at 25-90 mm: the
    weighted least squares rate is 2 K (to the scan's refinement) and nothing is warned."""
    radii = np.linspace(0.025, 0.090, 8)
    rows = model_rows(case, radii, 300.0, 2.0) + model_rows(case, radii, 700.0, 2.0)
    items = read_inspections(write(tmp_path, rows), case)
    assert [i.operating_hours for i in items] == [300.0, 700.0]
    fit = fit_rate(case, Inspections(items, case["inspection.gauge_sigma_m"]))
    assert fit.method == "weighted least squares"
    assert fit.factor == pytest.approx(2.0, rel=1e-4)
    assert fit.rms_residual_m < 1e-7
    assert fit_warnings(fit, *rate_factor_limit(case, None)) == []


def test_misfit_beyond_the_gauge_scatter_is_warned(tmp_path, case):
    """A flight 1 mm thinner than the model at one radius (a gouge): residual rms above 3 sigma."""
    rows = model_rows(case, np.linspace(0.025, 0.09, 6), 700.0)
    rows[2] = (rows[2][0], rows[2][1] - 1e-3, rows[2][2])
    fit = fit_rate(case, Inspections(read_inspections(write(tmp_path, rows), case), case["inspection.gauge_sigma_m"]))
    w = fit_warnings(fit, *rate_factor_limit(case, None))
    assert len(w) == 1 and "scatter about the model" in w[0]
    assert fit.worst_residual[1] == pytest.approx(rows[2][0])


def test_partial_gauge_survey_restarts_from_the_model_state(tmp_path, case):
    """A survey at 25-90 mm (issue 23): accepted; the restart state at the outer edge is the
    model's at the fitted rate, so hours + remaining = the life from new at that rate (1.5 K:
    the case's life / 1.5, time scaling)."""
    from cases.life import predict_life

    rows = model_rows(case, np.linspace(0.025, 0.090, 6), 400.0, 1.5)
    r = inspection_restart(case.deterministic(), write(tmp_path, rows))
    assert r.fit.factor == pytest.approx(1.5, rel=1e-4)
    edge = adapters.wear_setup(r.case, np.array([0.1]))
    assert r.inspection.thickness_m[-1] == pytest.approx(
        float(edge[0].advance(edge[1], 400 * 3600.0).thickness_left_m[0]), abs=1e-12)
    life_new = predict_life(case.deterministic()).life_hours
    pred = predict_life(r.case, inspection=r.inspection)
    assert pred.life_hours == pytest.approx(life_new / 1.5, rel=5e-4)


def test_cli_seconds_is_one_line_exit_2(tmp_path, capsys):
    case = load_case(LX200)
    p = write(tmp_path, model_rows(case, [0.03, 0.09], 700.0, label_hours=2520000.0))
    assert main(["life", str(LX200), "--inspection", str(p), "--no-output"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "looks like seconds: 700.0 h" in err[0]


def test_samples_mode_warns_the_same(tmp_path, capsys):
    """With --samples the readings' implied rate is checked the same way (issue 26): 50 h written as
    180,000 s, a K-only case."""
    case = load_case(LX200)
    k = tmp_path / "k.toml"
    k.write_text(f'base = "{LX200.as_posix()}"\n[uncertainty]\n'
                 f'"wear.coefficient" = {{ dist = "lognormal", median = {case["wear.coefficient"]!r}, factor_95 = 3.0 }}\n')
    p = write(tmp_path, model_rows(case, np.linspace(0.025, 0.09, 6), 50.0, label_hours=180000.0))
    assert main(["life", str(k), "--samples", "8", "--inspection", str(p), "--no-output", "--executor", "serial"]) == 0
    err = capsys.readouterr().err
    assert "written in seconds or minutes (180000 s = 50.0 h)" in err


def test_a_rate_far_outside_the_prior_is_warned_from_the_prior(tmp_path, case):
    """Readings of the 700 h state labelled 5,000 h (6x the predicted life) imply 0.14x the rate: outside
    the default prior's 4 sd (K lognormal, factor_95 1.42: exp(4 ln 1.42 / 1.96) = 2.05, the limit
    without the key), so warned, while 10 (without a prior) would have passed it silently."""
    from cases.uncertainty.analysis import uncertain_keys

    prior = next(u for u in uncertain_keys(case) if u.key == "wear.coefficient")
    limit, source = rate_factor_limit(case, prior)
    f95 = case.uncertainty["wear.coefficient"]["factor_95"]
    assert limit == pytest.approx(math.exp(4 * math.log(f95) / 1.959963984540054), rel=1e-9)
    assert "4 sd of the prior of wear.coefficient" in source
    rows = model_rows(case, np.linspace(0.025, 0.09, 6), 700.0, label_hours=5000.0)
    r = inspection_restart(case, write(tmp_path, rows))
    assert r.fit.factor == pytest.approx(700 / 5000, rel=2e-2)
    assert len(r.warnings) == 1 and "slower" in r.warnings[0] and "hours far beyond" in r.warnings[0]
    assert rate_factor_limit(case.deterministic(), None)[0] == 10.0
