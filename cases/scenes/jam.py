"""The jam scene: a lump wedged between the worn edge and the casing at the drive's torque limit.

The physics and the model are ``cases.scenes.jam_model`` (one open turn refined near the lump, never a sector:
:data:`JAM_REASON`); this module is the scene around it: its criteria (the linearised stress under
the lump and at the weld, against the allowable), its model choice (the case's ``jam.*`` mesh, or with
``accuracy.target`` the cheapest rung of :func:`jam_ladder` meeting it, :func:`select_jam`), its
screening bound (``cases.scenes.screening.jam_bounds``; where the lump passes the gap the scene's demands
are exactly 0, no solve) and its set-up in the summary. On with ``jam.enabled`` (the default) on a helicoid.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..input.errors import CaseError
from . import screening
from .base import Criterion, Scene, SceneModel, WearView

CRITERIA = (
    Criterion("jam_patch_stress", lambda lim: f"jam: stress under the lump <= {lim.allowable_stress_pa / 1e6:.4g} MPa"),
    Criterion("jam_weld_stress", lambda lim: f"jam: weld stress <= {lim.allowable_stress_pa / 1e6:.4g} MPa"),
)
#: Why the jam scene never runs on a sector (or any periodic model).
JAM_REASON = (
    "the jam is one lump on one turn, a local load: a helical-periodic sector (or a periodic turn) "
    "would repeat it on every sector (every turn); one open turn refined near the patch"
)
#: The demands the jam model's error estimate compares.
JAM_QUANTITIES = ("patch_stress_pa", "weld_stress_pa")


def jam_margins(limits, patch_stress_pa: float, weld_stress_pa: float) -> dict:
    """The jam scene's margins, 1 - demand / allowable."""
    return {
        "jam_patch_stress": 1.0 - patch_stress_pa / limits.allowable_stress_pa,
        "jam_weld_stress": 1.0 - weld_stress_pa / limits.allowable_stress_pa,
    }


def jam_ladder():
    """The jam models, cheapest first (``cases.scenes.jam_model.JamChoice``): one open turn, every size halved per rung."""
    from .jam_model import JamChoice

    base = JamChoice(4, 1, 2)
    return (base, base.finer(), base.finer().finer())


def select_jam(case, target: float | None = None, ladder=None) -> tuple[object, dict]:
    """(JamChoice, {"errors", "method", "reason"}): the first rung of ``ladder`` (default
    :func:`jam_ladder`) whose two-level estimate (the rung against its own ``finer()``, on the
    new and the worn flight, x RICHARDSON_FACTOR) of the patch and weld stress meets ``target``."""
    from .jam_model import JamModel, JamSetup
    from .selection import RICHARDSON_FACTOR, scene_states

    target = case["accuracy.target"] if target is None else target
    if target is None:
        raise CaseError("accuracy.target = None: select_jam() needs a target, allowed (0, 0.5]")
    setup = JamSetup.from_case(case)
    states = scene_states(case)
    cache: dict = {}

    def values(ch):
        if ch not in cache:
            m = JamModel(case, setup, ch)
            rows = [m.evaluate(r, t) for _, r, t in states]
            cache[ch] = {q: np.array([getattr(s, q) for s in rows]) for q in JAM_QUANTITIES}
        return cache[ch]

    for ch in list(ladder or jam_ladder()):
        fine = values(ch.finer())
        coarse = values(ch)
        errs = {
            q: float(np.max(np.abs(coarse[q] - fine[q]) / np.maximum(np.abs(fine[q]), 1e-30))) * RICHARDSON_FACTOR
            for q in JAM_QUANTITIES
        }
        if max(errs.values()) <= target:
            break
    return ch, {
        "errors": errs,
        "method": f"two-level: {ch.label} against its h/2, x {RICHARDSON_FACTOR:.3f}",
        "reason": JAM_REASON,
        "target": target,
    }


