"""The numbers a design check compares (``cases.input.requirements``): one function per quantity.

- ``flight_mass_kg``: the new flight's steel, ``material.density_kg_per_m3`` (7,800 kg/m3,
  the paper's Table 4) times the sheet's volume (:func:`flight_volume_m3`). The shaft is not
  included. A hardfacing layer is the top of the sheet (``docs/mesh.md``), so it adds no volume;
  its weld metal is taken at the same density.
- ``mass_flow_t_per_h``: the conveyed mass flow, ``cases.sweep.throughput`` (``wear.mass_flow``).
- ``power_kw``, ``torque_nm``: the drive's operating power and torque at the flight, no losses
  (``cases.scenes.drive``; the largest over the duty points).
- ``power_standard_kw``: DIN 15262's shaft power at the rated point (``cases.scenes.drive``'s
  standard estimate: ``wear.standard.din15262_power_w`` for the mass flow over the screw's
  length, all of it lift, L = H = ``flight.length_m``, lambda = ``drive.progress_resistance``),
  divided by the requirement's ``drive_efficiency``: the motor power the standard asks for.
- ``jam_margin``: the new flight's jam margin, 1 - (the larger of the stress under the lump and
  at the weld) / the allowable (``cases.scenes.jam_model``: the lump at the drive's torque limit; one open-turn
  solve, about 0.3 s).
- ``design_life_hours``: the life at the requirement's quantile of the prior
  (``cases.uncertainty.quantile``), or the nominal life.

Flight volume. The underside is the helicoid z = c theta, c = H / (2 pi), whose area element
is sqrt(r^2 + c^2) dr dtheta. A sheet of thickness t(r) normal to it (the default basis) fills
the volume int int (t - H_m t^2 + K t^3 / 3) dA of a normal offset (Steiner's formula), and a
helicoid is a minimal surface (mean curvature H_m = 0) with Gaussian curvature
K = -c^2 / (r^2 + c^2)^2, so per turn

    V_turn = 2 pi int_{r_i}^{r_a} (t(r) - t(r)^3 c^2 / (3 (r^2 + c^2)^2)) sqrt(r^2 + c^2) dr

(the curvature term is -0.14 % for the LX-200's 8 mm sheet at 0.15 m pitch). In the axial basis the volume
is the projected one, V_turn = 2 pi int t(r) r dr. The screw has L / H turns. The integrals
are Gauss-Legendre sums over [r_i, r_a] (64 points: exact to rounding for the constant and the
linearly tapering sheets of both flight forms); ``tests/test_design_check_metrics.py`` checks
them against the closed form of the constant sheet.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case
from ..input.requirements import Requirements

#: Gauss-Legendre points of the radial integrals (module doc)
POINTS = 64


def flight_volume_m3(case: Case) -> float:
    """The new flight's sheet volume over the screw length (module doc)."""
    pitch = case["flight.pitch_m"]
    if pitch <= 0.0:
        raise CaseError(
            f"flight.pitch_m = {pitch!r}: the flight mass needs a helicoid; allowed > 0 with a "
            "flight_mass_kg requirement or objective"
        )
    ri, ra = case["flight.inner_radius_m"], case["flight.outer_radius_m"]
    x, w = np.polynomial.legendre.leggauss(POINTS)
    r = 0.5 * (ra - ri) * x + 0.5 * (ra + ri)
    w = 0.5 * (ra - ri) * w
    t = adapters.nominal_thickness(case, r)
    if case["flight.thickness_basis"] == "axial":
        per_turn = 2.0 * math.pi * float(np.sum(w * t * r))
    else:
        c2 = (pitch / (2.0 * math.pi)) ** 2
        s = np.sqrt(r * r + c2)
        per_turn = 2.0 * math.pi * float(np.sum(w * (t - t**3 * c2 / (3.0 * s**4)) * s))
    return per_turn * case["flight.length_m"] / pitch


def flight_mass_kg(case: Case) -> float:
    return case["material.density_kg_per_m3"] * flight_volume_m3(case)


def mass_flow_t_per_h(case: Case) -> float:
    from .throughput import throughput_kg_per_s

    return throughput_kg_per_s(case) * 3.6


def _drive(case: Case):
    from ..scenes.drive import drive

    return drive(case)


def power_kw(case: Case) -> float:
    d = _drive(case)
    return max([d.rated.power_kw, *(p.power_kw for p in d.duty)])


