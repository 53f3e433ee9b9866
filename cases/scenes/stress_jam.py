"""``flightlife stress --scene jam``: the new flight under the lump at the torque limit (``cases.scenes.jam_model``)."""

from __future__ import annotations

import sys
import time
from typing import cast

import numpy as np


def stress(case, choice, margins, out: str | None = None, inp: str | None = None) -> tuple[dict, list[str]]:
    """The summary of the jam scene with the model ``choice`` (a ``cases.scenes.jam_model.JamChoice``) on the new flight,
    and its lines for the terminal; ``margins``: the scene's margins from its two stresses."""
    import fem

    from ..input.adapters import nominal_thickness
    from .comfort import stress_warnings
    from .jam_model import JamModel
    from .limits import Limits, checked

    t0 = time.perf_counter()
    model = JamModel(case, choice=choice)
    t_mesh = time.perf_counter() - t0
    r = np.array([case["flight.inner_radius_m"], case["flight.outer_radius_m"]])
    js = model.evaluate(r, nominal_thickness(case, r), keep_fields=True)
    fm, res = cast(tuple, js.fields)  # kept: keep_fields=True
    allow = case["material.yield_strength_pa"] / case["failure.safety_factor"]
    summary = {
        "scene": "jam",
        "model": choice.label,
        "element": "HexS2",
        "ends": res.ends,
        "dofs": res.dofs,
        "solver": res.solver,
        "patch_stress_pa": js.patch_stress_pa,
        "weld_stress_pa": js.weld_stress_pa,
        "tip_deflection_m": js.tip_deflection_m,
        "allowable_stress_pa": allow,
        "margins": checked(margins(Limits.from_case(case), js.patch_stress_pa, js.weld_stress_pa), 0.0),
        "weld_station_stress_pa": res.weld.station_stress_pa,
        "weld_corner_peak_pa": res.weld_corner_peak_pa,
        "applied_moment_nm": [float(v) for v in res.applied_moment_nm],
        "jam": model.setup.summary(case["flight.outer_radius_m"]),
        "seconds": {"mesh": t_mesh, **js.seconds},
    }
    for w in stress_warnings(
        case, {"jam: stress under the lump": js.patch_stress_pa, "jam: weld stress": js.weld_stress_pa}
    ):
        print(f"flightlife: warning: {w}", file=sys.stderr)
    if out:
        from mesh import write_mesh

        write_mesh(out, fm, point_data={"displacement_m": res.displacement_m, "von_mises_pa": res.nodal_von_mises_pa})
        summary["out"] = str(out)
    if inp:
        from fem.inp import write_inp

        # the load solved (spread over the edge element when narrower than it)
        info = write_inp(inp, fm, model.material, fem.Loads(patch=js.patch), element="HexS2", ends="open")
        summary["inp"] = {"path": str(inp), **info}
    return summary, _lines(summary, choice.label, allow)


def _lines(summary: dict, label: str, allow: float) -> list[str]:
    j = summary["jam"]
    return [
        f"jam scene: lump {j['lump_size_m'] * 1e3:g} mm in a {j['clearance_m'] * 1e3:g} mm gap, overhang "
        f"{j['overhang_m'] * 1e3:.3g} mm, torque limit {j['torque_limit_nm']:.4g} N m "
        f"-> {j.get('circumferential_force_n', 0.0):.4g} N at r = {j.get('contact_radius_m', 0.0) * 1e3:.4g} mm",
        f"model {label}, {summary['dofs']} DOFs, ends open, solver {summary['solver']}",
        f"stress under the lump {summary['patch_stress_pa'] / 1e6:10.4f} MPa (linearised membrane + bending; "
        f"margin {summary['margins']['jam_patch_stress']:.3f} against {allow / 1e6:.4g} MPa)",
        f"weld stress           {summary['weld_stress_pa'] / 1e6:10.4f} MPa (linearised, largest station; "
        f"margin {summary['margins']['jam_weld_stress']:.3f})",
        f"tip deflection        {summary['tip_deflection_m'] * 1e3:10.4f} mm",
    ]
