"""The capacities a flight's margins are measured against, and the check that every margin is a number.

Each criterion's margin is ``1 - demand / capacity`` (1 new, 0 trips); the scenes (``cases.scenes``)
compute them from these limits, and :func:`checked` refuses one that is not finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..input.loader import Case
from . import registry


@dataclass(frozen=True)
class Limits:
    """The capacities the margins are measured against (SI)."""

    allowable_stress_pa: float
    nominal_thickness_m: float  # the new flight's thickness (at the root for a helicoid form)
    min_thickness_m: float
    max_edge_recession_m: float
    max_tip_deflection_m: float
    thickness_basis: str = "normal"
    edge_thickness_m: float | None = None  # helicoid form: the new flight's edge thickness
    min_thickness_fraction: float = 0.5

    @staticmethod
    def from_case(case: Case) -> Limits:
        t0 = case["flight.thickness_m"]
        rec = case["failure.max_edge_recession_m"]
        return Limits(
            allowable_stress_pa=case["material.yield_strength_pa"] / case["failure.safety_factor"],
            nominal_thickness_m=t0,
            min_thickness_m=case["failure.min_thickness_fraction"] * t0,
            max_edge_recession_m=rec if rec is not None else case["bulk.particle_diameter_m"],
            max_tip_deflection_m=case["failure.max_tip_deflection_m"],
            thickness_basis=case["flight.thickness_basis"],
            edge_thickness_m=case["flight.edge_thickness_m"],
            min_thickness_fraction=case["failure.min_thickness_fraction"],
        )

    def thickness_used(self, nominal_m: np.ndarray, thickness_m: np.ndarray) -> float:
        """Share of the thickness allowance used, max over r of (t0 - t) / (t0 - f t0)."""
        f = self.min_thickness_fraction
        return float(np.max((nominal_m - thickness_m) / (nominal_m - f * nominal_m)))

    def describe(self) -> dict[str, str]:
        """Every registered criterion's limit, as the outputs state it (each scene describes its own)."""
        return {c.name: c.describe(self) for sc in registry.registered() for c in sc.criteria}


class MarginError(RuntimeError):
    """A criterion's margin is not a finite number (a model returned NaN or infinity).

    Never a user's input error as such: the CLI prints it as one line, ``flightlife: internal
    error: ...``, and exits 1 (``cases.cli``); a sweep records it as the design's error."""

    #: The CLI prints any exception whose class has ``internal_error = True`` as one line, exit 1.
    internal_error = True


def checked(margins: dict, hours: float) -> dict:
    """``margins`` if every one is finite, else :class:`MarginError` naming the first criterion that is
    not, its scene and the hour: a NaN compares false both ways, so a NaN margin would never trip
    and would read as "not reached" (issue 26)."""
    for name, value in margins.items():
        if not math.isfinite(value):
            raise MarginError(
                f"criterion {name} (scene {registry.scene_of(name) or '?'}) at {hours:.6g} h: margin {value} "
                f"is not a finite number (the model's demand is {value}); no result is reported"
            )
    return margins
