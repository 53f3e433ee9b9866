"""Issue 22, item 5: a rolled helicoid's default edge thickness from volume constancy (``cases.input.rolled``)."""

import math

import numpy as np
import pytest

from cases.input import adapters
from cases import load_case
from cases.input.errors import CaseError


def test_lx200_default_is_the_volume_constancy_ratio_of_the_issue():
    c = load_case("cases/lx200.toml", ["flight.form=helicoid"])
    l_i, l_a = math.hypot(2 * math.pi * 0.02, 0.15), math.hypot(2 * math.pi * 0.10, 0.15)
    assert c["flight.edge_thickness_m"] == pytest.approx(0.008 * l_i / l_a, rel=1e-12)
    assert c["flight.edge_thickness_m"] / 0.008 == pytest.approx(0.30, abs=0.005)  # issue 22: "about 0.30"


@pytest.mark.parametrize("pitch_m", [0.1, 0.15, 0.3])
def test_thickness_times_helix_length_is_the_same_at_root_and_edge(pitch_m):
    # t(r) l(r) = const: the volume per unit strip width of every rolled fibre equals the strip's
    c = load_case("cases/lx200.toml", ["flight.form=helicoid", f"flight.pitch_m={pitch_m}"])
    ri, ra, t0 = c["flight.inner_radius_m"], c["flight.outer_radius_m"], c["flight.thickness_m"]
    prof = adapters.nominal_thickness(c, np.array([ri, ra]))
    l = np.hypot(2 * np.pi * np.array([ri, ra]), pitch_m)
    assert prof[0] == pytest.approx(t0, rel=1e-12)
    assert prof[0] * l[0] == pytest.approx(prof[1] * l[1], rel=1e-12)


def test_axial_reading_is_the_same_sheet_read_along_the_axis():
    # t_ax = t / cos(alpha) = t l / (2 pi r): with t l constant the axial ratio is r_i / r_a
    c = load_case("cases/lx200.toml", ["flight.form=helicoid", "flight.thickness_basis=axial"])
    assert c["flight.edge_thickness_m"] / c["flight.thickness_m"] == pytest.approx(0.02 / 0.10, rel=1e-12)


def test_a_given_edge_thickness_still_wins_and_is_still_checked():
    assert load_case("cases/lx200.toml", ["flight.form=helicoid", "flight.edge_thickness_m=0.004"])[
        "flight.edge_thickness_m"] == 0.004
    with pytest.raises(CaseError, match="flight.edge_thickness_m = 0.009"):
        load_case("cases/lx200.toml", ["flight.form=helicoid", "flight.edge_thickness_m=0.009"])
