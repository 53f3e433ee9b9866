"""One wear step of the life loop (``cases.life``): the run's state, its evaluations and trip finding.

:class:`RunState` is where a run is between steps (frozen; a scene's checkpoint is one too);
:class:`RunSetup` what does not change during a run (the case's scenes built, the limits, the grid);
:class:`Tally` the ledger that only grows (evaluations, why each ran, solves per scene, seconds).
:class:`Step` does one step from a state: the step size (:func:`step_bound`), the snapshot at its end
(each scene solved only where one of its margins could trip, ``cases.scenes.screening``), every trip inside it
(``cases.life.trips``: regula falsi on a structural margin, bisection on a geometric one); :func:`stop_reason`
why a run ends before a step (the life, a first event, unless ``life.locate_all_trips``). A solve that breaks
its scene's screening bound is not an exception: the step records the broken scenes (``broken``), stops
its work, and the loop goes back to a checkpoint.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

import mesh
from wear.evolution import ThicknessState, WearModel

from ..input.loader import Case
from ..scenes import SceneModel, WearView, criterion, scene_of, screening
from .results import SECONDS_PER_HOUR, Limits, Snapshot, checked
from .trips import locate_trips

#: Largest change of any margin that has not tripped yet, per step.
MARGIN_STEP = 0.1
#: A step is at most this many times the previous one.
STEP_GROWTH = 4.0
#: Why a run ends at its governing trip (``life.locate_all_trips = false``, the default).
FIRST_EVENT = (
    "the governing criterion tripped (the life, a first event; life.locate_all_trips = true locates the others)"
)


@dataclass(frozen=True)
class RunState:
    """Where a run is between steps: the wear state and its snapshot, the history so far (start, steps,
    trips in time order), the trip hour of every criterion tripped so far, each scene's latest solved
    snapshot (``refs``: what its screening bound starts from), the last step and the horizon (s)."""

    wear: ThicknessState
    snap: Snapshot
    history: tuple[Snapshot, ...]
    trips: Mapping[str, float]
    refs: Mapping[str, Snapshot]
    dt_prev: float = math.inf
    horizon_s: float = math.inf


@dataclass(frozen=True)
class RunSetup:
    """What a run does not change: the case, its wear model, its scenes built (in order), the limits."""

    case: Case
    wm: WearModel
    models: Mapping[str, SceneModel]
    limits: Limits
    radius_m: np.ndarray  # the life grid (wm's and every state's)
    nominal_m: np.ndarray  # the new flight's thickness on it
    outer_radius_m: float
    keep_fields: bool
    screen: bool  # cases.scenes.screening: solve only where a margin could trip (life.screening; outputs or not)
    active: tuple[str, ...]  # every criterion of the scenes run, scene by scene

    @property
    def scenes(self) -> tuple[str, ...]:
        return tuple(self.models)

    @property
    def tol_s(self) -> float:
        return self.case["life.tolerance_hours"] * SECONDS_PER_HOUR

    def snapshot(self, st: ThicknessState, results: dict, kind: str, solved: frozenset) -> Snapshot:
        """The wear state ``st`` with each scene's ``results`` and every margin (checked finite)."""
        t_left = st.thickness_left_m
        wear = WearView(t_left, self.nominal_m, st.effective_outer_radius_m, self.outer_radius_m)
        m: dict = {}
        for sc, model in self.models.items():
            m.update(model.margins(self.limits, wear, results[sc]))
        hours = st.time_s / SECONDS_PER_HOUR
        return Snapshot(
            hours=hours,
            thickness_m=t_left,
            depth_m=st.depth_m.copy(),
            hardfacing_left_m=st.hardfacing_left_m,
            min_thickness_m=float(t_left.min()),
            effective_outer_radius_m=st.effective_outer_radius_m,
            results=results,
            margins=checked(m, hours),
            kind=kind,
            solved=solved,
        )


