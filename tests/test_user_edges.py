"""Study and life edge cases, warnings and advice as a user meets them (issue 15, part C)."""

import json
import math
import re
from pathlib import Path

import pytest

from cases.cli import main

ROOT = Path(__file__).resolve().parents[1]
LX200 = str(ROOT / "cases" / "lx200.toml")


def _run(capsys, argv):
    rc = main(argv)
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err
    return rc, cap.out, cap.err


# ---------------------------------------------------------------- study below the critical speed
#: the paper's single-particle kinematics, where the bulk co-rotates below the critical speed
#: (the default granular kinematics slide, and wear, at any speed above 0)
PARTICLE = ["model.kinematics=paper"]


@pytest.mark.parametrize("speed", [0, 50, 125])
def test_study_of_a_flight_that_does_not_wear_is_one_line_at_once(tmp_path, capsys, monkeypatch, speed):
    import cases.report.study

    monkeypatch.setattr(cases.report.study, "predict_life", lambda *a, **k: (_ for _ in ()).throw(AssertionError("ran")))
    sets = [x for kv in PARTICLE + [f"operation.speed_rpm={speed}"] for x in ("--set", kv)]
    rc, out, err = _run(capsys, ["study", LX200, "--quick", "--out", str(tmp_path / "s"), *sets])
    assert rc == 2 and out == "" and err.count("\n") == 1  # today: ZeroDivisionError after 14 s
    assert f"operation.speed_rpm = {speed}" in err
    if speed:
        # the critical speed at r_a the wear command prints for the same case (closed form checked in
        # test_wear_kinematics)
        rc_w, out_w, _ = _run(capsys, ["wear", LX200, "--json", *sets])
        crit = json.loads(out_w)["critical_rpm_outer"]
        assert crit > speed and f"critical speed {crit:.1f} rpm" in err
    else:
        assert "does not turn" in err
    assert not (tmp_path / "s").exists()


# ---------------------------------------------------------------- life: fails when new
@pytest.mark.slow
def test_a_criterion_tripping_when_new_is_reported_so_not_as_inf_percent(capsys):
    limit = 1e-7
    rc, out, err = _run(capsys, ["life", LX200, "--no-output", "--set", f"failure.max_tip_deflection_m={limit}"])
    assert rc == 0
    assert "inf%" not in out and "nan" not in out
    head = out.splitlines()[0]
    assert head.startswith("fails when new: tip_deflection margin ")
    assert re.search(r"^tip_deflection\s+at start\s", out, re.M)
    assert "estimated life error from the model: not defined" in out
    # the margin is 1 - tip / limit with the new flight's tip deflection (the stress command's)
    _run(capsys, ["stress", LX200, "--json", "--set", f"failure.max_tip_deflection_m={limit}"])
    rc_s, out_s, _ = _run(capsys, ["stress", LX200, "--json"])
    tip = json.loads(out_s)["tip_deflection_m"]
    margin = float(head.split("margin ")[1].split()[0])
    assert margin == pytest.approx(1.0 - tip / limit, abs=2e-3)


# ---------------------------------------------------------------- warnings outside the models' comfort
def _warnings(err):
    lines = err.strip().splitlines()
    return [ln for ln in lines if ln.startswith("flightlife: warning: ")]


def test_default_case_has_no_warnings(capsys):
    rc, out, err = _run(capsys, ["stress", LX200])
    assert rc == 0 and _warnings(err) == []


def test_stress_above_yield_pitch_and_helix_outside_the_checked_range_warn(capsys):
    rc, out, err = _run(capsys, ["stress", LX200, "--json", "--set", "flight.pitch_m=0.3",
                                 "--set", "loads.load_factor=100", "--set", "material.yield_strength_pa=100e6"])
    assert rc == 0
    w = _warnings(err)
    assert len(w) == len(err.strip().splitlines()) == 3  # one line each
    weld = json.loads(out)["weld_stress_pa"]
    assert weld > 100e6
    assert any(f"weld stress {weld / 1e6:.1f} MPa is above the yield strength 100.0 MPa" in x for x in w)
    assert any("flight.pitch_m = 0.3: outside 0.15-0.225 m" in x for x in w)
    # helix angle at the shaft atan(H / (2 pi r_i)) against the steepest checked run, 0.225 m at 0.020 m
    angle, checked = (math.degrees(math.atan(h / (2 * math.pi * 0.020))) for h in (0.3, 0.225))
    assert any(f"helix angle at the shaft {angle:.1f} deg" in x and f"{checked:.1f} deg" in x for x in w)


