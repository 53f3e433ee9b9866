"""The library's life entry: :func:`run_life` gives the answer ``flightlife life`` prints and writes.

Every decision of a life run is taken here, not in the command: the case and its overrides (as
``--set`` takes them), the drive's torque limit (checked before any work), the restart from
inspections (the rate that best explains every campaign, ``cases.uncertainty.update``), the model
choice and its error estimate (skipped where the life does not depend on the model), the design
check of ``[requirements]``, the plan (``cases.life.plan``) and every warning. :meth:`LifeResult.summary`
is exactly the dict ``flightlife life --json`` prints (``--no-output``; with outputs the command adds
the output's seconds and folder). The command parses, calls, prints and writes.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..input.loader import Case, load_case, parse_override
from ..life.results import LifePrediction

if TYPE_CHECKING:
    from ..scenes.models import ModelChoice
    from ..scenes.selection import Estimate
    from ..uncertainty.update import Restart


@dataclass(frozen=True)
class LifeResult:
    """One life run with every decision the CLI makes (``run_life``)."""

    prediction: LifePrediction
    case: Case  # the case as given, overrides applied
    run_case: Case  # the case the life ran on (the inspection's restart at its fitted rate, or ``case``)
    choice: Any  # the operating scene's model (``cases.scenes.models.ModelChoice``)
    model_error: Any  # its ``cases.scenes.selection.Estimate``, or None where skipped
    model_error_skipped: str | None  # why the estimate is skipped, or None
    drive: dict | None  # operating torque, power and torque limit (``cases.commands.wear.drive_summary``)
    restart: Any  # the inspections' restart (``cases.uncertainty.update.Restart``), or None
    requirements: dict | None  # the design check's verdict (``[requirements]``), or None
    plan: Any  # ``cases.life.plan.Plan``
    warnings: tuple[str, ...]  # every warning, one line each (the CLI prints them on stderr)
    inputs: dict = field(default_factory=dict)  # case_file, overrides, inspection as the summary states them

    @property
    def model_summary(self) -> dict:
        """The model's error estimate (or why it is skipped) and the life's error from it."""
        from ..scenes.selection import life_error

        pred = self.prediction
        if self.model_error_skipped is not None:
            gov = pred.governing_criterion or ""
            return {
                "model": self.choice.label,
                "skipped": self.model_error_skipped,
                "life_relative_error": None if not _primary_criterion(gov) else 0.0,
            }
        return {**self.model_error.summary(), "life_relative_error": life_error(pred, self.model_error)}

    def extra(self) -> dict:
        """What the command adds to the prediction's summary (and ``summary.json``)."""
        out = {"drive": self.drive, "case": self.case.to_dict(), **self.inputs}
        if self.restart is not None:  # issue 23: which rate the restart used, and why
            out["inspection_fit"] = self.restart.fit.summary()
        out["versions"] = versions()
        out.update(version=out["versions"]["flightlife"], solver=solver_used(self.prediction))
        out["model_error"] = self.model_summary
        if self.requirements is not None:
            out["requirements"] = self.requirements
        out["plan"] = self.plan.summary()
        return out

    def summary(self) -> dict:
        """Exactly the dict ``flightlife life --json --no-output`` prints."""
        body = self.prediction.summary()
        body.update(self.extra())
        return body


def _primary_criterion(name: str) -> bool:
    from .. import scenes

    return scenes.scene_of(name) == scenes.primary().name


def as_case(case: str | Path | Case, overrides: Mapping[str, Any] | Iterable[str] | None = None) -> tuple[Case, list]:
    """The case (a path, or a loaded case) with ``overrides`` applied as ``--set`` takes them (a mapping of
    keys to values, or ``key=value`` strings), and the overrides as ``key=value`` strings."""
    if overrides is None:
        texts: list[str] = []
    elif isinstance(overrides, Mapping):
        texts = [f"{k}={v}" for k, v in overrides.items()]
    else:
        texts = [str(t) for t in overrides]
    if isinstance(case, Case):
        if not texts:
            return case, texts
        return case.with_overrides(dict(parse_override(t) for t in texts)), texts
    return load_case(case, texts), texts


