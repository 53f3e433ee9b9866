"""Model no more than a scene needs: the cheapest model and mesh meeting an accuracy target.

A case may set ``accuracy.target`` (relative, e.g. 0.01). :func:`select` then walks the
ladder of :data:`LADDER`, cheapest first, and takes the first rung whose **estimated**
error meets the target. The estimate is a two-level one: the rung's solution f_h and the
solution on the mesh refined by 2 (h/2), on two states of the scene's flight (new, and
worn to the thickness limit, from the wear model alone, which needs no structure):

    e_h ~ |f_h - f_h/2| / |f_h/2| * 2^p / (2^p - 1),   p = ASSUMED_ORDER = 1.5

(Richardson's estimate of the error of f_h for an order-p method; the orders observed on
this flight are 1.6-2.1 on the levels the choice uses, 5x1 to 40x8, and fall to 1.4 for
the tip deflection on the finest, 20x4-80x16, where the clamp-corner singularity sets
the rate: docs/study.md),
for the weld stress and the tip deflection, the worst of the two quantities and states.

A scene with features a cheap model cannot represent gets a richer model family:

- ``fem.model = "turns"`` (the end turns of a real screw, open ends) or ``"turn"``: a
  helical-periodic sector cannot represent the ends, so the ladder is that model's own;
  its cross-section error is estimated on the sector with the same cross-section mesh
  (the helically invariant interior of the same discretisation; a full-turn h/2 solve
  would cost 8x the model itself).
- axially varying wear would need whole turns too; the wear state of this version is a
  function of radius only (``wear.evolution``), so no scene has it yet (``scene_features``).
- the closed-form plate is admitted only within its validity
  (``fem.plate.plate_validity_warnings`` empty: pitch 0 and t / (r_a - r_i) <= 0.2); its
  estimate is the difference to the cheapest FE rung meeting the target plus that rung's
  own estimate (two adjacent rungs of the ladder).

A pinned model (``--model``, or ``fem.model`` without a target) still gets its estimate
from :func:`estimate`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case
from . import registry
from .ladder import LADDER, TURN_LEVELS, Rung, rung_of
from .models import ModelChoice, load_cases, make_model

#: Order assumed in the two-level estimate (observed on the LX-200 flight: 1.6-2.1 on 5x1..40x8, 1.4 finer).
ASSUMED_ORDER = 1.5
#: Richardson factor 2^p / (2^p - 1) that turns |f_h - f_h/2| into an estimate of f_h's error.
RICHARDSON_FACTOR = 2.0**ASSUMED_ORDER / (2.0**ASSUMED_ORDER - 1.0)
#: Quantities the estimate (and the target) is about.
QUANTITIES = ("weld_stress_pa", "tip_deflection_m")


@dataclass(frozen=True)
class Estimate:
    """A model choice and its estimated relative error."""

    choice: ModelChoice
    relative_error: float  # worst over QUANTITIES and states
    errors: dict  # quantity -> estimated relative error
    method: str  # how it was estimated
    reason: str  # why this model family
    target: float | None = None
    values: dict = field(default_factory=dict)  # quantity -> value of the chosen rung (worn state)
    seconds: float = 0.0

    @property
    def meets_target(self) -> bool | None:
        return None if self.target is None else bool(self.relative_error <= self.target)

    def describe(self) -> str:
        """One line for the terminal."""
        e = self.errors
        text = (
            f"estimated model error {self.relative_error:.2%} (weld stress {e['weld_stress_pa']:.2%}, tip "
            f"deflection {e['tip_deflection_m']:.2%}; {self.method})"
        )
        if self.target is not None:
            text += f"; target {self.target:.2%} {'met' if self.meets_target else 'NOT met'}"
        return text

    def summary(self) -> dict:
        return {
            "model": self.choice.label,
            "estimated_relative_error": self.relative_error,
            "estimated_errors": dict(self.errors),
            "target": self.target,
            "meets_target": self.meets_target,
            "method": self.method,
            "reason": self.reason,
            "seconds": self.seconds,
        }


# ---------------------------------------------------------------- the scene
def scene_features(case: Case) -> dict[str, str]:
    """Features of the scene a helical-periodic sector cannot represent (name -> why)."""
    out = {}
    if case["fem.model"] == "turns":
        out["end_turns"] = (
            f"fem.model = 'turns' ({case['fem.turns']} open turns): the end turns of the "
            "screw, which a helical-periodic sector cannot represent"
        )
    elif case["fem.model"] == "turn":
        out["whole_turn"] = "fem.model = 'turn': a translation-periodic whole turn was asked for"
    # axially varying wear: none in this version (wear.evolution's state is t(r) only)
    return out


def plate_admissible(case: Case) -> list[str]:
    """Why the closed-form plate may not represent this scene (empty: admissible)."""
    from fem.plate import plate_validity_warnings

    return plate_validity_warnings(
        case["flight.pitch_m"], case["flight.inner_radius_m"], case["flight.outer_radius_m"], case["flight.thickness_m"]
    )


def scene_states(case: Case) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, radius_m, thickness_m): the new flight and the flight worn to the thickness limit.

    The worn state comes from the wear model alone (its rates do not depend on the
    structure): the time at which the thinnest point reaches ``failure.min_thickness_fraction``.
    """
    r = adapters.radial_grid(case)
    if not adapters.has_wear(case):  # the flat verification annulus without a wear rate: new only
        return [("new", r, adapters.nominal_thickness(case, r))]
    wm, st = adapters.wear_setup(case, r)
    out = [("new", r, st.thickness_left_m)]
    target = case["failure.min_thickness_fraction"] * float(st.nominal_m.min())
    dt = wm.time_to_thickness(st, target)
    if math.isfinite(dt) and dt > 0.0:
        out.append(("worn", r, wm.advance(st, dt).thickness_left_m))
    return out


