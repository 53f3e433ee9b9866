"""Thickness normal to the face in the life loop (issue 10), and the axial reading kept.

- The default case (sheet thickness normal to the face): the wear rates are constant in time,
  the outer edge wears fastest, so the thickness criterion trips when the largest normal depth
  reaches half the sheet: t0 / 2 / max hdot (to 1e-4; the life tolerance is 0.05 h of 1572 h).
- ``flight.thickness_basis = "axial"`` reproduces the results of the version before issue 10,
  pinned here: ``flightlife life cases/lx200.toml --json --no-output`` and ``flightlife stress
  cases/lx200.toml --json`` recorded on 2026-12-16 before any change (commit 5597b01).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters
from cases.input.inspection import Inspection
from cases.life import SECONDS_PER_HOUR, predict_life
from cases.input.loader import load_case
from wear.evolution import initial_state, wear_model

CASES = Path(__file__).resolve().parents[1] / "cases"
PAPER = ["model.kinematics=paper"]  # the kinematics before issue 14 (commit 5597b01 had no other)
AXIAL = ["flight.thickness_basis=axial", *PAPER]

#: before issue 10 (commit 5597b01), default case: life JSON
BEFORE_LIFE = {"life_hours": 1528.9149868927261, "edge_recession": 3832.5442962168154,
               "margins": {"weld_stress": 0.9873054906218509, "peak_stress": 0.9974005558218859,
                           "tip_deflection": 0.9990976018610409, "edge_recession": -0.028105655339697888}}
#: ... and stress JSON (sector HexS2 10x2)
BEFORE_STRESS = {"tip_deflection_m": 4.059043003554956e-06, "weld_stress_pa": 3930325.5236387528,
                 "weld_membrane_pa": 53263.78932032583, "weld_bending_pa": 3877061.734318427,
                 "peak_away_from_weld_pa": 823643.4291442586, "max_von_mises_pa": 2822997.3283020398}
#: The thickness physics of the operating scene, every trip located (the jam scene, on by default since
#: issue 24, governs the default case earlier; tests/test_golden_lives.py pins its lives)
OPERATING = ["jam.enabled=false", "life.locate_all_trips=true"]


def test_thickness_criterion_trips_at_half_the_sheet_over_the_largest_normal_depth_rate():
    case = load_case(CASES / "lx200.toml", OPERATING)
    assert case["flight.thickness_basis"] == "normal" and case["flight.form"] == "sectional"
    pred = predict_life(case)
    r = pred.radius_m
    wc = adapters.wear_case(case)
    hdot = wear_model(wc, r).depth_rate(initial_state(wc, r))
    expect_h = 0.5 * case["flight.thickness_m"] / hdot.max() / SECONDS_PER_HOUR
    assert pred.governing_criterion == "thickness"
    assert pred.criteria["thickness"].trip_hours == pytest.approx(expect_h, rel=1e-4)
    # the axial reading trips earlier by n_z at the fastest radius (the outer edge); the pinned
    # number is the paper's kinematics (the default before issue 14)
    assert int(np.argmax(hdot)) == r.size - 1
    paper = predict_life(load_case(CASES / "lx200.toml", OPERATING + PAPER))
    axial_h = paper.criteria["thickness"].trip_hours * float(initial_state(wc, r).normal_z[-1])
    assert BEFORE_LIFE["life_hours"] == pytest.approx(axial_h, rel=1e-4)


def test_axial_basis_reproduces_the_results_before_issue_10():
    pred = predict_life(load_case(CASES / "lx200.toml", OPERATING + AXIAL))
    assert pred.thickness_basis == "axial"
    assert pred.life_hours == pytest.approx(BEFORE_LIFE["life_hours"], rel=1e-9)
    # a geometric trip is located by bisection on the wear state since issue 13 (it was Brent's
    # method with a solve per trial): the same root to within the life tolerance, not bit for bit
    assert pred.criteria["edge_recession"].trip_hours == pytest.approx(BEFORE_LIFE["edge_recession"],
                                                                       abs=pred.tolerance_hours)
    for name, m in BEFORE_LIFE["margins"].items():
        assert pred.criteria[name].final_margin == pytest.approx(m, rel=1e-9)


def test_axial_basis_reproduces_the_stresses_before_issue_10(capsys):
    import json

    from cases.cli import main

    assert main(["stress", str(CASES / "lx200.toml"), "--json", "--set", AXIAL[0], "--set", AXIAL[1]]) == 0
    body = json.loads(capsys.readouterr().out)
    for key, v in BEFORE_STRESS.items():
        assert body[key] == pytest.approx(v, rel=1e-9), key


def test_helicoid_form_thickness_criterion_is_local():
    """Helicoid form 8 mm root, 4 mm edge: each radius may lose half of its own new thickness;
    the edge (thinnest and fastest) trips at 2 mm / hdot(r_a)."""
    case = load_case(CASES / "lx200.toml", OPERATING + ["flight.form=helicoid", "flight.edge_thickness_m=0.004"])
    pred = predict_life(case, choice=None)
    wc = adapters.wear_case(case)
    hdot = wear_model(wc, pred.radius_m).depth_rate(initial_state(wc, pred.radius_m))
    t0 = 0.008 + (0.004 - 0.008) * (pred.radius_m - 0.02) / 0.08
    assert pred.nominal_profile_m == pytest.approx(t0, rel=1e-12)
    with np.errstate(divide="ignore"):  # no sliding inside the critical radius: no wear there
        expect_h = float(np.min(0.5 * t0 / hdot)) / SECONDS_PER_HOUR
    assert pred.criteria["thickness"].trip_hours == pytest.approx(expect_h, rel=1e-4)
    assert "of new at every radius" in pred.criteria["thickness"].limit


def test_inspection_in_the_axial_basis_restarts_as_before():
    """The example inspection as it was before issue 10 (axial), read axially: 825.6 h remaining
    after 700 h, as then."""
    from test_inspection import read_inspection

    case = load_case(CASES / "lx200.toml", OPERATING + AXIAL)
    insp = read_inspection(Path(__file__).parent / "data" / "lx200_inspection_axial.csv", case)
    assert isinstance(insp, Inspection)
    pred = predict_life(case, inspection=insp)
    # the trip by bisection on the wear state since issue 13 (Brent before): within the tolerance
    assert pred.remaining_hours == pytest.approx(825.6140929220721, abs=pred.tolerance_hours)


def test_inspection_reads_the_gauge_normal_to_the_face(tmp_path):
    """The example file is the normal-basis state at 700 h plus gauge scatter: restarting from it
    gives the life from new within 0.5 %; a reading above the new sheet is refused naming the
    basis; a helicoid form is checked against its own thickness at each radius."""
    from cases.input.errors import CaseError
    from test_inspection import read_inspection

    case = load_case(CASES / "lx200.toml", OPERATING)  # the example file is the default model's state (scripts/make_example_inspection.py)
    header = (CASES / "lx200_inspection.csv").read_text().split("radius_m")[0]
    assert "normal to the carrying face" in header
    insp = read_inspection(CASES / "lx200_inspection.csv", case)
    new = predict_life(case)
    again = predict_life(case, inspection=insp)
    assert abs(again.life_hours / new.life_hours - 1) < 0.005
    bad = tmp_path / "thick.csv"
    bad.write_text("radius_m,thickness_m,operating_hours\n0.02,0.0085,10\n0.1,0.008,10\n")
    with pytest.raises(CaseError, match=r"row 1: thickness_m = 0.0085: allowed \[0, 0.00836\] \(the gauge reading "
                                        r"normal to the carrying face, flight.thickness_basis = 'normal'"):
        read_inspection(bad, case)
    form = load_case(CASES / "lx200.toml", OPERATING + ["flight.form=helicoid", "flight.edge_thickness_m=0.004"])
    edge = tmp_path / "edge.csv"
    edge.write_text("radius_m,thickness_m,operating_hours\n0.02,0.008,10\n0.1,0.0045,10\n")
    with pytest.raises(CaseError, match=r"row 2: thickness_m = 0.0045: allowed \[0, 0.00428\]"):
        read_inspection(edge, form)


def test_axial_outputs_say_axial(tmp_path):
    """summary, history.csv and the .vtu point data name the basis they report."""
    import csv
    import json

    import meshio

    from cases.report.life import write_history, write_pvd, write_summary

    pred = predict_life(load_case(CASES / "lx200.toml", OPERATING + AXIAL), keep_fields=True)
    write_history(pred, tmp_path / "history.csv")
    write_summary(pred, tmp_path / "summary.json")
    paths = write_pvd(pred, tmp_path)
    head = next(csv.reader((tmp_path / "history.csv").open()))
    assert "min_thickness_axial_m" in head and "min_thickness_normal_m" not in head
    body = json.loads((tmp_path / "summary.json").read_text())
    assert body["thickness_basis"] == "axial" and body["thickness"].startswith("axial thickness")
    assert body["criteria"]["thickness"]["limit"] == "thinnest point >= 4 mm (axial)"
    vtu = meshio.read(paths[0])
    assert {"thickness_axial_m", "wear_depth_axial_m"} <= set(vtu.point_data)
    np.testing.assert_allclose(vtu.point_data["thickness_axial_m"], 0.008)