def torque_nm(case: Case) -> float:
    d = _drive(case)
    return max([d.rated.torque_nm, *(p.torque_nm for p in d.duty)])


def power_standard_kw(case: Case, reqs: Requirements) -> float:
    """The motor power DIN 15262 asks for: ``cases.scenes.drive``'s standard estimate at the shaft
    (``wear.standard.din15262_power_w``, lambda = ``drive.progress_resistance``) / drive_efficiency."""
    return _drive(case).standard.power_kw / reqs.drive_efficiency


def jam_margin(case: Case) -> float:
    """1 - max(stress under the lump, weld stress) / allowable on the new flight (``cases.scenes.jam_model``)."""
    from ..scenes import choose_scene
    from ..scenes.jam_model import JamModel

    model = JamModel(case, choice=choose_scene(case, "jam", None))
    r = np.array([case["flight.inner_radius_m"], case["flight.outer_radius_m"]])
    js = model.evaluate(r, adapters.nominal_thickness(case, r))
    allow = case["material.yield_strength_pa"] / case["failure.safety_factor"]
    return 1.0 - max(js.patch_stress_pa, js.weld_stress_pa) / allow


def metrics(
    case: Case, reqs: Requirements, life_row: Mapping[str, Any] | None = None, life_runner=None
) -> dict[str, Any]:
    """Every quantity ``reqs`` compares or ranks by, as flat row columns; ``life_row``: the design's
    nominal life row (``LifePrediction.row()``), the reference of the life at the quantile;
    ``life_runner``: Case -> such a row, for the prior's samples that need their own life."""
    out: dict[str, Any] = {}
    for q in reqs.quantities:
        if q == "flight_mass_kg":
            out[q] = flight_mass_kg(case)
        elif q == "mass_flow_t_per_h":
            out[q] = mass_flow_t_per_h(case)
        elif q == "power_kw":
            out[q] = power_kw(case)
        elif q == "torque_nm":
            out[q] = torque_nm(case)
        elif q == "power_standard_kw":
            out[q] = power_standard_kw(case, reqs)
        elif q == "jam_margin":
            out[q] = jam_margin(case)
        elif q == "design_life_hours":
            out.update(_life(case, reqs, life_row, life_runner))
        else:  # pragma: no cover - requirements.LIMITS and OBJECTIVES name only the quantities above
            raise AssertionError(q)
    return out


def _life(case: Case, reqs: Requirements, life_row, life_runner) -> dict[str, Any]:
    if life_row is None:
        from ..life import run_design

        life_row = run_design(case)
    if "life_hours" not in life_row:
        raise CaseError(
            f"requirements.life_hours_min: the runner's row has no life_hours (its keys: "
            f"{', '.join(sorted(life_row)) or 'none'}); allowed a life runner, e.g. cases.life:run_design"
        )
    if reqs.life_quantile is None:
        life = life_row.get("life_hours")
        bound = life is None
        return {
            "design_life_hours": case["life.max_hours"] if bound else life,
            "design_life_lower_bound": int(bound),
            "design_life_method": "nominal",
            "design_life_lives": 0,
        }
    from ..uncertainty.quantile import life_at_quantile

    lq = life_at_quantile(
        case, life_row, reqs.life_quantile, reqs.life_quantile_keys, reqs.life_samples, runner=life_runner
    )
    return {
        "design_life_hours": lq.life_hours,
        "design_life_lower_bound": int(lq.lower_bound),
        "design_life_method": lq.method,
        "design_life_lives": lq.lives,
        "life_quantile": reqs.life_quantile,
    }


def lower_bounds(row: Mapping[str, Any]) -> tuple[str, ...]:
    """The quantities of a metrics row that are lower bounds only."""
    return ("design_life_hours",) if row.get("design_life_lower_bound") else ()


def check_design(case: Case, life_row: Mapping[str, Any], runner=None) -> dict[str, Any]:
    """The design check of a case with ``[requirements]``: every quantity they compare
    (:func:`metrics`) and the verdict columns (``cases.input.requirements.Verdict.columns``), one flat
    row (a sweep's results row; ``flightlife life``'s verdict lines)."""
    from ..input.requirements import parse_requirements, verdict

    reqs = parse_requirements(dict(case.requirements), case.uncertainty)
    m = metrics(case, reqs, life_row, runner)
    return {**m, **verdict(reqs, m, lower_bounds(m)).columns()}
