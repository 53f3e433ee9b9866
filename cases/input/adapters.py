"""Turn a validated :class:`cases.Case` into the parameter objects of the packages below.

One function per object, so every command builds them the same way. Other
packages' adapters (mesh, fem) may be appended below the wear section.
"""

from __future__ import annotations

import numpy as np

import wear
from wear.evolution import ThicknessState, WearModel, initial_state, wear_model

from .errors import CaseError
from .loader import Case


# ---------------------------------------------------------------- wear
def flight_geometry(case: Case) -> wear.FlightGeometry:
    """``[flight]`` -> :class:`wear.FlightGeometry` (the wear model needs a helicoid: pitch > 0)."""
    if case["flight.pitch_m"] <= 0:
        raise CaseError(
            f"flight.pitch_m = {case['flight.pitch_m']!r}: allowed (0, 5] for the wear model "
            "(pitch 0 is the flat-annulus FEM check only)"
        )
    return wear.FlightGeometry(
        inner_radius_m=case["flight.inner_radius_m"],
        outer_radius_m=case["flight.outer_radius_m"],
        pitch_m=case["flight.pitch_m"],
        thickness_m=case["flight.thickness_m"],
        thickness_basis=case["flight.thickness_basis"],
    )


def bulk(case: Case) -> wear.Bulk:
    """``[bulk]`` -> :class:`wear.Bulk`."""
    return wear.Bulk(
        density_kg_per_m3=case["bulk.density_kg_per_m3"],
        flight_friction_angle_deg=case["bulk.flight_friction_angle_deg"],
        shell_friction=case["bulk.shell_friction"],
        internal_friction=case["bulk.internal_friction"],
        particle_diameter_m=case["bulk.particle_diameter_m"],
    )


def operating_point(case: Case) -> wear.OperatingPoint:
    """The rated operating point ``[operation]``."""
    return wear.OperatingPoint(speed_rpm=case["operation.speed_rpm"], fill=case["operation.fill"])


def duty_schedule(case: Case) -> wear.DutySchedule:
    """``[[duty]]`` (or the rated point with share 1)."""
    return wear.DutySchedule(
        points=tuple(wear.OperatingPoint(d.speed_rpm, d.fill) for d in case.duty),
        shares=tuple(d.share for d in case.duty),
    )


def archard(case: Case) -> wear.Archard:
    """``[wear]`` -> :class:`wear.Archard` (base-metal hardness)."""
    return wear.Archard(coefficient=case["wear.coefficient"], hardness_pa=case["wear.hardness_pa"])


def layered_hardness(case: Case) -> wear.LayeredHardness:
    """Base metal ``wear.hardness_pa`` under an optional ``[hardfacing]`` (thickness in ``flight.thickness_basis``)."""
    layer = None
    if case["hardfacing.enabled"]:
        layer = wear.Layer(thickness_m=case["hardfacing.thickness_m"], hardness_pa=case["hardfacing.hardness_pa"])
    return wear.LayeredHardness(base_hardness_pa=case["wear.hardness_pa"], hardfacing=layer)


#: ``model.kinematics`` presets: (bulk_rotation, free_surface, shell_pressure, fluctuation, pressure).
KINEMATICS_PRESETS = {
    "paper": ("particle", "screw", "centrifugal", "none", "eq9"),
    "gabler": ("ring", "bulk", "janssen", "none", "eq9"),
    "granular": ("ring", "bulk", "janssen", "shear", "balance"),
}


