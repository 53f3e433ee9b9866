"""The trips inside one wear step of the life loop (``cases.life.step.Step``): which margins cross zero
in it, and where each crosses (:func:`locate`: regula falsi with inverse quadratic steps on a structural
margin, solving its scene at the trial times, :class:`Trials`; bisection on the wear state alone for a
geometric one, then one solve at the trip). A solve that breaks its scene's screening bound stops the
trip finding (the step's ``broken``; the loop rewinds).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from wear.evolution import ThicknessState
from wear.roots import bracketed_root

from ..scenes import criterion, scene_of, screening
from .results import SECONDS_PER_HOUR, Snapshot

if TYPE_CHECKING:  # pragma: no cover
    from .step import Step


def locate_trips(step: Step, new: Snapshot) -> list[Snapshot]:
    """Every criterion whose margin crosses zero between the step's start and ``new``: its trip time
    (recorded in ``trips``) and the snapshot there (:func:`locate`)."""
    found: list[Snapshot] = []
    for name in step.setup.active:
        if name in step.trips or not (step.snap.margins[name] > 0.0 >= new.margins[name]):
            continue
        t_trip, s_trip = locate(step, name, new)
        if step.broken:
            return found
        step.trips[name] = t_trip / SECONDS_PER_HOUR
        found.append(s_trip)
    return found


def locate(step: Step, name: str, b: Snapshot) -> tuple[float, Snapshot]:
    """The trip time (s) of one margin between the step's start and its end ``b``, and the snapshot there.

    A structural margin: regula falsi with inverse quadratic steps (``wear.roots.bracketed_root``),
    solving the structure at every trial time. A geometric one (thickness, edge recession) depends on
    the wear state alone: bisection on it to a small fraction of the tolerance, then one solve at the
    trip to confirm.
    """
    t_a, t_b = step.start.wear.time_s, b.hours * SECONDS_PER_HOUR
    trials = Trials(step, name, b)
    if not criterion(name).structural:
        root = (
            t_b
            if b.margins[name] == 0.0
            else screening.bisect(trials.geometric_margin, t_a, t_b, step.setup.tol_s * screening.GEOMETRIC_XTOL)
        )
        # a solve of every scene confirms it (and checks each scene's bound); at the step's end, of
        # those not solved there already
        at_end = root == t_b
        missing = tuple(sc for sc in step.setup.scenes if not (at_end and b.solved_in(sc)))
        if not missing:
            return root, replace(b, kind=trials.kind)
        return root, step.evaluate(
            trials.state(root), kind=trials.kind, why="trip confirmation", scenes=missing, base=b if at_end else None
        )
    # a bracketed root finder needs f(a) > 0 >= f(b): the two step snapshots give both ends
    # for free (wear.roots.bracketed_root: no scipy.optimize import, ~0.2 s of a cold start)
    root = (
        t_b
        if b.margins[name] == 0.0
        else bracketed_root(trials.linearised, t_a, t_b, step.setup.tol_s, 4 * np.finfo(float).eps)
    )
    snap = trials.snapshot(root)
    return root, snap if snap.kind == trials.kind else replace(snap, kind=trials.kind)


class Trials:
    """The trial times (s) of one trip's root finding, from the step's start to its end ``b``: each trial
    state solved at most once, the two step snapshots its ends. Once a solve breaks a bound the margin
    reads 0 (the root finder stops there; the step then stops)."""

    def __init__(self, step: Step, name: str, b: Snapshot):
        self.step, self.name, self.kind = step, name, f"trip:{name}"
        self.solved = {step.start.wear.time_s: step.snap, b.hours * SECONDS_PER_HOUR: b}

    def state(self, t_s: float) -> ThicknessState:
        start = self.step.start.wear
        return self.step.setup.wm.advance(start, t_s - start.time_s)

    def geometric_margin(self, t_s: float) -> float:
        """The margin on the wear state alone (no solve: the latest solve's structure)."""
        return self.step.carried(self.state(t_s)).margins[self.name]

    def snapshot(self, t_s: float) -> Snapshot:
        if t_s not in self.solved:  # the trip's scene solved, the other's values the step start's
            self.solved[t_s] = self.step.evaluate(
                self.state(t_s), kind=self.kind, scenes=(str(scene_of(self.name)),), base=self.step.snap
            )
        return self.solved[t_s]

    def linearised(self, t_s: float) -> float:
        """The margin as (capacity / demand)^(1/n) - 1 (n the demand's thickness exponent,
        ``cases.scenes.screening.ROOT_EXPONENTS``): the same sign and root, and nearly linear in the
        thickness, which wear makes linear in time, so the first secant lands close."""
        margin = self.snapshot(t_s).margins[self.name]
        return 0.0 if self.step.broken else screening.linear_margin(self.name, margin)
