"""The sweep's time estimate counts every scene its designs enable (issue 26, item 4).

Before: with ``jam.enabled = true`` the dry run of a sweep said 3 s for 24-40 s real (the jam scene's
open-turn solves were not in ``cases.sweep.estimate``).
"""

import re
from pathlib import Path

import pytest

from cases.input import loader
from cases.cli import main
from cases.scenes.jam_model import JamChoice, jam_estimate
from cases.sweep import estimate

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
TABLE6 = ROOT / "cases" / "sweep_edem_table6.toml"
#: measured 2026-12-23 (cases/sweep/estimate.py's docstring): the 10 designs of sweep_edem_table6 on 2
#: workers with the jam scene took 6.3 s of wall time, 11.0 s of CPU; 1.8 s without it
MEASURED_JAM_S, MEASURED_S = 6.3, 1.8


def _case(*sets):
    return loader.load_case(LX200, list(sets))


def test_a_default_design_is_one_default_life():
    assert estimate.design_seconds(_case("jam.enabled=false")) == estimate.SECONDS_PER_DESIGN


def test_the_jam_scene_adds_its_measured_seconds_at_the_mesh_they_were_measured_on():
    assert jam_estimate(_case("jam.enabled=true")).dofs == estimate.JAM_REFERENCE_DOFS
    assert estimate.design_seconds(_case("jam.enabled=true")) == pytest.approx(
        estimate.SECONDS_PER_DESIGN + estimate.JAM_SECONDS_PER_DESIGN, rel=1e-12)


def test_a_finer_jam_mesh_scales_by_the_solve_time_law():
    c = _case("jam.enabled=true", "jam.radial_elements=16")
    ratio = jam_estimate(c, JamChoice(16, 2, 3)).dofs / estimate.JAM_REFERENCE_DOFS
    assert ratio == 2.0  # twice the radial elements, the same circumferential nodes: twice the DOFs
    extra = estimate.design_seconds(c) - estimate.SECONDS_PER_DESIGN
    assert extra == pytest.approx(estimate.JAM_SECONDS_PER_DESIGN * 2.0 ** 1.07, rel=1e-3)


def test_a_finer_operating_mesh_costs_more_than_the_default_sector():
    fine = estimate.design_seconds(_case("fem.model=turn"))  # 39,600 DOFs against 330
    assert fine > estimate.SECONDS_PER_DESIGN + estimate.LIFE_SOLVES * 0.5


def _dry_run_seconds(capsys, *sets):
    argv = ["sweep", str(TABLE6), "--dry-run", "--workers", "2"]
    for kv in sets:
        argv += ["--set", kv]
    assert main(argv) == 0
    err = capsys.readouterr().err.strip().splitlines()[-1]
    m = re.search(r"if run: about (\d+) s on 2 workers", err)
    assert m, err
    return int(m.group(1)), err


def test_the_dry_run_of_a_jam_sweep_is_near_its_measured_time(capsys):
    with_jam, text = _dry_run_seconds(capsys, "jam.enabled=true")
    assert "(10 with the jam scene)" in text
    assert 0.5 * MEASURED_JAM_S <= with_jam <= 2.0 * MEASURED_JAM_S  # before: "about 1 s"
    without, text = _dry_run_seconds(capsys, "jam.enabled=false")
    assert "jam scene" not in text and without <= 0.5 * with_jam
    assert without <= 2.0 * MEASURED_S


def test_a_design_check_counts_the_lives_and_the_jam_solve_its_requirements_run():
    """A design check's extra cost per design (``estimate.requirement_seconds``): one jam solve for
    ``jam_margin``, and exactly as many lives as ``cases.uncertainty.quantile`` runs for the life at a quantile
    (counted by a runner that records its calls): none for K and H_v on a plain sheet (both only scale
    time), ``life_samples`` with a hardfacing (whose H_v is not a pure rate key)."""
    from cases.uncertainty.quantile import life_at_quantile
    from cases.sweep.spec import load_sweep

    sw = load_sweep(ROOT / "cases" / "sweep_design_check.toml")
    plain = next(d.case for d in sw.designs if not d.case["hardfacing.enabled"])
    faced = next(d.case for d in sw.designs if d.case["hardfacing.enabled"])
    for case in (plain, faced):
        calls = []
        req = case.requirements
        life_at_quantile(case, {"life_hours": 800.0}, req["life_quantile"], req["life_quantile_keys"],
                         req["life_samples"], runner=lambda c: calls.append(c) or {"life_hours": 800.0})
        life_s = 1.0
        extra = estimate.requirement_seconds(case, life_s, jam_factor=1.0)
        assert extra == pytest.approx(estimate.JAM_MARGIN_SECONDS + len(calls) * life_s, rel=1e-12)
        assert len(calls) == (req["life_samples"] if case is faced else 0)
    assert estimate.requirement_seconds(_case(), 1.0) == 0.0  # no [requirements]: a plain life
