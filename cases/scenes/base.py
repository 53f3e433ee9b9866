"""What a scene is: one load situation of the flight with its own model, criteria and screening bound.

A scene (:class:`Scene`) owns

- its **criteria** (:class:`Criterion`: name, whether its demand needs a structural solve, its limit's
  text), each a margin 1 - demand / capacity (1 new, 0 trips);
- its **model choice** (:meth:`Scene.choose`: the case's keys, an accuracy target, a pinned model);
- its **loads and model** (:meth:`Scene.build`: a :class:`SceneModel` on the case's flight);
- its **screening bound** (:meth:`SceneModel.bound`: the demands of a later, thinner state bounded from
  the last solve, so the life loop solves the scene only where one of its margins could trip;
  :meth:`SceneModel.bound_holds` checks the bound at every solve);
- its **outputs** (:meth:`SceneModel.summary`: the scene's set-up in ``summary.json``; :meth:`Scene.stress`:
  ``flightlife stress --scene NAME`` on the new flight).

The life loop (``cases.life``) walks the case's scenes (``cases.scenes.active``) and never names one.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Criterion:
    """One failure criterion of a scene."""

    name: str
    describe: Callable[[Any], str]  # its limit, as the outputs state it, from a ``cases.life.results.Limits``
    structural: bool = True  # its demand comes from a solve (else from the wear state alone: geometric)
    ends_run: str | None = None  # its trip ends the run (the model's premise ends): why
    wear_events: bool = False  # while it is open, wear steps end on wear events (a layer or the plate worn through)


@dataclass(frozen=True)
class WearView:
    """What a scene's margins read of a wear state (SI, in the case's thickness basis)."""

    thickness_m: Any  # remaining, on the life grid
    nominal_m: Any  # the new flight's, on the life grid
    effective_outer_radius_m: float
    outer_radius_m: float


class SceneModel(ABC):
    """A scene built on one case: solves it on a thickness profile and bounds it between solves."""

    #: The scene's keys of the prediction's ``seconds`` (beyond wear, mesh, fem).
    seconds_keys: tuple[str, ...] = ()

    @property
    @abstractmethod
    def label(self) -> str:
        """The model's name as the outputs print it."""

    @abstractmethod
    def solve(self, radius_m, thickness_m, keep_fields: bool = False) -> Any:
        """The scene's result (its demands) on the profile."""

    @abstractmethod
    def margins(self, limits, wear: WearView, result) -> dict[str, float]:
        """Every criterion's margin of the scene from its ``result`` on ``wear``."""

    def prepare(self, radius_m, thickness_m) -> Any:
        """Follow the geometry to the profile without a solve; what :meth:`bound` needs of it."""
        return None

    def exact(self, prepared) -> Any:
        """The scene's exact result where it needs no solve (from :meth:`prepare`), else None."""
        return None

    def is_exact(self, result) -> bool:
        """Whether ``result`` is one of :meth:`exact`'s (a later state keeps it without a solve)."""
        return False

    def counts(self, result) -> bool:
        """Whether the evaluation that gave ``result`` counts as a solve of the scene."""
        return True

    def account(self, seconds: dict, result, elapsed_s: float) -> None:
        """Add the time of one evaluation to the prediction's ``seconds`` (by default nothing)."""
        return None

    @abstractmethod
    def bound(self, ref, prepared, thickness_m, radius_m) -> Any:
        """An upper bound of the result at the profile from the solved snapshot ``ref`` (its results:
        ``ref.result(scene)``, ``ref.thickness_m``); ``prepared`` from :meth:`prepare`."""

    @abstractmethod
    def bound_holds(self, ref, solved, radius_m) -> bool:
        """Whether the solved snapshot ``solved`` respects :meth:`bound` from ``ref``."""

    def summary(self, first_result) -> dict | None:
        """The scene's set-up in the prediction's summary (None: nothing beyond its criteria)."""
        return None


class Scene(ABC):
    """A load situation the life loop tracks (register it with ``cases.scenes.register``)."""

    name: str
    criteria: tuple[Criterion, ...]
    #: What the scene is, in a few words (``flightlife stress --help``).
    help: str = ""
    #: Its solves run PARDISO's threads next to numpy's BLAS: a command process keeps numpy's BLAS on one
    #: thread while the scene runs (``cases.commands.process.one_blas_thread``; measured).
    blas_one_thread: bool = False

    @abstractmethod
    def enabled(self, case) -> bool:
        """Whether the case runs the scene."""

    @abstractmethod
    def choose(self, case, pinned=None) -> Any:
        """The scene's model choice (``pinned``: the ``--model`` the user gave, or None)."""

    @abstractmethod
    def build(self, case, choice) -> SceneModel:
        """The scene's loads and model on the case's new flight."""

    def stress(self, case, pinned=None, out: str | None = None, inp: str | None = None) -> tuple[dict, list[str]]:
        """``flightlife stress --scene NAME``: the scene on the new flight, its summary (``--json``) and its
        lines for the terminal; ``out`` / ``inp``: the mesh with its fields, the CalculiX deck."""
        raise NotImplementedError(f"the {self.name} scene has no stress command")

    # ---------------------------------------------------------------- outputs
    #: Columns of the scene's own demands in history.csv (beyond the flight's own columns).
    history_columns: tuple[str, ...] = ()

    def history_values(self, result) -> tuple[float, ...]:
        """The values of :attr:`history_columns` from one result."""
        return ()

    def is_exact(self, result) -> bool:
        """Whether ``result`` is the scene's exact value where it needs no solve (as its model's
        ``SceneModel.is_exact``): history.csv writes it on a row without a solve (``cases.report.history``)."""
        return False

    def plot_demands(self, ax, pred, hours) -> list[float]:
        """Draw the scene's stresses over ``hours`` (MPa) on ``ax`` with a title; return its tip deflection
        (um) for the right axis (``cases.report.life_plots.plot_margins``)."""
        raise NotImplementedError(f"the {self.name} scene draws no margins plot")

    def criterion(self, name: str) -> Criterion:
        return next(c for c in self.criteria if c.name == name)
