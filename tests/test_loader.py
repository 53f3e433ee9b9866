"""Case loading: the bundled case validates and round-trips."""

from pathlib import Path

import pytest

from cases import load_case
from cases.input.errors import CaseError

CASES = Path(__file__).resolve().parents[1] / "cases"


def test_lx200_loads_with_paper_values():
    case = load_case(CASES / "lx200.toml")
    # Table 2 and Table 4 of the paper
    assert case["flight.inner_radius_m"] == 0.020
    assert case["flight.outer_radius_m"] == 0.100
    # Table 2's K stays with the paper's model (issue 22: the default kinematics has its own, cases.input.calibrated)
    assert case.with_overrides({"model.kinematics": "paper"})["wear.coefficient"] == pytest.approx(3.685e-4)
    assert case["bulk.flight_friction_angle_deg"] == pytest.approx(21.77)
    assert len(case.duty) == 1 and case.duty[0].share == 1.0


def test_override_round_trip():
    case = load_case(CASES / "lx200.toml", ["operation.speed_rpm=200"])
    assert case["operation.speed_rpm"] == 200.0
    again = case.with_overrides({"operation.fill": 0.4})
    assert again["operation.fill"] == 0.4 and again["operation.speed_rpm"] == 200.0


def test_thickness_in_mm_is_caught_with_unit_hint():
    with pytest.raises(CaseError, match=r"flight.thickness_m = 8.*mm"):
        load_case(CASES / "lx200.toml", ["flight.thickness_m=8"])


def test_variant_inherits_its_base_and_refuses_cycles(tmp_path):
    hf = load_case(CASES / "lx200_hardfaced.toml")
    plain = load_case(CASES / "lx200.toml")
    assert hf["hardfacing.enabled"] and not plain["hardfacing.enabled"]
    assert hf["flight.outer_radius_m"] == plain["flight.outer_radius_m"]
    duty = load_case(CASES / "lx200_duty.toml")
    assert [d.share for d in duty.duty] == [0.6, 0.3, 0.1]
    (tmp_path / "a.toml").write_text('base = "b.toml"\n')
    (tmp_path / "b.toml").write_text('base = "a.toml"\n')
    with pytest.raises(CaseError, match="does not lead back"):
        load_case(tmp_path / "a.toml")
