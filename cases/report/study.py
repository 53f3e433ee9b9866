"""The model ladder study: error against wall time of every structural model and mesh.

Evaluated on the scene's worn state at failure (``predict_life`` of the case as it is:
the state of its governing trip). Every point of the ladder (:func:`ladder`) is timed
and compared with a converged reference:

- the reference is the finest solution of the reference family (helical-periodic sector,
  HexS2, levels ``cases.scenes.ladder.LEVELS``), extrapolated by Richardson from its three
  finest levels when the observed order p = log2(d1 / d2) is sane (monotone differences,
  0.5 < p < 6; else the finest value itself); the order and the other families' own
  extrapolations (their spread is the reference's uncertainty) are reported;
- the weld stress and the tip deflection errors are relative to that reference;
- the life: the default case's governing criterion (``thickness``) is geometric, so every
  model predicts the same life by construction; to make the life error informative the
  study also runs a *tip-deflection-governed variant*: ``failure.max_tip_deflection_m``
  is set to the reference tip deflection of the flight worn to half the governing life,
  so the reference model trips at exactly that time (the tip deflection grows
  monotonically with wear); each point's life is its own ``predict_life`` run of that
  variant. (A weld-stress variant would be ill-posed here: the weld stress changes by
  only 3.6 % over the whole life and then falls as the edge wears away.)

The point of the chart is the Pareto front of (wall seconds per evaluation, structural
error) and where the automatic choice (``cases.scenes.selection.select`` at the study target)
lies on it.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, cast

import numpy as np

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case
from ..life import LifePrediction, Snapshot, predict_life
from ..scenes.ladder import ELEMENT_NAMES, LEVELS, Rung, rung_of
from ..scenes.models import ModelChoice, load_cases, make_model
from ..scenes.selection import select
from .pareto import pareto_front

if TYPE_CHECKING:
    from fem import StressResult

COLUMNS = (
    "model",
    "element",
    "mesh",
    "radial_elements",
    "thickness_layers",
    "turns",
    "dofs",
    "wall_s",
    "wall_cold_s",
    "weld_stress_pa",
    "tip_deflection_m",
    "weld_error",
    "tip_error",
    "error",
    "life_h",
    "life_error",
    "life_tip_h",
    "life_tip_error",
    "life_wall_s",
    "on_front",
    "chosen",
    "case_default",
    "note",
)


@dataclass(frozen=True)
class Point:
    """One measured rung."""

    rung: Rung
    dofs: int
    wall_s: float  # median wall time of one evaluation (all load cases), topology cached
    wall_cold_s: float  # the first evaluation (mesh build and topology included)
    weld_stress_pa: float
    tip_deflection_m: float
    life_h: float = math.nan
    life_tip_h: float = math.nan
    life_wall_s: float = math.nan
    note: str = ""


@dataclass(frozen=True)
class Reference:
    weld_stress_pa: float
    tip_deflection_m: float
    order_weld: float
    order_tip: float
    extrapolated: dict
    family: str
    spread: dict  # other families' extrapolations, relative to the reference
    life_h: float
    life_tip_h: float
    tip_limit_m: float
    state_hours: float


@dataclass(frozen=True)
class StudyResult:
    points: tuple
    reference: Reference
    chosen: Rung
    case_default: Rung
    target: float
    front: tuple  # indices of points on the Pareto front
    seconds: float
    quick: bool
    meta: dict = field(default_factory=dict)

    def errors(self, p: Point) -> dict:
        ref = self.reference
        w = abs(p.weld_stress_pa / ref.weld_stress_pa - 1.0)
        t = abs(p.tip_deflection_m / ref.tip_deflection_m - 1.0)
        le = abs(p.life_h / ref.life_h - 1.0) if math.isfinite(p.life_h) else math.nan
        lt = abs(p.life_tip_h / ref.life_tip_h - 1.0) if math.isfinite(p.life_tip_h) else math.inf
        return {"weld_error": w, "tip_error": t, "error": max(w, t), "life_error": le, "life_tip_error": lt}

    def rows(self) -> list[dict]:
        out = []
        for i, p in enumerate(self.points):
            r = p.rung
            row = {
                "model": r.model_label,
                "element": r.element,
                "mesh": r.mesh,
                "radial_elements": r.radial_elements if r.model != "plate" else "",
                "thickness_layers": r.thickness_layers if r.model != "plate" else "",
                "turns": r.turns if r.model == "turns" else (1 if r.model == "turn" else ""),
                "dofs": p.dofs,
                "wall_s": p.wall_s,
                "wall_cold_s": p.wall_cold_s,
                "weld_stress_pa": p.weld_stress_pa,
                "tip_deflection_m": p.tip_deflection_m,
                "life_h": p.life_h,
                "life_tip_h": p.life_tip_h,
                "life_wall_s": p.life_wall_s,
                "on_front": i in self.front,
                "chosen": r == self.chosen,
                "case_default": r == self.case_default,
                "note": p.note,
            }
            row.update(self.errors(p))
            if math.isnan(p.life_tip_h):
                row["life_tip_error"] = math.nan
            out.append(row)
        return out


# ---------------------------------------------------------------- the ladder
def ladder(quick: bool) -> list[Rung]:
    """Every point: plate, sectors (4 elements, coarse to fine), full turn, open turns."""
    levels = LEVELS[:3] if quick else LEVELS[:4]
    out = [Rung("plate", "")]
    for el in ELEMENT_NAMES:
        out += [Rung("sector", el, nr, nl) for nr, nl in levels]
    out.append(Rung("sector", "HexS2", *LEVELS[3 if quick else 4]))  # the reference family's finest
    if not quick:
        out.append(Rung("sector", "TetP1", *LEVELS[4]))  # locking persists on the finest mesh
    out.append(Rung("turn", "HexS2", 5, 1))
    out += [Rung("turns", "HexS2", 5, 1, n) for n in ((1, 2) if quick else (1, 2, 3))]
    if not quick:
        out += [Rung("turn", "HexS2", 10, 2), Rung("turns", "HexS2", 10, 2, 3)]
    return out


def richardson(values) -> tuple[float, float, bool]:
    """(extrapolated value, observed order, used) from the three finest of a 2x refinement sequence."""
    f1, f2, f3 = (float(v) for v in values[-3:])
    d1, d2 = f2 - f1, f3 - f2
    if d1 == 0.0 or d2 == 0.0 or d1 * d2 < 0.0:
        return f3, math.nan, False
    p = math.log2(abs(d1) / abs(d2))
    if not 0.5 < p < 6.0:
        return f3, p, False
    return f3 + d2 / (2.0**p - 1.0), p, True


def _measure(case: Case, lcs, rung: Rung, radius, thickness, repeats: int, say) -> Point:
    """``rung`` on the worn state: its DOFs, its first (cold) and median wall time, its weld stress and tip."""
    t0 = time.perf_counter()
    model = make_model(case, lcs, rung.choice(case))
    s = model.evaluate(radius, thickness, keep_fields=True)
    cold = time.perf_counter() - t0
    dofs = 0 if s.fields is None else int(cast("tuple[object, StressResult]", s.fields)[1].dofs)  # keep_fields
    times = []
    for _ in range(repeats):
        t1 = time.perf_counter()
        model.evaluate(radius, thickness)
        times.append(time.perf_counter() - t1)
    p = Point(rung, dofs, statistics.median(times), cold, float(s.weld_stress_pa), float(s.tip_deflection_m))
    say(
        f"{rung.label:28s} {p.dofs:7d} DOFs {p.wall_s * 1e3:9.1f} ms  weld {p.weld_stress_pa / 1e6:.5f} MPa  "
        f"tip {p.tip_deflection_m * 1e6:.5f} um"
    )
    return p


def _life(case: Case, rung: Rung) -> tuple[float, float, float]:
    """(governing life as the case is, tip-criterion trip of the variant, wall s) of one run."""
    t0 = time.perf_counter()
    pred = predict_life(case, choice=rung.choice(case))
    gov = pred.criteria["thickness"].trip_hours
    tip = pred.criteria["tip_deflection"].trip_hours
    return (math.nan if gov is None else gov), (math.nan if tip is None else tip), time.perf_counter() - t0


def check_wears(case: Case) -> None:
    """The study measures the flight worn to failure: refuse, at once, a case that does not wear
    (every duty point below the critical speed, or at 0 rpm: the bulk co-rotates, Eq. 6)."""
    import wear

    wc = adapters.wear_case(case)
    rate = wear.average_rates(wc.flight, wc.bulk, wc.duty, wc.archard, wc.kinematics).area_weighted_m_per_s
    if rate > 0.0:
        return
    speeds = ", ".join(f"{d.speed_rpm:g}" for d in case.duty)
    if all(d.speed_rpm == 0.0 for d in case.duty):
        raise CaseError(
            f"operation.speed_rpm = {speeds}: the screw does not turn, so the flight does not wear and "
            "there is no worn state at failure to study; allowed a speed > 0"
        )
    kin = wc.kinematics
    crit = (
        float(wear.ring_critical_rpm(wc.flight, wc.bulk, case["operation.fill"], kin))
        if kin.bulk_rotation == "ring"
        else float(wear.critical_speed_rpm(np.array([wc.flight.outer_radius_m]), wc.flight, wc.bulk, kin)[0])
    )
    raise CaseError(
        f"operation.speed_rpm = {speeds}: the flight does not wear there (below the critical speed "
        f"{crit:.1f} rpm at r_a, the bulk turns with the flight), so there is no worn state at failure "
        f"to study; allowed a speed above {crit:.1f} rpm"
    )


def _excluded(case: Case, rung: Rung) -> str:
    """Why ``rung`` cannot be on the Pareto front ('' if it can): refused by the tool, or outside
    its validity for this flight."""
    if rung.element == "TetP1":
        return "not a choice: refused by stress and life (linear tetrahedra lock in bending)"
    if rung.model == "plate":
        from ..scenes.selection import plate_admissible

        if plate_admissible(case):
            return "not a choice: outside its validity (the closed plate ignores the pitch of this helicoid)"
    return ""


def run_study(
    case: Case, quick: bool = False, target: float | None = None, life_budget_s: float | None = None, log=None
) -> StudyResult:
    """Measure the ladder on ``case``'s worn state at failure; see the module docstring."""
    t_all = time.perf_counter()
    say = log or (lambda msg: None)
    target = target if target is not None else (case["accuracy.target"] or 0.01)
    life_budget_s = life_budget_s if life_budget_s is not None else (1.0 if quick else 60.0)
    base, fail = worn_state(case, say)
    lcs = load_cases(case)
    chosen_rung = rung_of(select(case, target).choice)
    case_default = rung_of(ModelChoice.from_case(case))
    rungs = ladder(quick)
    for extra in (chosen_rung, case_default):
        if extra not in rungs:
            rungs.append(extra)
    measured = [_measure(case, lcs, rung, base.radius_m, fail.thickness_m, 3 if quick else 5, say) for rung in rungs]
    ref_fam = _family(measured, "HexS2")
    t_half_h, tip_limit, variant = _tip_variant(case, lcs, ref_fam, fail, base.radius_m)
    ref = _reference(measured, ref_fam, fail.hours, t_half_h, tip_limit, say)
    lived = _lives(measured, variant, life_budget_s, (chosen_rung, case_default, ref_fam[-1].rung), say)
    points = tuple(replace(p, note="; ".join(x for x in (p.note, _excluded(case, p.rung)) if x)) for p in lived)
    res = StudyResult(
        points=points,
        reference=ref,
        chosen=chosen_rung,
        case_default=case_default,
        target=target,
        front=(),
        seconds=0.0,
        quick=quick,
        meta={"governing_criterion": base.governing_criterion, "failure_hours": fail.hours},
    )
    # a model the tool refuses, or one outside its validity, is measured and drawn but is no choice
    errs = [math.inf if _excluded(case, p.rung) else res.errors(p)["error"] for p in points]
    return replace(
        res, front=tuple(pareto_front([p.wall_s for p in points], errs)), seconds=time.perf_counter() - t_all
    )


