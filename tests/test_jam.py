"""The jam scene (``cases.scenes.jam_model``): geometry, the model choice per scene, criteria in the life
loop, the switch where the margins say, the CLI, and CalculiX on the jam deck.

Coarse jam meshes (``COARSE``) keep the tests cheap; the convergence of the patch on finer
levels is measured in ``bench/bench_jam.py`` (docs/fem.md, "The jam scene").
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import fem
from cases import load_case
from cases.cli import main
from cases.input.errors import CaseError
from cases.scenes.jam_model import JamChoice, JamModel, JamSetup, focus_nodes
from cases.life import predict_life
from cases.scenes.models import ModelChoice
from cases.scenes import choose_scene
from cases.scenes.jam import select_jam

LX200 = str(Path(__file__).resolve().parents[1] / "cases" / "lx200.toml")
COARSE = JamChoice(4, 1, 2)
COARSE_KEYS = ["jam.radial_elements=4", "jam.thickness_layers=1", "jam.patch_steps=2"]


def test_patch_geometry_and_torque():
    """Overhang d - (gap + recession); the lump passes once the edge has receded d - gap; the
    patch's circumferential force times its mean radius is the torque limit."""
    case = load_case(LX200, ["model.kinematics=paper"])  # 77.33 N m: the paper's kinematics (issue 14)
    js = JamSetup.from_case(case)
    assert js.torque_limit_nm == pytest.approx(2.0 * 77.3269, rel=1e-5)  # factor 2 x the operating torque
    p = js.patch(0.100)
    assert p.outer_radius_m == 0.100 and p.inner_radius_m == pytest.approx(0.100 - 0.011)
    assert p.half_angle_rad * p.centre_radius_m == pytest.approx(0.008)
    assert js.summary(0.100)["circumferential_force_n"] * p.centre_radius_m == pytest.approx(js.torque_limit_nm)
    assert js.patch(0.100 - 0.0109) is not None and js.patch(0.100 - 0.0111) is None  # passes the gap
    nodes = focus_nodes(p.half_angle_rad, 2)
    steps = np.diff(nodes) * 2 * math.pi
    assert nodes[0] == 0 and nodes[-1] == 1 and steps.min() == pytest.approx(p.half_angle_rad / 2, rel=1e-9)
    assert steps.max() <= 1.3 * math.radians(20.0) and np.allclose(steps, steps[::-1])  # symmetric


def test_jam_scene_never_runs_on_the_sector_automatic_choice():
    """Through the automatic choice: with the case's model a sector, with or without an accuracy
    target, the jam scene gets an open turn (the operating scene keeps the sector); a pinned
    sector is refused for the jam."""
    case = load_case(LX200, ["fem.model=sector", *COARSE_KEYS])
    assert choose_scene(case, "operating").name == "sector"
    jam = choose_scene(case, "jam")
    assert isinstance(jam, JamChoice) and jam == COARSE
    model = JamModel(case, choice=jam)
    s = model.evaluate(np.array([0.02, 0.1]), np.full(2, 0.008), keep_fields=True)
    fm, res = s.fields
    assert res.ends == "open" and fm.extent_rad == pytest.approx(2 * math.pi)
    with pytest.raises(CaseError, match="only for the operating scene"):
        choose_scene(case, "jam", ModelChoice(name="sector"))


@pytest.mark.slow
def test_jam_choice_with_an_accuracy_target_is_an_open_turn_ladder():
    case = load_case(LX200, ["accuracy.target=0.5"])
    ch, info = select_jam(case, ladder=(JamChoice(2, 1, 1), JamChoice(3, 1, 1)))
    assert isinstance(ch, JamChoice) and "open turn" in ch.label
    # the two-level estimates of the rung against its h/2: positive, finite; the choice is the first
    # rung meeting the target, or the last rung
    errs = info["errors"]
    assert all(0 < e < 10 for e in errs.values())
    assert max(errs.values()) <= 0.5 or ch == JamChoice(3, 1, 1)


def test_a_lump_that_barely_overhangs_the_receded_edge_is_still_carried():
    """Found by the life loop: at 10.55 mm recession the 16 mm lump overhangs the edge by 0.45 mm,
    narrower than the outermost element; the patch is spread over that element, torque unchanged."""
    case = load_case(LX200)
    model = JamModel(case, choice=COARSE)
    r = np.linspace(0.02, 0.10, 81)
    t = np.where(r < 0.0894, 0.008, 0.0)  # worn through beyond 89.4 mm
    s = model.evaluate(r, t, keep_fields=True)
    assert 0 < s.overhang_m < 0.001
    assert s.fields[1].applied_moment_nm[2] == pytest.approx(model.setup.torque_limit_nm, rel=1e-12)
    assert s.patch_stress_pa > 0


