"""Evolution of the thickness profile t(r, time) under Archard wear.

State: a radial grid, the worn depth NORMAL to the carrying face at each
radius, and the layer structure (a hardfacing over the base metal). The
thicknesses (the new plate's, per radius or one value, and the hardfacing's)
are read in the state's ``thickness_basis``: ``"normal"`` (default), the sheet
thickness along the face normal, which the normal depth wears down one to one
(wear removes material along the face normal; exact where the face is a
normal offset of the helicoid, t'(r) = 0, to first order in t' otherwise);
or ``"axial"``, where the normal depth of a layer boundary at radius r is
(axial thickness) * n_z(r), n_z from :func:`wear.face_normal_z`
(:func:`wear.axial_thinning_rate` is the same conversion for rates).
``depth_per_thickness`` is that factor (1 or n_z).

Rates. The pressure and the sliding speed do not depend on the thickness in
this model, so at each radius the depth rate is K / H_v(exposed layer) times
the duty-mixed sliding power sum_i share_i p_i v_i, constant between events.
An event is a radius wearing through the hardfacing (its rate jumps by
H_hardfacing / H_base) or through the whole plate (it is gone). Stepping is
event-driven: :meth:`WearModel.advance` never steps past a layer boundary or
zero thickness, it stops exactly on them and continues with the new rate, so
the profile is exact (piecewise linear in time) whatever the step.

Receding edge. Where the plate is worn through, the flight ends: the
effective outer radius is the innermost radius where the (linearly
interpolated) remaining thickness reaches zero. Nodes past it keep a
"virtual" depth growing at the base-metal rate, only so that the zero
crossing moves continuously between grid nodes. The bulk is still bounded by
the shell, so its fill height and pressure are not changed by the recession
(a decision: the gap flow between a receded edge and the shell is not modelled).

The life loop calls, between FEM solves: :meth:`WearModel.depth_rate`
(per radius, current state), :meth:`WearModel.thinning_rate` (in the state's
basis), :meth:`WearModel.time_to_next_event` and
:meth:`WearModel.advance` (state, dt) -> new state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .archard import wear_intensity
from .kinematics import face_normal_z
from .params import G, InputError, WearCase

HARDFACING, BASE, GONE = 0, 1, 2
_SNAP = 1e-12  # relative tolerance for landing on an event


THICKNESS_BASES = ("normal", "axial")


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only: a state's derived arrays are computed once (``cached_property``) and shared
    by every caller (the life loop reads them tens of times per state; issue 24)."""
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class ThicknessState:
    """Worn state of the flight on a radial grid.

    ``depth_m``: worn depth normal to the carrying face per radius (virtual
    beyond wear-through, see the module docstring). ``thickness_m`` (one value or
    one per radius) and ``hardfacing_m``: thicknesses of the new plate and of its
    hardfacing (0: none), read in ``thickness_basis`` ("normal": the sheet, along
    the face normal; "axial").
    """

    r_m: np.ndarray
    depth_m: np.ndarray
    time_s: float
    thickness_m: float | np.ndarray
    pitch_m: float
    hardfacing_m: float = 0.0
    thickness_basis: str = "normal"

    def __post_init__(self):
        if self.thickness_basis not in THICKNESS_BASES:
            raise InputError(f"thickness_basis = {self.thickness_basis!r}: allowed one of 'normal', 'axial'")

    @cached_property
    def normal_z(self) -> np.ndarray:
        return _frozen(face_normal_z(self.r_m, self.pitch_m))

    @cached_property
    def depth_per_thickness(self) -> np.ndarray:
        """Normal depth per unit thickness of the basis: 1 (normal) or n_z(r) (axial)."""
        if self.thickness_basis == "normal":
            return _frozen(np.ones_like(self.r_m))
        return self.normal_z

    @cached_property
    def interface_depth_m(self) -> np.ndarray:
        """Normal depth of the hardfacing / base interface."""
        return _frozen(self.hardfacing_m * self.depth_per_thickness)

    @cached_property
    def full_depth_m(self) -> np.ndarray:
        """Normal depth at which the plate is worn through."""
        return _frozen(self.thickness_m * self.depth_per_thickness)

    @cached_property
    def layer(self) -> np.ndarray:
        """Exposed layer per radius: 0 hardfacing, 1 base, 2 gone."""
        d = self.depth_m
        return _frozen(np.where(d >= self.full_depth_m, GONE, np.where(d >= self.interface_depth_m, BASE, HARDFACING)))

    @cached_property
    def loss_m(self) -> np.ndarray:
        """Thickness lost per radius, in the state's basis."""
        return _frozen(self.depth_m / self.depth_per_thickness)

    @property
    def nominal_m(self) -> np.ndarray:
        """The new plate's thickness per radius, in the state's basis."""
        return np.broadcast_to(np.asarray(self.thickness_m, dtype=float), self.r_m.shape)

    @cached_property
    def thickness_left_m(self) -> np.ndarray:
        """Remaining plate thickness t(r) >= 0 in the state's basis (what the mesh needs)."""
        return _frozen(np.maximum(self.thickness_m - self.loss_m, 0.0))

    @cached_property
    def hardfacing_left_m(self) -> np.ndarray:
        """Remaining hardfacing thickness per radius, in the state's basis."""
        return _frozen(np.clip(self.hardfacing_m - self.loss_m, 0.0, None))

    def with_thickness(self, thickness_left_m: np.ndarray, time_s: float) -> ThicknessState:
        """The state whose remaining thickness is ``thickness_left_m`` (same basis; e.g. measured)."""
        depth = (self.nominal_m - np.asarray(thickness_left_m, dtype=float)) * self.depth_per_thickness
        return replace(self, depth_m=np.maximum(depth, 0.0), time_s=float(time_s))

    @cached_property
    def effective_outer_radius_m(self) -> float:
        """Innermost radius where the remaining thickness reaches zero (r_a if nowhere)."""
        t = self.thickness_m - self.loss_m  # signed, virtual past wear-through
        idx = np.flatnonzero(t <= 0.0)
        if idx.size == 0:
            return float(self.r_m[-1])
        j = int(idx[0])
        if j == 0:
            return float(self.r_m[0])
        t0, t1 = t[j - 1], t[j]
        r0, r1 = self.r_m[j - 1], self.r_m[j]
        return float(r0 + (r1 - r0) * t0 / (t0 - t1))


