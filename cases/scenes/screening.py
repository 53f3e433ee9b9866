"""Evaluate only what can change the answer: when the life loop needs a structural solve.

Between wear steps the structural demands (weld stress, peak stress away from the weld, tip
deflection) change only because the flight gets thinner. The bound used here:

- **thickness exponent**: a plate whose thickness is everywhere at least ``rho`` times a
  reference profile carries the same load with bending stresses at most ``rho^-2`` and
  deflections at most ``rho^-3`` times the reference's (stress ~ M / t^2 with the moment
  set by the load, deflection ~ 1 / (E t^3); :data:`EXPONENTS`). The load does not grow with
  wear (the traction depends on radius only and acts on what is left of the face;
  centrifugal and gravity loads shrink with the mass; a hardfacing has the base metal's
  modulus, docs/fem.md). ``rho`` is the smallest ratio t / t_ref over the flight the
  structural model meshes (inside the receding edge, each thickness at least the mesh's
  floor). Assumption, NOT in the paper: a non-uniform thinning redistributes the load
  within this bound; it is checked at every solve (below).
- **where the peak may sit**: the peak stress away from the weld is the largest von Mises
  over r - r_i >= 2 t_root (``fem.StressResult``), a region that grows toward the weld as the
  root thins, into stresses the reference's peak did not include. The same pointwise scaling
  (each point's stress at most rho^-2 times the reference's there) bounds it by rho^-2 times
  the reference's largest stress over the NEW region: every solve keeps its peak as a function
  of the region's edge (``fem.analysis.peak_by_offset``, per load case), and the edge of a later
  state is at least the reference's times the smallest thinning ratio inside the reference's
  edge (the mesh's root thickness is a thickness of the flight there; :func:`bounds`). It matters
  on the granular kinematics, where the root thins: between two steps the peak can step to the
  next quadrature row inside the grown region, past the plain rho^-2 bound of the old peak.
- **monotone in time**: wear only removes material, so within a step every radius only
  thins and ``rho`` at the step's end bounds every state inside the step.

- **jam** (``cases.scenes.jam_model``, with ``jam.enabled``; each scene is solved where a margin of its own could
  trip, both at the start, at a geometric trip and at the end: ``cases.life``). The lump's patch at a state is geometric (the worn edge, the overhang
  w = d - gap, ``JamModel.prepare`` without a solve), its load the circumferential force
  T_lim / r_c. From the solved jam state (patch P_ref, weld W_ref; patch radius r_c,ref, width
  w_ref), :func:`jam_bounds`:

      P <= P_ref rho_band^-2 (r_c,ref / r_c) (w_ref / w)       W <= W_ref rho_root^-2 (r_c,ref / r_c) rho_path^-0.5

  with rho_band the thinning ratio over the radial band of both patches (the plate under the
  lump bends ~ t^-2), rho_root over r - r_i <= 2 t_root (the weld's section), rho_path over the
  flight between the shaft and the patch (the load's path, which only redistributes the load
  among the weld stations). The force ratio is statics (T_lim / r_c grows as the edge recedes
  and r_c falls; the lump's moment about the axis is T_lim whatever r_c); the narrowing
  w_ref / w (the same force on a narrower band: a bending moment per unit width ~ 1 / w) and
  the path's exponent 0.5 are assumptions, NOT in the paper and not derived: over every pair of
  solved states of the full loops on lx200 (both kinematics) the stress under the patch grew at
  most as rho_band^-1.3 and the weld stress as rho_path^-0.33 beyond rho_root^-2. Where the
  lump passes the gap (w <= 0) the jam loads nothing: both demands are exactly 0 (no solve).
  The gap only grows, so a lump that passed never wedges again. The check and the rewind below
  cover these bounds too.

So from the last solved state (demand D_ref at profile t_ref), every demand of a later state
is at most D_ref rho^-n, and a criterion whose margin stays positive under that bound
cannot trip before that state. The loop solves the structure only

- at the start, at every trip it locates (a confirmation), and at the end;
- at a step whose bounded margin of some open structural criterion reaches
  :data:`TRIP_MARGIN` (the margin could trip within the step): its end, and where a structural
  margin did trip there, its start too, so that a trip is bracketed by solved margins;
- during the root finding of a structural trip.

Every solve checks the bound against the demand it finds (:func:`bound_holds`); a
violation rewinds the loop to its last solved step (a trip that the failed bound hid since
then is located again, bracketed by solves), switches it to a solve at every step for the
rest of the run, and the violating solve is counted as ``"bound violated"`` in the
prediction's ``solves`` (instead of its own reason: the counts add up to the evaluations). A trip located on a geometric criterion (thickness, edge
recession) needs no structure: its root is found on the wear state alone.
"""

