"""What a life prediction is: the limits, the margins' check, and the result types.

``cases.life`` runs the loop that fills them (and re-exports every name here); the margins are
1 for a new flight and 0 when the criterion trips, each ``1 - demand / capacity``. The criteria
are the scenes' (``cases.scenes``: each scene's module lists and describes its own).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .. import scenes
from ..scenes.jam import jam_margins  # noqa: F401  (its old place)
from ..scenes.limits import Limits, MarginError, checked  # noqa: F401  (their old place)
from ..scenes.models import Structure
from ..scenes.operating import margins, reference  # noqa: F401  (margins: its old place)

#: The operating scene's criteria and the jam scene's, by name (their old place; ``cases.scenes`` has them).
CRITERIA = tuple(c.name for c in scenes.get("operating").criteria)
JAM_CRITERIA = tuple(c.name for c in scenes.get("jam").criteria)


class _SceneOf(Mapping):
    """criterion name -> its scene's name, over the scenes registered now (``cases.scenes.scene_of``)."""

    def _all(self) -> dict:
        return {c.name: s.name for s in scenes.registered() for c in s.criteria}

    def __getitem__(self, name: str) -> str:
        return self._all()[name]

    def __iter__(self):
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


#: The scene each criterion belongs to.
SCENE: Mapping[str, str] = _SceneOf()
#: What a thickness of each ``flight.thickness_basis`` is, as every output states it.
THICKNESS_DESCRIPTIONS = {
    "normal": "sheet thickness normal to the carrying face (flight.thickness_basis = 'normal'; as a gauge reads it)",
    "axial": "axial thickness, the carrying face's height above the underside along the screw axis "
    "(flight.thickness_basis = 'axial')",
}
SECONDS_PER_HOUR = 3600.0


def _structural(name: str) -> property:
    return property(lambda self: getattr(self.structure, name), doc=f"``structure.{name}``")


def _by_scene(mapping: Mapping, name: str):
    """A scene's entry of ``mapping`` read as an attribute (``snapshot.jam``, ``prediction.jam``); None
    where the scene did not run. AttributeError for any other name (as pickling expects)."""
    if name.startswith("__") or name not in scenes.names():
        raise AttributeError(name)
    return mapping.get(name)


@dataclass(frozen=True, eq=False)
class Snapshot:
    """The flight at one time: wear state, each scene's result, margins.

    ``results`` holds each active scene's result (``snapshot.<scene>`` reads it too; ``structure`` is
    the first scene's, the operating load's); ``solved`` the scenes solved at this state (the others
    carry their latest solve's values, ``cases.scenes.screening``, or an exact value that needs none)."""

    hours: float
    thickness_m: np.ndarray  # remaining, on LifePrediction.radius_m (LifePrediction.thickness_basis)
    depth_m: np.ndarray  # worn depth normal to the carrying face
    hardfacing_left_m: np.ndarray  # remaining hardfacing (zeros without a layer), same basis
    min_thickness_m: float  # the thinnest point, same basis
    effective_outer_radius_m: float  # of the wear state: where the remaining thickness reaches zero
    results: dict  # scene name -> its result (the operating scene's: a Structure)
    margins: dict
    kind: str = "step"  # "step", "start" or "trip:<criterion>"
    solved: frozenset = frozenset()  # the scenes solved here (not carried from an earlier solve)

    def __getattr__(self, name: str):
        return _by_scene(self.__dict__.get("results", {}), name)

    @property
    def structure(self) -> Structure:
        """The first scene's result (the operating load's structural response, worst over its load cases)."""
        return self.results[scenes.primary().name]

    # the structural model's results, read through (Snapshot keeps their names)
    tip_deflection_m = _structural("tip_deflection_m")
    weld_stress_pa = _structural("weld_stress_pa")
    max_von_mises_pa = _structural("max_von_mises_pa")
    peak_away_from_weld_pa = _structural("peak_away_from_weld_pa")
    fields = _structural("fields")  # (FlightMesh, StressResult) when kept for export, else None

    def result(self, scene: str):
        """The scene's result at this state (solved here or carried)."""
        return self.results[scene]

    def solved_in(self, scene: str) -> bool:
        """Whether the scene was solved at this state, not carried from an earlier solve."""
        return scene in self.solved

    def reference(self) -> dict:
        """What ``cases.scenes.screening.bounds`` reads of the operating solve: its values and ``thickness_m``."""
        return reference(self.structure, self.thickness_m)