# ---------------------------------------------------------------- evaluation
class _Evaluator:
    """Evaluates rungs on the scene's states, each rung once."""

    def __init__(self, case: Case, states=None):
        self.case = case
        self.load_cases = load_cases(case)
        self.states = scene_states(case) if states is None else states
        self._cache: dict[Rung, dict] = {}

    def values(self, rung: Rung) -> dict:
        """quantity -> array over the states."""
        if rung not in self._cache:
            model = make_model(self.case, self.load_cases, rung.choice(self.case))
            rows = [model.evaluate(r, t) for _, r, t in self.states]
            self._cache[rung] = {q: np.array([getattr(s, q) for s in rows]) for q in QUANTITIES}
        return self._cache[rung]


def two_level(coarse: dict, fine: dict) -> dict:
    """quantity -> estimated relative error of the coarse solution (worst over the states)."""
    return {q: float(np.max(np.abs(coarse[q] - fine[q]) / np.abs(fine[q])) * RICHARDSON_FACTOR) for q in QUANTITIES}


def _estimate_fe(ev: _Evaluator, rung: Rung) -> tuple[dict, str]:
    probe = rung.as_sector() if rung.model != "sector" else rung
    errs = two_level(ev.values(probe), ev.values(probe.finer()))
    how = (
        f"two-level: {probe.label} against {probe.finer().mesh} (h/2), "
        f"x {RICHARDSON_FACTOR:.3f} (order {ASSUMED_ORDER:g})"
    )
    if probe is not rung:
        how += f"; the {rung.model_label} cross-section error estimated on the sector with the same mesh"
    return errs, how


def estimate(
    case: Case,
    choice: ModelChoice,
    target: float | None = None,
    *,
    _ev: _Evaluator | None = None,
    reason: str = "pinned",
) -> Estimate:
    """The estimated relative error of ``choice`` on ``case`` (a pinned model)."""
    t0 = time.perf_counter()
    ev = _ev or _Evaluator(case)
    rung = rung_of(choice)
    if rung.model == "plate":
        # the FE rung compared with must be several times more accurate than the target itself
        fe = next((r for r in LADDER if max(_estimate_fe(ev, r)[0].values()) <= 0.25 * (target or 0.01)), LADDER[-1])
        fe_err, _ = _estimate_fe(ev, fe)
        pv, fv = ev.values(rung), ev.values(fe)
        errs = {q: float(np.max(np.abs(pv[q] - fv[q]) / np.abs(fv[q]))) + fe_err[q] for q in QUANTITIES}
        how = f"two rungs: plate against {fe.label} plus that rung's own estimate"
    else:
        errs, how = _estimate_fe(ev, rung)
    vals = {q: float(ev.values(rung)[q][-1]) for q in QUANTITIES} if rung.model in ("plate", "sector") else {}
    return Estimate(
        choice=choice,
        relative_error=max(errs.values()),
        errors=errs,
        method=how,
        reason=reason,
        target=target,
        values=vals,
        seconds=time.perf_counter() - t0,
    )


def candidates(case: Case) -> tuple[list[Rung], str]:
    """The ladder this scene needs, cheapest first, and why."""
    feats = scene_features(case)
    if "end_turns" in feats or "whole_turn" in feats:
        model = "turns" if "end_turns" in feats else "turn"
        turns = case["fem.turns"] if model == "turns" else 1
        el = case["fem.element"]
        return ([Rung(model, el, nr, nl, turns) for nr, nl in TURN_LEVELS], "; ".join(feats.values()))
    out = list(LADDER)
    why = "helical-periodic sector: the wear and the load vary with radius only"
    bad = plate_admissible(case)
    if not bad:
        out.insert(0, Rung("plate", ""))
        why = "flat annulus within plate validity: the closed-form plate is admitted first"
    else:
        why += "; plate refused: " + bad[0].split(";")[0]
    return out, why


