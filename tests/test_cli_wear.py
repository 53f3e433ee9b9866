"""``flightlife wear``: the table, the JSON keys, and agreement with the wear API."""

import json
from pathlib import Path

import numpy as np
import pytest

import wear
from cases import load_case
from cases.input.adapters import traction_function, wear_case
from cases.cli import main

ROOT = Path(__file__).resolve().parents[1]
LX200 = str(ROOT / "cases" / "lx200.toml")
PAPER = ("--set", "model.kinematics=paper")  # the paper's model made consistent (the default until issue 14)


def _json(capsys, *argv):
    assert main(["wear", LX200, "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_has_the_keys_of_the_issue(capsys):
    out = _json(capsys, PAPER[0], PAPER[1])
    for key in ("fill_case", "critical_rpm_outer", "wear_rate_avg_m_per_s", "wear_rate_line1_m_per_s", "profile"):
        assert key in out
    for key in ("r_m", "fill_height_m", "pressure_pa", "sliding_speed_m_per_s", "depth_rate_m_per_s"):
        assert len(out["profile"][key]) == 17
    assert out["fill_case"] == "IV"
    assert out["critical_rpm_outer"] == pytest.approx(125.6, abs=0.1)


def test_json_agrees_with_the_wear_api(capsys):
    out = _json(capsys, "--points", "9")
    wc = wear_case(load_case(LX200))
    avg = wear.average_rates(wc.flight, wc.bulk, wc.rated, wc.archard, wc.kinematics)
    assert out["wear_rate_avg_m_per_s"] == pytest.approx(avg.area_weighted_m_per_s, rel=1e-14)
    assert out["wear_rate_line1_m_per_s"] == pytest.approx(avg.line1_m_per_s, rel=1e-14)
    r = np.array(out["profile"]["r_m"])
    p, s = traction_function(load_case(LX200))(r)
    np.testing.assert_allclose(out["profile"]["pressure_pa"], p, rtol=1e-14)
    np.testing.assert_allclose(out["profile"]["shear_pa"], s, rtol=1e-14)


def test_set_overrides_reach_the_model(capsys):
    out = _json(capsys, *PAPER, "--set", "operation.speed_rpm=120")
    assert out["wear_rate_avg_m_per_s"] == 0.0 and set(out["profile"]["regime"]) <= {"static", "empty"}
    assert out["wear_through_s"] is None  # never: JSON null
    ring = _json(capsys, *PAPER, "--set", "operation.speed_rpm=120", "--set", "model.bulk_rotation=ring")
    assert ring["wear_rate_avg_m_per_s"] > 0 and ring["critical_rpm_ring"] < 120


def test_table_is_readable(capsys):
    assert main(["wear", LX200, *PAPER]) == 0
    text = capsys.readouterr().out
    assert "fill case IV" in text and "125.6 rpm at r_a" in text
    assert "area weighted" in text and "Line-1" in text
    assert text.count("sliding") >= 10


def test_duty_and_hardfacing_case(tmp_path, capsys):
    p = tmp_path / "duty.toml"
    p.write_text(Path(LX200).read_text().replace("enabled = false", "enabled = true\nthickness_m = 0.003")
                 + "\n[[duty]]\nspeed_rpm = 280.0\nfill = 0.8\nshare = 0.7\n"
                   "[[duty]]\nspeed_rpm = 200.0\nfill = 0.4\nshare = 0.3\n")
    assert main(["wear", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["duty"]["points"]) == 2
    assert out["duty"]["wear_rate_avg_m_per_s"] < out["wear_rate_avg_m_per_s"]
    assert out["hardfacing"]["thickness_m"] == 0.003
    assert main(["wear", str(p)]) == 0
    text = capsys.readouterr().out
    assert "duty schedule" in text and "hardfacing 3 mm" in text
