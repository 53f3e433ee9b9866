"""A cheap runner for tests: the thickness criterion from the wear model alone (a test helper, not in the
packages: issue 21 item 7; the sweep workers import it as ``uncertainty_runners:thickness_life``, this folder
being on ``sys.path`` under pytest and the spawned workers inheriting it).

``thickness_life(case)`` is the time at which the thinnest point reaches
``failure.min_thickness_fraction`` of ``flight.thickness_m`` (``WearModel.time_to_thickness``:
exact for the piecewise-linear thinning, no structure solved). It is the life of the full
loop (``cases.life.run_design``) whenever the thickness criterion governs, as it does for
the LX-200 (tested against ``predict_life``); it knows nothing of the other criteria, so it
is not the default runner.
"""

from __future__ import annotations

import numpy as np

from cases.input import adapters
from cases.input.loader import Case
from cases.life import SECONDS_PER_HOUR


def thickness_life(case: Case) -> dict:
    wm, st = adapters.wear_setup(case, adapters.radial_grid(case))
    t_s = wm.time_to_thickness(st, case["failure.min_thickness_fraction"] * case["flight.thickness_m"])
    hours = t_s / SECONDS_PER_HOUR
    reached = np.isfinite(hours) and hours <= case["life.max_hours"]
    return {
        "life_hours": hours if reached else None,
        "governing_criterion": "thickness" if reached else None,
        "trip_hours.thickness": hours if reached else None,
    }
