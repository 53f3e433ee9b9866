"""The life loop: wear thins the flight step by step, the structure is re-solved on the
worn geometry, and every failure criterion is tracked as a margin over time.

Margins are 1 for a new flight and 0 when the criterion trips; each is
``1 - demand / capacity``:

- ``weld_stress``: linearised membrane + bending stress at the shaft weld against the
  allowable ``material.yield_strength_pa / failure.safety_factor`` (the raw corner peak
  is singular and is never used, see docs/fem.md);
- ``peak_stress``: the largest von Mises stress away from the weld (r - r_i >= 2 t, the
  worn region) against the same allowable;
- ``thickness``: wear used of the allowance, max over r of (t0 - t) / (t0 - f t0), with
  f = ``failure.min_thickness_fraction`` and t0(r) the new flight's thickness (constant for a
  sectional flight, where this is (t0 - t_min) / (t0 - f t0): the thinnest point). Every
  thickness is read in ``flight.thickness_basis``: normal to the carrying face (the sheet,
  the default; wear removes it one to one) or axial;
- ``edge_recession``: (r_a - r_eff) / ``failure.max_edge_recession_m`` (default one particle
  diameter: a gap wider than a particle lets the bulk slip back past the flight);
- ``tip_deflection``: outer-edge deflection / ``failure.max_tip_deflection_m``.

Stepping. The wear state is integrated exactly between events (``wear.evolution``: the
rates do not depend on thickness, so t(r, time) is piecewise linear in time and no step
ever jumps a layer boundary or zero thickness). Steps are bounded by
``life.max_thickness_step_fraction`` of nominal thickness at the fastest-wearing radius
and by the change of every open margin, and end on wear events; they exist to bracket the structural margins. Each trip time
is then located between the two steps that bracket it, to ``life.tolerance_hours``: a
structural one by regula falsi (``wear.roots``), re-evaluating the structure at the trial times; a
geometric one (thickness, edge recession) by bisection on the wear state alone, then one
solve at the trip. The structure is solved only where it can change the answer
(``cases.scenes.screening``, ``life.screening``): at the start, at every trip, at the end, and at
the steps where a bound on the demands (stress ~ t^-2, deflection ~ t^-3 from the last
solve; the peak away from the weld over the region of the thinner root; with ``jam.enabled`` the
jam scene's stresses) lets a structural margin reach zero (the step's start is solved too where
one does trip). With the jam scene each scene is solved only where its own margins need it: a
step, and a structural trip's root finding, solve only the scene whose margin could trip (the
other keeps its latest solve's values, ``Snapshot.solved_in``); the start, every geometric trip
and the end solve both (the jam scene's zeros are exact where the lump passes the gap). A solve
that breaks its scene's bound sends the loop back to the latest step that began with that scene
solved (its checkpoint, a ``cases.life.step.RunState``), solving every scene at every step from there (``on_step`` then sees those steps again);
``LifePrediction.solves`` says how many evaluations ran and why, ``scene_solves`` how many
solves of each scene. The governing criterion is the first to trip, and its trip is the life (a
first event, as ProgPy's predictors end a prediction): the run ends after the step that holds it
(issue 24), and every other criterion is reported as not tripped before the hour the run reached
(``CriterionResult.not_before_hours``: every state up to it was screened or solved), not located.
With ``life.locate_all_trips = true`` the loop goes on, for the other criteria, until every
criterion has tripped, the edge has receded past its limit (the flight no longer carries the bulk,
so the model's premise ends), ``life.horizon_factor`` times the governing life, or as below. Either
way it ends where the wear has stopped everywhere, the flight can no longer be meshed, or at
``life.max_hours``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from wear.evolution import ThicknessState

from .. import scenes
from ..input import adapters
from ..input.inspection import Inspection
from ..input.loader import Case

# the result types live in cases.life.results; re-exported here, where callers have always found them
from .results import (  # noqa: F401
    CRITERIA,
    JAM_CRITERIA,
    SCENE,
    SECONDS_PER_HOUR,
    THICKNESS_DESCRIPTIONS,
    CriterionResult,
    LifePrediction,
    Limits,
    Snapshot,
    checked,
    jam_margins,
    margins,
)
from .step import RunSetup, RunState, Step, Tally


# ---------------------------------------------------------------- set-up
def state_from_inspection(state0: ThicknessState, insp: Inspection) -> ThicknessState:
    """The measured thickness (in the state's basis), resampled on the wear grid, as a worn state."""
    t = np.interp(state0.r_m, insp.radius_m, insp.thickness_m)
    return state0.with_thickness(np.minimum(t, state0.nominal_m), insp.operating_hours * SECONDS_PER_HOUR)


def scene_choices(case: Case, choice=None, choices: dict | None = None) -> dict:
    """The model of every scene the case runs (``cases.scenes``): ``choices`` by scene, ``choice`` the first
    scene's (the operating load's, as ``--model`` pins it), else each scene's own choice."""
    picked = dict(choices or {})
    if choice is not None:
        picked.setdefault(scenes.primary().name, choice)
    return {s.name: picked.get(s.name) or s.choose(case) for s in scenes.active(case)}


# ---------------------------------------------------------------- the loop
def predict_life(
    case: Case,
    *,
    inspection: Inspection | None = None,
    choice=None,
    choices: dict | None = None,
    keep_fields: bool = False,
    progress: bool = False,
    on_step: Callable[[Snapshot], None] | None = None,
) -> LifePrediction:
    """Predict when the flight of ``case`` fails, and by which criterion.

    ``inspection``: start from a measured state instead of a new flight. ``choice``: the operating
    scene's structural model (default: ``cases.scenes.selection.choose``, the case's ``fem.*`` / ``mesh.*``
    keys, or the cheapest model meeting ``accuracy.target``); ``choices``: any scene's model by name
    (:func:`scene_choices`). ``keep_fields``: keep the mesh and stress field of every solve (for the
    ParaView export; the same solves as without, ``cases.scenes.screening``). Every scene the case runs
    (``cases.scenes.active``: the jam scene with ``jam.enabled``) is tracked with its criteria.
    """
    t_start = time.perf_counter()
    seconds = {"wear": 0.0, "mesh": 0.0, "fem": 0.0}
    r = adapters.radial_grid(case)
    tw = time.perf_counter()
    wm, state = adapters.wear_setup(case, r)
    if inspection is not None:
        state = state_from_inspection(state, inspection)
    seconds["wear"] += time.perf_counter() - tw
    chosen = scene_choices(case, choice, choices)
    tm = time.perf_counter()
    active = scenes.active(case)
    models = {s.name: s.build(case, chosen[s.name]) for s in active}
    for model in models.values():
        seconds.update({k: seconds.get(k, 0.0) for k in model.seconds_keys})
    seconds["mesh"] += time.perf_counter() - tm
    setup = RunSetup(
        case=case,
        wm=wm,
        models=models,
        limits=Limits.from_case(case),
        radius_m=r,
        nominal_m=state.nominal_m,
        outer_radius_m=case["flight.outer_radius_m"],
        keep_fields=keep_fields,
        screen=case["life.screening"],
        active=tuple(c.name for s in active for c in s.criteria),
    )
    run = LifeRun(setup, state, seconds)
    with LifeProgress(progress, len(setup.active)) as bar:
        stop = run.run(bar, on_step)
    return run.prediction(stop, t_start)


class LifeRun:
    """One life run: the start (:meth:`begin`), wear steps to the end (:meth:`run`, each a
    ``cases.life.step.Step`` from a frozen ``RunState``), back to a checkpoint after a broken screening
    bound (:meth:`rewound`), the end confirmed by a solve (:meth:`confirm_end`), the result
    (:meth:`prediction`). ``tally`` counts the evaluations, why each ran and the solves per scene.
    """

    def __init__(self, setup: RunSetup, state: ThicknessState, seconds: dict):
        self.setup = setup
        self.tally = Tally(setup.scenes, seconds)
        self.checkpoints: dict[str, RunState] = {}  # per scene, where a rewind restarts (cases.scenes.screening)
        self.state = self.begin(state)

    def begin(self, wear: ThicknessState) -> RunState:
        """The first state: every scene solved, the criteria already tripped there."""
        step = Step(self.setup, self.tally)
        snap = step.evaluate(wear, "start", "start")
        trips = {n: snap.hours for n in self.setup.active if snap.margins[n] <= 0.0}
        return RunState(
            wear, snap, (snap,), trips, dict(step.refs), horizon_s=self.setup.case["life.max_hours"] * SECONDS_PER_HOUR
        )

    def run(self, progress: LifeProgress, on_step: Callable[[Snapshot], None] | None = None) -> str:
        """Step until every criterion has tripped or a reason to stop, then confirm the end with a solve;
        the reason. A solve that breaks a screening bound sends the run back to a checkpoint."""
        while True:
            stop = self.advance(progress, on_step)
            if stop is None:
                continue  # rewound
            if self.confirm_end():
                return stop

    def advance(self, progress: LifeProgress, on_step) -> str | None:
        """Wear steps from ``state`` until a reason to stop (returned) or a broken bound (None, rewound)."""
        while len(self.state.trips) < len(self.setup.active):
            self.checkpoint(self.state)
            step = Step(self.setup, self.tally, self.state)
            out = step.run()
            if step.broken:
                self.state = self.rewound(step.broken, step.history)
                return None
            if isinstance(out, str):
                return out
            self.state = out
            progress.show(out.snap, len(out.trips))
            if on_step is not None:
                on_step(out.snap)
        return "every criterion tripped"

    def checkpoint(self, state: RunState) -> None:
        """The state as each scene solved at its snapshot's restart point (cases.scenes.screening)."""
        for sc in self.setup.scenes:
            if state.snap.solved_in(sc):
                self.checkpoints[sc] = state

    def rewound(self, broken: tuple[str, ...], history: list) -> RunState:
        """The earliest of the ``broken`` scenes' checkpoints: the latest step that began with that scene
        solved, each scene's latest solve as it was then; its history entries as they are now (a step's
        start solved later, to bracket a trip, stays solved)."""
        cp = min((self.checkpoints[sc] for sc in broken), key=lambda c: c.wear.time_s)
        return RunState(
            cp.wear, cp.snap, tuple(history[: len(cp.history)]), cp.trips, cp.refs, cp.dt_prev, cp.horizon_s
        )

    def confirm_end(self) -> bool:
        """A solve at the state the run stopped at (always ``history[-1]``) of every scene it has none of
        (a scene's exact values need none); False when it broke a bound (then the run is rewound)."""
        st, models = self.state, self.setup.models
        last = st.history[-1]
        missing = tuple(sc for sc, m in models.items() if not last.solved_in(sc) and not m.is_exact(last.result(sc)))
        if not missing:
            return True
        step = Step(self.setup, self.tally, st)
        out = step.evaluate(st.wear, last.kind, "end", scenes=missing, base=last)
        if step.broken:
            self.state = self.rewound(step.broken, step.history)
            return False
        self.state = RunState(
            st.wear, out, st.history[:-1] + (out,), st.trips, dict(step.refs), st.dt_prev, st.horizon_s
        )
        return True

    # -------------------------------------------------------- the result
    def prediction(self, stop: str, t_start: float) -> LifePrediction:
        """The prediction after :meth:`run` stopped for ``stop``."""
        setup, tally, st = self.setup, self.tally, self.state
        trips, history, limits, case = st.trips, st.history, setup.limits, setup.case
        desc = limits.describe()
        reached = history[-1].hours  # every criterion not tripped: not before this hour
        criteria = {
            n: CriterionResult(n, desc[n], trips.get(n), float(history[-1].margins[n]), None if n in trips else reached)
            for n in setup.active
        }
        gov = min(trips, key=lambda n: trips[n]) if trips else None
        tally.seconds["total"] = time.perf_counter() - t_start
        setups = {sc: m.summary(history[0].result(sc)) for sc, m in setup.models.items()}
        return LifePrediction(
            radius_m=setup.radius_m,
            nominal_thickness_m=limits.nominal_thickness_m,
            start_hours=history[0].hours,
            history=tuple(history),
            criteria=criteria,
            life_hours=trips.get(gov) if gov else None,
            governing_criterion=gov,
            stop_reason=stop,
            model=setup.models[scenes.primary().name].label,
            tolerance_hours=case["life.tolerance_hours"],
            limits={
                "min_thickness_fraction": case["failure.min_thickness_fraction"],
                "allowable_stress_pa": limits.allowable_stress_pa,
                "max_edge_recession_m": limits.max_edge_recession_m,
                "max_tip_deflection_m": limits.max_tip_deflection_m,
            },
            seconds=tally.seconds,
            evaluations=tally.evaluations,
            hardfacing_thickness_m=st.wear.hardfacing_m,
            thickness_basis=st.wear.thickness_basis,
            nominal_profile_m=setup.nominal_m,
            scene_setups={sc: v for sc, v in setups.items() if v is not None},
            solves={k: v for k, v in tally.solves.items() if v},
            scene_solves=dict(tally.scene_solves),
        )


class LifeProgress:
    """The life-used bar on stderr (tqdm), or nothing when not ``enabled``."""

    def __init__(self, enabled: bool, criteria: int):
        self.bar, self.criteria = None, criteria
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(
                total=100,
                unit="%",
                desc="life used",
                leave=True,
                bar_format="{l_bar}{bar}| {n:.0f}% [{elapsed}] {postfix}",
            )

    def __enter__(self) -> LifeProgress:
        return self

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.close()

    def show(self, snap: Snapshot, tripped: int) -> None:
        """The share of life used (1 - the smallest margin) and where the run is."""
        if self.bar is None:
            return
        used = max(0.0, min(1.0, 1.0 - min(snap.margins.values())))
        self.bar.n = round(100 * used, 1)
        self.bar.set_postfix_str(
            f"{snap.hours:,.0f} h, t_min {snap.min_thickness_m * 1e3:.2f} mm, "
            f"{tripped}/{self.criteria} criteria tripped"
        )
        self.bar.refresh()


def run_design(case: Case) -> dict:
    """One flat result row for a sweep (no outputs written, no progress shown)."""
    pred = predict_life(case)
    return pred.row()