def run_life(
    case: str | Path | Case,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    *,
    inspection: str | Path | None = None,
    model: str | None = None,
    keep_fields: bool = False,
    progress: bool = False,
) -> LifeResult:
    """The life of ``case`` (a path or a loaded case) with ``overrides``, as ``flightlife life`` answers it.

    ``inspection``: a gauge-reading file (``--inspection``): the life restarts from the model's state at
    the rate that best explains every campaign. ``model``: the operating scene's model as ``--model``
    pins it. ``keep_fields``: keep the mesh and fields of every solve (the ParaView files need them;
    the same solves run either way). ``progress``: the life-used bar on stderr.
    """
    from ..life import predict_life
    from ..life.plan import life_plan
    from ..scenes.models import ModelChoice
    from ..scenes.selection import choose

    case, texts = as_case(case, overrides)
    drive = drive_summary(case)  # before any work: a bad torque limit is one line, exit 2
    restart = _restart(case, inspection)
    pinned = ModelChoice.from_case(case, model=model) if model else None
    choice, model_error = choose(case, pinned)  # an estimate already when accuracy.target chose the model
    run_case = restart.case if restart is not None else case
    pred = predict_life(
        run_case,
        inspection=restart.inspection if restart is not None else None,
        choice=choice,
        keep_fields=keep_fields,
        progress=progress,
    )
    model_error, skipped = _model_error(case, pred, choice, model_error)
    return LifeResult(
        prediction=pred,
        case=case,
        run_case=run_case,
        choice=choice,
        model_error=model_error,
        model_error_skipped=skipped,
        drive=drive,
        restart=restart,
        requirements=design_check(case, pred, restart is not None, choice),  # issue 25: [requirements]
        plan=life_plan(case, pred, restart),  # issue 23: the replace-by hour at plan.risk, the next inspection
        warnings=_warnings(case, pred, restart, model_error),
        inputs={
            "case_file": case.source if isinstance(case, Case) else str(case),
            "overrides": texts,
            "inspection": str(inspection) if inspection else None,
        },
    )


def _restart(case: Case, inspection: str | Path | None) -> Restart | None:
    """The inspections' restart (issue 23: the rate that best explains every campaign, and the model
    state at it; ``cases.uncertainty.update.Restart``), or None without an inspection file."""
    if not inspection:
        return None
    from ..uncertainty.update import inspection_restart

    return inspection_restart(case, inspection)


def _model_error(
    case: Case, pred: LifePrediction, choice: ModelChoice, model_error: Estimate | None
) -> tuple[Estimate | None, str | None]:
    """(the model's error estimate, why it is skipped): the estimate the model choice made, else, for a
    model the case pins, its estimate only where the life depends on it (:func:`estimate_skipped`)."""
    if model_error is not None:
        return model_error, None
    skipped = estimate_skipped(pred)
    if skipped is not None:
        return None, skipped
    from ..scenes.selection import choose_estimated

    return choose_estimated(case, choice), None


def _warnings(
    case: Case, pred: LifePrediction, restart: Restart | None, model_error: Estimate | None
) -> tuple[str, ...]:
    """Every warning of the run, one line each: the restart's, the case's, the stresses' and the model error's."""
    from ..scenes import comfort

    return (
        *(restart.warnings if restart is not None else ()),
        *comfort.case_warnings(case),
        *comfort.stress_warnings(case, _stresses(pred)),
        *(comfort.model_error_warnings(model_error) if model_error is not None else []),
    )


def _stresses(pred: LifePrediction) -> dict:
    return {
        "weld stress": max(s.weld_stress_pa for s in pred.history),
        "peak stress away from the weld": max(
            (s.peak_away_from_weld_pa for s in pred.history if math.isfinite(s.peak_away_from_weld_pa)), default=None
        ),
    }


