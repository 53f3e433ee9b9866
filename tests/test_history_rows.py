"""history.csv and the ParaView series of a life run with outputs (issue 24 item 4): the solves the life
needs, no more; a row holds a scene's values only where that scene was solved (or is exact), each equal
to a fresh solve of the row's wear state; the wear state and the geometric margins at every row."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from cases import scenes
from cases.input.loader import load_case
from cases.life import predict_life, scene_choices
from cases.report.history import write_history
from cases.scenes.jam_model import JamStructure

LX200 = Path(__file__).resolve().parents[1] / "cases" / "lx200.toml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    # every trip located (the run goes on past the life, issue 24): solved rows on both sides of it
    case = load_case(LX200, ["jam.enabled=false", "life.locate_all_trips=true"])
    pred = predict_life(case, keep_fields=True)
    path = tmp_path_factory.mktemp("history") / "history.csv"
    write_history(pred, path)
    return case, pred, list(csv.DictReader(path.open()))


def test_outputs_solve_what_the_life_solves(run):
    case, pred, _ = run
    alone = predict_life(case)  # no fields kept: the run the README quotes
    assert pred.solves == alone.solves and pred.scene_solves == alone.scene_solves == {"operating": 5}
    assert [s.hours for s in pred.history] == [s.hours for s in alone.history]
    assert pred.life_hours == alone.life_hours


def test_solved_rows_hold_a_fresh_solve_and_the_others_nothing(run):
    case, pred, rows = run
    model = scenes.get("operating").build(case, scene_choices(case)["operating"])
    solved = [i for i, r in enumerate(rows) if r["solved_operating"] == "1"]
    unsolved = [i for i, r in enumerate(rows) if r["solved_operating"] == "0"]
    assert solved[0] == 0 and solved[-1] == len(rows) - 1 and len(solved) + len(unsolved) == len(rows)
    for i in (solved[1], solved[-1]):  # the values of a solve of that row's own wear state
        fresh = model.solve(pred.radius_m, pred.history[i].thickness_m)
        assert float(rows[i]["weld_stress_pa"]) == pytest.approx(fresh.weld_stress_pa, rel=1e-7)
        assert float(rows[i]["tip_deflection_m"]) == pytest.approx(fresh.tip_deflection_m, rel=1e-7)
    j = unsolved[len(unsolved) // 2]
    assert all(rows[j][c] == "" for c in ("weld_stress_pa", "tip_deflection_m", "max_von_mises_pa",
                                           "margin_weld_stress", "margin_peak_stress", "margin_tip_deflection"))
    # what a row would say if it carried the latest solve forward: wrong by more than 1 %
    fresh = model.solve(pred.radius_m, pred.history[j].thickness_m)
    latest = max(i for i in solved if i < j)
    assert abs(float(rows[latest]["weld_stress_pa"]) / fresh.weld_stress_pa - 1.0) > 0.01


def test_every_row_has_its_wear_state_and_geometric_margins(run):
    """The thickness margin of a sectional flight from the row's thinnest point alone:
    1 - (t0 - t_min) / (t0 - f t0), t0 = 8 mm, f = 0.5."""
    case, _, rows = run
    t0, f = case["flight.thickness_m"], case["failure.min_thickness_fraction"]
    t_min = np.array([float(r["min_thickness_normal_m"]) for r in rows])
    m = np.array([float(r["margin_thickness"]) for r in rows])
    np.testing.assert_allclose(m, 1.0 - (t0 - t_min) / (t0 - f * t0), atol=1e-12)
    assert all(r["margin_edge_recession"] != "" and r["effective_outer_radius_m"] != "" for r in rows)


def test_an_exact_value_needs_no_solve_and_is_written():
    jam = scenes.get("jam")
    assert jam.is_exact(JamStructure(0.0, 0.0, 0.0, 0.001, 0))  # the lump passes the gap: every demand 0
    assert not jam.is_exact(JamStructure(1.0, 1.0, 1e-6, 0.001, 1, patch=object()))  # type: ignore[arg-type]
    assert not scenes.get("operating").is_exact(object())


@pytest.mark.slow
def test_the_jam_scene_rows_files_and_its_view_at_failure(tmp_path):
    """With the jam scene on (it governs the default case, jam_patch_stress): its columns on its own solved
    rows, zeros where the lump passes the gap (exact, no solve), a .vtu per solved row, and flight_3d.png
    drawn from the jam's own solve at the governing trip."""
    from cases.report.life import failure_view
    from cases.report.paraview import write_pvd

    # every trip located (the run goes on past the life, issue 24): the rows where the lump passes the gap
    case = load_case(LX200, ["jam.enabled=true", "life.locate_all_trips=true"])
    pred = predict_life(case, keep_fields=True)
    assert pred.governing_criterion == "jam_patch_stress"
    write_history(pred, tmp_path / "history.csv")
    rows = list(csv.DictReader((tmp_path / "history.csv").open()))
    jam_rows = [i for i, r in enumerate(rows) if r["solved_jam"] == "1"]
    passing = [i for i in jam_rows if not pred.history[i].solved_in("jam")]  # exact: the lump passes the gap
    assert passing and all(float(rows[i]["jam_patch_stress_pa"]) == 0.0 for i in passing)
    assert all(rows[i]["jam_patch_stress_pa"] == "" for i, r in enumerate(rows) if r["solved_jam"] == "0")
    written = write_pvd(pred, tmp_path, scene="jam")
    assert sorted(written) == [i for i in jam_rows if i not in passing]
    i, scene, view = failure_view(pred)
    assert scene == "jam" and i == pred.failure_index() and pred.history[i].kind == "trip:jam_patch_stress"
    assert float(rows[i]["margin_jam_patch_stress"]) == pytest.approx(0.0, abs=1e-6)
    assert view.point_data["von_mises_pa"].max() > 0.5 * pred.history[i].result("jam").patch_stress_pa
