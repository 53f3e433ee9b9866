"""cases.scenes.screening: the life loop solves the structure only where a structural margin could trip.

The screened loop must give the life of the loop that solves at every step (``life.screening =
false``) within the life tolerance, on the default case, the hardfaced and duty variants and a
stress-governed case, with far fewer solves where the structure is far from its limits; and its
bound must hold on the solved states of the full loop (an independent check of the assumption).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cases import load_case
from cases.scenes import screening
from cases.life import SCENE, predict_life
from fem import annular_plate, Material

ROOT = Path(__file__).resolve().parents[1]
#: The operating scene's screening, every trip located (as these runs were before issue 24 turned the jam
#: scene on and ended a run at its life): the jam scene's is tests/test_screening_jam.py.
OPERATING = ["jam.enabled=false", "life.locate_all_trips=true"]


def _both(name: str, **overrides):
    case = load_case(ROOT / "cases" / name, OPERATING).with_overrides(overrides)
    full = predict_life(case.with_overrides({"life.screening": False}))
    screened = predict_life(case)
    return case, full, screened


def _same_life(case, full, screened):
    tol = case["life.tolerance_hours"]
    assert screened.governing_criterion == full.governing_criterion
    assert abs(screened.life_hours - full.life_hours) <= tol
    for n, c in full.criteria.items():
        s = screened.criteria[n]
        assert (s.trip_hours is None) == (c.trip_hours is None), n
        if c.trip_hours is not None:
            assert abs(s.trip_hours - c.trip_hours) <= tol, n
    assert screened.stop_reason == full.stop_reason
    # the start is solved in every scene, every trip by a solve of its criterion's scene (a geometric
    # trip by the operating scene's), the end in every scene (the jam's zeros exact where the lump passes)
    scenes = tuple(screened.scene_solves)
    start, end = screened.history[0], screened.history[-1]
    assert all(start.solved_in(sc) for sc in scenes)
    for s in screened.history:
        if s.kind.startswith("trip:"):
            assert s.solved_in(SCENE[s.kind[len("trip:"):]]), s.kind
    assert all(end.solved_in(sc) or (sc == "jam" and end.jam.patch is None) for sc in scenes)
    assert screened.evaluations == sum(screened.solves.values())
    # the full loop solves every scene at every evaluation; the screened one each scene only where needed
    assert all(full.scene_solves[sc] == full.evaluations or sc == "jam" for sc in scenes)
    assert all(screened.scene_solves[sc] <= screened.evaluations for sc in scenes)


@pytest.mark.parametrize("name", ["lx200.toml", "lx200_hardfaced.toml"])
def test_geometry_governed_life_needs_only_a_few_solves(name):
    case, full, screened = _both(name)
    _same_life(case, full, screened)
    assert screened.governing_criterion == "thickness"
    # start, the two geometric trips, the end, and the steps where the receding edge thins the
    # flight enough that the bound could reach the limit
    assert screened.solves["start"] == 1 and screened.solves["trip confirmation"] == 2
    assert screened.evaluations <= 10 < full.evaluations
    assert "root finding" not in screened.solves  # geometric trips need no structure


@pytest.mark.slow
def test_duty_variant_same_life_fewer_solves():
    case, full, screened = _both("lx200_duty.toml")
    _same_life(case, full, screened)
    assert screened.evaluations <= 10 < full.evaluations


#: the paper's kinematics leave the root unworn; the granular default (issue 14) thins it, so the
#: region of the peak away from the weld grows toward the weld (cases.scenes.screening)
KINEMATICS = ["paper", "granular"]


def _stress_governed(kinematics: str) -> dict:
    """Overrides of lx200.toml that make the weld stress govern."""
    # without the plate's own weight and centrifugal load (which shrink as it wears) the weld
    # stress rises with wear; the allowable halfway between its start and its peak before the
    # thickness trip (from the full loop) makes the weld stress govern
    loads = {"loads.centrifugal": False, "loads.gravity": False, "model.kinematics": kinematics}
    case = load_case(ROOT / "cases" / "lx200.toml", OPERATING).with_overrides({"life.screening": False, **loads})
    full = predict_life(case)
    upto = [s for s in full.history if s.hours <= full.life_hours]
    w0, peak = upto[0].weld_stress_pa, max(s.weld_stress_pa for s in upto)
    assert peak > 1.01 * w0
    return {**loads, "material.yield_strength_pa": case["failure.safety_factor"] * 0.5 * (w0 + peak)}


@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_stress_governed_case_same_life(kinematics):
    case, full, screened = _both("lx200.toml", **_stress_governed(kinematics))
    _same_life(case, full, screened)
    assert screened.governing_criterion == "weld_stress" and screened.life_hours > 0.0
    assert screened.solves["root finding"] >= 1 and screened.solves["margin could trip"] >= 1


@pytest.mark.parametrize("name", ["lx200.toml", "lx200_hardfaced.toml",
                                  pytest.param("lx200_duty.toml", marks=pytest.mark.slow)])
@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_the_bound_holds_on_every_solved_step_of_the_full_loop(kinematics, name):
    """Each solved state's demands are within rho^-2 (stress) and rho^-3 (deflection) of the
    previous solved state's, rho the smallest thinning ratio the mesh sees (the peak away from
    the weld: of the previous state's largest stress over the region of the thinner root)."""
    case = load_case(ROOT / "cases" / name, OPERATING).with_overrides({"life.screening": False,
                                                           "model.kinematics": kinematics})
    pred = predict_life(case)
    floor = 0.05 * case["flight.thickness_m"]
    steps = [s for s in pred.history if s.kind in ("start", "step")]
    checked = 0
    for a, b in zip(steps, steps[1:]):
        rho = screening.thinning_ratio(a.thickness_m, b.thickness_m, floor)
        assert screening.bound_holds(a.reference(), b.reference(), floor, pred.radius_m)
        checked += rho < 1.0
    assert checked >= 10


