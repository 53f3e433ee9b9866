"""``flightlife stress --scene operating``: the operating scene on the new flight (scikit-fem).

The model, its load cases and its evaluation are the life loop's own (``cases.scenes.models``:
``load_cases``, ``make_model``; the choice by ``cases.scenes.selection.choose``), on the new flight: the
wear model's traction on the carrying face at every operating point of the duty schedule
(Eqs. 9-10), the flight's centrifugal load and weight, times the design factor
(``loads.load_factor`` or ``loads.drive_torque_nm``, docs/fem.md); ``loads.uniform_pressure_pa``
replaces the traction for verification. With several load cases the result is their envelope
(``cases.scenes.models.envelope``) and the fields, the ``--out`` and ``--inp`` files are those of the
governing one (largest weld stress).
"""

from __future__ import annotations

import sys
import time
from typing import cast


def stress(case, pinned, out: str | None = None, inp: str | None = None) -> tuple[dict, list[str]]:
    """The summary of the new flight under the operating load, and its lines for the terminal."""
    import fem

    from ..input import adapters
    from .comfort import report
    from .models import load_cases, make_model
    from .selection import choose_estimated

    if pinned is not None:
        fem.element_spec(pinned.element)  # refuse TetP1 before any work
    lcs = load_cases(case)
    model_error = choose_estimated(case, pinned)  # the automatic choice, or the pinned model's estimate
    choice = model_error.choice
    t0 = time.perf_counter()
    model = make_model(case, lcs, choice)
    t_mesh = time.perf_counter() - t0
    r = adapters.radial_grid(case)
    t = adapters.nominal_thickness(case, r)
    structure = model.evaluate(r, t, keep_fields=True)  # the new flight, as the life loop starts
    _check_finite(case, structure)
    lc = next(c for c in lcs if c.name == structure.governing_load_case)
    common = {
        "load_case": (
            lc.factor_from if lc.loads.uniform_pressure_pa is None else f"uniform pressure, {lc.factor_from}"
        ),
        "load_factor": lc.loads.load_factor,
        "governing_load_case": lc.name,
    }
    if choice.name == "plate":
        kirchhoff = model.results(r, t)[lcs.index(lc)].tip_deflection_kirchhoff_m  # type: ignore[attr-defined]
        summary = _plate_summary(case, structure, lc, kirchhoff, common, time.perf_counter() - t0)
    else:
        summary = _fe_summary(structure, choice, common, t_mesh)
        fm, res = cast(tuple, structure.fields)  # kept: keep_fields=True
        _write_files(out, inp, fm, res, model, lc, summary)
    summary["model_error"] = model_error.summary()
    report(
        case,
        model_error,
        {
            "weld stress": summary["weld_stress_pa"],
            "peak stress away from the weld": summary.get("peak_away_from_weld_pa"),
        },
    )
    return summary, [model_error.describe(), *_lines(summary)]


def _fe_summary(structure, choice, common: dict, t_mesh: float) -> dict:
    fm, res = cast(tuple, structure.fields)
    summary = res.summary()
    # the envelope over the load cases (the same as the governing one's fields for one load case)
    summary.update(
        tip_deflection_m=structure.tip_deflection_m,
        max_von_mises_pa=structure.max_von_mises_pa,
        peak_away_from_weld_pa=structure.peak_away_from_weld_pa,
        model=choice.model_label,
        **common,
        weld_station_stress_pa=res.weld.station_stress_pa,
    )
    sec = dict(res.seconds)
    summary["seconds"] = {
        "mesh": t_mesh,
        "assembly": sec["assembly"] + sec["topology"],
        "solve": sec["solve"],
        "recovery": sec["recovery"],
        "topology": sec["topology"],
        "total": t_mesh + sec["total"],
    }
    return summary


def _lines(summary: dict) -> list[str]:
    lines = [
        f"model {summary['model']}, element {summary['element']}, {summary['dofs']} DOFs, "
        f"solver {summary['solver']} ({summary['load_case']}, factor {summary['load_factor']:g})",
        f"tip deflection   {summary['tip_deflection_m'] * 1e6:10.4f} um",
        f"weld stress      {summary['weld_stress_pa'] / 1e6:10.4f} MPa (linearised membrane + bending)",
    ]
    if "weld_corner_peak_pa" in summary:
        lines += [
            f"corner peak      {summary['weld_corner_peak_pa'] / 1e6:10.4f} MPa (singular; not a failure stress)",
            f"peak away        {summary['peak_away_from_weld_pa'] / 1e6:10.4f} MPa (r - r_i >= 2 t)",
        ]
    lines += [
        f"max von Mises    {summary['max_von_mises_pa'] / 1e6:10.4f} MPa",
        "seconds " + ", ".join(f"{k} {v:.3f}" for k, v in summary["seconds"].items()),
    ]
    return lines


def _check_finite(case, structure) -> None:
    """The structural margins of the new flight are numbers, or one line naming the criterion
    (``cases.life.results.checked``; exit 1): never a printed ``nan``."""
    from .limits import Limits, checked

    limits = Limits.from_case(case)
    checked(
        {
            "weld_stress": 1.0 - structure.weld_stress_pa / limits.allowable_stress_pa,
            "tip_deflection": 1.0 - structure.tip_deflection_m / limits.max_tip_deflection_m,
        },
        0.0,
    )


def _plate_summary(case, structure, lc, kirchhoff_tip_m: float, common: dict, seconds: float) -> dict:
    """The closed-form plate's JSON (``cases.scenes.models.PlateModel``), with its validity warnings."""
    from .selection import plate_admissible

    warnings = plate_admissible(case)
    for w in warnings:
        print(f"flightlife: warning: {w}", file=sys.stderr)
    return {
        "model": "plate",
        "tip_deflection_m": structure.tip_deflection_m,
        "tip_deflection_kirchhoff_m": kirchhoff_tip_m,
        "weld_stress_pa": structure.weld_stress_pa,
        "max_von_mises_pa": structure.max_von_mises_pa,
        "mean_pressure_pa": lc.mean_pressure_pa,
        "dofs": 0,
        "solver": "closed form",
        "element": None,
        **common,
        "warnings": warnings,
        "seconds": {"mesh": 0.0, "assembly": 0.0, "solve": seconds, "recovery": 0.0},
    }


def _write_files(out, inp, fm, res, model, lc, summary: dict) -> None:
    """``--out`` (mesh with displacement and stresses) and ``--inp`` (the CalculiX deck)."""
    from mesh import write_mesh

    if out:
        write_mesh(
            out,
            fm,
            point_data={
                "displacement_m": res.displacement_m,
                "von_mises_pa": res.nodal_von_mises_pa,
                "max_principal_pa": res.nodal_max_principal_pa,
            },
        )
        summary["out"] = str(out)
    if inp:
        from fem.inp import write_inp

        info = write_inp(inp, fm, model.material, lc.loads, element=model.choice.element, ends=model.ends)
        summary["inp"] = {"path": str(inp), **info}