def worn_state(case: Case, say) -> tuple[LifePrediction, Snapshot]:
    """The case's life as it is and its state at failure, the state the study measures; refused at once
    for a flight that does not wear, fails when new or never fails."""
    check_wears(case)
    base = predict_life(case)
    if base.life_hours is None or base.life_hours <= 0.0:
        why = "fails when new" if base.life_hours is not None else f"no criterion trips ({base.stop_reason})"
        raise CaseError(
            f"study of {case.source or 'the case'}: {why}; allowed a case whose flight wears to a "
            "failure after a positive time (the study measures that worn state)"
        )
    fail = base.history[base.failure_index()]
    say(
        f"worn state at failure: {fail.hours:,.1f} h ({base.governing_criterion}), t_min "
        f"{fail.min_thickness_m * 1e3:.2f} mm"
    )
    return base, fail


def _family(points: list[Point], element: str) -> list[Point]:
    """The sector rungs of ``element``, coarse to fine."""
    seq = [p for p in points if p.rung.model == "sector" and p.rung.element == element]
    return sorted(seq, key=lambda p: p.rung.radial_elements)


def _reference(
    points: list[Point], ref_fam: list[Point], failure_hours: float, t_half_h: float, tip_limit_m: float, say
) -> Reference:
    """Richardson on the reference family (sector HexS2), the other families' extrapolations as the spread,
    and the tip-governed variant's trip (half the life) and limit."""
    weld_ref, p_weld, _ = richardson([p.weld_stress_pa for p in ref_fam])
    tip_ref, p_tip, _ = richardson([p.tip_deflection_m for p in ref_fam])
    spread = {}
    for el in ("Hex2", "TetP2"):
        fam = _family(points, el)
        w, pw, _ = richardson([p.weld_stress_pa for p in fam])
        t, pt, _ = richardson([p.tip_deflection_m for p in fam])
        spread[el] = {"weld": w / weld_ref - 1.0, "tip": t / tip_ref - 1.0, "order_weld": pw, "order_tip": pt}
    spread_text = "; ".join(f"{el} weld {v['weld']:+.3%}, tip {v['tip']:+.3%}" for el, v in spread.items())
    say(
        f"reference: weld {weld_ref / 1e6:.6f} MPa (order {p_weld:.2f}), tip {tip_ref * 1e6:.6f} um "
        f"(order {p_tip:.2f}); other families' extrapolations against it: {spread_text}"
    )
    return Reference(
        weld_stress_pa=weld_ref,
        tip_deflection_m=tip_ref,
        order_weld=p_weld,
        order_tip=p_tip,
        extrapolated={"weld": weld_ref != ref_fam[-1].weld_stress_pa, "tip": tip_ref != ref_fam[-1].tip_deflection_m},
        family=f"sector HexS2, levels {[p.rung.mesh for p in ref_fam]}",
        spread=spread,
        life_h=failure_hours,
        life_tip_h=t_half_h,
        tip_limit_m=tip_limit_m,
        state_hours=failure_hours,
    )


