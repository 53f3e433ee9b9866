"""Warnings where a result is outside the models' comfort: one line each, on stderr.

A warning does not stop a command (the input is valid); it says which result to distrust
and why. Printed by ``stress``, ``life`` and ``wear`` as ``flightlife: warning: ...``.

- The wear model (Eqs. 1-17) was checked against the paper's EDEM runs (Tables 6 and 7,
  ``cases/edem_table7.csv``): pitch 0.150-0.225 m, speed 120-360 rpm, fill 0.2-0.8, on the
  LX-200 shaft (r_i = 0.020 m). A pitch outside that range, or a helix angle at the shaft
  steeper than the steepest of those runs (pitch 0.225 m at r_i = 0.020 m: 60.8 deg), is
  outside what it was checked on.
- Linear elasticity (fem/) holds below yield: a weld or peak stress above
  ``material.yield_strength_pa`` is an upper estimate of a plastic state.
- The structural model's estimated error (``cases.scenes.selection``) above ``accuracy.target``,
  or above :data:`MODEL_ERROR_WARN` without a target.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable

#: pitch range of the EDEM runs the wear model was checked on (Table 6 / edem_table7.csv), m
CHECKED_PITCH_M = (0.150, 0.225)
#: shaft radius of those runs (the LX-200, cases/lx200.toml), m
CHECKED_SHAFT_RADIUS_M = 0.020
#: the steepest helix angle at the shaft among them, deg: atan(0.225 / (2 pi 0.020))
MAX_CHECKED_SHAFT_HELIX_DEG = math.degrees(math.atan(CHECKED_PITCH_M[1] / (2 * math.pi * CHECKED_SHAFT_RADIUS_M)))
#: model error worth a warning when the case sets no accuracy.target (assumption: 5 %, the issue's figure)
MODEL_ERROR_WARN = 0.05


def shaft_helix_deg(pitch_m: float, inner_radius_m: float) -> float:
    """Helix angle of the flight at the shaft, atan(H / (2 pi r_i)), in degrees."""
    return math.degrees(math.atan(pitch_m / (2 * math.pi * inner_radius_m)))


def case_warnings(case) -> list[str]:
    """The wear model's comfort: pitch and helix angle at the shaft against the checked runs."""
    pitch, ri = case["flight.pitch_m"], case["flight.inner_radius_m"]
    if pitch <= 0.0:
        return []  # the flat verification annulus: no wear model involved
    out = []
    lo, hi = CHECKED_PITCH_M
    if not lo <= pitch <= hi:
        out.append(
            f"flight.pitch_m = {pitch:g}: outside {lo:g}-{hi:g} m, the pitches the wear model was checked "
            "on against EDEM (paper Tables 6-7); treat the wear rates as an extrapolation"
        )
    angle = shaft_helix_deg(pitch, ri)
    if angle > MAX_CHECKED_SHAFT_HELIX_DEG + 0.05:
        out.append(
            f"helix angle at the shaft {angle:.1f} deg (flight.pitch_m = {pitch:g}, flight.inner_radius_m = "
            f"{ri:g}): steeper than the {MAX_CHECKED_SHAFT_HELIX_DEG:.1f} deg the wear model was checked "
            "on; the fill pressure near the shaft is an extrapolation"
        )
    return out


def stress_warnings(case, stresses_pa: dict[str, float | None]) -> list[str]:
    """A stress above yield: ``stresses_pa`` maps a name ('weld stress') to its value."""
    fy = case["material.yield_strength_pa"]
    return [
        f"{name} {value / 1e6:.1f} MPa is above the yield strength {fy / 1e6:.1f} MPa "
        "(material.yield_strength_pa): the linear-elastic result overstates a plastic state"
        for name, value in stresses_pa.items()
        if value is not None and math.isfinite(value) and value > fy
    ]


def model_error_warnings(estimate) -> list[str]:
    """The estimated model error above the target, or above 5 % without one."""
    err = estimate.relative_error
    if err is None or not math.isfinite(err):
        return []
    if estimate.target is not None:
        if err <= estimate.target:
            return []
        limit = f"the target accuracy.target = {estimate.target:g}"
    elif err <= MODEL_ERROR_WARN:
        return []
    else:
        limit = f"{MODEL_ERROR_WARN:.0%}"
    choice = getattr(estimate, "choice", None)
    fix = (
        "use --model sector"
        if getattr(choice, "name", "") == "plate"
        else "refine with --set mesh.radial_elements=N --set mesh.thickness_layers=N"
    )
    return [
        f"estimated model error {err:.1%} is above {limit}: {fix}, or set accuracy.target to let the tool "
        "choose the model"
    ]


def warn(lines: Iterable[str]) -> None:
    for line in lines:
        print(f"flightlife: warning: {line}", file=sys.stderr)


def report(case, estimate=None, stresses_pa: dict[str, float | None] | None = None) -> list[str]:
    """Print (and return) every warning of a command's result."""
    lines = [
        *case_warnings(case),
        *stress_warnings(case, stresses_pa or {}),
        *(model_error_warnings(estimate) if estimate is not None else []),
    ]
    warn(lines)
    return lines