def test_stress_scene_jam_cli(capsys, tmp_path):
    deck = tmp_path / "jam.inp"
    assert main(["stress", LX200, "--scene", "jam", "--json", "--inp", str(deck), *sum((["--set", k] for k in
                                                                                     COARSE_KEYS), [])]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ends"] == "open" and out["scene"] == "jam"
    assert out["applied_moment_nm"][2] == pytest.approx(out["jam"]["torque_limit_nm"], rel=1e-12)
    allow = 235e6 / 1.5
    assert out["margins"]["jam_weld_stress"] == pytest.approx(1 - out["weld_stress_pa"] / allow)
    assert deck.exists()
    assert main(["stress", LX200, "--scene", "jam", "--model", "sector"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--model" in err[0]


@pytest.mark.slow
def test_jam_governs_or_not_with_the_switch_where_the_margins_say():
    """The jam stresses are linear in the torque limit and nothing else depends on it, so the
    run at T_ref (thickness governs) predicts the switch: the first jam criterion reaches 0 at
    the thickness trip t_th when T* = T_ref / (1 - m), m its smallest jam margin at t_th.
    Just above T* a jam criterion governs, before t_th; just below, thickness governs."""
    keys = ["jam.enabled=true", "life.horizon_factor=1.0", "life.max_thickness_step_fraction=0.25"]
    coarse = JamChoice(3, 1, 1)
    ref = predict_life(load_case(LX200, [*keys, "drive.torque_limit_nm=90"]), choices={"jam": coarse})
    assert ref.governing_criterion == "thickness"
    at_trip = next(s for s in ref.history if s.kind == "trip:thickness")
    m = min(at_trip.margins["jam_patch_stress"], at_trip.margins["jam_weld_stress"])
    assert 0.0 < m < 1.0  # the jam criteria are open at the thickness trip: the switch is above 90 N m
    t_star = 90.0 / (1.0 - m)
    above = predict_life(load_case(LX200, [*keys, f"drive.torque_limit_nm={1.03 * t_star}"]), choices={"jam": coarse})
    below = predict_life(load_case(LX200, [*keys, f"drive.torque_limit_nm={0.97 * t_star}"]), choices={"jam": coarse})
    assert above.governing_criterion in ("jam_patch_stress", "jam_weld_stress")
    assert above.life_hours < ref.life_hours
    assert above.scenes()["jam"]["first_trip_hours"] == pytest.approx(above.life_hours)
    assert below.governing_criterion == "thickness"
    assert below.life_hours == pytest.approx(ref.life_hours, rel=1e-9)  # the jam does not change the wear


@pytest.mark.slow
def test_life_outputs_per_scene(tmp_path):
    out = tmp_path / "out"
    assert main(["life", LX200, "-q", "--out", str(out), "--set", "jam.enabled=true", "--set", "life.horizon_factor=1.0",
                 "--set", "life.max_thickness_step_fraction=0.25", "--set", "jam.radial_elements=3",
                 "--set", "jam.patch_steps=1", "--set", "jam.thickness_layers=1"]) == 0
    body = json.loads((out / "summary.json").read_text())
    assert body["criteria"]["jam_weld_stress"]["scene"] == "jam"
    assert body["criteria"]["thickness"]["scene"] == "operating"
    assert set(body["scenes"]) == {"operating", "jam"}
    assert body["scenes"]["jam"]["torque_limit_nm"] == pytest.approx(body["drive"]["torque_limit_nm"])
    assert (out / "margins.png").exists() and (out / "margins_jam.png").exists()
    assert (out / "jam.pvd").exists() and any((out / "steps").glob("jam_*.vtu"))
    import meshio

    jam0 = meshio.read(out / "steps" / "jam_0000.vtu")
    assert "von_mises_pa" in jam0.point_data and jam0.points.shape[0] > 0


def test_calculix_re_solves_the_jam_deck(tmp_path):
    """The jam deck (one open turn, the patch's consistent nodal forces) solved by ccx: every
    vertex displacement within ccx's print precision (1e-6 of the largest) of fem.solve."""
    from fem.inp import write_inp
    from test_fem_calculix import TOL, ccx_displacements, ccx_executable, run_ccx

    ccx_executable()
    case = load_case(LX200)
    model = JamModel(case, choice=JamChoice(3, 1, 1))
    s = model.evaluate(np.array([0.02, 0.1]), np.full(2, 0.008), keep_fields=True)
    fm, res = s.fields
    deck = tmp_path / "jam.inp"
    loads = fem.Loads(patch=s.patch)
    info = write_inp(deck, fm, model.material, loads, element="HexS2", ends="open", print_displacements=True)
    u = ccx_displacements(run_ccx(deck), info["nodes"])
    scale = float(np.abs(res.displacement_m).max())
    assert scale > 1e-5
    assert np.abs(u[:fm.mesh.nvertices] - res.displacement_m).max() <= TOL * scale
