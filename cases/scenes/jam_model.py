"""The jam scene: a lump wedged between the worn outer edge and the casing, pushed by the
drive up to its torque limit.

Geometry (assumptions, NOT in the paper). A lump of size d (``jam.lump_size_m``) wedges in
the radial gap between the flight's outer edge and the casing: the new flight's clearance
``casing.clearance_m`` plus the edge's recession by wear, g = clearance + (r_a - r_eff). It
overhangs the flight by w = d - g, and rests on the carrying face over its footprint: the
radial band [r_eff - w, r_eff] (at most the flight's width) times the lump's size d along
the circumference. A lump smaller than the gap passes (w <= 0): no jam, no demand; the
case refuses a lump that can never wedge (d <= clearance) or does not fit between flights
(d > pitch). The drive turns the flight against the stuck lump until its torque limit
T_lim (``cases.scenes.drive``): the patch resists with the circumferential force T_lim / r_c
(r_c the patch's mean radius), split into the normal part and the flight friction
mu_p = tan(beta) (Eq. 4) by the face's inclination (``fem.loads.PatchLoad``: its moment
against the rotation is exactly T_lim). The whole limit torque goes into the one lump:
the bulk's own traction is left out (it is 2 % of T_lim per turn at the LX-200 default).

Model. The load is local, so no helical-periodic sector can carry it: the scene runs on
one open turn of HexS2 hexahedra (clamped at the shaft, free ends half a turn from the
patch), refined circumferentially near the patch (``circumferential_nodes``: a fine
zone of +-2 patch half-widths, then a geometric growth to the ends). Criteria: the
linearised membrane + bending stress through the thickness under the patch (on the axial
line through the patch centre, ``fem.sections.linearised_at``) and at the weld (the
largest station of the open model, ``fem.weld``), both against yield / safety factor.
The point value under the patch is singular in the limit of a point load and never used.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

import fem
import mesh
from fem.loads import PatchLoad
from fem.sections import linearised_at

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case

#: Patch centre: the middle of the open turn (its free ends are half a turn away).
CENTRE_RAD = math.pi
#: The fine zone spans this many patch half-widths either side of the centre.
FINE_ZONE = 2.0
#: Growth of the circumferential element angle away from the fine zone, and its cap.
GROWTH = 1.35
MAX_STEP_RAD = math.radians(20.0)


@dataclass(frozen=True)
class JamChoice:
    """The jam model's discretisation (one open turn; ``level`` halves every size)."""

    radial_elements: int = 8
    thickness_layers: int = 2
    patch_steps: int = 3  # circumferential elements per patch half-width in the fine zone
    radial_grading: float = 1.0

    @staticmethod
    def from_case(case: Case) -> JamChoice:
        return JamChoice(case["jam.radial_elements"], case["jam.thickness_layers"], case["jam.patch_steps"])

    def finer(self) -> JamChoice:
        return JamChoice(
            2 * self.radial_elements, 2 * self.thickness_layers, 2 * self.patch_steps, self.radial_grading**0.5
        )

    @property
    def label(self) -> str:
        return (
            f"open turn HexS2 {self.radial_elements}x{self.thickness_layers}, {self.patch_steps} per patch half-width"
        )


@dataclass(frozen=True)
class JamSetup:
    """What the jam scene needs from the case."""

    torque_limit_nm: float
    lump_size_m: float
    clearance_m: float
    friction: float  # mu_p of the bulk on the flight (Eq. 4)
    inner_radius_m: float
    outer_radius_m: float

    @staticmethod
    def from_case(case: Case) -> JamSetup:
        from .drive import drive

        return JamSetup(
            torque_limit_nm=drive(case).torque_limit_nm,
            lump_size_m=case["jam.lump_size_m"],
            clearance_m=case["casing.clearance_m"],
            friction=adapters.bulk(case).flight_friction,
            inner_radius_m=case["flight.inner_radius_m"],
            outer_radius_m=case["flight.outer_radius_m"],
        )

    def overhang_m(self, effective_outer_radius_m: float) -> float:
        """w = d - (clearance + recession): how far the lump overhangs the worn flight."""
        return self.lump_size_m - self.clearance_m - (self.outer_radius_m - effective_outer_radius_m)

    def patch(self, effective_outer_radius_m: float, centre_rad: float = CENTRE_RAD) -> PatchLoad | None:
        """The lump's contact patch on the worn flight, or None when the lump passes the gap."""
        w = min(self.overhang_m(effective_outer_radius_m), effective_outer_radius_m - self.inner_radius_m)
        if w <= 0.0:
            return None
        r_c = effective_outer_radius_m - 0.5 * w
        return PatchLoad(
            centre_angle_rad=centre_rad,
            half_angle_rad=0.5 * self.lump_size_m / r_c,
            inner_radius_m=effective_outer_radius_m - w,
            outer_radius_m=effective_outer_radius_m,
            torque_nm=self.torque_limit_nm,
            friction=self.friction,
        )

    def summary(self, effective_outer_radius_m: float) -> dict:
        p = self.patch(effective_outer_radius_m)
        out = {
            "torque_limit_nm": self.torque_limit_nm,
            "lump_size_m": self.lump_size_m,
            "clearance_m": self.clearance_m,
            "overhang_m": self.overhang_m(effective_outer_radius_m),
        }
        if p is not None:
            r_c = p.centre_radius_m
            out.update(
                patch_inner_radius_m=p.inner_radius_m,
                patch_outer_radius_m=p.outer_radius_m,
                patch_half_angle_rad=p.half_angle_rad,
                contact_radius_m=r_c,
                circumferential_force_n=self.torque_limit_nm / r_c,
            )
        return out


