"""A margin is a number or an error (issue 26): weld stations that cannot be empty, and a
criterion whose margin reaches zero at any evaluated hour trips at or before that hour.

Before the fix the jam turn's weld stations were equal angular bins one root thickness long:
on a 1 mm sheet 50 of its 81 bins held no shaft element, their mid-plane was NaN, ``argmax``
picked one, and the life loop reported a NaN criterion as never tripping.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fem.analysis as fa
from cases import load_case
from cases.input.adapters import nominal_thickness
from cases.cli import main
from cases.scenes.jam_model import JamChoice, JamModel
from cases.life import predict_life
from cases.life.results import Limits, MarginError, jam_margins, margins
from cases.scenes.models import load_cases, make_model
from cases.scenes.selection import choose

LX200 = str(Path(__file__).resolve().parents[1] / "cases" / "lx200.toml")
COARSE_KEYS = ["jam.radial_elements=4", "jam.thickness_layers=1", "jam.patch_steps=2"]


def _worn(case, r):
    """A flight worn towards the edge: the new profile times 1 - 0.7 (r - r_i) / (r_a - r_i)."""
    ri, ra = case["flight.inner_radius_m"], case["flight.outer_radius_m"]
    return nominal_thickness(case, r) * (1.0 - 0.7 * (r - ri) / (ra - ri))


def test_thin_sheet_weld_stations_hold_the_whole_shaft_face():
    """The jam turn at 1 mm (the issue's probe): every station's stress finite, and the stations
    partition the shaft face, whose area is 2 pi r_i times the root's axial thickness (closed form,
    less the chords' deficit)."""
    case = load_case(LX200, ["flight.thickness_m=0.001", "jam.enabled=true"])
    model = JamModel(case)
    r = np.array([case["flight.inner_radius_m"], case["flight.outer_radius_m"]])
    js = model.evaluate(r, nominal_thickness(case, r), keep_fields=True)
    fm, res = js.fields
    assert np.isfinite(res.weld.station_stress_pa).all() and res.weld.station_stress_pa.size > 1
    assert js.weld_stress_pa == pytest.approx(res.weld.station_stress_pa.max())
    topo = fa.topology(fm, "HexS2", "open")
    g = fm.geometry
    ri, lead = g.inner_radius_m, g.lead_per_rad_m
    cos_a = ri / math.hypot(ri, lead)                       # the helix angle at the shaft
    t_axial = 0.001 / cos_a                                 # the 1 mm sheet, axially at the root
    station, area, centres = fa.weld_stations(fm, topo, t_axial)
    assert area.size == centres.size == station.max() + 1 and (area > 0).all()
    # the shaft face is chorded: a column of angle d has area 2 r_i sin(d / 2) t <= r_i d t, at least
    # (1 - d^2 / 24) of the arc; the jam turn's columns are at most 1.3 x 20 deg (tests/test_jam.py)
    d_max = 1.3 * math.radians(20.0)
    assert (1 - d_max**2 / 24) * 2 * math.pi * ri * t_axial <= area.sum() <= 2 * math.pi * ri * t_axial


@settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(thickness_mm=st.floats(1.0, 10.0), pitch_m=st.sampled_from([0.10, 0.15, 0.24, 0.40]),
       hardfacing=st.booleans(), radial=st.integers(2, 10), layers=st.integers(1, 3),
       steps=st.integers(1, 4))
@pytest.mark.slow
def test_every_stress_and_margin_of_both_scenes_is_finite(thickness_mm, pitch_m, hardfacing, radial, layers, steps):
    """Property: over sheet thickness 1-10 mm, pitch, hardfacing and the jam mesh keys, new and worn,
    the operating and jam demands and all seven margins are finite numbers."""
    case = load_case(LX200, [f"flight.thickness_m={thickness_mm / 1e3}", f"flight.pitch_m={pitch_m}",
                             f"hardfacing.enabled={'true' if hardfacing else 'false'}", "jam.enabled=true",
                             f"hardfacing.thickness_m={min(0.003, 0.4 * thickness_mm / 1e3)}",
                             f"jam.radial_elements={radial}", f"jam.thickness_layers={layers}",
                             f"jam.patch_steps={steps}"])
    limits = Limits.from_case(case)
    op = make_model(case, load_cases(case), choose(case)[0])
    jam = JamModel(case, choice=JamChoice(radial, layers, steps))
    r = np.linspace(case["flight.inner_radius_m"], case["flight.outer_radius_m"], 9)
    for t in (nominal_thickness(case, r), _worn(case, r)):
        s = op.evaluate(r, t)
        js = jam.evaluate(r, t)
        m = margins(limits, limits.thickness_used(nominal_thickness(case, r), t), case["flight.outer_radius_m"],
                    case["flight.outer_radius_m"], s.tip_deflection_m, s.weld_stress_pa, s.peak_away_from_weld_pa)
        m.update(jam_margins(limits, js.patch_stress_pa, js.weld_stress_pa))
        values = [s.weld_stress_pa, s.tip_deflection_m, js.patch_stress_pa, js.weld_stress_pa, *m.values()]
        assert np.isfinite(values).all(), (thickness_mm, pitch_m, hardfacing, radial, layers, steps, m)
        assert s.weld_stress_pa > 0 and (js.patch is None or js.weld_stress_pa > 0)


@pytest.mark.slow
@pytest.mark.parametrize("keys", [
    ["flight.thickness_m=0.004"],                       # the probe: the jam criteria fail when new
    ["flight.thickness_m=0.006", "flight.pitch_m=0.1"],  # the NaN at pitch 0.10 m
    ["model.kinematics=paper"],                         # the jam governs (README: 1,277 h)
], ids=["4mm", "6mm-pitch0.1", "paper"])
def test_a_margin_at_or_below_zero_has_tripped_by_then(keys):
    """For every criterion of both scenes: a margin <= 0 at any evaluated hour of the history means a
    trip at or before that hour (a NaN margin used to read as "not reached")."""
    case = load_case(LX200, ["jam.enabled=true", *COARSE_KEYS, *keys])
    pred = predict_life(case)
    assert set(pred.criteria) >= {"jam_weld_stress", "jam_patch_stress", "weld_stress", "thickness"}
    checked = 0
    for snap in pred.history:
        for name, m in snap.margins.items():
            assert math.isfinite(m), (name, snap.hours)
            if m <= 0.0:
                trip = pred.criteria[name].trip_hours
                assert trip is not None and trip <= snap.hours + pred.tolerance_hours, (name, snap.hours, trip)
                checked += 1
    assert checked > 0


def test_a_nan_margin_stops_the_run_naming_criterion_scene_and_hour(monkeypatch, capsys):
    """A model that returns NaN (here a jam solve made to) stops the life with one line, exit 1."""
    real = JamModel.evaluate

    def nan_weld(self, radius_m, thickness_m, keep_fields=False):
        return dataclasses.replace(real(self, radius_m, thickness_m, keep_fields), weld_stress_pa=math.nan)

    monkeypatch.setattr(JamModel, "evaluate", nan_weld)
    case = load_case(LX200, ["jam.enabled=true", *COARSE_KEYS])
    with pytest.raises(MarginError, match=r"jam_weld_stress \(scene jam\) at 0 h"):
        predict_life(case)
    assert main(["life", LX200, "--set", "jam.enabled=true", *sum((["--set", k] for k in COARSE_KEYS), []),
                 "--no-output"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("flightlife: internal error: criterion jam_weld_stress")


def test_stress_jam_on_a_1mm_sheet_is_finite_and_flagged_above_yield(capsys):
    """``flightlife stress --scene jam`` on the issue's 1 mm sheet: finite stresses and margins, the
    margins 1 - stress / (yield / safety factor) from the printed stresses, and each stress above
    yield named on stderr as a linear-elastic overstatement."""
    import json

    assert main(["stress", LX200, "--scene", "jam", "--set", "flight.thickness_m=0.001", "--json"]) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    allow = 235e6 / 1.5
    assert np.isfinite(d["weld_station_stress_pa"]).all()
    assert d["margins"]["jam_weld_stress"] == pytest.approx(1 - d["weld_stress_pa"] / allow, rel=1e-12)
    assert d["margins"]["jam_patch_stress"] == pytest.approx(1 - d["patch_stress_pa"] / allow, rel=1e-12)
    assert d["weld_stress_pa"] > 235e6 and "jam: weld stress" in err and "above the yield strength" in err
