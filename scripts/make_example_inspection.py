"""Write cases/lx200_inspection.csv: a synthetic gauge inspection of the default LX-200 flight.

The model's own wear state after ``HOURS`` operating hours (``cases.input.adapters.wear_setup`` and
``wear.evolution``, the state the life loop would reach) at nine radii, plus seeded normal gauge
scatter of ``SCATTER_M``, rounded to the gauge's 0.01 mm and never above the new sheet. Rerun it
after a change to the default wear model (scripts/regenerate-docs.sh says when), so that the
README's inspection example and its test restart from the default model's own state.

    python scripts/make_example_inspection.py [cases/lx200.toml] [cases/lx200_inspection.csv]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cases import load_case
from cases.input.adapters import wear_setup

HOURS = 400.0  # before the default life (634.9 h, jam_patch_stress) so the restart has a life left
SCATTER_M = 0.02e-3
SEED = 700
RADII_M = np.linspace(0.020, 0.100, 9)
#: the inspection's calendar date (synthetic; the plan's dates count from it, cases.life.plan)
DATE = "2027-01-20"

HEADER = """\
# Example inspection of an LX-200 flight (cases/lx200.toml): sheet thickness measured with an
# ultrasonic gauge, normal to the carrying face (flight.thickness_basis = "normal", the case's
# default; a case with "axial" reads this column axially), at nine radii after {hours:.0f} operating
# hours. Synthetic (scripts/make_example_inspection.py): the default model's state at {hours:.0f} h
# (kinematics "{kin}", thickness normal to the face) plus {scatter_mm:.2f} mm gauge scatter, dated
# {date} (synthetic; with plan.hours_per_week the plan gives calendar dates from it).
# Use: flightlife life cases/lx200.toml --inspection cases/lx200_inspection.csv
"""


def main(case_path: str = "cases/lx200.toml", out_path: str = "cases/lx200_inspection.csv") -> None:
    case = load_case(Path(case_path))
    wm, state = wear_setup(case, RADII_M)
    worn = wm.advance(state, HOURS * 3600.0)
    t = np.asarray(worn.thickness_left_m)
    noisy = t + np.random.default_rng(SEED).normal(0.0, SCATTER_M, t.shape)
    gauge = np.minimum(np.round(noisy * 1e5) / 1e5, np.asarray(worn.nominal_m))
    rows = "".join(f"{r:.3f},{g:.5f},{HOURS:.0f},{DATE}\n" for r, g in zip(RADII_M, gauge))
    text = HEADER.format(hours=HOURS, kin=case["model.kinematics"], scatter_mm=SCATTER_M * 1e3, date=DATE)
    Path(out_path).write_text(text + "radius_m,thickness_m,operating_hours,date\n" + rows)
    print(f"wrote {out_path}: thickness {gauge.min() * 1e3:.2f}-{gauge.max() * 1e3:.2f} mm at {HOURS:.0f} h")


if __name__ == "__main__":
    main(*sys.argv[1:])
