"""The golden lives (issue 21, item 4): every shipped case with the jam scene off and on and with the
paper's kinematics gives the pinned life, governing criterion, trip hours (to 1e-9 relative) and solve
counts of ``tests/data/golden_lives.json`` (made by ``scripts/golden_lives.py``). A refactor moves no
number; a change of the physics regenerates the file and states the before and after."""

from __future__ import annotations

import functools
import importlib.util
import json
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = json.loads((ROOT / "tests" / "data" / "golden_lives.json").read_text())


def _script():
    spec = importlib.util.spec_from_file_location("golden_lives", ROOT / "scripts" / "golden_lives.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GOLDEN_SCRIPT = _script()
JAM_CRITERIA = ("jam_patch_stress", "jam_weld_stress")


@functools.cache
def _record(key: str) -> dict:
    """A fresh run of one pinned life (each run once per session: two tests read it)."""
    case_file, variant = key.split(":")
    return GOLDEN_SCRIPT.record(case_file, GOLDEN_SCRIPT.VARIANTS[variant])


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(GOLDEN))
def test_golden_life(key):
    got = _record(key)
    want = GOLDEN[key]
    assert got["governing_criterion"] == want["governing_criterion"]
    assert got["scene_solves"] == want["scene_solves"]
    assert got["structural_evaluations"] == want["structural_evaluations"]
    _same_hours(got["trip_hours"], want["trip_hours"])
    _same_hours(got["not_before_hours"], want["not_before_hours"])


def _same_hours(got: dict, want: dict) -> None:
    """Each criterion's hours equal to 1e-9, and None (not located / not bounded) exactly where pinned; not
    pytest.approx, which refuses None from pytest 9.2 on."""
    assert set(got) == set(want)
    for name, hours in want.items():
        if hours is None:
            assert got[name] is None, name
        else:
            assert got[name] is not None and math.isclose(got[name], hours, rel_tol=1e-9), (name, got[name], hours)


@pytest.mark.slow
@pytest.mark.parametrize("case_file", GOLDEN_SCRIPT.CASES)
def test_jam_scene_moves_a_life_only_where_it_governs(case_file):
    """The jam scene on (the default since issue 24) against off, fresh runs of every shipped case: where a
    jam criterion does not govern, the life and its criterion are the jam-off run's to 1e-9 (the scene only
    adds criteria); where one does, the life is shorter. Either way the operating criteria trip at the
    jam-off run's hours (every trip located)."""
    on, off = _record(f"{case_file}:jam_on"), _record(f"{case_file}:jam_off")
    if on["governing_criterion"] in JAM_CRITERIA:
        assert on["life_hours"] < off["life_hours"]
    else:
        assert on["governing_criterion"] == off["governing_criterion"]
        assert math.isclose(on["life_hours"], off["life_hours"], rel_tol=1e-9)
    # with every trip located, each operating criterion located in both runs trips at the same hour
    every = _record(f"{case_file}:jam_on_all_trips")
    both = [n for n, h in off["trip_hours"].items() if h is not None and every["trip_hours"][n] is not None]
    assert both
    for n in both:
        assert math.isclose(every["trip_hours"][n], off["trip_hours"][n], rel_tol=1e-9), n


def test_locating_every_trip_moves_no_life():
    """The pinned runs that locate every trip (``life.locate_all_trips = true``) govern with the same
    criterion at the same hour as the first-event runs: the option only adds the later trips."""
    for case_file in GOLDEN_SCRIPT.CASES:
        first, every = GOLDEN[f"{case_file}:jam_on"], GOLDEN[f"{case_file}:jam_on_all_trips"]
        assert every["governing_criterion"] == first["governing_criterion"]
        assert math.isclose(every["life_hours"], first["life_hours"], rel_tol=1e-9)
        assert every["structural_evaluations"] > first["structural_evaluations"]
        assert all(first["trip_hours"][n] in (None, every["trip_hours"][n]) for n in first["trip_hours"])


def test_golden_file_covers_every_shipped_life_case():
    """Every shipped case file that is a life case (not a sweep) is pinned in all three variants."""
    shipped = {p.name for p in (ROOT / "cases").glob("*.toml") if not p.name.startswith("sweep")}
    assert set(GOLDEN_SCRIPT.CASES) == shipped
    assert set(GOLDEN) == {f"{c}:{v}" for c in shipped for v in GOLDEN_SCRIPT.VARIANTS}