def kinematics(case: Case) -> wear.Kinematics:
    """``[model]`` -> :class:`wear.Kinematics`: the ``model.kinematics`` preset, single keys override it."""
    preset = KINEMATICS_PRESETS[case["model.kinematics"]]
    names = ("bulk_rotation", "free_surface", "shell_pressure", "fluctuation", "pressure")
    rot, surf, shell, fluct, pressure = (
        case[f"model.{n}"] if case[f"model.{n}"] is not None else d for n, d in zip(names, preset)
    )
    if surf == "bulk" and rot != "ring":
        raise CaseError(
            f"model.free_surface = {surf!r}: allowed 'bulk' only with model.bulk_rotation = 'ring' "
            f"(got {rot!r}); use 'screw'"
        )
    if shell != "centrifugal" and rot != "ring":
        raise CaseError(
            f"model.shell_pressure = {shell!r}: allowed only with "
            f"model.bulk_rotation = 'ring' (got {rot!r}); use 'centrifugal'"
        )
    if pressure == "balance" and (rot != "ring" or case["model.helix_angle"] != "local"):
        raise CaseError(
            f"model.pressure = {pressure!r}: allowed 'balance' only with model.bulk_rotation = 'ring' "
            f"and model.helix_angle = 'local' (got {rot!r}, {case['model.helix_angle']!r}); use 'eq9'"
        )
    return wear.Kinematics(
        helix_angle=case["model.helix_angle"],
        helix_angle_deg=case["model.helix_angle_deg"],
        bulk_rotation=rot,
        free_surface=surf,
        shell_pressure=shell,
        fluctuation=fluct,
        pressure=pressure,
    )


def wear_case(case: Case) -> wear.WearCase:
    """Everything the wear model needs, from one validated case."""
    return wear.WearCase(
        flight=flight_geometry(case),
        bulk=bulk(case),
        rated=operating_point(case),
        duty=duty_schedule(case),
        archard=archard(case),
        layers=layered_hardness(case),
        kinematics=kinematics(case),
    )


def traction_function(case: Case, op: wear.OperatingPoint | None = None):
    """The FEM load ``r -> (pressure_pa, shear_pa)`` for the case (rated point by default)."""
    return wear.traction_function(flight_geometry(case), bulk(case), op or operating_point(case), kinematics(case))


def radial_grid(case: Case) -> np.ndarray:
    """The wear and life grid: ``life.radial_points`` radii from r_i to r_a."""
    return np.linspace(case["flight.inner_radius_m"], case["flight.outer_radius_m"], case["life.radial_points"])


def has_wear(case: Case) -> bool:
    """Whether the case wears: a helicoid (the wear model needs pitch > 0) or a uniform rate."""
    return case["life.uniform_wear_rate_m_per_s"] is not None or case["flight.pitch_m"] > 0


def wear_setup(case: Case, r_m: np.ndarray) -> tuple[WearModel, ThicknessState]:
    """The wear rates and the new flight's state on the grid ``r_m`` (``wear.evolution``).

    ``life.uniform_wear_rate_m_per_s`` replaces the paper's rates by a uniform depth rate
    everywhere (verification: the semi-analytic plate life); the hardness of the base metal
    is kept so that a hardfacing still changes the rate by H_hf / H_base.
    """
    rate = case["life.uniform_wear_rate_m_per_s"]
    # the new flight's thickness per radius for a helicoid form (one value for a sectional one)
    t0 = nominal_thickness(case, r_m) if case["flight.form"] != "sectional" else None
    if rate is None:
        wc = wear_case(case)
        return wear_model(wc, r_m), initial_state(wc, r_m, t0)
    k, h = case["wear.coefficient"], case["wear.hardness_pa"]
    hf = case["hardfacing.hardness_pa"] if case["hardfacing.enabled"] else h
    wm = WearModel(
        r_m=r_m,
        intensity_w_per_m2=np.full(r_m.shape, rate * h / k),
        coefficient=k,
        base_hardness_pa=h,
        hardfacing_hardness_pa=hf,
    )
    st = ThicknessState(
        r_m=r_m,
        depth_m=np.zeros_like(r_m),
        time_s=0.0,
        thickness_m=case["flight.thickness_m"] if t0 is None else t0,
        pitch_m=case["flight.pitch_m"],
        hardfacing_m=case["hardfacing.thickness_m"] if case["hardfacing.enabled"] else 0.0,
        thickness_basis=case["flight.thickness_basis"],
    )
    return wm, st


# ---------------------------------------------------------------- mesh
def mesh_geometry(case: Case):
    """``[flight]`` -> :class:`mesh.FlightGeometry` (pitch 0 allowed: the flat annulus)."""
    import mesh

    return mesh.FlightGeometry(
        inner_radius_m=case["flight.inner_radius_m"],
        outer_radius_m=case["flight.outer_radius_m"],
        pitch_m=case["flight.pitch_m"],
        handedness=case["flight.handedness"],
        thickness_basis=case["flight.thickness_basis"],
    )