def drive_summary(case: Case) -> dict | None:
    """Operating torque, power and torque limit (``cases.scenes.drive``); None without a wear traction
    (the flat verification annulus or ``loads.uniform_pressure_pa``)."""
    if case["flight.pitch_m"] <= 0.0 or case["loads.uniform_pressure_pa"] is not None:
        return None
    from ..scenes.drive import drive

    return drive(case).summary()


def estimate_skipped(pred: LifePrediction) -> str | None:
    """Why the model-error estimate of a pinned model is skipped, or None (it is needed).

    The estimate (``cases.scenes.selection.estimate``: the model and its h/2 refinement on two
    states, 0.1-0.2 s) matters only through the life's error, and a life governed by a
    geometric criterion (thickness, edge recession) does not depend on the structural model
    (``cases.scenes.selection.life_error`` is 0 for it): skipped there (issue 13). A structurally
    governed life, or one with no trip, gets the estimate. A life governed by another scene's
    criterion: the operating model's estimate does not apply to it (each scene's own error
    is not estimated per run).
    """
    from .. import scenes
    from ..scenes.selection import STRUCTURAL

    gov = pred.governing_criterion
    if gov is None or gov in STRUCTURAL:
        return None
    if not _primary_criterion(gov):
        return (
            f"the life is governed by {gov}, a criterion of the {scenes.scene_of(gov)} scene: the operating "
            f"model's estimate does not apply to it, and the {scenes.scene_of(gov)} model's own error is not "
            'estimated per run (its convergence over three levels: docs/fem.md, "The jam scene")'
        )
    return (
        f"the case pins the model ({pred.model}) and the life is governed by {gov}, a geometric "
        "criterion, which does not depend on the structural model"
    )


def design_check(case: Case, pred: LifePrediction, inspected: bool, choice) -> dict | None:
    """The verdict of the case's ``[requirements]`` for this design (``cases.input.requirements``), or
    None without them: ``lines`` to print and the summary's entry. A failing design is an
    answer, not an error (exit 0). With an inspection the requirements are not checked: they are
    the new design's (its life from new at the prior's quantile)."""
    if not case.requirements:
        return None
    if inspected:
        return {
            "skipped": "the requirements are the new design's; run without --inspection to check them",
            "lines": [
                "requirements: not checked from an inspected state (they are the new design's; "
                "run without --inspection)"
            ],
        }
    from ..input.requirements import parse_requirements, verdict
    from ..life import predict_life
    from ..sweep.design_metrics import check_design, lower_bounds

    out = check_design(case, pred.row(), lambda c: predict_life(c, choice=choice).row())  # samples: same model
    reqs = parse_requirements(dict(case.requirements), case.uncertainty)
    assert reqs is not None  # the case has a [requirements] table
    v = verdict(reqs, out, lower_bounds(out))
    lines = v.lines()
    if out.get("design_life_method") not in (None, "nominal"):
        lines.append(
            f"  (life at P{100 * out['life_quantile']:g} of the prior by {out['design_life_method']}; "
            f"{out['design_life_lives']} lives beyond the nominal one)"
        )
    quantities = {k: x for k, x in out.items() if not k.startswith("req.") and k not in v.columns()}
    return {**v.summary(), "quantities": quantities, "lines": lines}


def versions() -> dict:
    """The versions of flightlife and the libraries a result depends on (None: not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    out: dict[str, str | None] = {}
    for name in ("flightlife", "numpy", "scipy", "scikit-fem", "gmsh", "meshio", "pyvista", "pypardiso"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


def solver_used(pred: LifePrediction) -> str | None:
    """The linear solver that ran (``fem.solver = 'auto'`` resolved): from the kept FE fields, or
    'closed form' for the plate; None when the run kept no fields (``--no-output``)."""
    if pred.model.startswith("plate"):
        return "closed form"
    return next((getattr(s.fields[1], "solver", None) for s in pred.history if s.fields is not None), None)
