"""Mesh convergence on the helicoid (LX-200 flight, periodic 1-degree sector).

Uniform refinement by 2 radially and through the thickness (the radial grading refined
with it); the observed order
p = log2((f1 - f2) / (f2 - f3)) is printed and asserted to be positive and sane, and the
two finest levels must agree within 0.5 %. The raw corner peak must NOT converge (it is
singular), which is why it is never the failure stress.
"""

from __future__ import annotations

import math

import pytest

import fem
from mesh import FlightGeometry, ThicknessProfile, build_flight

GEOM = FlightGeometry(inner_radius_m=0.02, outer_radius_m=0.10, pitch_m=0.15, handedness="right")
PROF = ThicknessProfile.constant(0.008)
LEVELS = [(5, 1), (10, 2), (20, 4), (40, 8)]


def _grading(nr: int) -> float:
    """Ratio 1.2 at 10 radial elements; halving every element keeps the graded spacing
    (ratio -> sqrt(ratio)), so the levels are a uniform refinement by 2."""
    return 1.2 ** (10 / nr)


def _levels(element, kind):
    out = []
    for nr, nl in LEVELS:
        fm = build_flight(GEOM, PROF, extent_deg=1.0, kind=kind, radial_elements=nr,
                          circumferential_elements=1, thickness_layers=nl, radial_grading=_grading(nr))
        out.append(fem.solve(fm, fem.Material(), fem.Loads(uniform_pressure_pa=5e3), element=element))
    return out


def _order(f):
    return math.log2(abs(f[-3] - f[-2]) / abs(f[-2] - f[-1]))


@pytest.mark.slow
@pytest.mark.parametrize("element,kind", [("HexS2", "hex"), ("Hex2", "hex"), ("TetP2", "tet")])
def test_tip_deflection_and_weld_stress_converge(element, kind, record_property):
    res = _levels(element, kind)
    tip = [r.tip_deflection_m for r in res]
    weld = [r.weld_stress_pa for r in res]
    peak = [r.weld_corner_peak_pa for r in res]
    p_tip, p_weld = _order(tip), _order(weld)
    print(f"\n{element}: tip {tip[-1]:.6e} m, observed order {p_tip:.2f}; "
          f"weld {weld[-1]:.6e} Pa, observed order {p_weld:.2f}; corner peaks {[f'{v:.3g}' for v in peak]}")
    record_property("observed_order_tip", round(p_tip, 3))
    record_property("observed_order_weld", round(p_weld, 3))
    assert abs(tip[-1] / tip[-2] - 1) < 0.005
    assert abs(weld[-1] / weld[-2] - 1) < 0.005
    assert 1.0 < p_tip < 6.0 and 1.0 < p_weld < 6.0
    # monotone toward the limit from below (quadratic elements are too stiff on coarse meshes)
    assert tip[0] < tip[1] < tip[2] < tip[3]
    # the raw corner peak keeps growing: singular, not a failure stress
    assert peak[3] > 1.08 * peak[2] and peak[2] > 1.08 * peak[1]
