"""Inspections as the update reads them: the campaigns with their gauge scatter, and the model's
thickness at given times (``cases.uncertainty.update``, ``cases.uncertainty.posterior``)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

import wear.evolution as we

from ..input.inspection import Inspection

U_EPS = 1e-12


def thickness_at(wm: we.WearModel, st: we.ThicknessState, times_s: np.ndarray) -> np.ndarray:
    """Thickness (the life loop's ``thickness_left_m``, in ``flight.thickness_basis``) of a new flight at ``times_s``,
    shape ``times_s.shape + (radii,)``: closed form of ``wm.advance(st, t)``."""
    t = np.asarray(times_s, dtype=float)[..., None]
    r_hf = wm.rate_in_layer(we.HARDFACING)
    r_b = wm.rate_in_layer(we.BASE)
    d_i, d_f = st.interface_depth_m, st.full_depth_m
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(d_i > 0, np.where(r_hf > 0, d_i / r_hf, np.inf), 0.0)
        depth = np.where(t <= t1, r_hf * t, d_i + r_b * (t - t1))
    depth = np.minimum(np.where(np.isfinite(depth), depth, 0.0), d_f)
    return replace(st, depth_m=depth).thickness_left_m


@dataclass(frozen=True)
class Inspections:
    """Measured profiles stacked for the likelihood."""

    items: tuple[Inspection, ...]
    sigma_m: float

    @property
    def last(self) -> Inspection:
        return self.items[-1]
