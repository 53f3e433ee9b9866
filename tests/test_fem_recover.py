"""Work a solve need not do: the stress fields a caller does not read (``fem.solve(recover="weld")``)
must leave the very numbers of the full recovery."""

from __future__ import annotations

import numpy as np
import pytest

import fem
from cases import adapters, load_case
from cases.jam import JamChoice, JamModel

from test_jam import LX200


def test_recover_weld_gives_the_full_recovery_s_weld_tip_and_displacement():
    """The jam scene's open turn (coarse): recover="weld" returns the same displacement, weld
    stress, tip deflection and resultants as the full recovery, bit for bit, and no stress field."""
    case = load_case(LX200)
    model = JamModel(case, choice=JamChoice(4, 1, 2))
    r = adapters.radial_grid(case)
    patch = model.prepare(r, np.full(r.size, 0.006))
    loads = fem.Loads(patch=patch)
    full = fem.solve(model.flight_mesh, model.material, loads, ends="open", element="HexS2")
    weld = fem.solve(model.flight_mesh, model.material, loads, ends="open", element="HexS2", recover="weld")
    assert np.array_equal(full.dof_displacement_m, weld.dof_displacement_m)
    for name in ("weld_stress_pa", "weld_membrane_pa", "weld_bending_pa", "tip_deflection_m", "away_offset_m"):
        assert getattr(weld, name) == getattr(full, name), name
    assert np.array_equal(full.reaction_n, weld.reaction_n)
    assert weld.von_mises_qp_pa is None and np.isnan(weld.max_von_mises_pa)
    with pytest.raises(fem.FemError, match="recover"):
        fem.solve(model.flight_mesh, model.material, loads, ends="open", recover="stresses")
