"""The [requirements] table (cases.input.requirements): parsing, one-line errors, verdicts, ranking."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from cases.input.errors import CaseError
from cases.input.loader import load_case
from cases.input.requirements import check, parse_requirements, ranked, verdict

ROOT = Path(__file__).resolve().parents[1]
PRIOR = ("wear.coefficient", "wear.hardness_pa")


def test_parse_reads_each_limit_with_its_sense_and_unit():
    r = parse_requirements({"mass_flow_t_per_h_min": 50, "flight_mass_kg_max": 60.0, "life_hours_min": 500.0,
                            "life_quantile": 0.05, "objective": "power_kw", "power_kw_max": 4.0}, PRIOR)
    got = {i.key: (i.quantity, i.sense, i.limit, i.unit) for i in r.items}
    assert got == {"mass_flow_t_per_h_min": ("mass_flow_t_per_h", "min", 50.0, "t/h"),
                   "flight_mass_kg_max": ("flight_mass_kg", "max", 60.0, "kg"),
                   "life_hours_min": ("design_life_hours", "min", 500.0, "h"),
                   "power_kw_max": ("power_kw", "max", 4.0, "kW")}
    assert r.life_quantile == 0.05 and r.life_samples == 8 and r.life_quantile_keys == ()
    assert r.objective_quantity == "power_kw" and not r.maximise
    assert parse_requirements(None) is None


@pytest.mark.parametrize("raw, words", [
    ({"mass_flow_min": 5.0}, ["requirements.mass_flow_min", "unknown key", "mass_flow_t_per_h_min"]),
    ({"life_hours_min": -1.0}, ["requirements.life_hours_min = -1.0", "(0, 1e+08]"]),
    ({"flight_mass_kg_max": "60"}, ["requirements.flight_mass_kg_max = '60'", "a number"]),
    ({"objective": "life_hours"}, ["no requirement", "mass_flow_t_per_h_min"]),
    ({"mass_flow_t_per_h_min": 5.0, "life_quantile": 0.05}, ["life_quantile = 0.05", "life_hours_min"]),
    ({"life_hours_min": 5.0, "life_quantile": 1.0}, ["requirements.life_quantile = 1.0", "(0, 1)"]),
    ({"life_hours_min": 5.0, "life_samples": 4}, ["life_samples = 4", "only with requirements.life_quantile"]),
    ({"life_hours_min": 5.0, "life_quantile": 0.1, "life_quantile_keys": ["operation.fill"]},
     ["'operation.fill' is not in the [uncertainty] prior", "wear.coefficient"]),
    ({"life_hours_min": 5.0, "life_quantile": 0.1, "life_quantile_keys": []}, ["non-empty list"]),
    ({"power_kw_max": 5.5, "drive_efficiency": 0.8}, ["drive_efficiency = 0.8", "motor_power_kw"]),
    ({"power_kw_max": 5.5, "objective": "mass"}, ["requirements.objective = 'mass'", "'flight_mass_kg'"]),
])
def test_unknown_or_contradictory_entries_are_one_line_errors(raw, words):
    with pytest.raises(CaseError) as e:
        parse_requirements(raw, PRIOR)
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_a_quantile_needs_a_prior():
    with pytest.raises(CaseError, match="no \\[uncertainty\\] prior"):
        parse_requirements({"life_hours_min": 5.0, "life_quantile": 0.05}, ())


def test_margins_are_signed_in_the_unit_and_as_a_fraction():
    r = parse_requirements({"mass_flow_t_per_h_min": 50.0, "motor_power_kw": 6.0,
                            "jam_margin_min": 0.0, "flight_mass_kg_max": 40.0})
    v = verdict(r, {"mass_flow_t_per_h": 60.0, "power_standard_kw": 6.5, "jam_margin": -0.05,
                    "flight_mass_kg": 41.0})
    c = {x.requirement.key: x for x in v.checks}
    assert (c["mass_flow_t_per_h_min"].margin, c["mass_flow_t_per_h_min"].fraction) == (10.0, 0.2)
    assert c["mass_flow_t_per_h_min"].passed
    assert c["motor_power_kw"].margin == pytest.approx(-0.5) and c["motor_power_kw"].fraction == pytest.approx(-0.5 / 6)
    assert c["jam_margin_min"].fraction == pytest.approx(-0.05)  # a limit of 0: the margin itself
    assert c["flight_mass_kg_max"].fraction == pytest.approx(-1 / 40)
    assert not v.passed and len(v.failing) == 3
    assert v.first_failing == "motor_power_kw"  # -8.3 % is the largest miss (jam -5 %, mass -2.5 %)
    cols = v.columns()
    assert cols["verdict"] == "fail" and cols["n_failing"] == 3
    assert cols["req.mass_flow_t_per_h_min.pass"] == 1 and cols["req.flight_mass_kg_max.pass"] == 0
    # exactly at the limit passes; a quantity that could not be computed fails
    assert check(r.items[0], 50.0).passed and check(r.items[0], 50.0).margin == 0.0
    assert not check(r.items[0], None).passed
    assert check(r.items[0], math.inf).passed  # an infinite mass flow meets any minimum
    assert not check(r.items[-1], math.inf).passed


def test_ranking_follows_the_objective_and_keeps_only_passing_designs():
    r = parse_requirements({"life_hours_min": 100.0, "objective": "life_hours"})
    df = pd.DataFrame({"seq": [0, 1, 2, 3, 4], "status": ["ok", "ok", "ok", "error", "ok"],
                       "verdict": ["pass", "fail", "pass", None, "pass"],
                       "design_life_hours": [300.0, 900.0, 500.0, None, 500.0]})
    assert list(ranked(df, r)["seq"]) == [2, 4, 0]  # longest first; the tie in sweep order
    r = parse_requirements({"life_hours_min": 100.0, "objective": "flight_mass_kg"})
    df["flight_mass_kg"] = [30.0, 10.0, 20.0, None, 25.0]
    assert list(ranked(df, r)["seq"]) == [2, 4, 0]  # lightest first


def test_a_case_carries_its_requirements(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(f'base = "{(ROOT / "cases" / "lx200.toml").as_posix()}"\n[requirements]\n'
                 'life_hours_min = 500.0\nlife_quantile = 0.05\nlife_quantile_keys = ["wear.coefficient"]\n')
    case = load_case(p)
    assert dict(case.requirements) == {"life_hours_min": 500.0, "life_quantile": 0.05,
                                       "life_quantile_keys": ("wear.coefficient",)}
    # it survives an override (every sweep design is one) and does not change the design's id
    from cases.sweep.ids import design_id

    other = case.with_overrides({"operation.speed_rpm": 200.0})
    assert other.requirements == case.requirements
    assert design_id(case) == design_id(load_case(ROOT / "cases" / "lx200.toml"))


def test_cli_refuses_a_bad_table_with_one_line(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(f'base = "{(ROOT / "cases" / "lx200.toml").as_posix()}"\n[requirements]\nlife_hours_mn = 5.0\n')
    res = subprocess.run([sys.executable, "-m", "cases.cli", "life", str(p), "--no-output"],
                         capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "requirements.life_hours_mn" in res.stderr
    assert "Traceback" not in res.stderr
