"""cases.scenes.screening with the jam scene on: the jam criteria screened like the operating ones.

The reference is the loop that solves both scenes at every step (``life.screening = false``):
the screened loop must give its governing criterion, life and every trip within the life
tolerance on lx200 with ``jam.enabled``, granular (thickness governs, the lump trips later) and
paper kinematics (the jam governs), with fewer jam solves; the jam bounds must hold on the full
loop's solved states; a bound broken on purpose must send the loop back and still give the full
loop's answer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cases import load_case
from cases.scenes import screening
from cases.life import predict_life

from test_screening import _same_life

ROOT = Path(__file__).resolve().parents[1]
KINEMATICS = ["granular", "paper"]


#: the thickness-governed scenario is issue 14's granular ring with Eq. 9's pressure and Table 2's K (the
#: default before issue 22, whose numbers these are); the balanced default of issue 22 is jam-governed
#: (its 79.2 N m operating torque sets a 158.4 N m limit: the patch trips at 634.9 h, before 828.9 h)
SCENARIO = {"granular": {"model.pressure": "eq9", "wear.coefficient": 3.685e-4}, "paper": {}}


def _case(kinematics: str):
    # every trip located (life.locate_all_trips): these runs check the trips after the life too
    return load_case(ROOT / "cases" / "lx200.toml").with_overrides({"jam.enabled": True,
                                                                    "life.locate_all_trips": True,
                                                                    "model.kinematics": kinematics,
                                                                    **SCENARIO[kinematics]})


@pytest.fixture(scope="module")
def full_loops():
    """The full loop (every step solved) per kinematics: the reference of every test here."""
    return {k: predict_life(_case(k).with_overrides({"life.screening": False})) for k in KINEMATICS}


@pytest.mark.slow
@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_screened_jam_life_equals_the_full_loop(full_loops, kinematics):
    case = _case(kinematics)
    full, screened = full_loops[kinematics], predict_life(case)
    _same_life(case, full, screened)
    # granular: thickness governs, the lump's patch trips later; paper: the jam governs (issue 11's numbers)
    want = {"granular": ("thickness", 1457.0), "paper": ("jam_patch_stress", 1276.9)}[kinematics]
    assert screened.governing_criterion == want[0]
    assert screened.life_hours == pytest.approx(want[1], abs=0.05)
    assert screened.criteria["jam_patch_stress"].trip_hours is not None
    assert screened.scene_solves["jam"] < full.scene_solves["jam"]
    assert screened.evaluations < full.evaluations
    assert full.scene_solves["operating"] == full.evaluations
    # every jam solve found its demands within the bound of the solve before it
    assert "bound violated" not in screened.solves
    # each scene is solved only where its own margins need it: the operating scene no more often than
    # in the same life without the jam scene (the jam's steps and root finding carry its values)
    alone = predict_life(case.with_overrides({"jam.enabled": False}))
    assert screened.scene_solves["operating"] <= alone.evaluations < screened.evaluations
    assert screened.scene_solves["jam"] < screened.evaluations


@pytest.mark.slow
@pytest.mark.parametrize("kinematics", KINEMATICS)
def test_the_jam_bounds_hold_on_every_solved_state_of_the_full_loop(full_loops, kinematics):
    """Each jam state's demands are within the bound of EVERY earlier state of the full loop
    (the screened loop reads it from any earlier solve)."""
    pred = full_loops[kinematics]
    floor = 0.05 * 0.008  # cases.scenes.jam_model: 5 % of the new flight's thickness
    states = [s for s in pred.history if s.jam.patch is not None]
    checked = 0
    for i, a in enumerate(states):
        for b in states[i + 1:]:
            assert screening.jam_bound_holds(a.jam, a.thickness_m, b.jam, b.thickness_m, floor, pred.radius_m), \
                (a.hours, b.hours)
            checked += 1
    assert checked >= 100
    # a lump that passes the gap loads nothing: its bound is exactly 0
    passed = next(s for s in pred.history if s.jam.patch is None)
    bound = screening.jam_bounds(states[-1].jam, states[-1].thickness_m, None, passed.thickness_m, floor,
                                 pred.radius_m)
    assert bound == {"patch_stress_pa": 0.0, "weld_stress_pa": 0.0}
    assert passed.jam.patch_stress_pa == 0.0 and passed.jam.weld_stress_pa == 0.0


@pytest.mark.slow
def test_a_broken_jam_bound_rewinds_and_still_finds_every_trip(full_loops, monkeypatch):
    """Bounds that do not grow with thinning at all: the first solve after the start (the thickness
    trip) breaks them, the loop goes back to the start, solves every step and gives the full loop's
    trips (the lump's patch trips after the thickness); the violating solve counts once."""
    for f in screening.JAM_EXPONENTS:
        monkeypatch.setitem(screening.JAM_EXPONENTS, f, 0.0)
    monkeypatch.setattr(screening, "REDISTRIBUTION_EXPONENT", 0.0)
    monkeypatch.setattr(screening, "NARROWING_EXPONENT", 0.0)
    case = _case("granular")
    screened = predict_life(case)
    assert screened.solves["bound violated"] == 1
    _same_life(case, full_loops["granular"], screened)
    assert screened.criteria["jam_patch_stress"].trip_hours > screened.life_hours


def test_jam_bound_factors_on_a_uniform_thinning():
    """The bound's factors, by hand: a flight thinned uniformly by rho = 0.8 with the patch
    unchanged is bounded by rho^-2 under the patch and rho^-2.5 at the weld (root rho^-2, load path
    rho^-0.5); the patch at a receded edge adds the force ratio r_c,ref / r_c and the narrowing
    w_ref / w."""
    from cases.scenes.jam_model import JamStructure
    from fem.loads import PatchLoad

    r = np.linspace(0.02, 0.1, 41)
    t0 = np.full(r.size, 0.008)
    p0 = PatchLoad(np.pi, 0.09, 0.089, 0.1, 100.0)
    ref = JamStructure(patch_stress_pa=100e6, weld_stress_pa=50e6, tip_deflection_m=0.0, overhang_m=0.011, dofs=1,
                       patch=p0)
    b = screening.jam_bounds(ref, t0, p0, 0.8 * t0, 0.0004, r)
    assert b["patch_stress_pa"] == pytest.approx(100e6 / 0.8 ** 2, rel=1e-12)
    assert b["weld_stress_pa"] == pytest.approx(50e6 / 0.8 ** 2.5, rel=1e-12)
    p1 = PatchLoad(np.pi, 0.1, 0.085, 0.09, 100.0)  # the edge receded 10 mm, the patch 5 mm wide
    b = screening.jam_bounds(ref, t0, p1, t0, 0.0004, r)
    force = p0.centre_radius_m / p1.centre_radius_m
    assert b["patch_stress_pa"] == pytest.approx(100e6 * force * 11.0 / 5.0, rel=1e-12)
    assert b["weld_stress_pa"] == pytest.approx(50e6 * force, rel=1e-12)


@pytest.mark.parametrize("f, a, b, xtol, root", [
    (lambda x: 1.0 - x ** 3 / 8.0, 0.0, 5.0, 1e-9, 2.0),
    (lambda x: np.cos(x) - x, 0.0, 2.0, 1e-12, 0.7390851332151607),      # the Dottie number
    (lambda x: np.exp(-x / 1000.0) - 0.2, 10.0, 9000.0, 180.0, 1000.0 * np.log(5.0)),  # a margin in s, 0.05 h
    (lambda x: 1.0 - 1e-4 * x if x < 5000.0 else -1.0, 0.0, 6000.0, 180.0, 5000.0),  # a jump (a lump that passes)
    (lambda x: (x - 1234.5) ** 3, 0.0, 5000.0, 1e-6, 1234.5),              # a triple root: slow interpolation
    (lambda x: -(x - 1234.5) ** 3, 0.0, 5000.0, 1e-6, 1234.5),             # f(a) > 0 > f(b), as a margin
])
def test_bracketed_root_finds_the_closed_form_roots_within_the_tolerance(f, a, b, xtol, root):
    """wear.roots.bracketed_root (the life loop's structural trips and the ring model's bulk speed,
    without scipy.optimize's import): within xtol of the exact root, in no more evaluations than
    scipy.optimize.brentq needs plus two."""
    from scipy.optimize import brentq

    from wear.roots import bracketed_root

    rtol = 4 * np.finfo(float).eps
    n = {"own": 0, "scipy": 0}

    def counted(key):
        def g(x):
            n[key] += 1
            return f(x)
        return g

    got = bracketed_root(counted("own"), a, b, xtol, rtol)
    assert abs(got - root) <= xtol
    brentq(counted("scipy"), a, b, xtol=xtol, rtol=rtol)
    assert n["own"] <= n["scipy"] + 2
    with pytest.raises(ValueError, match="opposite signs"):
        bracketed_root(f, a, a + 1e-3 * (b - a), xtol, rtol)


def test_the_linearised_margin_makes_a_thickness_law_trip_a_straight_line():
    """A stress ~ t^-2 on a plate thinning linearly in time: its margin's root found by regula
    falsi in fewer solves through ``linear_margin`` (exactly linear then: t / t_trip - 1), at the same root."""
    from wear.roots import bracketed_root

    t0, rate, t_trip = 8e-3, 2.5e-6, 4e-3  # thickness (m), wear (m/h); trips where t = t_trip

    def margin(h):
        return 1.0 - (t_trip / (t0 - rate * h)) ** 2

    exact = (t0 - t_trip) / rate
    n = {"plain": 0, "linear": 0}

    def counted(key, f):
        def g(h):
            n[key] += 1
            return f(h)
        return g

    plain = bracketed_root(counted("plain", margin), 0.0, 2500.0, 0.05, 1e-15)
    lin = bracketed_root(counted("linear", lambda h: screening.linear_margin("weld_stress", margin(h))),
                   0.0, 2500.0, 0.05, 1e-15)
    assert abs(plain - exact) <= 0.05 and abs(lin - exact) <= 0.05
    assert screening.linear_margin("weld_stress", margin(1000.0)) == pytest.approx((t0 - rate * 1000.0) / t_trip - 1.0,
                                                                                  rel=1e-12)
    assert n["linear"] < n["plain"]
    assert screening.linear_margin("jam_weld_stress", 0.3) == 0.3  # not a local thickness law: as it is
    assert screening.linear_margin("jam_patch_stress", 1.0) == 1.0  # no demand (the lump passes)