class JamSceneModel(SceneModel):
    """``cases.scenes.jam_model.JamModel`` as a scene: solved only where the lump wedges."""

    seconds_keys = ("jam",)

    def __init__(self, case, model):
        self.model = model
        self.outer_radius_m = case["flight.outer_radius_m"]

    @property
    def label(self) -> str:
        return self.model.choice.label

    def solve(self, radius_m, thickness_m, keep_fields: bool = False):
        return self.model.evaluate(radius_m, thickness_m, keep_fields=keep_fields)

    def counts(self, result) -> bool:
        return result.patch is not None  # a lump that passes the gap needs no solve

    def account(self, seconds: dict, result, elapsed_s: float) -> None:
        seconds["jam"] = seconds.get("jam", 0.0) + elapsed_s

    def prepare(self, radius_m, thickness_m):
        return self.model.prepare(radius_m, thickness_m)  # the lump's patch (None: it passes the gap)

    def exact(self, prepared):
        return self.model.passing() if prepared is None else None

    def is_exact(self, result) -> bool:
        return result.patch is None

    def margins(self, limits, wear: WearView, result) -> dict:
        return jam_margins(limits, result.patch_stress_pa, result.weld_stress_pa)

    def bound(self, ref, prepared, thickness_m, radius_m):
        rj = ref.result(SCENE.name)
        return replace(
            rj,
            patch=prepared,
            **screening.jam_bounds(rj, ref.thickness_m, prepared, thickness_m, self.model.floor_m, radius_m),
        )

    def bound_holds(self, ref, solved, radius_m) -> bool:
        return screening.jam_bound_holds(
            ref.result(SCENE.name),
            ref.thickness_m,
            solved.result(SCENE.name),
            solved.thickness_m,
            self.model.floor_m,
            radius_m,
        )

    def summary(self, first_result) -> dict:
        return {"model": self.label, "dofs": first_result.dofs, **self.model.setup.summary(self.outer_radius_m)}


class JamScene(Scene):
    name = "jam"
    criteria = CRITERIA
    help = (
        "a lump at the drive's torque limit on the outer edge (cases.scenes.jam_model; one open turn, never a sector)"
    )
    blas_one_thread = True

    def enabled(self, case) -> bool:
        """With ``jam.enabled`` (the default) on a helicoid: a flat flight (pitch 0) has no inclined face for
        the lump to wedge against, so no jam scene (``cases.scenes.jam_model.JamModel`` refuses one)."""
        return bool(case["jam.enabled"]) and case["flight.pitch_m"] > 0.0

    def choose(self, case, pinned=None):
        """A ``cases.scenes.jam_model.JamChoice``, never a sector (:data:`JAM_REASON`): the case's ``jam.*`` mesh, or
        with ``accuracy.target`` :func:`select_jam`'s. A pinned model is refused (it is the operating scene's)."""
        if pinned is not None:
            raise CaseError(f"--model = {pinned.label!r}: allowed only for the operating scene ({JAM_REASON})")
        from .jam_model import JamChoice

        if case["accuracy.target"] is not None:
            return select_jam(case)[0]
        return JamChoice.from_case(case)

    def build(self, case, choice) -> JamSceneModel:
        from .jam_model import JamModel

        return JamSceneModel(case, JamModel(case, choice=choice))

    history_columns = ("jam_patch_stress_pa", "jam_weld_stress_pa")

    def is_exact(self, result) -> bool:
        return result.patch is None  # the lump passes the gap: every demand 0 (JamSceneModel.is_exact)

    def history_values(self, result) -> tuple[float, ...]:
        return (float(result.patch_stress_pa), float(result.weld_stress_pa))

    def plot_demands(self, ax, pred, hours) -> list[float]:
        results = [s.result(self.name) for s in pred.history]
        ax.plot(hours, [j.patch_stress_pa / 1e6 for j in results], label="jam: stress under the lump (MPa)")
        ax.plot(hours, [j.weld_stress_pa / 1e6 for j in results], label="jam: weld stress (MPa)")
        setup = pred.scene_setups[self.name]
        ax.set_title(
            f"jam scene: lump at the torque limit {setup['torque_limit_nm']:.4g} N m ({setup['model']})", fontsize=9
        )
        return [j.tip_deflection_m * 1e6 for j in results]

    def stress(self, case, pinned=None, out=None, inp=None):
        from .stress_jam import stress

        return stress(case, self.choose(case, pinned), jam_margins, out, inp)


SCENE = JamScene()