def choose(case: Case, pinned: ModelChoice | None = None) -> tuple[ModelChoice, Estimate | None]:
    """The one model-choice policy (``flightlife life``, ``flightlife stress``, ``predict_life``).

    The ``pinned`` model (``--model`` / ``--element``) if any; else, when the case sets
    ``accuracy.target``, the cheapest model meeting it (:func:`select`, which solves the
    ladder and returns its :class:`Estimate`); else the case's ``fem.*`` / ``mesh.*`` model.
    The Estimate is None unless the choice needed one (:func:`choose_estimated` makes it).
    """
    if pinned is None and case["accuracy.target"] is not None:
        est = select(case)
        return est.choice, est
    return pinned or ModelChoice.from_case(case), None


def choose_estimated(case: Case, pinned: ModelChoice | None = None) -> Estimate:
    """:func:`choose`, with the estimated error of the model chosen."""
    choice, est = choose(case, pinned)
    return est or estimate(case, choice, case["accuracy.target"])


def select(case: Case, target: float | None = None) -> Estimate:
    """The cheapest rung whose estimated error meets ``target`` (default ``accuracy.target``)."""
    t0 = time.perf_counter()
    target = case["accuracy.target"] if target is None else target
    if target is None:
        raise CaseError("accuracy.target = None: select() needs a target, allowed (0, 0.5]")
    ev = _Evaluator(case)
    rungs, why = candidates(case)
    for rung in rungs:  # never empty (candidates)
        est = estimate(case, rung.choice(case), target, _ev=ev, reason=why)
        if est.relative_error <= target:
            break
    else:
        est = replace(est, reason=why + f"; no rung met the target {target:g}: the finest is used")
    return replace(est, seconds=time.perf_counter() - t0)


#: Criteria whose demand is a structural result, and the quantity of the estimate behind it.
STRUCTURAL = {"weld_stress": "weld_stress_pa", "tip_deflection": "tip_deflection_m", "peak_stress": None}


def life_error(pred, est: Estimate) -> float | None:
    """Estimated relative error of ``pred.life_hours`` due to the structural model's error.

    A geometric governing criterion (thickness, edge recession) does not depend on the
    structural model: 0. Another scene's criterion (the jam's) depends on that scene's model, whose
    error is not the estimated one: None (not estimated). A structural one trips when its margin m = 1 - D / C reaches 0;
    a relative error e of the demand D moves the trip by e / |dm/dt| (first order), so the
    life's relative error is e / (life |dm/dt|), the slope taken over the steps that
    bracket the trip. It is large when the demand changes slowly with wear.
    """
    gov = pred.governing_criterion
    if gov is None or pred.life_hours is None or registry.scene_of(gov) != registry.primary().name:
        return None  # another scene's criterion: that scene's model, not the one estimated here
    if gov not in STRUCTURAL:
        return 0.0
    q = STRUCTURAL[gov]
    e = est.errors[q] if q else est.relative_error
    steps = [s for s in pred.history if s.kind in ("start", "step")]
    before = [s for s in steps if s.hours <= pred.life_hours]
    after = [s for s in steps if s.hours > pred.life_hours]
    if not before or not after:
        return math.inf
    a, b = before[-1], after[0]
    slope = abs(b.margins[gov] - a.margins[gov]) / (b.hours - a.hours)
    span = pred.life_hours - pred.start_hours
    return math.inf if slope == 0.0 or span <= 0.0 else e / (span * slope)


# ---------------------------------------------------------------- moved
#: Names that moved (issue 21): the per-scene model choice to each scene, the ladder to its own module.
MOVED = {
    "choose_scene": "cases.scenes.choose_scene",
    "select_jam": "cases.scenes.jam.select_jam",
    "jam_ladder": "cases.scenes.jam.jam_ladder",
    "JAM_REASON": "cases.scenes.jam.JAM_REASON",
    "JAM_QUANTITIES": "cases.scenes.jam.JAM_QUANTITIES",
    "SCENES": "cases.scenes.names()",
    "LEVELS": "cases.scenes.ladder.LEVELS",
    "ELEMENT_NAMES": "cases.scenes.ladder.ELEMENT_NAMES",
}


def __getattr__(name: str):
    if name in MOVED:
        raise AttributeError(f"cases.scenes.selection.{name} moved to {MOVED[name]} (issue 21)")
    raise AttributeError(f"module 'cases.scenes.selection' has no attribute {name!r}")