@dataclass(frozen=True, eq=False)
class WearModel:
    """Rates of the flight's wear on a fixed radial grid (cheap to evaluate)."""

    r_m: np.ndarray
    intensity_w_per_m2: np.ndarray  # duty-mixed sum_i share_i p_i v_i
    coefficient: float
    base_hardness_pa: float
    hardfacing_hardness_pa: float

    @cached_property
    def _layer_rates(self) -> tuple[np.ndarray, np.ndarray]:
        hf, base = (
            self.coefficient / h * self.intensity_w_per_m2 for h in (self.hardfacing_hardness_pa, self.base_hardness_pa)
        )
        return _frozen(hf), _frozen(base)

    def rate_in_layer(self, layer: int) -> np.ndarray:
        return self._layer_rates[0 if layer == HARDFACING else 1]

    def depth_rate(self, state: ThicknessState) -> np.ndarray:
        """Normal depth rate (m/s) per radius for the current state; 0 where worn through."""
        lay = state.layer
        rate = np.where(lay == HARDFACING, self.rate_in_layer(HARDFACING), self.rate_in_layer(BASE))
        return np.where(lay == GONE, 0.0, rate)

    def axial_rate(self, state: ThicknessState) -> np.ndarray:
        """Axial thinning rate (m/s) per radius for the current state (first order, t' = 0)."""
        return self.depth_rate(state) / state.normal_z

    def thinning_rate(self, state: ThicknessState) -> np.ndarray:
        """Thinning rate (m/s) per radius in the state's thickness basis."""
        return self.depth_rate(state) / state.depth_per_thickness

    def _events(self, state: ThicknessState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(event times, depth rates, the depth each radius's next event lands on) of ``state``."""
        lay = state.layer
        rate = self.depth_rate(state)
        target = np.where(lay == HARDFACING, state.interface_depth_m, state.full_depth_m)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where((rate > 0) & (lay != GONE), (target - state.depth_m) / rate, np.inf)
        return np.maximum(t, 0.0), rate, target

    def _event_times(self, state: ThicknessState) -> np.ndarray:
        return self._events(state)[0]

    def time_to_next_event(self, state: ThicknessState) -> float:
        """Time (s) until the next radius wears through a layer or the plate (inf: never)."""
        return float(np.min(self._event_times(state)))

    def _advance_once(self, state: ThicknessState, dt: float, events=None) -> ThicknessState:
        ev, rate, target = self._events(state) if events is None else events
        virtual = np.where(state.layer == GONE, self.rate_in_layer(BASE), 0.0)
        d = state.depth_m + (rate + virtual) * dt
        hit = ev <= dt * (1.0 + _SNAP) + 1e-300
        d = np.where(hit, target, d)  # land exactly on the boundary
        return replace(state, depth_m=d, time_s=state.time_s + dt)

    def advance(self, state: ThicknessState, dt: float) -> ThicknessState:
        """New state after ``dt`` seconds, stopping on every event in between (exact)."""
        if not (dt >= 0.0 and math.isfinite(dt)):
            raise InputError(f"dt = {dt!r}: allowed [0, inf)")
        left = float(dt)
        for _ in range(10 * state.r_m.size + 10):
            events = self._events(state)
            te = float(np.min(events[0]))
            if te > left * (1.0 + _SNAP):
                return self._advance_once(state, left, events) if left > 0 else state
            state = self._advance_once(state, te, events)
            left -= te
            if left <= 0.0:
                return state
        raise RuntimeError("advance: too many events")  # pragma: no cover

    def step(self, state: ThicknessState, max_dt: float = math.inf) -> ThicknessState:
        """Advance by min(max_dt, time to the next event): one adaptive step."""
        te = self.time_to_next_event(state)
        dt = min(max_dt, te)
        if not math.isfinite(dt):
            raise InputError("step: no wear anywhere (all rates are zero) and no max_dt given")
        return self.advance(state, dt)

    def time_to_thickness(
        self, state: ThicknessState, target_m: float, max_dt: float = math.inf, max_steps: int = 1_000_000
    ) -> float:
        """Time from ``state`` until the thinnest remaining radius reaches ``target_m`` (state's basis).

        Marches with adaptive steps (at most ``max_dt``); inside the last step the
        crossing is found by linear interpolation of the minimum thickness.
        Returns inf if it never gets there.
        """

        def tmin(s):
            return float(np.min(s.thickness_m - s.loss_m))

        t0 = state.time_s
        if tmin(state) <= target_m:
            return 0.0
        for _ in range(max_steps):
            te = self.time_to_next_event(state)
            dt = min(max_dt, te)
            if not math.isfinite(dt):
                return math.inf
            new = self.advance(state, dt)
            a, b = tmin(state), tmin(new)
            if b <= target_m:
                return state.time_s - t0 + dt * (a - target_m) / (a - b)
            state = new
        raise RuntimeError("time_to_thickness: too many steps")  # pragma: no cover


def radial_grid(wc: WearCase, n: int = 81) -> np.ndarray:
    """Uniform radial grid from r_i to r_a (what the mesh's radial stations use by default)."""
    if n < 2:
        raise InputError(f"radial points = {n!r}: allowed >= 2")
    return np.linspace(wc.flight.inner_radius_m, wc.flight.outer_radius_m, n)


def initial_state(wc: WearCase, r_m=None, thickness_m=None) -> ThicknessState:
    """Unworn flight: depth 0, with the case's layers, in the flight's thickness basis.

    ``thickness_m``: the new plate's thickness per radius of ``r_m`` (a flight thicker at the
    root); default ``wc.flight.thickness_m`` everywhere.
    """
    r = radial_grid(wc) if r_m is None else np.asarray(r_m, dtype=float)
    hf = wc.layers.hardfacing.thickness_m if wc.layers.hardfacing is not None else 0.0
    t0 = wc.flight.thickness_m if thickness_m is None else np.asarray(thickness_m, dtype=float)
    return ThicknessState(
        r_m=r,
        depth_m=np.zeros_like(r),
        time_s=0.0,
        thickness_m=t0,
        pitch_m=wc.flight.pitch_m,
        hardfacing_m=hf,
        thickness_basis=wc.flight.thickness_basis,
    )


def wear_model(wc: WearCase, r_m=None, g: float = G) -> WearModel:
    """Rates on the grid for the case's duty schedule, hardnesses and model options."""
    r = radial_grid(wc) if r_m is None else np.asarray(r_m, dtype=float)
    inten = wear_intensity(r, wc.flight, wc.bulk, wc.duty, wc.kinematics, g)
    hf = wc.layers.hardfacing
    return WearModel(
        r_m=r,
        intensity_w_per_m2=inten,
        coefficient=wc.archard.coefficient,
        base_hardness_pa=wc.layers.base_hardness_pa,
        hardfacing_hardness_pa=hf.hardness_pa if hf is not None else wc.layers.base_hardness_pa,
    )
