"""The life loop: ``loop`` (``predict_life``, ``LifeRun``: the start, the wear steps, back to a checkpoint
after a broken screening bound, the end confirmed, the prediction), ``step`` (one wear step: the frozen
``RunState``, ``Step``), ``results`` (``Snapshot``, ``LifePrediction``, the criteria), ``plan`` (a life
turned into a decision: the replace-by hour, its date, the next inspection) and ``survey_value`` (the next
inspection's expected value).

``cases.life`` re-exports the loop's names, where callers have always found them
(``from cases.life import predict_life``; runner strings ``"cases.life:run_design"``).
"""

from .loop import (
    CRITERIA,
    JAM_CRITERIA,
    SCENE,
    SECONDS_PER_HOUR,
    THICKNESS_DESCRIPTIONS,
    Case,
    CriterionResult,
    Inspection,
    LifePrediction,
    LifeProgress,
    LifeRun,
    Limits,
    RunSetup,
    RunState,
    Snapshot,
    Step,
    Tally,
    checked,
    jam_margins,
    margins,
    predict_life,
    run_design,
    scene_choices,
    state_from_inspection,
)

__all__ = [
    "CRITERIA",
    "JAM_CRITERIA",
    "SCENE",
    "SECONDS_PER_HOUR",
    "THICKNESS_DESCRIPTIONS",
    "Case",
    "CriterionResult",
    "Inspection",
    "LifePrediction",
    "LifeProgress",
    "LifeRun",
    "Limits",
    "RunSetup",
    "RunState",
    "Snapshot",
    "Step",
    "Tally",
    "checked",
    "jam_margins",
    "margins",
    "predict_life",
    "run_design",
    "scene_choices",
    "state_from_inspection",
]