def test_model_error_above_5_percent_warns_with_a_user_option(capsys):
    rc, out, err = _run(capsys, ["stress", LX200, "--model", "plate", "--json"])
    assert rc == 0
    est = json.loads(out)["model_error"]["estimated_relative_error"]
    assert est > 0.05
    w = [x for x in _warnings(err) if "estimated model error" in x]
    assert len(w) == 1 and f"{est:.1%} is above 5%" in w[0] and "--model sector" in w[0]
    plate = [x for x in _warnings(err) if "plate model" in x]
    assert plate and not any("stack-notes" in x or "notes" in x for x in plate)


def test_model_error_above_the_target_warns(capsys):
    rc, out, err = _run(capsys, ["stress", LX200, "--json", "--set", "mesh.radial_elements=2",
                                 "--set", "mesh.thickness_layers=1", "--model", "sector"])
    est = json.loads(out)["model_error"]
    w = [x for x in _warnings(err) if "estimated model error" in x]
    assert (est["estimated_relative_error"] > 0.05) == bool(w)
    if w:
        assert "mesh.radial_elements" in w[0] and "circumferential" not in w[0]


# ---------------------------------------------------------------- advice names user options only
@pytest.mark.parametrize("n,bad", [(64, 1.2), (10, 3.0)])
def test_radial_grading_advice_is_an_allowed_value_not_the_failing_one(capsys, n, bad):
    from mesh.build import MIN_RADIAL_FRACTION
    from mesh.grid import graded_radii

    def smallest(x):
        return float(min(graded_radii(0.0, 1.0, n, x)[1:] - graded_radii(0.0, 1.0, n, x)[:-1]))

    rc, out, err = _run(capsys, ["stress", LX200, "--set", f"mesh.radial_elements={n}",
                                 "--set", f"mesh.radial_grading={bad}"])
    assert rc == 2 and err.count("\n") == 1
    g = float(re.search(r"e\.g\. radial_grading = ([0-9.]+)", err).group(1))
    assert g != bad and 1.0 < g < bad  # today, for 10 elements: "e.g. radial_grading = 3"
    if n == 64:
        assert g == pytest.approx(bad ** (10 / 64), abs=5e-3)  # the same overall ratio as 10 elements
    assert smallest(g) >= MIN_RADIAL_FRACTION > smallest(bad)


def test_a_wide_sector_needs_no_internal_key():
    # today: "circumferential_elements = 1: allowed [3, inf) for extent_deg = 200", keys the user never set
    from mesh.build import MAX_ELEMENT_DEG, make_spec
    from mesh.grid import AUTO_ELEMENT_DEG

    from cases.input.adapters import geometry_from_case
    from cases.input.loader import load_case
    from cases.scenes.models import ModelChoice

    assert ModelChoice.from_case(load_case(LX200)).circumferential_elements == 1  # the default 2 deg: as before
    for deg in (90.0, 91.0, 200.0, 360.0):
        case = load_case(LX200, [f"fem.sector_deg={deg}"])
        n = ModelChoice.from_case(case).circumferential_elements
        assert n == (1 if deg <= MAX_ELEMENT_DEG else math.ceil(deg / AUTO_ELEMENT_DEG))
        geom, profile, _ = geometry_from_case(case)
        make_spec(geom, profile, extent_deg=deg, turns=None, start_deg=0.0, kind="hex", radial_elements=10,
                  circumferential_elements=n, thickness_layers=2, hardfacing_layers=1, radial_grading=1.2,
                  thickness_floor_m=None, hardfacing_thickness_m=None, engine="numpy")  # the mesh accepts it


def test_study_marks_refused_and_invalid_models():
    from cases.input.loader import load_case
    from cases.scenes.selection import Rung
    from cases.report.study import _excluded

    case = load_case(LX200)
    assert "refused" in _excluded(case, Rung("sector", "TetP1", 5, 1))
    assert "validity" in _excluded(case, Rung("plate", ""))
    assert _excluded(case, Rung("sector", "HexS2", 5, 1)) == ""
    flat = load_case(LX200, ["flight.pitch_m=0", "loads.uniform_pressure_pa=5000"])
    assert _excluded(flat, Rung("plate", "")) == ""
