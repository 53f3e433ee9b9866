"""The replacement and inspection plan (issue 23 item 3, ``cases.life.plan``).

References: the life at K's (1 - p) quantile computed by another route (``WearModel.time_to_thickness``,
``tests/uncertainty_runners.py``) is the p quantile of the life; the calendar at
``plan.hours_per_week``; the Fisher-information forecast of the next survey against the curvature of
the actual refit with that survey added (Gauss-Newton is exact for noise-free readings).
"""

from __future__ import annotations

import datetime as dt
import json
import math
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pytest

from cases.input import adapters
from cases.cli import main
from cases.input.errors import CaseError
from cases.input.inspection import Inspection
from cases.life import predict_life
from cases.input.loader import load_case
from cases.life.plan import life_plan, plan_from_draws
from uncertainty_runners import thickness_life
from cases.uncertainty.update import Inspections, fit_rate, inspection_restart

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
RADII = np.linspace(0.025, 0.095, 8)


def make_case(tmp_path, extra: str = "", prior: bool = True):
    p = tmp_path / "c.toml"
    # K pinned here (the shipped case's K may move with its kinematics); the prior centred on it
    unc = ('[uncertainty]\n"wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }\n'
           if prior else "[uncertainty]\n")
    # the jam scene off (on by default since issue 24): the plan's reference below is the thickness life
    p.write_text(f'base = "{LX200.as_posix()}"\n[jam]\nenabled = false\n[wear]\ncoefficient = 3.685e-4\n{extra}\n{unc}')
    return load_case(p)


def csv_of(case, k, hours, path, dates=None):
    c = case.deterministic().with_overrides({"wear.coefficient": k})
    lines = ["radius_m,thickness_m,operating_hours" + (",date" if dates else "")]
    for j, h in enumerate(hours):
        wm, st = adapters.wear_setup(c, RADII)
        for r, t in zip(RADII, wm.advance(st, h * 3600.0).thickness_left_m):
            lines.append(f"{r:.6f},{t:.9f},{h:g}" + (f",{dates[j]}" if dates else ""))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_replace_by_is_the_life_at_the_rate_quantile(tmp_path):
    """New flight, K lognormal (factor 3 at 95 %): the replace-by hour at 1 % risk is the life at
    K's 99 % quantile, here from the wear model's own time to the thickness limit."""
    case = make_case(tmp_path)
    plan = life_plan(case, predict_life(case.deterministic()))
    sig = math.log(3.0) / NormalDist().inv_cdf(0.975)
    k99 = case["wear.coefficient"] * math.exp(sig * NormalDist().inv_cdf(0.99))
    direct = thickness_life(case.deterministic().with_overrides({"wear.coefficient": k99}))["life_hours"]
    assert plan.replace_by_hours == pytest.approx(direct, rel=1e-4)
    assert plan.next_inspection_hours == pytest.approx(0.5 * direct, rel=1e-4)  # half the remaining life
    assert plan.risk == 0.01 and plan.last_hours == 0.0


def test_dates_from_the_hours_per_week_and_the_cap(tmp_path):
    case = make_case(tmp_path, '[plan]\nhours_per_week = 40.0\nstart_date = 2027-01-04\nmax_interval_hours = 100.0\n')
    plan = life_plan(case, predict_life(case.deterministic()))
    # 40 operating hours a week: an operating hour is 168 / 40 calendar hours
    days = plan.replace_by_hours * 168.0 / 40.0 / 24.0
    assert plan.replace_by_date == dt.date(2027, 1, 4) + dt.timedelta(days=math.floor(days))
    assert plan.next_inspection_hours == pytest.approx(100.0)  # capped: half the life is longer
    assert plan.next_inspection_date == dt.date(2027, 1, 4) + dt.timedelta(days=math.floor(100 * 168 / 40 / 24))
    assert plan.replace_by_date.isoformat() in plan.sentence()


def test_bad_start_date_is_one_line(tmp_path):
    case = make_case(tmp_path, '[plan]\nstart_date = "next monday"\n')
    with pytest.raises(CaseError, match=r"plan.start_date = 'next monday': allowed an ISO date YYYY-MM-DD"):
        life_plan(case, predict_life(case.deterministic()))


