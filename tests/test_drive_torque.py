"""Operating torque and drive power (``wear.drive``, ``cases.scenes.drive``) against the FE load.

The operating torque per turn, T_turn = 2 pi int (p c r + tau r^2) dr from the wear
model's traction, must be the moment about the axis of the finite-element load vector of
that very traction (the load the structure carries), and the moment of the clamp's
reaction. The FE face is made of straight-sided cells, so its moment carries a chord
error c theta_e^2 in the element angle theta_e (observed order 2.000 here); the
Richardson value of the 2- and 1-degree sectors, (4 M_1 - M_2) / 3, removes it. The
radial nodes include the traction's kinks (``wear.drive.traction_break_radii``), so the
face quadrature is not spoiled by them. Measured: the extrapolated load moment and
reaction moment within 1.1e-8 / 3.5e-8 / 5.4e-8 of the operating torque at the three
operating points below (acceptance: 1e-6); on each mesh the reaction moment equals the
load moment within 7e-10 (equilibrium).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import fem
from cases import load_case
from cases.input.adapters import traction_function, wear_case
from cases.cli import main
from wear.drive import operating_torque, torque_per_turn_nm, traction_break_radii
from test_fem_support import sector

LX200 = str(Path(__file__).resolve().parents[1] / "cases" / "lx200.toml")
POINTS = {
    "rated": [],
    "200 rpm, fill 0.4": ["operation.speed_rpm=200", "operation.fill=0.4"],
    "ring model": ["model.kinematics=gabler"],  # ring, bulk surface, Janssen, no fluctuations
}


def _moments(case, extent_deg):
    wc = wear_case(case)
    f = wc.flight
    edges = [f.inner_radius_m, *traction_break_radii(f, wc.bulk, wc.rated, wc.kinematics), f.outer_radius_m]
    radii = np.unique(np.concatenate([np.linspace(a, b, 5) for a, b in zip(edges[:-1], edges[1:])]))
    sm = sector(pitch=f.pitch_m, t=case["flight.thickness_m"], extent_deg=extent_deg, nc=1, nl=2, radii=radii)
    res = fem.solve(sm, fem.Material(), fem.Loads(traction=traction_function(case)), ends="helical")
    per_turn = 2 * math.pi / sm.extent_rad  # right-handed: the moment against the rotation is +z
    return res.applied_moment_nm[2] * per_turn, -res.reaction_moment_nm[2] * per_turn


@pytest.mark.parametrize("name", list(POINTS))
def test_operating_torque_is_the_moment_of_the_fe_load_and_of_the_clamp_reaction(name):
    case = load_case(LX200, POINTS[name])
    wc = wear_case(case)
    t_turn = sum(torque_per_turn_nm(wc.flight, wc.bulk, wc.rated, wc.kinematics))
    (load2, reac2), (load1, reac1) = _moments(case, 2.0), _moments(case, 1.0)
    assert abs(reac1 / load1 - 1) < 1e-8 and abs(reac2 / load2 - 1) < 1e-8  # equilibrium
    order = math.log2((load2 - t_turn) / (load1 - t_turn))
    assert order == pytest.approx(2.0, abs=0.01)  # the chord error, nothing else
    assert (4 * load1 - load2) / 3 == pytest.approx(t_turn, rel=1e-6)
    assert (4 * reac1 - reac2) / 3 == pytest.approx(t_turn, rel=1e-6)


def test_torque_over_the_screw_length_and_power():
    """T = (L / H) T_turn and P = T omega; the pressure part is the lifting, the rest friction."""
    wc = wear_case(load_case(LX200))
    d = operating_torque(wc.flight, wc.bulk, wc.rated, 3.0, wc.kinematics)
    assert d.turns == pytest.approx(3.0 / 0.15, rel=1e-15)
    assert d.torque_nm == pytest.approx(20 * d.torque_per_turn_nm, rel=1e-15)
    assert d.power_kw == pytest.approx(d.torque_nm * 280 * math.pi / 30 / 1e3, rel=1e-15)
    assert d.pressure_torque_per_turn_nm + d.friction_torque_per_turn_nm == pytest.approx(d.torque_per_turn_nm)
    assert 0 < d.pressure_torque_per_turn_nm < d.torque_per_turn_nm


def test_friction_torque_is_mu_times_the_pressure_torque_shape_where_everything_slides():
    """Uniform check of the radial integral: with tau = mu_p p wherever the bulk slides, the
    friction part is mu_p int p r^2 against the pressure part's int p c r: the ratio is
    bounded by mu_p r_a / c and mu_p r_i / c (mean-value theorem), here 1.01 ... 5.06."""
    wc = wear_case(load_case(LX200, ["operation.speed_rpm=900"]))  # above 583 rpm: the whole face slides
    tp, tf = torque_per_turn_nm(wc.flight, wc.bulk, wc.rated, wc.kinematics)
    mu, c = wc.bulk.flight_friction, wc.flight.lead_per_rad_m
    assert mu * 0.02 / c < tf / tp < mu * 0.10 / c


def test_wear_and_life_report_the_drive(capsys):
    import json

    assert main(["wear", LX200, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["drive"]
    wc = wear_case(load_case(LX200))
    ref = operating_torque(wc.flight, wc.bulk, wc.rated, 3.0, wc.kinematics)
    assert d["operating_torque_nm"] == pytest.approx(ref.torque_nm, rel=1e-14)
    assert d["power_kw"] == pytest.approx(ref.power_kw, rel=1e-14)
    assert d["torque_limit_nm"] == pytest.approx(2.0 * ref.torque_nm, rel=1e-14)  # default factor 2
    assert main(["wear", LX200, "--set", "model.kinematics=paper"]) == 0  # the paper's kinematics
    assert "operating torque 77.33 N m" in capsys.readouterr().out


@pytest.mark.parametrize("override, field", [
    ("drive.torque_limit_nm=50", "drive.torque_limit_nm = 50.0"),     # below the 77 N m operating torque
    ("jam.lump_size_m=0.004", "jam.lump_size_m = 0.004"),             # passes the 5 mm gap
    ("jam.lump_size_m=0.2", "jam.lump_size_m = 0.2"),                 # larger than the 150 mm pitch
])
@pytest.mark.parametrize("command", ["wear", "life"])
def test_bad_drive_or_jam_input_is_one_line_exit_2(capsys, tmp_path, override, field, command):
    extra = ["--out", str(tmp_path / "out")] if command == "life" else []
    assert main([command, LX200, "--set", override, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0]
    assert not (tmp_path / "out").exists()