@dataclass
class Tally:
    """The run's ledger (it survives a rewind): evaluations, why each ran (``cases.scenes.screening.REASONS``),
    the solves of each scene, the seconds per phase."""

    scenes: tuple[str, ...]
    seconds: dict
    evaluations: int = 0
    solves: dict = field(default_factory=lambda: dict.fromkeys(screening.REASONS, 0))
    scene_solves: dict = field(default_factory=dict)

    def __post_init__(self):
        self.scene_solves = dict.fromkeys(self.scenes, 0)

    @property
    def full(self) -> bool:
        """A bound was broken: from then on every scene is solved at every evaluation."""
        return self.solves["bound violated"] > 0


class Step:
    """The work of one step (or of the start, or the end's confirmation) from ``start``: working copies
    of its history, trips and refs, and ``broken``, the scenes whose bound a solve broke (then the step's
    work stops; the loop rewinds)."""

    def __init__(self, setup: RunSetup, tally: Tally, start: RunState | None = None):
        self.setup, self.tally, self._start = setup, tally, start
        self.history: list[Snapshot] = list(start.history) if start else []
        self.trips: dict[str, float] = dict(start.trips) if start else {}
        self.refs: dict[str, Snapshot] = dict(start.refs) if start else {}
        self._snap = start.snap if start else None
        self.broken: tuple[str, ...] = ()

    @property
    def start(self) -> RunState:
        """The state the step starts from (the start's own evaluation has none)."""
        assert self._start is not None, "a step from the run's first state has no start"
        return self._start

    @property
    def snap(self) -> Snapshot:
        """The step start's snapshot (its start solved too where a structural trip needs it)."""
        assert self._snap is not None, "a step from the run's first state has no start"
        return self._snap

    @snap.setter
    def snap(self, value: Snapshot) -> None:
        self._snap = value

    # -------------------------------------------------------- evaluations
    def evaluate(
        self,
        st: ThicknessState,
        kind: str = "step",
        why: str = "root finding",
        scenes: tuple[str, ...] | None = None,
        base: Snapshot | None = None,
    ) -> Snapshot:
        """The ``scenes`` solved on ``st`` (default every one; ``why``: cases.scenes.screening.REASONS), each other
        scene's values carried from ``base`` (default: its latest solve); each solve ahead of its scene's
        latest checks that scene's bound (a broken one sets ``broken``) and becomes the scene's ref."""
        run, tally = self.setup, self.tally
        if scenes is None or not run.screen or tally.full:
            scenes = run.scenes  # the full loop, and every step after a broken bound: every scene
        solved = {sc: self._solve(sc, st) for sc in run.scenes if sc in scenes}
        tally.evaluations += 1
        tally.solves[why] += 1
        src = {sc: base or self.refs[sc] for sc in run.scenes if sc not in scenes}
        hours = st.time_s / SECONDS_PER_HOUR
        here = {sc for sc, b in src.items() if b.solved_in(sc) and b.hours == hours}
        results = {sc: solved[sc] if sc in solved else src[sc].result(sc) for sc in run.scenes}
        out = run.snapshot(st, results, kind, frozenset(solved) | here)
        # a trip behind a scene's latest solve neither checks its bound nor replaces it (the bound runs forward)
        ahead = [sc for sc in scenes if sc not in self.refs or out.hours >= self.refs[sc].hours]
        if run.screen and not tally.full:
            self.broken = tuple(
                sc
                for sc in ahead
                if sc in self.refs and not run.models[sc].bound_holds(self.refs[sc], out, run.radius_m)
            )
            if self.broken:
                tally.solves[why] -= 1  # counted as the violation (the counts add up to the evaluations)
                tally.solves["bound violated"] += 1  # from here on every step is solved
                return out
        self.refs.update(dict.fromkeys(ahead, out))
        return out

    def _solve(self, scene: str, st: ThicknessState):
        model = self.setup.models[scene]
        t0 = time.perf_counter()
        res = model.solve(self.setup.radius_m, st.thickness_left_m, keep_fields=self.setup.keep_fields)
        model.account(self.tally.seconds, res, time.perf_counter() - t0)
        self.tally.scene_solves[scene] += model.counts(res)
        return res

    def carried(
        self, st: ThicknessState, kind: str = "step", exact: dict | None = None, keep: Snapshot | None = None
    ) -> Snapshot:
        """The wear state ``st`` with each scene's values from its latest solve (not solved here; ``exact``:
        a scene's exact values instead, where it needs no solve; ``keep``: a snapshot of ``st`` whose solved
        scenes, and exact values, are kept)."""
        results: dict = {}
        solved: set[str] = set()
        for sc, model in self.setup.models.items():
            if exact and sc in exact:
                results[sc] = exact[sc]
            elif keep is not None and (keep.solved_in(sc) or model.is_exact(keep.result(sc))):
                results[sc] = keep.result(sc)
                solved.update({sc} if keep.solved_in(sc) else ())
            else:
                results[sc] = self.refs[sc].result(sc)
        return self.setup.snapshot(st, results, kind, frozenset(solved))

    def bound_margins(self, st: ThicknessState, prepared: dict) -> dict:
        """Every margin of ``st`` with each scene's demands at their bound from its latest solve."""
        run = self.setup
        results = {
            sc: m.bound(self.refs[sc], prepared[sc], st.thickness_left_m, run.radius_m) for sc, m in run.models.items()
        }
        return run.snapshot(st, results, "step", frozenset(run.scenes)).margins

    def next_snapshot(self, new_state: ThicknessState) -> Snapshot:
        """The snapshot at the end of a step: each scene solved where one of its structural margins could
        trip in the step (and where one does, the step's start too, so a trip is bracketed by solves),
        else the wear state with that scene's latest solve (cases.scenes.screening)."""
        run = self.setup
        if not run.screen or self.tally.full:
            return self.evaluate(new_state, why="margin could trip" if run.screen else "every step")
        prepared = {sc: m.prepare(run.radius_m, new_state.thickness_left_m) for sc, m in run.models.items()}
        open_criteria = [n for n in run.active if n not in self.trips]
        bounded = self.bound_margins(new_state, prepared)
        want = tuple(
            sc
            for sc in run.scenes
            if any(
                bounded[n] <= screening.TRIP_MARGIN
                for n in open_criteria
                if scene_of(n) == sc and criterion(n).structural
            )
        )
        exact = {sc: e for sc, m in run.models.items() if (e := m.exact(prepared[sc])) is not None}
        carried = self.carried(new_state, exact=exact)
        if not want:
            return carried
        end = self.evaluate(new_state, why="margin could trip", scenes=want, base=carried)
        redo = tuple(
            sc
            for sc in want
            if not self.snap.solved_in(sc)
            and any(end.margins[n] <= 0.0 for n in open_criteria if scene_of(n) == sc and criterion(n).structural)
        )
        if redo and not self.broken:
            # a structural trip in the step: its start solved too (that scene), so the root finding starts
            # from solved margins at both ends (as the full loop's); no trip, no solve there
            again = self.evaluate(self.start.wear, self.snap.kind, "margin could trip", scenes=redo, base=self.snap)
            if not self.broken:
                self.snap = self.history[-1] = again
        return end

    # -------------------------------------------------------- the step
    def step_size(self) -> float | None:
        """The next step (s) from the accuracy controls, wear events and the horizon; None when the wear
        has stopped everywhere."""
        run, st = self.setup, self.start
        fastest = float(run.wm.thinning_rate(st.wear).max())
        if fastest <= 0.0:
            return None
        dt = step_bound(run.case, run.limits, fastest, self.history, self.trips, st.dt_prev)
        # end steps on wear events (a layer or the plate worn through at a radius) while such a criterion
        # (thickness) is open; afterwards the edge recedes node by node, an event per node, and the step
        # bounds alone control the step (advance() is exact across events either way)
        waits = any(criterion(n).wear_events and n not in self.trips for n in run.active)
        te = run.wm.time_to_next_event(st.wear) if waits else math.inf
        if te > 0.0:
            dt = min(dt, te)
        return min(dt, st.horizon_s - st.wear.time_s)

    def run(self) -> RunState | str:
        """One wear step and the trips inside it: the state after it, or the reason to stop instead (the
        caller reads ``broken`` first)."""
        run, tally = self.setup, self.tally
        reason = stop_reason(run, self.start, self.trips)
        if reason is not None:
            return reason
        tw = time.perf_counter()
        dt = self.step_size()
        if dt is None:
            tally.seconds["wear"] += time.perf_counter() - tw
            return "wear has stopped everywhere (no sliding on the remaining flight)"
        new_state = run.wm.advance(self.start.wear, dt)
        tally.seconds["wear"] += time.perf_counter() - tw
        try:
            new = self.next_snapshot(new_state)
        except mesh.MeshError as exc:  # a flight worn too far to mesh ends the run
            return f"the worn flight can no longer be meshed ({exc})"
        found = locate_trips(self, new) if not self.broken else []
        if self.broken:
            return "bound violated"
        return self.finish(new_state, new, found, dt)

    def finish(self, new_state: ThicknessState, new: Snapshot, found: list, dt: float) -> RunState:
        """The state after the step: its trips and its end in the history (one entry per time)."""
        if found and not all(new.solved_in(sc) for sc in self.setup.scenes):
            new = self.carried(new_state, keep=new)  # a scene not solved here: its latest solve's (a trip's) values
        # a trip located at the step's own end (a wear event ends the step there) is that step:
        # one history entry per time, so history.csv, the .vtu files and the pvd times agree
        kept = [s for s in sorted(found, key=lambda s: s.hours) if s is not new]
        self.history.extend(kept)
        if not (kept and kept[-1].hours >= new.hours):
            self.history.append(new)
        horizon = self.start.horizon_s
        if found and len(self.trips) == len(found):  # the governing criterion just tripped
            horizon = min(horizon, self.setup.case["life.horizon_factor"] * min(self.trips.values()) * SECONDS_PER_HOUR)
        return RunState(new_state, new, tuple(self.history), dict(self.trips), dict(self.refs), dt, horizon)