from __future__ import annotations

import math

import numpy as np

#: Power of the thinning ratio in each demand's bound: bending stress ~ t^-2, deflection ~ t^-3.
EXPONENTS = {"weld_stress_pa": 2.0, "peak_away_from_weld_pa": 2.0, "max_von_mises_pa": 2.0, "tip_deflection_m": 3.0}
#: A step is solved when a bounded structural margin falls to this value (0: could trip).
TRIP_MARGIN = 0.0
#: Structural criteria and the snapshot field of their demand.
DEMANDS = {
    "weld_stress": "weld_stress_pa",
    "peak_stress": "peak_away_from_weld_pa",
    "tip_deflection": "tip_deflection_m",
}
#: Criteria of the jam scene (``cases.scenes.jam_model``) and the ``JamStructure`` field of their demand.
JAM_DEMANDS = {"jam_patch_stress": "patch_stress_pa", "jam_weld_stress": "weld_stress_pa"}
#: Power of the thinning ratio in the jam stresses' bounds (bending ~ t^-2): under the patch, of the
#: ratio over the patch's radial band; at the weld, over the root band (module docstring, "jam").
JAM_EXPONENTS = {"patch_stress_pa": 2.0, "weld_stress_pa": 2.0}
#: The root band of the jam weld's bound: r - r_i <= this many root thicknesses (of the reference).
ROOT_BAND = 2.0
#: Power of the thinning ratio over the flight between the root and the patch (the lump's load path)
#: in the jam weld's bound: that flight only redistributes the load among the weld stations
#: (assumption, NOT in the paper; over every pair of solved states of the full loops on lx200, both
#: kinematics, the weld stress grew at most as this ratio^-0.33 beyond the root's ratio^-2, which a
#: test re-checks with 0.5: 0.5 keeps a margin over that).
REDISTRIBUTION_EXPONENT = 0.5
#: Power of the patch's narrowing w_ref / w in the bound of the stress under it (assumption, NOT in
#: the paper: the same force on a narrower band, a bending moment per unit width ~ 1 / w).
NARROWING_EXPONENT = 1.0
#: Snapshot fields of one structural evaluation (all bounded alike between solves).
VALUES = ("tip_deflection_m", "weld_stress_pa", "max_von_mises_pa", "peak_away_from_weld_pa")
#: Relative slack on the peak's region edge (a quadrature point on the edge counts as inside).
OFFSET_SLACK = 1e-6
#: Why a structural evaluation ran (LifePrediction.solves).
REASONS = ("start", "margin could trip", "root finding", "trip confirmation", "end", "every step", "bound violated")
#: Geometric trips are bisected to this fraction of life.tolerance_hours (the wear state is cheap).
GEOMETRIC_XTOL = 1.0 / 64.0
#: Relative slack in the bound check (round-off of two solves of nearly equal geometry).
CHECK_SLACK = 1e-9


def thinning_ratio(t_ref_m: np.ndarray, t_m: np.ndarray, floor_m: float = 0.0) -> float:
    """Smallest t / t_ref over the flight the structural model sees: the radii inside the
    receding edge (where t first drops below the mesh's ``floor_m``, ``mesh.build_flight``),
    each thickness at least the floor as in the mesh (1 when nothing thinned)."""
    below = np.flatnonzero(t_m < floor_m) if floor_m > 0.0 else np.flatnonzero(t_m <= 0.0)
    end = int(below[0]) if below.size else t_m.size
    if end == 0:
        return 0.0
    lo = max(floor_m, 1e-300)
    return float(min(1.0, np.min(np.maximum(t_m[:end], lo) / np.maximum(t_ref_m[:end], lo))))


