"""The life loop: consistency of its outputs, a semi-analytic check, step independence,
inspection restarts, and the switch of the governing criterion."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from cases import load_case
from cases.cli import main
from cases.input.inspection import Inspection
from cases.life import predict_life
from fem import kirchhoff_coefficients

CASES = Path(__file__).resolve().parents[1] / "cases"
LX200 = CASES / "lx200.toml"
#: The operating scene alone (the jam scene, on by default since issue 24, governs lx200 earlier): the
#: wear and structure physics these tests check
NO_JAM = ["jam.enabled=false"]


@pytest.fixture(scope="module")
def default_run():
    case = load_case(LX200, NO_JAM)
    return case, predict_life(case)


def _plate_case(overrides=()):
    """Flat closed annulus (pitch 0, periodic sector), uniform pressure, uniform wear."""
    base = [
        "flight.pitch_m=0.0", "flight.thickness_m=0.004",
        "loads.uniform_pressure_pa=17000.0", "loads.centrifugal=false", "loads.gravity=false",
        "life.uniform_wear_rate_m_per_s=5.6e-10", "failure.min_thickness_fraction=0.01",
        "failure.max_tip_deflection_m=0.05", "mesh.radial_elements=24", "mesh.thickness_layers=2",
    ]
    return load_case(LX200, base + list(overrides))


def test_semi_analytic_plate_life_within_2_percent():
    """Uniform wear on a clamped-free annulus under uniform q: the stress reaches the
    allowable at t_f = a sqrt(k q / sigma_allow) (Kirchhoff, k from our closed form); the
    life is (t0 - t_f) / rate."""
    case = _plate_case()
    pred = predict_life(case)
    assert pred.governing_criterion == "weld_stress"
    a, b = case["flight.outer_radius_m"], case["flight.inner_radius_m"]
    k, _ = kirchhoff_coefficients(a / b, case["material.poisson_ratio"])
    allow = case["material.yield_strength_pa"] / case["failure.safety_factor"]
    t_f = a * math.sqrt(k * case["loads.uniform_pressure_pa"] / allow)
    expected_h = (case["flight.thickness_m"] - t_f) / case["life.uniform_wear_rate_m_per_s"] / 3600.0
    assert pred.life_hours == pytest.approx(expected_h, rel=0.02)


def test_step_halving_changes_life_by_less_than_half_a_percent():
    a = predict_life(_plate_case(["life.max_thickness_step_fraction=0.1"]))
    b = predict_life(_plate_case(["life.max_thickness_step_fraction=0.05"]))
    assert a.governing_criterion == b.governing_criterion == "weld_stress"
    assert abs(a.life_hours - b.life_hours) / b.life_hours < 0.005


def test_default_case_outputs_are_consistent(tmp_path):
    out = tmp_path / "run"
    assert main(["life", str(LX200), "--out", str(out), "--quiet"]) == 0
    for name in ("summary.json", "history.csv", "flight.pvd", "thickness.png", "margins.png", "flight_3d.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    gov = summary["governing_criterion"]
    life = summary["life_hours"]
    assert summary["criteria"][gov]["trip_hours"] == life
    assert set(summary["criteria"]) == {"weld_stress", "peak_stress", "thickness", "edge_recession",
                                        "tip_deflection", "jam_patch_stress", "jam_weld_stress"}
    assert summary["case"]["flight"]["pitch_m"] == 0.15 and summary["versions"]["scikit-fem"]
    rows = list(csv.DictReader((out / "history.csv").open()))
    # a structural margin (the jam's governs the default since issue 24) only on its scene's solved rows
    solved = [r for r in rows if r[f"margin_{gov}"] != ""]
    h = np.array([float(r["hours"]) for r in solved])
    m = np.array([float(r[f"margin_{gov}"]) for r in solved])
    # the zero crossing of the governing margin, by linear interpolation of history.csv
    i = int(np.flatnonzero(m <= 0.0)[0])
    root = h[i] if m[i] == 0.0 else h[i - 1] + (h[i] - h[i - 1]) * m[i - 1] / (m[i - 1] - m[i])
    assert abs(root - life) <= summary["tolerance_hours"]
    # every criterion that tripped, tripped no earlier than the governing one
    trips = [c["trip_hours"] for c in summary["criteria"].values() if c["trip_hours"] is not None]
    assert min(trips) == life
    # one vtu per listed step, readable
    import meshio

    pvd = (out / "flight.pvd").read_text()
    first = pvd.split('file="')[1].split('"')[0]
    vtu = meshio.read(out / first)
    # every thickness output names its basis (issue 10): the sheet, normal to the face
    assert {"thickness_normal_m", "wear_depth_normal_m", "displacement_m", "von_mises_pa"} <= set(vtu.point_data)
    assert summary["thickness_basis"] == "normal" and "normal to the carrying face" in summary["thickness"]
    assert "min_thickness_normal_m" in rows[0]


def test_inspection_restart_matches_life_from_new(default_run):
    """Hours at inspection plus the remaining life from the simulated state at that time
    equal the life from new."""
    case, pred = default_run
    s = pred.history[len(pred.history) // 4]
    assert 0 < s.hours < pred.life_hours
    insp = Inspection(radius_m=pred.radius_m, thickness_m=s.thickness_m, operating_hours=s.hours)
    again = predict_life(case, inspection=insp)
    assert again.governing_criterion == pred.governing_criterion
    assert again.start_hours == pytest.approx(s.hours)
    assert abs(again.start_hours + again.remaining_hours - pred.life_hours) / pred.life_hours < 0.005


def test_safety_factor_switches_governing_criterion_where_margins_say(default_run):
    case, pred = default_run
    assert pred.governing_criterion == "thickness"
    upto = [s for s in pred.history if s.hours <= pred.life_hours]
    peak_weld = max(s.weld_stress_pa for s in upto)
    y = case["material.yield_strength_pa"]
    # twice the load (linear: twice every stress, the wear unchanged) keeps the safety factor in range
    f = 2.0
    # allowable just above the largest weld stress before the thickness trip: thickness still governs
    keep = predict_life(case.with_overrides({"loads.load_factor": f, "failure.safety_factor": y / (1.02 * f * peak_weld)}))
    assert keep.governing_criterion == "thickness"
    # allowable just below it: the weld stress trips first, at a time where its margin crosses 0
    switch = predict_life(case.with_overrides({"loads.load_factor": f,
                                               "failure.safety_factor": y / (0.995 * f * peak_weld)}))
    assert switch.governing_criterion == "weld_stress"
    assert switch.life_hours < pred.life_hours


def test_tip_deflection_limit_switches_governing_criterion(default_run):
    case, pred = default_run
    upto = [s for s in pred.history if s.hours <= pred.life_hours]
    w_end = upto[-1].tip_deflection_m
    w0 = upto[0].tip_deflection_m
    limit = 0.5 * (w0 + w_end)
    run = predict_life(case.with_overrides({"failure.max_tip_deflection_m": limit}))
    assert run.governing_criterion == "tip_deflection"
    assert 0 < run.life_hours < pred.life_hours


@pytest.mark.parametrize("body", [
    "radius_m,thickness_m,operating_hours\n0.02,0.008,3e6\n0.1,0.007,3e6\n",      # seconds (issue 26)
    "radius_m,thickness_m,operating_hours\n-0.02,0.008,10\n0.1,0.007,10\n",     # negative radius
    "radius_m,thickness_m,operating_hours\n0.02,0.012,10\n0.1,0.007,10\n",      # above nominal
    "radius_m,thickness_m,operating_hours\n0.2,0.008,10\n0.6,0.007,10\n",       # another flight
])
def test_bad_inspection_exits_2_and_leaves_no_output(tmp_path, capsys, body):
    f = tmp_path / "insp.csv"
    f.write_text(body)
    out = tmp_path / "run"
    assert main(["life", str(LX200), "--inspection", str(f), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("flightlife: error: inspection")
    assert not out.exists() and list(tmp_path.iterdir()) == [f]


def test_hardfaced_variant_outlives_plain_by_the_hardness_ratio(default_run):
    """The edge wears through the 3 mm overlay H_hf / H_base times slower, then the base
    metal at the plain rate: L_hf = L (h/a * H_hf/H_base + (a - h)/a), a = 4 mm allowance."""
    case, pred = default_run
    hf = load_case(CASES / "lx200_hardfaced.toml", NO_JAM)
    assert hf["hardfacing.enabled"] and hf["flight.pitch_m"] == case["flight.pitch_m"]  # inherits lx200
    allowance = case["flight.thickness_m"] * (1 - case["failure.min_thickness_fraction"])
    h = hf["hardfacing.thickness_m"]
    ratio = hf["hardfacing.hardness_pa"] / hf["wear.hardness_pa"]
    expected = pred.life_hours * (h / allowance * ratio + (allowance - h) / allowance)
    got = predict_life(hf, choice=_plate()).life_hours
    assert got == pytest.approx(expected, rel=1e-6)


def test_duty_schedule_life_is_the_time_share_mix(default_run):
    """Archard wear adds by sliding work: the edge's axial rate under the schedule is the
    share-weighted mean of the single-point rates, so 1/L = sum share_i / L_i."""
    duty = load_case(CASES / "lx200_duty.toml", NO_JAM)
    inv = 0.0
    for d in duty.duty:
        single = load_case(LX200, [*NO_JAM, f"operation.speed_rpm={d.speed_rpm}", f"operation.fill={d.fill}"])
        inv += d.share / predict_life(single, choice=_plate()).life_hours
    assert predict_life(duty, choice=_plate()).life_hours == pytest.approx(1.0 / inv, rel=1e-6)


def _plate():
    from cases.scenes.models import ModelChoice

    return ModelChoice(name="plate")


def test_hardfaced_export_shows_the_overlay_wearing_off(tmp_path):
    """The .vtu of each step carries the remaining overlay: 3 mm everywhere when new; at the
    governing trip (the edge at half thickness, so past the 3 mm overlay) none at the edge,
    the full overlay at the shaft (below the critical radius nothing slides)."""
    import meshio

    from cases.report.life import write_pvd

    hf = load_case(CASES / "lx200_hardfaced.toml", [*NO_JAM, "model.kinematics=paper"])  # a critical radius
    pred = predict_life(hf, keep_fields=True)
    paths = write_pvd(pred, tmp_path)
    first = meshio.read(paths[0])
    np.testing.assert_allclose(first.point_data["hardfacing_left_normal_m"], hf["hardfacing.thickness_m"])
    trip = meshio.read(paths[pred.failure_index()])
    r = np.hypot(trip.points[:, 0], trip.points[:, 1])
    h = trip.point_data["hardfacing_left_normal_m"]
    assert h[r > 0.0999].max() == 0.0
    np.testing.assert_allclose(h[r < 0.0201], hf["hardfacing.thickness_m"])
