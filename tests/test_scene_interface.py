"""A new scene is one module plus one registration (issue 21, item 1): a small scene defined here,
registered, runs in a life with no edit anywhere else, and its criterion trips at the hour a closed
form gives.

The scene: a gauge that reads the thinnest point of the flight and trips when it falls to
``LIMIT_FRACTION`` of the new sheet. Its demand is ``limit / t_min`` (structural: solved by the loop
where its margin could trip, located by the root finder). The wear rates of the sectional LX-200
flight do not depend on the thickness (``wear.evolution``), so the thinnest point thins at the
fastest rate of the new flight, and the gauge trips at (1 - f) t0 / max(rate), a closed form."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters
from cases import load_case, scenes
from cases.life import SECONDS_PER_HOUR, predict_life
from cases.scenes import Criterion, Scene, SceneModel

ROOT = Path(__file__).resolve().parents[1]
LIMIT_FRACTION = 0.77


@dataclass(frozen=True)
class Gauge:
    demand: float  # limit / t_min: 1 at the trip


class GaugeModel(SceneModel):
    def __init__(self, case):
        self.limit_m = LIMIT_FRACTION * case["flight.thickness_m"]
        self.solves = 0

    @property
    def label(self) -> str:
        return "gauge"

    def solve(self, radius_m, thickness_m, keep_fields=False):
        self.solves += 1
        return Gauge(self.limit_m / float(np.min(thickness_m)))

    def margins(self, limits, wear, result):
        return {"gauge_thickness": 1.0 - result.demand}

    def bound(self, ref, prepared, thickness_m, radius_m):
        return Gauge(self.limit_m / float(np.min(thickness_m)))  # exact: the gauge needs no model

    def bound_holds(self, ref, solved, radius_m):
        return solved.result("gauge").demand <= self.bound(ref, None, solved.thickness_m, radius_m).demand * (1 + 1e-12)


class GaugeScene(Scene):
    name = "gauge"
    criteria = (Criterion("gauge_thickness", lambda lim: f"gauge: thinnest point >= {LIMIT_FRACTION:.0%} of new"),)

    def __init__(self):
        self.built = []

    def enabled(self, case):
        return True

    def choose(self, case, pinned=None):
        return None

    def build(self, case, choice):
        self.built.append(GaugeModel(case))
        return self.built[-1]


@pytest.fixture
def gauge():
    scene = scenes.register(GaugeScene())
    yield scene
    scenes.unregister(scene.name)


def test_a_registered_scene_trips_in_a_life_at_the_closed_form_hour(gauge):
    # every trip located: the thickness criterion's trip after the gauge's is checked too
    case = load_case(ROOT / "cases" / "lx200.toml", ["jam.enabled=false", "life.locate_all_trips=true"])
    r = adapters.radial_grid(case)
    wm, state = adapters.wear_setup(case, r)
    fastest = float(wm.thinning_rate(state).max())
    closed_form_h = (1.0 - LIMIT_FRACTION) * case["flight.thickness_m"] / fastest / SECONDS_PER_HOUR

    pred = predict_life(case)
    trip = pred.criteria["gauge_thickness"].trip_hours
    assert trip == pytest.approx(closed_form_h, abs=case["life.tolerance_hours"])
    assert pred.governing_criterion == "gauge_thickness"  # it trips before the thickness criterion (50 %)
    assert pred.criteria["thickness"].trip_hours == pytest.approx(0.5 / (1.0 - LIMIT_FRACTION) * closed_form_h, abs=0.05)
    summary = pred.summary()
    # solved where its margin could trip, not at every step
    assert pred.scene_solves["gauge"] == gauge.built[-1].solves < summary["wear_steps"]
    assert summary["criteria"]["gauge_thickness"]["scene"] == "gauge"
    assert summary["scenes"]["gauge"]["first_trip"] == "gauge_thickness"
    assert pred.criteria["gauge_thickness"].limit == "gauge: thinnest point >= 77% of new"


def test_the_registry_refuses_a_second_scene_of_a_name_and_a_taken_criterion(gauge):
    with pytest.raises(ValueError, match="registered already"):
        scenes.register(GaugeScene())

    class Clash(GaugeScene):
        name = "clash"
        criteria = (Criterion("thickness", lambda lim: ""),)

    with pytest.raises(ValueError, match="'thickness' belongs to another scene"):
        scenes.register(Clash())
    assert scenes.names() == ("operating", "jam", "gauge")
