"""Structural models of the flight, cheapest first, behind one interface.

A model turns a thickness profile t(r) (``flight.thickness_basis``: normal to the face, or
axial) and the scene's load cases into the few
numbers the life depends on (tip deflection, weld stress, peak stresses). The life loop
calls :meth:`StructuralModel.evaluate` at every wear step, so the FEM model builds its
mesh once and morphs it afterwards (``mesh.morph``), and ``fem.solve`` caches what
depends on the topology.

- ``plate``: the closed-form annular plate (``fem.annular_plate``), clamped at the shaft,
  free outside, under the load cases' mean normal pressure, at the thickness at the
  root. Cheapest; blind to the helix (it warns outside its validity) and to a worn edge.
- ``sector``: a thin helical-periodic HexS2 sector (``fem.solve(ends="helical")``): a long
  uniform flight, exact for a profile that varies with radius only.
- ``turn`` / ``turns:N``: whole turns, translation-periodic or with open ends.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

import fem
import mesh
import wear

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case

MODELS = ("plate", "sector", "turn", "turns")
#: The end conditions of ``fem.solve`` for each finite-element model.
MODEL_ENDS = {"sector": "helical", "turn": "translation", "turns": "open"}


@dataclass(frozen=True)
class LoadCase:
    """One load case: a name and the ``fem.Loads`` that define it."""

    name: str
    loads: fem.Loads
    mean_pressure_pa: float  # area-weighted mean normal pressure on the face (for the plate)
    factor_from: str = "loads.load_factor"  # where the design factor came from (or loads.drive_torque_nm)


@dataclass(frozen=True)
class Structure:
    """What one structural evaluation returns: the worst over the load cases, each quantity
    its own maximum (:func:`envelope`)."""

    tip_deflection_m: float
    weld_stress_pa: float
    max_von_mises_pa: float
    peak_away_from_weld_pa: float
    governing_load_case: str
    effective_outer_radius_m: float
    seconds: dict = field(default_factory=dict)
    fields: object = None  # (FlightMesh, StressResult) of the governing load case, if kept (FE models)
    away_offset_m: float = math.nan  # FE models: the peak's region is r - r_i >= this (2 t at the root)
    peak_by_offset: tuple = ()  # FE models: fem.peak_by_offset per load case (cases.scenes.screening)


def envelope(load_cases: tuple[LoadCase, ...], weld_pa, tip_m, von_mises_pa, peak_pa, **rest) -> tuple[int, Structure]:
    """(index of the governing load case, the worst over the load cases), the one rule of
    every model.

    Each quantity is its own maximum over the load cases: every criterion trips when any
    operating point violates it, so a margin is judged on the load case worst for it (the
    largest deflection is not always under the largest stress: centrifugal and weight loads
    do not scale with the bulk's pressure). The governing load case, whose fields are kept
    for the export, is the one of the largest weld stress (the first on a tie). NaN peaks
    (the plate has none) are ignored.
    """
    i = int(np.argmax(weld_pa))
    peaks = [float(p) for p in peak_pa if math.isfinite(p)]
    return i, Structure(
        tip_deflection_m=float(max(tip_m)),
        weld_stress_pa=float(weld_pa[i]),
        max_von_mises_pa=float(max(von_mises_pa)),
        peak_away_from_weld_pa=max(peaks) if peaks else math.nan,
        governing_load_case=load_cases[i].name,
        **rest,
    )


def sector_elements(case: Case) -> int:
    """Circumferential elements of the sector when the case does not set them: one for a thin
    sector (the default 2 deg), else the mesh's automatic count for a wide ``fem.sector_deg``
    (``mesh.grid.AUTO_ELEMENT_DEG`` each), never an element wider than the mesh allows."""
    from mesh.build import MAX_ELEMENT_DEG
    from mesh.grid import AUTO_ELEMENT_DEG

    deg = case["fem.sector_deg"]
    return 1 if deg <= MAX_ELEMENT_DEG else max(1, math.ceil(deg / AUTO_ELEMENT_DEG - 1e-9))


@dataclass(frozen=True)
class ModelChoice:
    """Which model and mesh: ``name`` in MODELS, plus its discretisation."""

    name: str = "sector"
    element: str = "HexS2"
    turns: int = 1
    sector_deg: float = 2.0
    radial_elements: int = 10
    thickness_layers: int = 2
    radial_grading: float = 1.2
    circumferential_elements: int | None = None

    def __post_init__(self):
        if self.name not in MODELS:
            raise CaseError(f"--model = {self.name!r}: allowed sector, turn, turns:N, plate")

    @staticmethod
    def parse(text: str, **kw) -> ModelChoice:
        """``sector``, ``turn``, ``turns:3``, ``plate``."""
        if text.startswith("turns:"):
            try:
                n = int(text.split(":", 1)[1])
            except ValueError:
                n = 0
            if not 1 <= n <= 100:
                raise CaseError(f"--model = {text!r}: allowed sector, turn, turns:N (N in 1..100), plate")
            return ModelChoice(name="turns", turns=n, **kw)
        return ModelChoice(name=text, **kw)

    @staticmethod
    def from_case(case: Case, model: str | None = None, element: str | None = None) -> ModelChoice:
        """The case's ``fem.*`` model and its ``mesh.*`` discretisation; ``model`` (as
        :meth:`parse` reads it) and ``element`` replace ``fem.model`` and ``fem.element`` when
        given. Runs nothing: the choice by accuracy is ``cases.scenes.selection.choose``."""
        name, turns = case["fem.model"], case["fem.turns"]
        if model is not None:
            parsed = ModelChoice.parse(model)
            name, turns = parsed.name, parsed.turns
        circ = case["mesh.circumferential_elements"]
        return ModelChoice(
            name=name,
            element=element or case["fem.element"],
            turns=turns,
            sector_deg=case["fem.sector_deg"],
            radial_elements=case["mesh.radial_elements"],
            thickness_layers=case["mesh.thickness_layers"],
            radial_grading=case["mesh.radial_grading"],
            circumferential_elements=circ if name != "sector" else (circ or sector_elements(case)),
        )

    @property
    def model_label(self) -> str:
        """``sector``, ``turn``, ``turns:N`` or ``plate`` (as ``--model`` reads it)."""
        return f"turns:{self.turns}" if self.name == "turns" else self.name

    @property
    def label(self) -> str:
        if self.name in ("turns", "plate"):
            return self.model_label
        return f"{self.name} {self.element} {self.radial_elements}x{self.thickness_layers}"


class StructuralModel:
    """Base: evaluate a thickness profile under the load cases."""

    choice: ModelChoice

    def evaluate(self, radius_m: np.ndarray, thickness_m: np.ndarray, keep_fields: bool = False) -> Structure:
        raise NotImplementedError

    def prepare(self, radius_m: np.ndarray, thickness_m: np.ndarray) -> None:
        """Follow the geometry to ``thickness_m`` without solving (raises what evaluate's meshing raises)."""


def load_cases(case: Case) -> tuple[LoadCase, ...]:
    """Every load case of the scene: one per operating point of the duty schedule.

    Each carries the wear model's traction at that point (``adapters.traction_function``,
    the very formula the wear rates use), the flight's centrifugal load and weight
    (``loads.centrifugal``, ``loads.gravity``), times the design factor
    (``loads.load_factor`` or the one derived from ``loads.drive_torque_nm``, docs/fem.md).
    ``loads.uniform_pressure_pa`` replaces the traction (verification): one load case.
    """
    from fem.loads import drive_torque_factor

    g = wear.G if case["loads.gravity"] else 0.0
    ri, ra = case["flight.inner_radius_m"], case["flight.outer_radius_m"]
    factor = case["loads.load_factor"]
    q = case["loads.uniform_pressure_pa"]
    if q is not None:
        omega = adapters.operating_point(case).omega_rad_per_s if case["loads.centrifugal"] else 0.0
        return (
            LoadCase(
                "uniform pressure",
                fem.Loads(uniform_pressure_pa=q, angular_speed_rad_per_s=omega, gravity_m_per_s2=g, load_factor=factor),
                factor * q,
            ),
        )
    if case["flight.pitch_m"] <= 0.0:
        raise CaseError(
            f"flight.pitch_m = {case['flight.pitch_m']!r}: the wear traction needs a helicoid, allowed > 0 "
            "(or set loads.uniform_pressure_pa for the flat-annulus verification)"
        )
    out = []
    for point in dict.fromkeys((d.speed_rpm, d.fill) for d in case.duty):
        op = wear.OperatingPoint(speed_rpm=point[0], fill=point[1])
        trac = adapters.traction_function(case, op)
        f, source = factor, "loads.load_factor"
        if case["loads.drive_torque_nm"] is not None:
            f = drive_torque_factor(
                case["loads.drive_torque_nm"], case["flight.length_m"], trac, ri, ra, case["flight.pitch_m"]
            )
            source = "loads.drive_torque_nm"
        omega = op.omega_rad_per_s if case["loads.centrifugal"] else 0.0
        loads = fem.Loads(traction=trac, angular_speed_rad_per_s=omega, gravity_m_per_s2=g, load_factor=f)
        out.append(LoadCase(f"{point[0]:g} rpm, fill {point[1]:g}", loads, f * mean_pressure(trac, ri, ra), source))
    return tuple(out)


def mean_pressure(traction, ri: float, ra: float) -> float:
    """Area-weighted mean normal pressure on the annulus (the plate model's load)."""
    x, w = np.polynomial.legendre.leggauss(64)
    r = 0.5 * (ra - ri) * (x + 1.0) + ri
    p, _ = traction(r)
    return float(np.dot(w, np.asarray(p) * r) / np.dot(w, r))


class PlateModel(StructuralModel):
    """Closed-form annular plate at the root thickness (Kirchhoff, ``fem.annular_plate``)."""

    def __init__(self, case: Case, load_cases: tuple[LoadCase, ...], choice: ModelChoice):
        adapters.thickness_floor_m(case)  # no mesh to cut, but the key is refused as by every other model
        self.case, self.load_cases, self.choice = case, load_cases, choice
        self.material = adapters.material(case)

    def results(self, radius_m, thickness_m) -> list:
        """``fem.PlateResult`` per load case, at the thickness at the root."""
        ri, ra = self.case["flight.inner_radius_m"], self.case["flight.outer_radius_m"]
        t_root = float(np.interp(ri, radius_m, thickness_m))
        return [fem.annular_plate(ri, ra, t_root, lc.mean_pressure_pa, self.material) for lc in self.load_cases]

    def evaluate(self, radius_m, thickness_m, keep_fields=False) -> Structure:
        res = self.results(radius_m, thickness_m)
        root = [r.root_stress_pa for r in res]
        return envelope(
            self.load_cases,
            root,
            [r.tip_deflection_m for r in res],
            root,
            [math.nan] * len(res),
            effective_outer_radius_m=self.case["flight.outer_radius_m"],
        )[1]


def model_estimate(case: Case, choice: ModelChoice):
    """The size of the operating scene's finite-element model before it is built (a
    ``cases.scenes.budget.Estimate``, from the mesh keys alone); None for the plate (no mesh)."""
    from mesh.grid import resolve_circumferential

    from .budget import Estimate, structured_dofs

    if choice.name == "plate":
        return None
    extent = (
        math.radians(choice.sector_deg)
        if choice.name == "sector"
        else 2.0 * math.pi * (1 if choice.name == "turn" else choice.turns)
    )
    nc = resolve_circumferential(extent, choice.circumferential_elements)
    keys = (
        ("mesh.radial_elements", choice.radial_elements),
        ("mesh.thickness_layers", choice.thickness_layers),
        ("mesh.circumferential_elements", nc),
    )
    dofs = structured_dofs(choice.radial_elements, nc, choice.thickness_layers, choice.element, MODEL_ENDS[choice.name])
    return Estimate(f"operating scene ({choice.label})", keys, dofs, fem.solvers.choose(case["fem.solver"], dofs))


class FemModel(StructuralModel):
    """A mesh built once and morphed to each profile, solved with ``fem.solve`` per load case."""

    def __init__(self, case: Case, load_cases: tuple[LoadCase, ...], choice: ModelChoice):
        from .budget import check

        check(case, model_estimate(case, choice))  # before anything is built (issue 26)
        self.case, self.load_cases, self.choice = case, load_cases, choice
        self.material = adapters.material(case)
        self.solver = case["fem.solver"]
        self.geometry = adapters.mesh_geometry(case)
        new_flight = adapters.new_flight_profile(case)
        self.floor_m = adapters.thickness_floor_m(case)  # mesh.thickness_floor_m, as `flightlife mesh` cuts
        self.ends = MODEL_ENDS[choice.name]
        extent = (
            dict(extent_deg=choice.sector_deg)
            if choice.name == "sector"
            else dict(turns=1 if choice.name == "turn" else choice.turns)
        )
        self.flight_mesh = mesh.build_flight(
            self.geometry,
            new_flight,
            kind="tet" if choice.element.startswith("Tet") else "hex",
            radial_elements=choice.radial_elements,
            circumferential_elements=choice.circumferential_elements,
            thickness_layers=choice.thickness_layers,
            radial_grading=choice.radial_grading,
            thickness_floor_m=self.floor_m,
            **extent,
        )

    def prepare(self, radius_m, thickness_m) -> None:
        """Morph the mesh to the profile (``mesh.morph``; a regeneration when the edge recedes)."""
        profile = mesh.ThicknessProfile(
            radius_m=np.asarray(radius_m, float), thickness_m=np.asarray(thickness_m, float)
        )
        self.flight_mesh = mesh.morph(self.flight_mesh, profile)

    def evaluate(self, radius_m, thickness_m, keep_fields=False) -> Structure:
        t0 = time.perf_counter()
        self.prepare(radius_m, thickness_m)
        t1 = time.perf_counter()
        res = [  # a step reads von Mises peaks, weld and tip: principal stresses only when kept (issue 24)
            fem.solve(
                self.flight_mesh,
                self.material,
                lc.loads,
                ends=self.ends,
                element=self.choice.element,
                solver=self.solver,
                recover="all" if keep_fields else "peaks",
            )
            for lc in self.load_cases
        ]
        t2 = time.perf_counter()
        i, out = envelope(
            self.load_cases,
            [r.weld_stress_pa for r in res],
            [r.tip_deflection_m for r in res],
            [r.max_von_mises_pa for r in res],
            [r.peak_away_from_weld_pa for r in res],
            effective_outer_radius_m=float(self.flight_mesh.effective_outer_radius_m),
            away_offset_m=res[0].away_offset_m,
            peak_by_offset=tuple(r.peak_by_offset for r in res),
            seconds={"mesh": t1 - t0, "fem": t2 - t1},
        )
        return replace(out, fields=(self.flight_mesh, res[i])) if keep_fields else out


def make_model(case: Case, load_cases: tuple[LoadCase, ...], choice: ModelChoice) -> StructuralModel:
    if choice.name == "plate":
        return PlateModel(case, load_cases, choice)
    return FemModel(case, load_cases, choice)