def test_expected_narrowing_equals_the_refit_with_that_survey(tmp_path):
    """A case without a prior (weighted least squares), noise-free readings at 300 h of a flight at
    1.4 K: the forecast sd of ln K after a survey at the next inspection equals the sd of the actual
    fit with that survey (read from the model at the fitted rate) added."""
    case = make_case(tmp_path, prior=False)
    k = 1.4 * case["wear.coefficient"]
    r = inspection_restart(case, csv_of(case, k, [300.0], tmp_path / "a.csv"))
    assert r.fit.method == "weighted least squares"
    plan = life_plan(case, predict_life(r.case, inspection=r.inspection), r)
    nxt = plan.next_inspection_hours
    assert 300.0 < nxt < plan.replace_by_hours
    c = case.deterministic().with_overrides({"wear.coefficient": r.fit.value})
    wm, st = adapters.wear_setup(c, RADII)
    items = r.items + (Inspection(RADII, wm.advance(st, nxt * 3600.0).thickness_left_m, nxt),)
    after = fit_rate(case, Inspections(items, case["inspection.gauge_sigma_m"]))
    assert plan.narrowing["sd_ln_after"] == pytest.approx(after.sd_log, rel=0.01)
    assert plan.narrowing["sd_ln_after"] < 0.8 * plan.narrowing["sd_ln_now"]


def test_plan_from_draws_takes_the_empirical_quantile(tmp_path):
    case = make_case(tmp_path)
    n = 2000
    lives = 1000.0 * np.exp(0.3 * np.array([NormalDist().inv_cdf((i + 0.5) / n) for i in range(n)]))
    plan = plan_from_draws(case, list(lives), last_hours=200.0, basis="test")
    assert plan.replace_by_hours == lives[19]  # the 20th of 2,000: the inverse empirical CDF at 0.01
    assert plan.replace_by_hours == pytest.approx(1000.0 * math.exp(0.3 * NormalDist().inv_cdf(0.01)), rel=5e-3)
    assert plan.remaining_hours == pytest.approx(plan.replace_by_hours - 200.0)
    assert plan.notes == ()
    few = plan_from_draws(case, list(lives[::100]), last_hours=0.0, basis="test")
    assert few.replace_by_hours == lives[0] and "optimistic bound" in few.notes[0]
    past = plan_from_draws(case, [150.0, 180.0, 260.0], last_hours=200.0, basis="test")
    assert past.remaining_hours == 0.0 and past.sentence().startswith("replace now")


def test_plan_in_the_cli_and_summary_json(tmp_path, capsys):
    """The inspection file's date and plan.hours_per_week give the dates; summary.json holds the plan
    and names its clock; the printed plan is the same."""
    case = make_case(tmp_path, "[plan]\nhours_per_week = 60.0\n")
    f = csv_of(case, 1.2 * case["wear.coefficient"], [300.0, 600.0], tmp_path / "i.csv",
               dates=["2026-11-02", "2027-01-20"])
    out = tmp_path / "run"
    assert main(["life", str(case.source), "--inspection", str(f), "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    plan = json.loads((out / "summary.json").read_text())["plan"]
    assert plan["clock"] == "operating hours since new" and plan["last_inspection_hours"] == 600.0
    rb = plan["replace_by_hours"]
    weeks = (rb - 600.0) / 60.0
    assert plan["replace_by_date"] == (dt.date(2027, 1, 20) + dt.timedelta(weeks=weeks)).isoformat()
    assert f"plan: replace by {plan['replace_by_date']} ({rb:,.0f} h) at 1 % risk" in text
    assert plan["next_inspection_hours"] == pytest.approx(600.0 + 0.5 * (rb - 600.0))


def test_no_spread_no_quantile_but_an_inspection(tmp_path):
    """A case whose rate has no prior and no inspection: no replace-by hour (said, not 'no replacement
    needed'), and the next inspection at half the life at the case's rate."""
    case = make_case(tmp_path, prior=False)
    pred = predict_life(case.deterministic())
    plan = life_plan(case, pred)
    assert plan.replace_by_hours is None and plan.sentence().startswith("no replace-by hour at 1 % risk")
    assert plan.next_inspection_hours == pytest.approx(0.5 * pred.life_hours)


def test_the_next_inspection_never_lies_past_the_horizon(tmp_path):
    """A flight that outlives life.max_hours (no trip, no replace-by hour): the next inspection is at the
    horizon the model was run to, not the 2,000 h interval past it."""
    from cases.life.plan import next_inspection

    case = make_case(tmp_path, "[life]\nmax_hours = 100.0\n", prior=False)
    pred = predict_life(case.deterministic())
    assert pred.life_hours is None
    plan = life_plan(case, pred)
    assert plan.next_inspection_hours == pytest.approx(100.0)
    assert next_inspection(case, 40.0, None, None) == pytest.approx(100.0)   # 40 + 2,000 capped at 100
    assert next_inspection(case, 40.0, 80.0) == pytest.approx(60.0)          # half the hours to 80
