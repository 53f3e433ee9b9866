"""The default edge thickness of a cold-rolled (continuous helicoid) flight, from volume constancy.

A continuous helicoid flight is rolled from a straight strip of uniform thickness t_0 whose
inner edge becomes the root (radius r_i) and whose outer edge becomes the flight's edge (r_a).
Rolling stretches each radial fibre of the strip to the length of its helix per turn,

    l(r) = sqrt((2 pi r)^2 + H^2),

and cold plastic forming keeps the volume (incompressibility). With the strip's width kept (the
radius of each fibre is set by the rolls), volume constancy per unit width gives t(r) l(r) = const,
so the sheet thickness, normal to the face, has

    t(r_a) / t(r_i) = l(r_i) / l(r_a)            (flight.thickness_basis = "normal")

(0.303 for the LX-200: r_i = 20 mm, r_a = 100 mm, H = 150 mm). Read axially, t_ax = t / cos(alpha) =
t l / (2 pi r), the ratio is r_i / r_a (``"axial"``). A manufacturer's measured edge thickness
(``flight.edge_thickness_m``) overrides it.
"""

from __future__ import annotations

import math


def helix_length_per_turn_m(r_m: float, pitch_m: float) -> float:
    """l(r) = sqrt((2 pi r)^2 + H^2)."""
    return math.hypot(2.0 * math.pi * r_m, pitch_m)


def rolled_edge_ratio(inner_radius_m: float, outer_radius_m: float, pitch_m: float, basis: str = "normal") -> float:
    """edge / root thickness of a rolled helicoid (module doc): l(r_i) / l(r_a), or r_i / r_a read axially."""
    if basis == "axial":
        return inner_radius_m / outer_radius_m
    return helix_length_per_turn_m(inner_radius_m, pitch_m) / helix_length_per_turn_m(outer_radius_m, pitch_m)


def rolled_edge_thickness_m(
    root_thickness_m: float, inner_radius_m: float, outer_radius_m: float, pitch_m: float, basis: str = "normal"
) -> float:
    """The default ``flight.edge_thickness_m``: root thickness x :func:`rolled_edge_ratio`."""
    return root_thickness_m * rolled_edge_ratio(inner_radius_m, outer_radius_m, pitch_m, basis)