def new_flight_profile(case: Case):
    """The new flight's thickness profile (``flight.thickness_basis``): constant for
    ``flight.form = 'sectional'``, root to edge for ``'helicoid'`` (``mesh.helicoid_form_profile``)."""
    import mesh

    if case["flight.form"] == "helicoid":
        return mesh.helicoid_form_profile(
            case["flight.inner_radius_m"],
            case["flight.thickness_m"],
            case["flight.outer_radius_m"],
            case["flight.edge_thickness_m"],
        )
    return mesh.ThicknessProfile.constant(case["flight.thickness_m"])


def nominal_thickness(case: Case, r_m) -> np.ndarray:
    """The new flight's thickness at radii ``r_m`` (``flight.thickness_basis``)."""
    return np.asarray(new_flight_profile(case)(np.asarray(r_m, dtype=float)), dtype=float)


def geometry_from_case(case: Case):
    """(FlightGeometry, ThicknessProfile of the new flight, hardfacing thickness or None)."""
    hf = case["hardfacing.thickness_m"] if case["hardfacing.enabled"] else None
    return mesh_geometry(case), new_flight_profile(case), hf


#: The thickness floor of every mesh of a case that sets no ``mesh.thickness_floor_m``: this share of
#: the new flight's thinnest thickness (the edge's). Assumption, NOT in the paper: 5 % of the sheet is
#: where the worn edge is taken as gone, well below any thickness limit (``failure.min_thickness_fraction``).
DEFAULT_FLOOR_FRACTION = 0.05


def thickness_floor_m(case: Case) -> float:
    """The one thickness floor of ``mesh``, ``stress`` and ``life`` (``mesh.build_flight``: a worn edge
    thinner than it is cut off): ``mesh.thickness_floor_m``, else :data:`DEFAULT_FLOOR_FRACTION` of the
    new flight's thinnest thickness. Refused at or above that thinnest thickness, with the reason: it
    would cut the new flight's own edge off (a floor above the root leaves no flight at all)."""
    thinnest = float(new_flight_profile(case).thickness_m.min())
    floor = case["mesh.thickness_floor_m"]
    if floor is None:
        return DEFAULT_FLOOR_FRACTION * thinnest
    if floor >= thinnest:
        what = "flight.edge_thickness_m" if case["flight.form"] == "helicoid" else "flight.thickness_m"
        raise CaseError(
            f"mesh.thickness_floor_m = {floor!r}: allowed (0, {thinnest:g}), below the new flight's "
            f"thinnest thickness ({what} = {thinnest:g} m): a floor at or above it cuts the new "
            f"flight's edge off before any wear (default: {DEFAULT_FLOOR_FRACTION:g} x {thinnest:g} m)"
        )
    return float(floor)


def mesh_options_from_case(case: Case) -> dict:
    """Keyword arguments of ``mesh.build_flight`` from the case's ``[mesh]`` section (the floor:
    :func:`thickness_floor_m`, the same as ``stress`` and ``life`` mesh with)."""
    opts = dict(
        kind=case["mesh.kind"],
        radial_elements=case["mesh.radial_elements"],
        circumferential_elements=case["mesh.circumferential_elements"],
        thickness_layers=case["mesh.thickness_layers"],
        hardfacing_layers=case["mesh.hardfacing_layers"],
        radial_grading=case["mesh.radial_grading"],
        thickness_floor_m=thickness_floor_m(case),
    )
    if case["mesh.sector_deg"] is not None:
        opts["extent_deg"] = case["mesh.sector_deg"]
    else:
        opts["turns"] = case["mesh.turns"]
    return opts


# ---------------------------------------------------------------- fem
def material(case: Case):
    """``[material]`` -> :class:`fem.Material`."""
    import fem

    return fem.Material(
        youngs_modulus_pa=case["material.youngs_modulus_pa"],
        poisson_ratio=case["material.poisson_ratio"],
        density_kg_per_m3=case["material.density_kg_per_m3"],
    )