def demand_bound(field: str, demand_ref: float, rho: float) -> float:
    """Upper bound of a structural demand after thinning by ``rho`` (inf when worn through)."""
    if not math.isfinite(demand_ref):
        return demand_ref
    if rho <= 0.0:
        return math.inf
    return demand_ref * rho ** -EXPONENTS[field]


def peak_beyond(stairs, offset_m: float) -> float:
    """Largest stress at r - r_i >= ``offset_m`` over the load cases' staircases
    (``fem.analysis.peak_by_offset``: offsets falling, peaks rising); nan without any."""
    out = -math.inf
    for o, p in stairs:
        k = int(np.searchsorted(-o, -offset_m, side="right")) - 1  # the last offset >= offset_m
        if k >= 0:
            out = max(out, float(p[k]))
    return out if stairs else math.nan


def bounds(ref: dict, t_m: np.ndarray, floor_m: float, radius_m: np.ndarray) -> dict:
    """Upper bounds of every structural value (:data:`VALUES`) at the profile ``t_m`` (on
    ``radius_m``, from the shaft) from the solved reference ``ref`` (a snapshot's fields: its
    values, ``thickness_m``, ``away_offset_m`` and ``peak_by_offset``). The peak away from the weld is bounded over
    the region of the thinner root (module docstring), each other value by :func:`demand_bound`."""
    t_ref = np.asarray(ref["thickness_m"])
    rho = thinning_ratio(t_ref, t_m, floor_m)
    out = {f: demand_bound(f, ref[f], rho) for f in VALUES}
    stairs, edge = ref.get("peak_by_offset") or (), ref.get("away_offset_m", math.nan)
    f = "peak_away_from_weld_pa"
    if stairs and math.isfinite(edge) and math.isfinite(out[f]):
        # the edge 2 t_root follows the mesh's root thickness, a thickness of the flight next to
        # the shaft: it thins at most to the smallest ratio inside the old edge (not to t(r_i)'s
        # own ratio: with a sloped worn profile the mesh's root measure thins ~2 % faster)
        inside = np.asarray(radius_m) - radius_m[0] <= edge
        rho_root = max(rho, thinning_ratio(t_ref[inside], np.asarray(t_m)[inside], floor_m))
        out[f] = demand_bound(f, peak_beyond(stairs, edge * rho_root * (1.0 - OFFSET_SLACK)), rho)
    return out


def bound_holds(ref: dict, solved: dict, floor_m: float, radius_m: np.ndarray) -> bool:
    """Whether the solved demands of a state respect the bound (:func:`bounds`) from the
    reference ``ref`` (both a snapshot's fields)."""
    bound = bounds(ref, solved["thickness_m"], floor_m, radius_m)
    for f in DEMANDS.values():
        b, s = bound[f], solved[f]
        if math.isfinite(b) and math.isfinite(s) and s > b * (1.0 + CHECK_SLACK) + 1e-300:
            return False
    return True


def _band_ratio(
    t_ref_m: np.ndarray, t_m: np.ndarray, floor_m: float, radius_m: np.ndarray, lo_m: float, hi_m: float
) -> float:
    """:func:`thinning_ratio` over the radii of [lo_m, hi_m] (and the wear-grid point either side:
    the profile is linear between them)."""
    r = np.asarray(radius_m)
    i = max(int(np.searchsorted(r, lo_m, side="right")) - 1, 0)
    j = min(int(np.searchsorted(r, hi_m, side="left")) + 1, r.size)
    below = np.flatnonzero(t_m < floor_m) if floor_m > 0.0 else np.flatnonzero(t_m <= 0.0)
    j = min(j, int(below[0])) if below.size else j  # inside the mesh's receding edge
    if j <= i:
        return 0.0
    return thinning_ratio(np.asarray(t_ref_m)[i:j], np.asarray(t_m)[i:j], floor_m)


