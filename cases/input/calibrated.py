"""The Archard coefficient K that belongs to each kinematics preset.

K is not a material constant the paper's model and ours share: it is calibrated with the model
it is used with. A case that does not set ``wear.coefficient`` gets the K of its
``model.kinematics`` preset:

- ``paper``: 3.685e-4, the paper's own K (Table 2; Sect. 2.3), which stays with the paper's model;
- ``gabler``: 7.305e-4, fitted on all 12 rows of Table 7 (relative least squares, area-weighted
  averages; ``flightlife calibrate cases/lx200.toml cases/edem_table7.csv --loo
  --set model.kinematics=gabler``);
- ``granular`` (the default, the balanced bulk of ``wear.bulk_balance``): 4.909e-4, fitted the same
  way (``flightlife calibrate cases/lx200.toml cases/edem_table7.csv --loo``; leave-one-out over the
  10 distinct runs: worst 34.6 %, RMS 16.7 %, docs/wear-model.md).

A single ``model.*`` key that overrides one choice of the preset keeps the preset's K: refit it
with ``flightlife calibrate`` (and set ``wear.coefficient``) for another combination.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

#: model.kinematics preset -> its calibrated K (module doc)
PRESET_COEFFICIENT = {"paper": 3.685e-4, "gabler": 7.305e-4, "granular": 4.909e-4}


def default_coefficient(values: Mapping[str, Any]) -> float:
    """``wear.coefficient`` of a case that does not set it: its preset's K (module doc)."""
    return PRESET_COEFFICIENT[values["model.kinematics"]]
