"""``flightlife stress``: JSON keys, models, refusals, exports."""

from __future__ import annotations

import json

import meshio
import pytest

from cases.cli import main

CASE = "cases/lx200.toml"


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_sector_json_has_the_required_keys(capsys):
    out = _json(capsys, ["stress", CASE, "--json"])
    for k in ("tip_deflection_m", "weld_stress_pa", "max_von_mises_pa", "dofs", "solver", "seconds"):
        assert k in out
    assert set(out["seconds"]) >= {"mesh", "assembly", "solve", "recovery"}
    assert out["model"] == "sector" and out["element"] == "HexS2"
    assert 0 < out["tip_deflection_m"] < 1e-3 and out["weld_stress_pa"] > 0
    # the corner peak is reported, separately from the failure stress
    assert out["weld_corner_peak_pa"] != out["weld_stress_pa"]


def test_uniform_pressure_and_load_factor_scale_linearly(capsys):
    a = _json(capsys, ["stress", CASE, "--json", "--set", "loads.uniform_pressure_pa=5000",
                       "--set", "loads.centrifugal=false", "--set", "loads.gravity=false"])
    b = _json(capsys, ["stress", CASE, "--json", "--set", "loads.uniform_pressure_pa=5000",
                       "--set", "loads.centrifugal=false", "--set", "loads.gravity=false",
                       "--set", "loads.load_factor=2.0"])
    assert b["weld_stress_pa"] == pytest.approx(2 * a["weld_stress_pa"], rel=1e-9)


def test_flat_plate_model_matches_flat_sector(capsys):
    """pitch 0, uniform pressure: the plate model (shear-corrected) and the FE sector of the
    closed annulus agree within 1 % (the LX-200 flight: width / thickness = 10)."""
    common = ["--set", "flight.pitch_m=0.0", "--set", "loads.uniform_pressure_pa=5000",
              "--set", "loads.centrifugal=false", "--set", "loads.gravity=false", "--json"]
    plate = _json(capsys, ["stress", CASE, "--model", "plate", *common])
    fe = _json(capsys, ["stress", CASE, "--model", "sector", "--set", "mesh.radial_elements=16", *common])
    assert plate["warnings"] == []
    assert fe["tip_deflection_m"] == pytest.approx(plate["tip_deflection_m"], rel=0.01)
    assert fe["weld_stress_pa"] == pytest.approx(plate["weld_stress_pa"], rel=0.01)


def test_plate_warns_on_a_helicoid(capsys):
    assert main(["stress", CASE, "--model", "plate", "--json"]) == 0
    cap = capsys.readouterr()
    assert "pitch" in json.loads(cap.out)["warnings"][0]
    assert cap.err.startswith("flightlife: warning: plate model ignores the pitch")


def test_linear_tets_refused_exit_2(capsys):
    assert main(["stress", CASE, "--element", "TetP1"]) == 2
    err = capsys.readouterr().err
    assert "TetP1" in err and "lock" in err and len(err.strip().splitlines()) == 1


def test_bad_model_exit_2(capsys):
    assert main(["stress", CASE, "--model", "turns:0"]) == 2
    assert "--model" in capsys.readouterr().err


def test_flat_without_pressure_is_a_user_error(capsys):
    assert main(["stress", CASE, "--set", "flight.pitch_m=0.0"]) == 2
    assert "loads.uniform_pressure_pa" in capsys.readouterr().err


def test_exports(tmp_path, capsys):
    vtu, inp = tmp_path / "s.vtu", tmp_path / "s.inp"
    out = _json(capsys, ["stress", CASE, "--json", "--out", str(vtu), "--inp", str(inp)])
    m = meshio.read(vtu)
    assert "von_mises_pa" in m.point_data and m.point_data["displacement_m"].shape[1] == 3
    back = meshio.read(inp)
    assert back.points.shape[0] == out["inp"]["nodes"]


def test_sector_equals_turn_under_the_wear_traction(capsys):
    """LX-200 rated point (wear traction + centrifugal + gravity): the helical sector and the
    translation-periodic turn (9 degrees per element) agree within 0.5 %."""
    sec = _json(capsys, ["stress", CASE, "--json", "--model", "sector"])
    turn = _json(capsys, ["stress", CASE, "--json", "--model", "turn",
                          "--set", "mesh.circumferential_elements=40"])
    assert turn["model"] == "turn" and turn["ends"] == "translation"
    assert sec["tip_deflection_m"] == pytest.approx(turn["tip_deflection_m"], rel=0.005)
    assert sec["weld_stress_pa"] == pytest.approx(turn["weld_stress_pa"], rel=0.005)
    assert turn["dofs"] > 30 * sec["dofs"]


def test_open_turns_model(capsys):
    out = _json(capsys, ["stress", CASE, "--json", "--model", "turns:2",
                         "--set", "mesh.circumferential_elements=48", "--set", "mesh.radial_elements=6"])
    assert out["model"] == "turns:2" and out["ends"] == "open"
    assert len(out["weld_station_stress_pa"]) > 1
    assert out["weld_stress_pa"] == pytest.approx(max(out["weld_station_stress_pa"]))
