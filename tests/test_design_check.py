"""A sweep with [requirements]: every design's verdict checked against its requirement from the
row's own numbers; the ranked designs, the counts, the chart; --resume keeps the verdicts; the
shipped design check and the single-design check of ``flightlife life``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from cases.cli import main
from cases.input.errors import CaseError
from cases.input.requirements import LIMITS
from cases.sweep import Backend, load_sweep, read_results, run_sweep

ROOT = Path(__file__).resolve().parents[1]
REQS = """
[requirements]
mass_flow_t_per_h_min = 45.0
life_hours_min = 300.0
life_quantile = 0.05
life_quantile_keys = ["wear.coefficient"]
motor_power_kw = 5.5
drive_efficiency = 0.8
jam_margin_min = 0.3
flight_mass_kg_max = 35.0
objective = "flight_mass_kg"
"""


#: the tests' own prior (replacing the bundled case's, which may change): K lognormal about the
#: case's K, a factor 3 at 95 %, so the 5 % life is the nominal one / K95, K95 / K = 3^(1.645 / 1.960)
PRIOR = '[wear]\ncoefficient = 3.685e-4\n[uncertainty]\n"wear.coefficient" = { dist = "lognormal", factor_95 = 3.0 }\n'
K95 = math.exp(math.log(3.0) / 1.959963984540054 * 1.6448536269514722)


def _base_case(tmp_path):
    p = tmp_path / "lx200_prior.toml"
    # the jam scene off in the lives (on by default since issue 24): the table below was set on the operating
    # scene's lives; the jam_margin requirement solves the jam on the new flight either way
    p.write_text(f'base = "{(ROOT / "cases" / "lx200.toml").as_posix()}"\n[jam]\nenabled = false\n' + PRIOR)
    return p


def _sweep_file(tmp_path, reqs=REQS):
    p = tmp_path / "dc.toml"
    p.write_text(f'base = "{_base_case(tmp_path).as_posix()}"\n[grid]\n'
                 '"flight.pitch_m" = [0.15, 0.30]\n"operation.speed_rpm" = [200.0, 400.0]\n' + reqs)
    return p


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    """The four-design check run once through the CLI (serial), its store read back."""
    tmp = tmp_path_factory.mktemp("dc")
    sf, out = _sweep_file(tmp), tmp / "out"
    code = main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "-q"])
    return sf, out, code, read_results(out)


def test_every_verdict_follows_from_the_rows_own_numbers(checked):
    _, _, code, df = checked
    assert code == 0 and len(df) == 4 and (df["status"] == "ok").all()
    limits = {"mass_flow_t_per_h_min": 45.0, "life_hours_min": 300.0, "motor_power_kw": 5.5,
              "jam_margin_min": 0.3, "flight_mass_kg_max": 35.0}
    for _, row in df.iterrows():
        fractions = {}
        for key, limit in limits.items():
            quantity, sense = LIMITS[key][:2]
            value = row[quantity]
            assert row[f"req.{key}.value"] == value
            margin = value - limit if sense == "min" else limit - value
            assert row[f"req.{key}.margin"] == pytest.approx(margin, rel=1e-12, abs=1e-12)
            assert row[f"req.{key}.margin_fraction"] == pytest.approx(margin / limit, rel=1e-12)
            assert row[f"req.{key}.pass"] == int(margin >= 0)
            fractions[key] = margin / limit
        failing = {k: f for k, f in fractions.items() if f < 0}
        assert row["verdict"] == ("fail" if failing else "pass")
        assert row["n_failing"] == len(failing)
        if failing:
            assert row["failing_requirement"] == min(failing, key=failing.get)
        else:
            assert pd.isna(row["failing_requirement"])
        # the quantities themselves, from the row's other columns: the life at P5 of K alone is the
        # nominal life times K_0 / K_0.95 (lognormal, factor 3 at 95 %), the mass flow the throughput
        assert row["design_life_hours"] == pytest.approx(row["life_hours"] / K95, rel=1e-9)
        assert row["design_life_method"] == "time scaling" and row["design_life_lives"] == 0
        assert row["mass_flow_t_per_h"] == pytest.approx(row["throughput_kg_per_s"] * 3.6, rel=1e-12)
        assert row["power_standard_kw"] == pytest.approx(row["mass_flow_t_per_h"] * 21.0 / 367.0 / 0.8, rel=2e-3)
    # the checks discriminate: this table passes some designs and fails others, for several reasons
    assert 0 < (df["verdict"] == "pass").sum() < 4
    assert df["failing_requirement"].nunique() >= 2


def test_the_answer_ranks_the_passing_designs_and_counts_the_failures(checked):
    _, out, _, df = checked
    ranked = pd.read_csv(out / "ranked.csv")
    passing = df[df["verdict"] == "pass"].sort_values("flight_mass_kg")
    assert list(ranked["design_id"]) == list(passing["design_id"])
    summary = json.loads((out / "design_check.json").read_text())
    assert summary["n_pass"] == len(passing) and summary["n_fail"] == 4 - len(passing)
    for key in ("mass_flow_t_per_h_min", "flight_mass_kg_max", "jam_margin_min"):
        assert summary["missed_by_requirement"][key] == int((df[f"req.{key}.pass"] == 0).sum())
        assert summary["first_failing_by_requirement"][key] == int((df["failing_requirement"] == key).sum())
    assert [r["design_id"] for r in summary["ranked"]] == list(passing["design_id"])
    results = pd.read_csv(out / "results.csv")
    assert {"verdict", "failing_requirement", "req.life_hours_min.margin"} <= set(results.columns)
    assert (out / "design_check.png").stat().st_size > 10_000


def test_resume_keeps_the_verdicts_and_refuses_other_requirements(checked, tmp_path):
    sf, out, _, df = checked
    res = run_sweep(load_sweep(sf), out, backend=Backend("serial"), resume=True, progress=False)
    assert res.n_run == 0
    again = read_results(out)
    cols = [c for c in df.columns if c.startswith("req.") or c in ("verdict", "failing_requirement")]
    pd.testing.assert_frame_equal(again[cols], df[cols])
    edited = _sweep_file(tmp_path, REQS.replace("flight_mass_kg_max = 35.0", "flight_mass_kg_max = 45.0"))
    with pytest.raises(CaseError, match="other requirements"):
        run_sweep(load_sweep(edited), out, backend=Backend("serial"), resume=True, progress=False)


def test_requirements_of_the_base_case_apply_unless_the_sweep_file_has_its_own(tmp_path):
    base = _base_case(tmp_path)
    base.write_text(base.read_text() + "[requirements]\nflight_mass_kg_max = 30.0\n")
    sf = tmp_path / "plain.toml"
    sf.write_text(f'base = "{base.as_posix()}"\n[grid]\n"flight.pitch_m" = [0.15, 0.30]\n')
    sw = load_sweep(sf)
    assert [r.key for r in sw.requirements.items] == ["flight_mass_kg_max"]
    assert all(dict(d.case.requirements) == {"flight_mass_kg_max": 30.0} for d in sw.designs)
    sf.write_text(sf.read_text() + "[requirements]\nmass_flow_t_per_h_min = 40.0\n")  # replaces the case's whole
    assert [r.key for r in load_sweep(sf).requirements.items] == ["mass_flow_t_per_h_min"]


def test_a_quantile_over_a_swept_key_is_refused(tmp_path):
    sf = _sweep_file(tmp_path, REQS.replace('["wear.coefficient"]', '["wear.coefficient", "operation.speed_rpm"]'))
    base = _base_case(tmp_path)
    base.write_text(base.read_text() + '"operation.speed_rpm" = { dist = "normal", sd = 5.0 }\n')
    with pytest.raises(CaseError, match="operation.speed_rpm is set by the sweep"):
        load_sweep(sf)


def test_the_shipped_design_check_gives_every_design_its_requirements():
    sw = load_sweep(ROOT / "cases" / "sweep_design_check.toml")
    reqs = sw.requirements
    assert len(sw.designs) == 96
    assert {r.key for r in reqs.items} == {"mass_flow_t_per_h_min", "life_hours_min", "motor_power_kw",
                                           "jam_margin_min", "flight_mass_kg_max"}
    assert reqs.life_quantile == 0.05 and reqs.objective == "life_hours"
    assert all(d.case.requirements == sw.base.requirements for d in sw.designs)


def test_a_hardfaced_design_of_the_shipped_check_samples_its_hardness():
    """The shipped check's fallback on real lives: with a hardfacing H_v is no rate key, so its
    quantile takes life_samples lives; the verdict still follows from the row's numbers."""
    from cases.sweep.execute import run_task

    sw = load_sweep(ROOT / "cases" / "sweep_design_check.toml")
    d = next(d for d in sw.designs if dict(d.overrides) == {
        "flight.pitch_m": 0.3, "operation.speed_rpm": 200.0, "flight.thickness_m": 0.01, "hardfacing.enabled": True})
    row = run_task({"design_id": d.design_id, "case": d.case.to_dict(), "runner": "cases.life:run_design"})
    assert row["status"] == "ok", row["error"]
    assert row["design_life_method"] == "time scaling x 8 samples" and row["design_life_lives"] == 8
    # the hardness's 5 % scatter moves a hardfaced life little: P5 lies between K alone at P5 (the
    # bundled prior's K, lognormal: its 95 % point over the case's K; times 0.9) and the nominal life
    k = d.case.uncertainty["wear.coefficient"]
    assert k["dist"] == "lognormal"
    k95 = k.get("median", d.case["wear.coefficient"]) * k["factor_95"] ** (1.6448536269514722 / 1.959963984540054)
    k95 /= d.case["wear.coefficient"]
    assert 0.9 * row["life_hours"] / k95 < row["design_life_hours"] < row["life_hours"]
    for r in sw.requirements.items:
        m = row[r.quantity] - r.limit if r.sense == "min" else r.limit - row[r.quantity]
        assert row[f"req.{r.key}.margin"] == pytest.approx(m, rel=1e-12, abs=1e-12)
        assert row[f"req.{r.key}.pass"] == int(m >= 0)
    assert row["verdict"] == ("pass" if all(row[f"req.{r.key}.pass"] for r in sw.requirements.items) else "fail")