@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_a_broken_bound_rewinds_and_still_finds_the_trip(monkeypatch, kinematics):
    """A bound too small for the demands (no growth with thinning at all) is broken at the first
    solve after the start, which comes only at the thickness trip, after the weld stress tripped:
    the loop must go back to its last solved step, solve every step from there and find the weld
    trip of the full loop; that solve counts once, as "bound violated"."""
    case = load_case(ROOT / "cases" / "lx200.toml", OPERATING).with_overrides(_stress_governed(kinematics))
    full = predict_life(case.with_overrides({"life.screening": False}))
    for f in screening.EXPONENTS:
        monkeypatch.setitem(screening.EXPONENTS, f, 0.0)
    screened = predict_life(case)
    assert screened.solves["bound violated"] == 1
    _same_life(case, full, screened)  # evaluations == sum of the solves included
    assert screened.governing_criterion == "weld_stress"


def test_every_evaluation_is_counted_once_when_the_bound_breaks(monkeypatch):
    """The solve that breaks the bound is counted once, as "bound violated" (it was counted
    under its own reason as well: one more solve than evaluations)."""
    for f in screening.EXPONENTS:
        monkeypatch.setitem(screening.EXPONENTS, f, 0.0)
    pred = predict_life(load_case(ROOT / "cases" / "lx200.toml", OPERATING))
    assert pred.evaluations == sum(pred.solves.values())
    assert pred.solves["bound violated"] == 1


def test_thickness_exponents_are_exact_for_a_uniformly_thinned_plate():
    """The closed-form clamped annular plate: root stress ~ t^-2 exactly, tip deflection ~ t^-3
    (bending), so the bound is tight when the whole plate thins by rho."""
    mat = Material()
    a, b = annular_plate(0.02, 0.1, 0.008, 5e3, mat), annular_plate(0.02, 0.1, 0.006, 5e3, mat)
    rho = screening.thinning_ratio(np.full(5, 0.008), np.full(5, 0.006))
    assert rho == pytest.approx(0.75)
    assert screening.demand_bound("weld_stress_pa", a.root_stress_pa, rho) == pytest.approx(b.root_stress_pa, rel=1e-12)
    # the plate's deflection carries a shear part (~ t^-1) besides bending (~ t^-3): the bound
    # holds and is tight to the shear share
    bound = screening.demand_bound("tip_deflection_m", a.tip_deflection_m, rho)
    assert b.tip_deflection_m <= bound <= 1.01 * b.tip_deflection_m


def test_peak_by_region_edge_equals_the_maximum_over_the_region():
    """The staircase each solve keeps gives, for any region edge c, max(stress at offset >= c)
    (brute force over the points; ties of offset, several load cases, c on a point and past all)."""
    from fem.analysis import peak_by_offset

    rng = np.random.default_rng(13)
    cases = [(rng.choice(np.linspace(0.0, 0.08, 40), size=(30, 8)), rng.random((30, 8))) for _ in range(2)]
    stairs = tuple(peak_by_offset(o, v) for o, v in cases)
    for c in np.concatenate([np.unique(cases[0][0]), rng.uniform(-0.01, 0.09, 50)]):
        brute = max((v[o >= c].max() if (o >= c).any() else -np.inf) for o, v in cases)
        assert screening.peak_beyond(stairs, c) == brute
    assert math.isnan(screening.peak_beyond((), 0.0))


def test_thinning_ratio_sees_only_the_meshed_flight():
    t_ref = np.array([8.0, 8.0, 6.0, 2.0, 1.0]) * 1e-3
    t_new = np.array([7.0, 8.0, 3.0, 0.3, 0.0]) * 1e-3
    # floor 0.4 mm: the mesh ends before the 0.3 mm station; over the rest min(7/8, 1, 3/6) = 0.5
    assert screening.thinning_ratio(t_ref, t_new, 0.4e-3) == pytest.approx(0.5)
    assert screening.thinning_ratio(t_ref, np.zeros(5), 0.4e-3) == 0.0
    assert math.isinf(screening.demand_bound("tip_deflection_m", 1.0, 0.0))