@dataclass(frozen=True)
class CriterionResult:
    name: str
    limit: str
    trip_hours: float | None  # None: not reached (see LifePrediction.stop_reason)
    final_margin: float
    #: Not located: the hour the run reached, before which it did not trip (every state up to it screened or
    #: solved, ``cases.scenes.screening``); None where it tripped. The run ends at the governing trip unless
    #: ``life.locate_all_trips``: then this is a bound, not the criterion's trip.
    not_before_hours: float | None = None

    def row(self, scene: str | None = None) -> dict:
        """Its entry of the summary's criteria (``scene``: with its scene's name)."""
        out: dict = {"trip_hours": self.trip_hours, "not_before_hours": self.not_before_hours}
        out.update(final_margin=self.final_margin, limit=self.limit)
        return out if scene is None else {**out, "scene": scene}


@dataclass(frozen=True, eq=False)
class LifePrediction:
    """The result of :func:`predict_life`."""

    radius_m: np.ndarray
    nominal_thickness_m: float  # the new flight's (at the root for a helicoid form)
    start_hours: float
    history: tuple[Snapshot, ...]
    criteria: dict  # name -> CriterionResult
    life_hours: float | None
    governing_criterion: str | None
    stop_reason: str
    model: str
    tolerance_hours: float
    limits: dict
    seconds: dict = field(default_factory=dict)
    evaluations: int = 0
    hardfacing_thickness_m: float = 0.0  # overlay of the new flight (0: none)
    thickness_basis: str = "normal"  # how every thickness above is read: "normal" (the sheet) or "axial"
    nominal_profile_m: np.ndarray | None = None  # the new flight's thickness on radius_m
    scene_setups: dict = field(default_factory=dict)  # scene -> its set-up and model (``prediction.<scene>``)
    solves: dict = field(default_factory=dict)  # why each structural evaluation ran (cases.scenes.screening)
    scene_solves: dict = field(default_factory=dict)  # solves per scene ("jam": not counting a lump passing the gap)

    def __getattr__(self, name: str):
        return _by_scene(self.__dict__.get("scene_setups", {}), name)

    def failure_index(self) -> int:
        """Index in ``history`` of the governing trip (the last entry if nothing tripped)."""
        want = f"trip:{self.governing_criterion}"
        i = next((i for i, s in enumerate(self.history) if s.kind == want), None)
        if i is None and self.life_hours is not None:  # the trip fell on a step's end: that step
            i = next((i for i, s in enumerate(self.history) if s.hours >= self.life_hours), None)
        return len(self.history) - 1 if i is None else i

    @property
    def remaining_hours(self) -> float | None:
        return None if self.life_hours is None else self.life_hours - self.start_hours

    @property
    def thickness_description(self) -> str:
        """What every thickness of this prediction is (summary.json, history.csv, .vtu, plots)."""
        return THICKNESS_DESCRIPTIONS[self.thickness_basis]

    def summary(self) -> dict:
        return {
            "thickness_basis": self.thickness_basis,
            "thickness": self.thickness_description,
            "life_hours": self.life_hours,
            "remaining_hours": self.remaining_hours,
            "start_hours": self.start_hours,
            "governing_criterion": self.governing_criterion,
            "criteria": {n: c.row(SCENE[n]) for n, c in self.criteria.items()},
            "scenes": self.scenes(),
            "stop_reason": self.stop_reason,
            "model": self.model,
            "tolerance_hours": self.tolerance_hours,
            "steps": len(self.history),  # rows of history.csv, .vtu files of flight.pvd
            "wear_steps": sum(1 for s in self.history if s.kind == "step"),
            "structural_evaluations": self.evaluations,
            "structural_solves": dict(self.solves),
            "scene_solves": dict(self.scene_solves),
            "seconds": dict(self.seconds),
        }

    def scenes(self) -> dict:
        """Per scene: its criteria (trip, final margin, limit), the first to trip, and its set-up."""
        out = {}
        for scene in dict.fromkeys(SCENE[n] for n in self.criteria):
            crit = {n: c.row() for n, c in self.criteria.items() if SCENE[n] == scene}
            trips = {n: c["trip_hours"] for n, c in crit.items() if c["trip_hours"] is not None}
            out[scene] = {
                "criteria": crit,
                "first_trip": min(trips, key=lambda n: trips[n]) if trips else None,
                "first_trip_hours": min(trips.values()) if trips else None,
            }
        for scene, setup in self.scene_setups.items():
            out[scene].update(setup)
        return out

    def row(self) -> dict:
        """One flat row (for sweeps)."""
        out = {
            "life_hours": self.life_hours,
            "governing_criterion": self.governing_criterion,
            "remaining_hours": self.remaining_hours,
            "stop_reason": self.stop_reason,
            "model": self.model,
        }
        for n, c in self.criteria.items():
            out[f"trip_hours.{n}"] = c.trip_hours
            out[f"margin.{n}"] = c.final_margin
        for k, v in self.seconds.items():
            out[f"seconds.{k}"] = v
        return out