def focus_nodes(
    half_angle_rad: float, steps: int, centre_rad: float = CENTRE_RAD, extent_rad: float = 2.0 * math.pi
) -> np.ndarray:
    """Node angles as fractions of the extent: uniform steps of half_angle / ``steps`` over
    +-FINE_ZONE half-widths about the centre, then growing by GROWTH up to MAX_STEP_RAD (the
    last step to each end at most 1.3 x that); symmetric about the centre, which is a node."""
    h = half_angle_rad / steps
    fine = FINE_ZONE * half_angle_rad
    n_fine = int(math.ceil(fine / h))
    steps_out: list[float] = list(h * np.arange(n_fine + 1))  # angles from the centre, growing
    step = h
    limit = min(centre_rad, extent_rad - centre_rad)
    while steps_out[-1] < limit:
        step = min(step * GROWTH, MAX_STEP_RAD)
        steps_out.append(steps_out[-1] + step)
    steps_out[-1] = limit  # the end node exactly; a sliver last step is merged
    if len(steps_out) > 2 and steps_out[-1] - steps_out[-2] < 0.3 * (steps_out[-2] - steps_out[-3]):
        del steps_out[-2]
    side = np.asarray(steps_out)
    nodes = np.unique(np.concatenate((centre_rad - side, centre_rad + side)))
    return np.clip(nodes / extent_rad, 0.0, 1.0)


def jam_estimate(case: Case, choice: JamChoice | None = None, circumferential: int | None = None):
    """The size of the jam scene's open turn before it is built (a ``cases.scenes.budget.Estimate``, from the
    ``jam.*`` mesh keys); ``circumferential``: its element count when the caller has it (else from the
    lump's patch on the new flight, as :class:`JamModel` builds it)."""
    from .budget import Estimate, structured_dofs

    choice = choice or JamChoice.from_case(case)
    if circumferential is None:
        setup = JamSetup.from_case(case)
        patch = setup.patch(setup.outer_radius_m)
        circumferential = focus_nodes(patch.half_angle_rad, choice.patch_steps).size - 1 if patch else 1
    keys = (
        ("jam.radial_elements", choice.radial_elements),
        ("jam.thickness_layers", choice.thickness_layers),
        ("jam.patch_steps", choice.patch_steps),
    )
    dofs = structured_dofs(choice.radial_elements, circumferential, choice.thickness_layers, "HexS2", "open")
    return Estimate("jam scene (open turn HexS2)", keys, dofs, fem.solvers.choose(case["fem.solver"], dofs))


@dataclass(frozen=True)
class JamStructure:
    """One evaluation of the jam scene (SI); stresses 0 when the lump passes the gap."""

    patch_stress_pa: float  # linearised membrane + bending on the line through the patch centre
    weld_stress_pa: float  # linearised at the weld (largest station)
    tip_deflection_m: float
    overhang_m: float
    dofs: int
    seconds: dict = field(default_factory=dict)
    fields: object = None  # (FlightMesh, StressResult) if kept
    patch: PatchLoad | None = None  # the load solved (None: the lump passes)