def step_bound(case, limits: Limits, fastest_rate: float, history: list, trips: dict, dt_prev: float) -> float:
    """The largest step (s) the accuracy controls allow.

    The fastest-wearing radius that still has material may lose at most
    ``life.max_thickness_step_fraction`` of nominal thickness per step. Every open
    margin may change by at most MARGIN_STEP per step, judged from its rate over the
    last step, and a step grows at most STEP_GROWTH-fold. The wear itself is integrated
    exactly whatever the step (``wear.evolution``); steps only bracket the trips.
    """
    bounds = [
        dt_prev * STEP_GROWTH,
        case["life.max_thickness_step_fraction"] * limits.nominal_thickness_m / fastest_rate,
    ]
    steps = [s for s in history if s.kind in ("step", "start")]
    for name in steps[-1].margins:  # every criterion of the active scenes
        # a structural margin's trend: from its scene's solves, not from its bound
        pair = [s for s in steps if s.solved_in(scene_of(name))] if criterion(name).structural else steps
        if name in trips or len(pair) < 2:
            continue
        a, b = pair[-2], pair[-1]
        span = (b.hours - a.hours) * SECONDS_PER_HOUR
        slope = abs(b.margins[name] - a.margins[name]) / span if span > 0.0 else 0.0
        if slope > 0.0:
            bounds.append(MARGIN_STEP / slope)
    return min(bounds)


def stop_reason(setup: RunSetup, start: RunState, trips: Mapping[str, float]) -> str | None:
    """Why the run stops before a step from ``start`` (its ``trips`` so far), if it does: a trip that ends
    the model's premise, the life (the first trip, unless ``life.locate_all_trips``), the horizon."""
    ended = next((criterion(n).ends_run for n in setup.active if n in trips and criterion(n).ends_run), None)
    if ended:
        return ended
    if trips and not setup.case["life.locate_all_trips"]:
        return FIRST_EVENT
    if start.wear.time_s >= start.horizon_s * (1 - 1e-12):
        return "reached life.max_hours" if not trips else "reached life.horizon_factor x the governing life"
    return None
