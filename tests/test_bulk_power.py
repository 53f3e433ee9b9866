"""Issue 22, item 2: torque, power and mass flow of the balanced bulk, and the standard's estimate beside them."""

import math

import numpy as np
import pytest

import wear
from cases.input import adapters
from cases import load_case
from cases.commands.wear import summary
from wear.bulk_balance import balanced_bulk
from wear.drive import operating_torque
from wear.equilibrium import equilibrium
from wear.mass_flow import mass_flow_kg_per_s
from wear.quadrature import radial_nodes
from wear.traction import carrying_face_traction

BALANCED = ["--set", "model.pressure=balance"]


def _parts(*overrides):
    c = load_case("cases/lx200.toml", [s for s in overrides])
    return c, adapters.flight_geometry(c), adapters.bulk(c), adapters.kinematics(c)


@pytest.mark.parametrize("speed_rpm, fill, pitch_m", [(120, 0.8, 0.15), (280, 0.8, 0.15), (280, 0.3, 0.22),
                                                       (420, 0.9, 0.12)])
@pytest.mark.parametrize("kinematics", ["gabler", "granular"])
def test_power_is_lift_plus_casing_and_flight_dissipation(kinematics, speed_rpm, fill, pitch_m):
    # energy conservation of the steady bulk: T omega = m_dot g L + (L/H) (mu_g N |v_casing| + int tau u dA)
    c, f, b, kin = _parts(f"model.kinematics={kinematics}", "model.pressure=balance",
                          f"operation.speed_rpm={speed_rpm}", f"operation.fill={fill}", f"flight.pitch_m={pitch_m}")
    kin = wear.Kinematics(**{**kin.__dict__, "fluctuation": "none"})  # mean friction x mean slip is the dissipation
    op, length = adapters.operating_point(c), c["flight.length_m"]
    w = op.omega_rad_per_s
    state = balanced_bulk(f, b, op, kin)
    assert state.lifting
    power = operating_torque(f, b, op, length, kin).power_kw * 1e3
    lift = mass_flow_kg_per_s(f, b, op, kin) * wear.G * length
    e = equilibrium(f, b, op, kin)
    om, cc, ra = state.omega_rad_per_s, f.lead_per_rad_m, f.outer_radius_m
    casing = b.shell_friction * e.casing_normal_n * math.hypot(om * ra, (w - om) * cc)
    x, wq = radial_nodes(f.inner_radius_m, ra, wear.clip_radii(f, fill, state.surface_omega_rad_per_s), panels=16)
    t = carrying_face_traction(x, f, b, op, kin)
    slip = (w - om) * np.sqrt(x * x + cc * cc)  # (omega - Omega) r / cos(alpha) along the helix, Eq. 6 corrected
    flight = 2.0 * math.pi * float(np.sum(wq * t.shear_pa * slip * np.sqrt(x * x + cc * cc)))  # dA = sqrt(r^2+c^2)
    turns = length / f.pitch_m
    assert power == pytest.approx(lift + turns * (casing + flight), rel=1e-6)
    # and the mass flow is the ring's plug lift, rho phi A (omega - Omega) c (volumetric efficiency 1 - Omega/omega)
    area = math.pi * (ra ** 2 - f.inner_radius_m ** 2)
    assert mass_flow_kg_per_s(f, b, op, kin) == pytest.approx(b.density_kg_per_m3 * fill * area * (w - om) * cc,
                                                              rel=1e-9)


def test_wear_json_reports_the_standard_beside_the_model():
    c = load_case("cases/lx200.toml", ["model.pressure=balance"])
    d = summary(c)["drive"]
    length, lam = c["flight.length_m"], c["drive.progress_resistance"]
    # DIN 15262 / CEMA, P[kW] = Q[t/h] (lambda L + H) / 367, for the model's own mass flow
    assert d["din15262_power_kw"] == pytest.approx(d["mass_flow_t_per_h"] * (lam * length + length) / 367, rel=1e-4)
    assert d["power_ratio_to_din15262"] == pytest.approx(d["power_kw"] / d["din15262_power_kw"], rel=1e-12)
    assert d["din15262_power_kw"] * (d["equivalent_progress_resistance"] + 1) / (lam + 1) == pytest.approx(
        d["power_kw"], rel=1e-12)
    assert "efficiency" in d["din15262_includes"] and "bearings" in d["model_includes"]
    assert abs(d["bulk_balance"]["axial_residual"]) < 1e-9 and abs(d["bulk_balance"]["moment_residual"]) < 1e-9
    # the Eq. 9 default says how far it is from balance: 0.88 support (issue 22)
    d9 = summary(load_case("cases/lx200.toml", ["model.pressure=eq9"]))["drive"]
    assert round(d9["bulk_balance"]["support_ratio"], 2) == 0.88 and d9["bulk_balance"]["pressure_model"] == "eq9"


def test_life_summary_carries_the_standard_and_the_balance(capsys, tmp_path):
    import json

    from cases.cli import main

    assert main(["life", "cases/lx200.toml", "--json", "--out", str(tmp_path / "out")]) == 0
    printed = json.loads(capsys.readouterr().out)["drive"]
    written = json.loads((tmp_path / "out" / "summary.json").read_text())["drive"]
    for d in (printed, written):
        assert d["power_ratio_to_din15262"] == pytest.approx(d["power_kw"] / d["din15262_power_kw"], rel=1e-12)
        assert d["din15262_progress_resistance"] == 6.0 and "CE Schneckenfluegel" in d[
            "din15262_progress_resistance_source"]
        assert abs(d["bulk_balance"]["axial_residual"]) < 1e-9 and abs(d["bulk_balance"]["moment_residual"]) < 1e-9
