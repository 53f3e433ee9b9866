"""Sweep files: parsing, validation, design generation, ids, throughput."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cases import load_case
from cases.input.errors import CaseError
from cases.sweep import load_sweep, throughput_kg_per_s
from cases.sweep.throughput import upper_bound_kg_per_s
from cases.sweep.ids import design_id
from cases.report.pareto import pareto_front

CASES = Path(__file__).resolve().parents[1] / "cases"


def write(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    (tmp_path / "base.toml").write_text((CASES / "lx200.toml").read_text())
    p = tmp_path / name
    p.write_text('base = "base.toml"\n' + text)
    return p


def test_grid_is_the_cartesian_product_last_key_fastest(tmp_path):
    sw = load_sweep(write(tmp_path, '[grid]\n"operation.speed_rpm" = [200, 320]\n'
                                    '"flight.pitch_m" = [0.15, 0.2, 0.25]\n'))
    got = [tuple(v for _, v in d.overrides) for d in sw.designs]
    assert got == [(200.0, 0.15), (200.0, 0.2), (200.0, 0.25), (320.0, 0.15), (320.0, 0.2), (320.0, 0.25)]
    assert sw.swept_keys == ("operation.speed_rpm", "flight.pitch_m")
    # every design is the base case with exactly its overrides changed
    base = load_case(tmp_path / "base.toml")
    d = sw.designs[4]
    assert {k: v for k, v in d.case.values.items() if base[k] != v} == {
        "operation.speed_rpm": 320.0, "flight.pitch_m": 0.2}


def test_set_constants_cross_with_grid_and_list(tmp_path):
    sw = load_sweep(write(tmp_path, '[set]\n"operation.fill" = 0.5\n'
                                    '[grid]\n"hardfacing.enabled" = [false, true]\n'
                                    '[[design]]\nlabel = "a"\n"operation.speed_rpm" = 100\n'
                                    '[[design]]\nlabel = "b"\n"operation.speed_rpm" = 150\n'))
    assert len(sw.designs) == 4
    assert {(d.case["hardfacing.enabled"], d.case["operation.speed_rpm"], d.label) for d in sw.designs} == {
        (False, 100.0, "a"), (False, 150.0, "b"), (True, 100.0, "a"), (True, 150.0, "b")}
    assert all(d.case["operation.fill"] == 0.5 for d in sw.designs)
    assert sw.swept_keys == ("hardfacing.enabled", "operation.speed_rpm")


#: Table 6 of the paper, transcribed: case, speed [rpm], fill, pitch [mm]
TABLE6 = [(1, 120, 0.8, 150), (2, 200, 0.8, 150), (3, 280, 0.8, 150), (4, 360, 0.8, 150),
          (5, 280, 0.2, 150), (6, 280, 0.4, 150), (7, 280, 0.6, 150), (8, 280, 0.8, 150),
          (9, 280, 0.8, 150), (10, 280, 0.8, 175), (11, 280, 0.8, 200), (12, 280, 0.8, 225)]


def test_edem_table6_sweep_is_the_papers_matrix():
    sw = load_sweep(CASES / "sweep_edem_table6.toml")
    got = {}
    for d in sw.designs:
        for label in d.label.split("/"):
            got[int(label)] = (d.case["operation.speed_rpm"], d.case["operation.fill"],
                               round(d.case["flight.pitch_m"] * 1000, 9))
    assert got == {c: (float(n), f, float(h)) for c, n, f, h in TABLE6}
    # rows 3, 8, 9 are one point, run once
    assert len(sw.designs) == 10
    assert [d.label for d in sw.designs if "/" in d.label] == ["3/8/9"]


def test_design_check_sweep_covers_the_issue_ranges():
    sw = load_sweep(CASES / "sweep_design_check.toml")
    assert len(sw.designs) == 4 * 4 * 3 * 2
    vals = {k: sorted({d.case[k] for d in sw.designs}) for k in sw.swept_keys}
    assert vals["flight.pitch_m"][0] == 0.1 and vals["flight.pitch_m"][-1] == 0.4
    assert vals["operation.speed_rpm"][0] == 120.0 and vals["operation.speed_rpm"][-1] == 400.0
    assert vals["hardfacing.enabled"] == [False, True]
    assert len(vals["flight.thickness_m"]) == 3
    assert len({d.design_id for d in sw.designs}) == 96


def test_latin_hypercube_one_point_per_stratum_and_seeded(tmp_path):
    text = ('[lhs]\nsamples = 7\nseed = 3\n[lhs.ranges]\n"flight.pitch_m" = [0.1, 0.4]\n'
            '"operation.speed_rpm" = [120, 400]\n')
    sw = load_sweep(write(tmp_path, text))
    assert len(sw.designs) == 7
    for key, lo, hi in (("flight.pitch_m", 0.1, 0.4), ("operation.speed_rpm", 120.0, 400.0)):
        strata = sorted(int((d.case[key] - lo) / (hi - lo) * 7) for d in sw.designs)
        assert strata == list(range(7))  # the defining property of a Latin hypercube
    again = load_sweep(write(tmp_path, text, "t.toml"))
    assert [d.design_id for d in again.designs] == [d.design_id for d in sw.designs]
    other = load_sweep(write(tmp_path, text.replace("seed = 3", "seed = 4"), "u.toml"))
    assert not {d.design_id for d in other.designs} & {d.design_id for d in sw.designs}


def test_design_id_hashes_the_resolved_case(tmp_path):
    base = load_case(CASES / "lx200.toml")
    # an int and a float of the same value resolve to the same case, hence the same id
    assert design_id(base.with_overrides({"operation.speed_rpm": 200})) == \
        design_id(base.with_overrides({"operation.speed_rpm": 200.0}))
    assert design_id(base.with_overrides({"operation.speed_rpm": 200.0})) != \
        design_id(base.with_overrides({"operation.speed_rpm": 200.5}))
    # setting a key to its base value is the base design
    assert design_id(base.with_overrides({"operation.fill": 0.8})) == design_id(base)
    assert len(design_id(base)) == 16 and int(design_id(base), 16) >= 0


@pytest.mark.parametrize("text, match", [
    ('[grid]\n"operation.sped_rpm" = [1, 2]\n', r'"operation.sped_rpm" = \[1, 2\]: unknown key'),
    ('[grid]\n"operation.speed_rpm" = []\n', r'grid."operation.speed_rpm" = \[\]: allowed a non-empty list'),
    ('[grid]\n"operation.speed_rpm" = 200\n', r'allowed a non-empty list'),
    ('[grid]\n"operation.speed_rpm" = [200, 200]\n', r"allowed distinct values"),
    ('[lhs]\nsamples = 4\nseed = 1\n[lhs.ranges]\n"flight.pitch_m" = [0.3, 0.3]\n', r"an empty range"),
    ('[lhs]\nsamples = 0\nseed = 1\n[lhs.ranges]\n"flight.pitch_m" = [0.1, 0.3]\n', r"lhs.samples = 0"),
    ('[lhs]\nsamples = 4\n[lhs.ranges]\n"flight.pitch_m" = [0.1, 0.3]\n', r"lhs.seed = None"),
    ('[lhs]\nsamples = 4\nseed = 1\n[lhs.ranges]\n"hardfacing.enabled" = [0, 1]\n', r"only number keys"),
    ('[grid]\n"operation.speed_rpm" = [200, 5000]\n', r"design 2 \(operation.speed_rpm=5000\): operation.speed_rpm = 5000: allowed \[0, 3000\]"),
    ('[grid]\n"flight.thickness_m" = [0.008, 8]\n', r"flight.thickness_m = 8: allowed .*mm"),
    ('[set]\n"operation.fill" = 0.5\n[grid]\n"operation.fill" = [0.2, 0.4]\n', r"set in two parts"),
    ('[gird]\n"operation.fill" = [0.2]\n', r"gird: unknown key; allowed: base, set, grid, design, lhs"),
    ('', r"no designs"),
])
def test_bad_sweep_files_are_one_line_user_errors(tmp_path, text, match):
    with pytest.raises(CaseError, match=match) as info:
        load_sweep(write(tmp_path, text))
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("s.toml: ")


def test_missing_base_is_a_user_error(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('base = "nope.toml"\n[grid]\n"operation.fill" = [0.2]\n')
    with pytest.raises(CaseError, match=r"base = 'nope.toml': no such file"):
        load_sweep(p)


def test_throughput_upper_bound_matches_hand_calculation():
    case = load_case(CASES / "lx200.toml")
    # 1500 kg/m3 * 0.8 * pi (0.1^2 - 0.02^2) m2 * (280/60 1/s * 0.15 m)
    hand = 1500 * 0.8 * math.pi * 0.0096 * 0.7
    assert upper_bound_kg_per_s(case) == pytest.approx(hand, rel=1e-12)
    assert hand == pytest.approx(25.334, abs=1e-3)


def _reference_throughput(case) -> float:
    """Particle model written out (Eq. 5 with tan inside the root; Eq. 6 corrected), scipy quad."""
    from scipy.integrate import quad

    from cases.input import adapters
    from wear.fill import fill_height

    g = 9.80665
    ri, ra, h = case["flight.inner_radius_m"], case["flight.outer_radius_m"], case["flight.pitch_m"]
    beta = math.radians(case["bulk.flight_friction_angle_deg"])
    mu_g, n, fill = case["bulk.shell_friction"], case["operation.speed_rpm"], case["operation.fill"]
    w = n * 2 * math.pi / 60
    flight = adapters.flight_geometry(case)

    def vz(r):
        a = math.atan(h / (2 * math.pi * r))
        vk = math.sqrt(r * g * math.tan(a + beta) / mu_g) if a + beta < math.pi / 2 else math.inf
        return max(w * r - min(w * r, vk), 0.0) * math.tan(a)

    k = lambda r: float(fill_height(r, flight, fill, w))  # noqa: E731
    num = quad(lambda r: k(r) * vz(r) * r, ri, ra, limit=200, epsabs=1e-14)[0]
    den = quad(lambda r: k(r) * r, ri, ra, limit=200, epsabs=1e-14)[0]
    return case["bulk.density_kg_per_m3"] * fill * math.pi * (ra**2 - ri**2) * num / den


@pytest.mark.parametrize("over", [{}, {"flight.pitch_m": 0.3}, {"operation.speed_rpm": 400.0},
                                  {"operation.fill": 0.3, "flight.pitch_m": 0.1}])
def test_throughput_matches_written_out_kinematics(over):
    case = load_case(CASES / "lx200.toml", ["model.kinematics=paper"]).with_overrides(over)
    q = throughput_kg_per_s(case)
    assert q == pytest.approx(_reference_throughput(case), rel=1e-6)
    assert 0 < q < upper_bound_kg_per_s(case)


def test_throughput_is_zero_when_the_bulk_co_rotates():
    # far below the critical speed the flight carries the bulk round without lifting it
    case = load_case(CASES / "lx200.toml", ["model.kinematics=paper"]).with_overrides({"operation.speed_rpm": 20.0})
    assert throughput_kg_per_s(case) == 0.0


def test_pareto_front_exact_set():
    q = [1.0, 2.0, 3.0, 2.5, 0.5, 3.0]
    t = [9.0, 7.0, 1.0, 3.0, 8.0, 2.0]
    # (3,1) is beaten by (3,2); (0.5,8) by (1,9); the rest trade throughput for life
    assert sorted(pareto_front(-np.asarray(q), -np.asarray(t))) == [0, 1, 3, 5]  # both maximised

_SPEEDS = [120.0, 160.0, 200.0, 240.0, 280.0, 320.0, 400.0]
_FILLS = [0.2, 0.4, 0.6, 0.8, 1.0]
_PITCHES = [0.1, 0.15, 0.2, 0.3]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(speeds=st.lists(st.sampled_from(_SPEEDS), min_size=1, max_size=4, unique=True),
       fills=st.lists(st.sampled_from(_FILLS), min_size=1, max_size=3, unique=True),
       pitches=st.lists(st.sampled_from(_PITCHES), min_size=1, max_size=3, unique=True))
def test_grid_expansion_is_exactly_the_product(tmp_path, speeds, fills, pitches):
    text = ("[grid]\n" + f'"operation.speed_rpm" = {speeds}\n' + f'"operation.fill" = {fills}\n'
            + f'"flight.pitch_m" = {pitches}\n')
    sw = load_sweep(write(tmp_path, text))
    got = [(d.case["operation.speed_rpm"], d.case["operation.fill"], d.case["flight.pitch_m"])
           for d in sw.designs]
    assert got == [(n, f, h) for n in speeds for f in fills for h in pitches]
    assert len({d.design_id for d in sw.designs}) == len(got)
    assert [d.seq for d in sw.designs] == list(range(len(got)))


def test_life_map_table_is_the_worst_case_over_the_other_keys():
    import pandas as pd

    from cases.report.sweep_plots import is_grid, map_table

    df = pd.DataFrame({"a": [1, 1, 1, 1, 2, 2, 2], "b": [10, 10, 20, 20, 10, 10, 20],
                       "c": [0, 1, 0, 1, 0, 1, 0], "life_hours": [5.0, 3.0, 7.0, 9.0, 4.0, 6.0, 2.0]})
    t = map_table(df, "a", "b")
    assert {(a, b): t.loc[b, a] for a in (1, 2) for b in (10, 20)} == {
        (1, 10): 3.0, (1, 20): 7.0, (2, 10): 4.0, (2, 20): 2.0}
    assert is_grid(t)
    scattered = pd.DataFrame({"a": [0.1, 0.2, 0.3], "b": [1.0, 3.0, 2.0], "life_hours": [1.0, 2.0, 3.0]})
    assert not is_grid(map_table(scattered, "a", "b"))  # 3 of 9 cells filled


def test_log_scale_only_for_lives_spanning_more_than_20x():
    from cases.report.sweep_plots import wide

    assert wide([100.0, 2001.0]) and not wide([100.0, 2000.0])
    assert not wide([float("nan"), 5.0]) and not wide([0.0, 1.0, 15.0])