def jam_bounds(ref, t_ref_m: np.ndarray, patch, t_m: np.ndarray, floor_m: float, radius_m: np.ndarray) -> dict:
    """Upper bounds of the jam scene's demands (:data:`JAM_DEMANDS`' fields) at the profile ``t_m``
    with the lump's ``patch`` there (``cases.scenes.jam_model.JamModel.prepare``: None when it passes), from the
    solved jam state ``ref`` (a ``cases.scenes.jam_model.JamStructure``) at ``t_ref_m`` (module docstring, "jam")."""
    if patch is None:  # the lump passes the gap: no load, nothing to bound
        return dict.fromkeys(JAM_DEMANDS.values(), 0.0)
    p0 = ref.patch
    if p0 is None:  # passed at the reference and wedged again: the gap only grows, so never; solve
        return dict.fromkeys(JAM_DEMANDS.values(), math.inf)
    force = max(1.0, p0.centre_radius_m / patch.centre_radius_m)  # T_lim / r_c: grows as the edge recedes
    narrowing = max(1.0, (p0.outer_radius_m - p0.inner_radius_m) / (patch.outer_radius_m - patch.inner_radius_m))
    rho_band = _band_ratio(
        t_ref_m,
        t_m,
        floor_m,
        radius_m,
        min(p0.inner_radius_m, patch.inner_radius_m),
        max(p0.outer_radius_m, patch.outer_radius_m),
    )
    r = np.asarray(radius_m)
    rho_root = _band_ratio(t_ref_m, t_m, floor_m, r, r[0], r[0] + ROOT_BAND * float(t_ref_m[0]))
    rho = _band_ratio(t_ref_m, t_m, floor_m, r, r[0], min(p0.inner_radius_m, patch.inner_radius_m))
    if min(rho_band, rho_root, rho) <= 0.0:
        return dict.fromkeys(JAM_DEMANDS.values(), math.inf)
    return {
        "patch_stress_pa": ref.patch_stress_pa
        * rho_band ** -JAM_EXPONENTS["patch_stress_pa"]
        * force
        * narrowing**NARROWING_EXPONENT,
        "weld_stress_pa": ref.weld_stress_pa
        * rho_root ** -JAM_EXPONENTS["weld_stress_pa"]
        * force
        * rho**-REDISTRIBUTION_EXPONENT,
    }


def jam_bound_holds(ref, t_ref_m: np.ndarray, solved, t_m: np.ndarray, floor_m: float, radius_m: np.ndarray) -> bool:
    """Whether the solved jam state ``solved`` at ``t_m`` respects :func:`jam_bounds` from ``ref``."""
    bound = jam_bounds(ref, t_ref_m, solved.patch, t_m, floor_m, radius_m)
    return all(
        getattr(solved, f) <= bound[f] * (1.0 + CHECK_SLACK) + 1e-300
        for f in JAM_DEMANDS.values()
        if math.isfinite(bound[f])
    )


#: Thickness exponent of a structural criterion's demand where it follows the local thickness
#: (stress ~ t^-2, deflection ~ t^-3), for :func:`linear_margin`; the jam weld stress does not (it
#: grows slowly with the thinning edge: docstring "jam"), its margin is used as it is.
ROOT_EXPONENTS = {"weld_stress": 2.0, "peak_stress": 2.0, "tip_deflection": 3.0, "jam_patch_stress": 2.0}


def linear_margin(name: str, margin: float) -> float:
    """A margin m = 1 - demand / capacity as (capacity / demand)^(1/n) - 1 (n:
    :data:`ROOT_EXPONENTS`): positive, zero and negative with m, and ~ t / t_trip - 1 for a demand
    ~ t^-n; a vanishing demand (the lump passes the gap) is far from tripping (1)."""
    if name not in ROOT_EXPONENTS:
        return margin
    used = 1.0 - margin
    return 1.0 if used <= 0.0 else used ** (-1.0 / ROOT_EXPONENTS[name]) - 1.0


def bisect(f, a: float, b: float, xtol: float) -> float:
    """Root of ``f`` with f(a) > 0 >= f(b) by bisection, to ``xtol``: the last point with f <= 0
    (for the geometric margins, cheap to evaluate; scipy.optimize is not imported)."""
    while b - a > xtol:
        m = 0.5 * (a + b)
        if f(m) > 0.0:
            a = m
        else:
            b = m
    return b