def test_flightlife_life_prints_the_verdict_and_exits_0(tmp_path, capsys):
    case = tmp_path / "c.toml"
    case.write_text(f'base = "{_base_case(tmp_path).as_posix()}"\n' + REQS.replace(
        'objective = "flight_mass_kg"\n', "").replace("jam_margin_min = 0.3\n", ""))
    assert main(["life", str(case), "--no-output"]) == 0
    out = capsys.readouterr().out
    all_lines = out.splitlines()
    i = next(j for j, ln in enumerate(all_lines) if ln.startswith("requirements:"))
    lines = [all_lines[i]] + [ln for ln in all_lines[i + 1:i + 6] if ln.startswith("  ")]
    assert lines[0].startswith("requirements: FAIL, 1 of 4 missed; first: flight_mass_kg_max")
    mass = next(ln for ln in lines if ln.strip().startswith("flight_mass_kg_max"))
    assert "FAIL" in mass and "40.89 kg" in mass and "margin -5.89 kg" in mass
    nominal = float(out.splitlines()[0].split()[1].replace(",", ""))  # "life 1,457.0 h, governed by ..."
    k95 = K95  # P5 of the life: K at its P95
    life = next(ln for ln in lines if ln.strip().startswith("life_hours_min"))
    value = float(life.split()[2].replace(",", ""))  # "life_hours_min  pass  579.6 h  margin ..."
    assert life.split()[1] == "pass" and value == pytest.approx(nominal / k95, rel=1e-3)
