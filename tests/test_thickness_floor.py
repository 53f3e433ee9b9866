"""``mesh.thickness_floor_m`` acts in ``life`` and ``stress`` as in ``mesh``, or is refused in all three
with the reason (issue 26, item 3).

Before: the structural models of ``life`` and ``stress`` cut the worn edge at a fixed 5 % of the new
sheet whatever the key said (identical results for any value), ``flightlife mesh`` refused a floor
above the sheet, and ``fem.solvers``' ill-conditioning message told users to raise the key.
"""

from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters, loader
from cases.cli import main
from cases.input.errors import CaseError
from cases.scenes.jam_model import JamModel
from cases.scenes.models import ModelChoice, load_cases, make_model

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
T0 = 0.008  # cases/lx200.toml flight.thickness_m
RI, RA = 0.020, 0.100  # its flight.inner_radius_m, flight.outer_radius_m


def _case(*sets):
    return loader.load_case(LX200, list(sets))


def _wedge(ri, ra, n=81):
    """A flight worn linearly from T0 at the shaft to nothing at the outer radius."""
    r = np.linspace(ri, ra, n)
    return r, T0 * (ra - r) / (ra - ri)


def _edge(ri, ra, floor_m):
    """Closed form: the wedge crosses the floor at r_e = r_a - (r_a - r_i) floor / T0."""
    return ra - (ra - ri) * floor_m / T0


def test_the_case_geometry_is_the_one_the_closed_forms_use():
    c = _case()
    assert (c["flight.inner_radius_m"], c["flight.outer_radius_m"], c["flight.thickness_m"]) == (RI, RA, T0)


def test_default_floor_is_five_percent_of_the_thinnest_new_thickness():
    assert adapters.thickness_floor_m(_case()) == pytest.approx(0.05 * T0, rel=1e-12)
    c = _case("flight.form=helicoid", "flight.edge_thickness_m=0.006")
    assert adapters.thickness_floor_m(c) == pytest.approx(0.05 * 0.006, rel=1e-12)  # the edge is the thinnest
    assert adapters.thickness_floor_m(_case("mesh.thickness_floor_m=0.002")) == 0.002


@pytest.mark.parametrize("floor_m", [0.002, 0.004])
def test_the_floor_cuts_the_operating_models_worn_edge_where_the_closed_form_says(floor_m):
    c = _case(f"mesh.thickness_floor_m={floor_m}", "mesh.radial_elements=40", "mesh.radial_grading=1.0")
    model = make_model(c, load_cases(c), ModelChoice.from_case(c))
    assert model.floor_m == floor_m
    r, t = _wedge(RI, RA)
    model.prepare(r, t)
    assert model.flight_mesh.effective_outer_radius_m == pytest.approx(_edge(RI, RA, floor_m), rel=1e-9)


def test_the_floor_cuts_the_jam_models_worn_edge_as_the_operating_models():
    floor_m = 0.003
    c = _case("jam.enabled=true", f"mesh.thickness_floor_m={floor_m}")
    model = JamModel(c)
    assert model.floor_m == floor_m
    r, t = _wedge(RI, RA)
    model.prepare(r, t)
    assert model.flight_mesh.effective_outer_radius_m == pytest.approx(_edge(RI, RA, floor_m), rel=1e-9)


def test_mesh_command_and_models_use_one_floor():
    for sets in ((), ("mesh.thickness_floor_m=0.001",)):
        c = _case(*sets)
        model = make_model(c, load_cases(c), ModelChoice.from_case(c))
        assert adapters.mesh_options_from_case(c)["thickness_floor_m"] == model.floor_m


@pytest.mark.parametrize("floor_m", [0.008, 0.01, 0.05])
def test_a_floor_at_or_above_the_new_sheet_is_refused_by_every_command(tmp_path, capsys, floor_m):
    with pytest.raises(CaseError, match=rf"^mesh\.thickness_floor_m = {floor_m}: allowed \(0, 0\.008\)"):
        adapters.thickness_floor_m(_case(f"mesh.thickness_floor_m={floor_m}"))
    sets = ["--set", f"mesh.thickness_floor_m={floor_m}"]
    for argv in (["mesh", str(LX200), "--out", str(tmp_path / "m.vtu")], ["stress", str(LX200)],
                 ["stress", str(LX200), "--scene", "jam"], ["life", str(LX200), "--no-output"],
                 ["stress", str(LX200), "--model", "plate"]):
        rc = main([*argv, *sets])
        cap = capsys.readouterr()
        assert rc == 2 and cap.out == "" and cap.err.count("\n") == 1, argv
        assert "mesh.thickness_floor_m" in cap.err and "cuts the new flight's edge off" in cap.err, argv
    assert not (tmp_path / "m.vtu").exists()


def test_a_helicoid_floor_between_edge_and_root_is_refused_naming_the_edge():
    c = _case("flight.form=helicoid", "flight.edge_thickness_m=0.006", "mesh.thickness_floor_m=0.007")
    with pytest.raises(CaseError, match=r"flight\.edge_thickness_m = 0\.006 m"):
        adapters.thickness_floor_m(c)