def _tip_variant(case, lcs, ref_fam, fail, r):
    """The tip-governed variant: its tip limit is the reference's tip at half the governing life, so the
    reference trips there; (half the life, the limit, the variant case)."""
    t_half_h = 0.5 * fail.hours
    wm, st = adapters.wear_setup(case, r)
    half = wm.advance(st, t_half_h * 3600.0).thickness_left_m
    tips = []
    for rung in [p.rung for p in ref_fam]:
        m = make_model(case, lcs, rung.choice(case))
        tips.append(m.evaluate(r, half).tip_deflection_m)
    tip_limit, _, _ = richardson(tips)
    variant = case.with_overrides(
        {"failure.max_tip_deflection_m": tip_limit, "life.horizon_factor": min(1000.0, 1.25 * fail.hours / t_half_h)}
    )
    return t_half_h, tip_limit, variant


def _lives(points, variant, life_budget_s: float, always, say) -> list:
    """Each point with its life on the variant (its governing and tip-governed lives and wall time), except
    where about 30 evaluations would exceed ``life_budget_s`` (``always``: the rungs that run anyway)."""
    out = []
    for p in points:
        est = p.wall_cold_s + 30 * p.wall_s  # about 30 evaluations per life run
        if est > life_budget_s and p.rung not in always:
            out.append(replace(p, note=f"life not run (about {est:.0f} s > budget {life_budget_s:g} s)"))
            continue
        lh, lt, lw = _life(variant, p.rung)
        out.append(replace(p, life_h=lh, life_tip_h=lt, life_wall_s=lw))
        say(f"  life {p.rung.label:24s} {lh:10.2f} h, tip-governed {lt:10.2f} h ({lw:.1f} s)")
    return out
