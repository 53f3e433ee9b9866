"""The operating scene: the bulk's traction (one load case per duty point) on the worn flight.

Its criteria are the flight's under the conveyed bulk (``cases.life`` describes each): the weld
stress, the peak stress away from the weld, the tip deflection (structural, from the model
``cases.scenes.models`` builds: the closed-form plate, a helical-periodic sector, a turn or open turns,
``cases.scenes.selection.choose``), and the two geometric ones, thickness and edge recession, read off the
wear state alone. Between solves its demands are bounded by ``cases.scenes.screening.bounds``.
"""

from __future__ import annotations

import math
from dataclasses import replace

from . import screening
from .base import Criterion, Scene, SceneModel, WearView


def _mpa(limits) -> str:
    return f"{limits.allowable_stress_pa / 1e6:.4g} MPa"


def _thickness(limits) -> str:
    if limits.edge_thickness_m is None:
        return f"thinnest point >= {limits.min_thickness_m * 1e3:.4g} mm ({limits.thickness_basis})"
    return (
        f"thickness >= {limits.min_thickness_fraction:.0%} of new at every radius ({limits.thickness_basis}; "
        f"{limits.min_thickness_m * 1e3:.4g} mm at the root, "
        f"{limits.min_thickness_fraction * limits.edge_thickness_m * 1e3:.4g} mm at the edge)"
    )


CRITERIA = (
    Criterion("weld_stress", lambda lim: f"weld stress <= {_mpa(lim)}"),
    Criterion("peak_stress", lambda lim: f"peak stress away from the weld <= {_mpa(lim)}"),
    Criterion("thickness", _thickness, structural=False, wear_events=True),
    # past the recession limit the bulk slips back past the flight: the load and wear model
    # (a flight carrying the bulk) no longer describes the machine
    Criterion(
        "edge_recession",
        lambda lim: f"outer edge recession <= {lim.max_edge_recession_m * 1e3:.4g} mm",
        structural=False,
        ends_run="the outer edge receded past its limit (the flight no longer carries the bulk)",
    ),
    Criterion("tip_deflection", lambda lim: f"tip deflection <= {lim.max_tip_deflection_m * 1e3:.4g} mm"),
)


def margins(
    limits,
    thickness_used: float,
    effective_outer_radius_m: float,
    outer_radius_m: float,
    tip_deflection_m: float,
    weld_stress_pa: float,
    peak_away_pa: float,
) -> dict:
    """Every operating criterion's margin, 1 - demand / capacity (1 new, 0 fails); ``thickness_used``
    from ``Limits.thickness_used``."""
    peak = 0.0 if not math.isfinite(peak_away_pa) else peak_away_pa
    return {
        "weld_stress": 1.0 - weld_stress_pa / limits.allowable_stress_pa,
        "peak_stress": 1.0 - peak / limits.allowable_stress_pa,
        "thickness": 1.0 - thickness_used,
        "edge_recession": 1.0 - (outer_radius_m - effective_outer_radius_m) / limits.max_edge_recession_m,
        "tip_deflection": 1.0 - tip_deflection_m / limits.max_tip_deflection_m,
    }


def reference(structure, thickness_m) -> dict:
    """What ``cases.scenes.screening.bounds`` reads of a solved state: the structure's values and ``thickness_m``."""
    return {**vars(structure), "thickness_m": thickness_m}


class OperatingModel(SceneModel):
    """The case's structural model (``cases.scenes.models.StructuralModel``) under its load cases."""

    def __init__(self, model):
        self.model = model
        self.floor_m = getattr(model, "floor_m", 0.0)

    @property
    def label(self) -> str:
        return self.model.choice.label

    def solve(self, radius_m, thickness_m, keep_fields: bool = False):
        return self.model.evaluate(radius_m, thickness_m, keep_fields=keep_fields)

    def account(self, seconds: dict, result, elapsed_s: float) -> None:
        for k, v in result.seconds.items():
            seconds[k] = seconds.get(k, 0.0) + v

    def prepare(self, radius_m, thickness_m):
        self.model.prepare(radius_m, thickness_m)  # the mesh follows every step

    def margins(self, limits, wear: WearView, result) -> dict:
        return margins(
            limits,
            limits.thickness_used(wear.nominal_m, wear.thickness_m),
            wear.effective_outer_radius_m,
            wear.outer_radius_m,
            result.tip_deflection_m,
            result.weld_stress_pa,
            result.peak_away_from_weld_pa,
        )

    def bound(self, ref, prepared, thickness_m, radius_m):
        s = ref.result(SCENE.name)
        return replace(s, **screening.bounds(reference(s, ref.thickness_m), thickness_m, self.floor_m, radius_m))

    def bound_holds(self, ref, solved, radius_m) -> bool:
        return screening.bound_holds(
            reference(ref.result(SCENE.name), ref.thickness_m),
            reference(solved.result(SCENE.name), solved.thickness_m),
            self.floor_m,
            radius_m,
        )


class OperatingScene(Scene):
    name = "operating"
    criteria = CRITERIA
    help = "the bulk's traction (default)"

    def enabled(self, case) -> bool:
        return True

    def choose(self, case, pinned=None):
        """``cases.scenes.selection.choose``: the pinned model, the cheapest meeting ``accuracy.target`` or the case's."""
        from .selection import choose

        return choose(case, pinned)[0]

    def build(self, case, choice) -> OperatingModel:
        from .models import load_cases, make_model

        return OperatingModel(make_model(case, load_cases(case), choice))

    def plot_demands(self, ax, pred, hours) -> list[float]:
        ax.plot(hours, [s.weld_stress_pa / 1e6 for s in pred.history], label="weld stress (MPa)")
        ax.plot(hours, [s.max_von_mises_pa / 1e6 for s in pred.history], label="max von Mises (MPa)", ls=":")
        life = (
            f"life {pred.life_hours:,.0f} h, governed by {pred.governing_criterion}"
            if pred.life_hours is not None
            else "no criterion trips"
        )
        ax.set_title(f"Stresses, tip deflection and margins over time ({life})", fontsize=9)
        return [s.tip_deflection_m * 1e6 for s in pred.history]

    def stress(self, case, pinned=None, out=None, inp=None):
        from .stress_operating import stress

        return stress(case, pinned, out, inp)


SCENE = OperatingScene()