class JamModel:
    """One open turn, refined near the patch, morphed to each thickness profile."""

    def __init__(self, case: Case, setup: JamSetup | None = None, choice: JamChoice | None = None):
        choice = choice or JamChoice.from_case(case)
        if case["flight.pitch_m"] <= 0.0:
            raise CaseError(
                "flight.pitch_m = 0.0: the jam scene needs a helicoid (the lump pushes on the "
                "inclined face), allowed > 0"
            )
        self.case, self.choice = case, choice
        self.setup = setup or JamSetup.from_case(case)
        self.material = adapters.material(case)
        self.solver = case["fem.solver"]
        new_flight = adapters.new_flight_profile(case)
        patch = self.setup.patch(self.setup.outer_radius_m)
        if patch is None:  # the mesh is refined about the patch: without one there is no jam scene
            raise CaseError(
                f"jam lump overhang on the new flight = {self.setup.overhang_m(self.setup.outer_radius_m):.4g} m "
                "(jam.lump_size_m - casing.clearance_m): allowed > 0 for the jam scene (the lump passes the gap)"
            )
        nodes = focus_nodes(patch.half_angle_rad, choice.patch_steps)
        from .budget import check

        check(case, jam_estimate(case, choice, nodes.size - 1))  # before the mesh is built (issue 26)
        self.floor_m = adapters.thickness_floor_m(case)  # mesh.thickness_floor_m, as cases.scenes.models
        self.flight_mesh = mesh.build_flight(
            adapters.mesh_geometry(case),
            new_flight,
            turns=1,
            kind="hex",
            radial_elements=choice.radial_elements,
            circumferential_elements=nodes.size - 1,
            circumferential_nodes=nodes,
            thickness_layers=choice.thickness_layers,
            radial_grading=choice.radial_grading,
            engine="numpy",
            thickness_floor_m=self.floor_m,
        )

    def prepare(self, radius_m, thickness_m) -> PatchLoad | None:
        """Morph the mesh to the profile (``mesh.morph``) without solving; the lump's patch on it
        (None: the lump passes the gap). ``cases.scenes.screening`` bounds the demands from it."""
        profile = mesh.ThicknessProfile(
            radius_m=np.asarray(radius_m, float), thickness_m=np.asarray(thickness_m, float)
        )
        self.flight_mesh = mesh.morph(self.flight_mesh, profile)
        patch = self.setup.patch(float(self.flight_mesh.effective_outer_radius_m))
        if patch is None:
            return None
        radii = self.flight_mesh.radii_m
        edge_element = float(radii[-1] - radii[-2])
        if patch.outer_radius_m - patch.inner_radius_m < edge_element:
            # a lump that barely overhangs the receded edge: a patch narrower than the outermost
            # radial element is spread over that element (resultant and torque unchanged); its
            # stress is then the mesh's, not the lump's (resolution limit of the jam model)
            patch = replace(patch, inner_radius_m=patch.outer_radius_m - edge_element)
        return patch

    def passing(self, seconds: dict | None = None) -> JamStructure:
        """The jam scene where the lump passes the gap of the current mesh: no load, every demand 0."""
        r_eff = float(self.flight_mesh.effective_outer_radius_m)
        return JamStructure(0.0, 0.0, 0.0, self.setup.overhang_m(r_eff), 0, seconds or {})

    def evaluate(self, radius_m, thickness_m, keep_fields: bool = False) -> JamStructure:
        """The two jam demands on the profile; only the weld stations and the line under the patch are
        recovered (``fem.solve(recover="weld")``), every stress field with ``keep_fields``."""
        t0 = time.perf_counter()
        patch = self.prepare(radius_m, thickness_m)
        r_eff = float(self.flight_mesh.effective_outer_radius_m)
        t1 = time.perf_counter()
        if patch is None:
            return self.passing({"mesh": t1 - t0, "fem": 0.0})
        res = fem.solve(
            self.flight_mesh,
            self.material,
            fem.Loads(patch=patch),
            ends="open",
            element="HexS2",
            solver=self.solver,
            recover="all" if keep_fields else "weld",
        )
        scl = linearised_at(self.flight_mesh, res, self.material, patch.centre_radius_m, patch.centre_angle_rad)
        t2 = time.perf_counter()
        return JamStructure(
            patch_stress_pa=float(scl.stress_pa[0]),
            weld_stress_pa=float(res.weld_stress_pa),
            tip_deflection_m=float(res.tip_deflection_m),
            overhang_m=self.setup.overhang_m(r_eff),
            dofs=res.dofs,
            seconds={"mesh": t1 - t0, "fem": t2 - t1},
            fields=(self.flight_mesh, res) if keep_fields else None,
            patch=patch,
        )
