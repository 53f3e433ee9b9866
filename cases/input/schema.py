"""The case-file schema: every key, its unit, type, default and allowed range.

A case is a TOML file of tables (``[flight]``, ``[operation]`` ...). Keys carry
their unit in the name (``pitch_m``, ``speed_rpm``, ``hardness_pa``). Ranges are
wide enough for any real vertical screw conveyor and narrow enough to catch a
value given in the wrong unit (a thickness of 8 "m" was meant as 8 mm).

``REQUIRED`` keys have no default. Dimensionless keys carry no unit suffix
(``operation.fill``, ``wear.coefficient``).

Each section belongs to one concern; add keys to your own section only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

REQUIRED = object()


@dataclass(frozen=True)
class Key:
    """One case key: ``section.name``, its type and allowed values."""

    name: str
    kind: type  # float, int, bool or str
    default: Any = REQUIRED
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False  # True: lo itself is not allowed
    hi_open: bool = False
    choices: tuple[str, ...] = ()
    optional: bool = False  # True: may be absent (None) with no default
    doc: str = ""

    def allowed(self) -> str:
        """Human-readable allowed range, e.g. ``(0, 0.05]``."""
        if self.kind is bool:
            return "true or false"
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{'(' if self.lo_open or self.lo is None else '['}{lo}, {hi}{')' if self.hi_open or self.hi is None else ']'}"

    def in_range(self, v: float) -> bool:
        if not math.isfinite(v):
            return False
        if self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo)):
            return False
        if self.hi is not None and (v > self.hi or (self.hi_open and v == self.hi)):
            return False
        return True


def _k(name: str, kind: type, default: Any = REQUIRED, **kw) -> Key:
    return Key(name=name, kind=kind, default=default, **kw)


def _preset_override(name: str, choices: tuple[str, ...], doc: str) -> Key:
    """A ``[model]`` key that overrides one choice of the ``model.kinematics`` preset."""
    return _k(f"model.{name}", str, optional=True, choices=choices, doc="default from model.kinematics. " + doc)


#: Every key of a case, by dotted name. Sources of the defaults are in
#: ``cases/lx200.toml`` next to each value.
# a hand-aligned data table (one key a line or two, its range and doc together): not formatted
# fmt: off
KEYS: dict[str, Key] = {
    k.name: k
    for k in (
        # ---- flight geometry --------------------------------------------------
        _k("flight.inner_radius_m", float, lo=0.0, hi=2.0, lo_open=True,
           doc="shaft radius r_i (the weld)"),
        _k("flight.outer_radius_m", float, lo=0.0, hi=2.0, lo_open=True,
           doc="flight outer radius r_a"),
        _k("flight.pitch_m", float, lo=0.0, hi=5.0,
           doc="pitch H; 0 is allowed only for the flat-annulus verification"),
        _k("flight.thickness_m", float, lo=0.0, hi=0.05, lo_open=True,
           doc="sheet thickness of the new flight, normal to the carrying face (flight.thickness_basis); "
               "at the root for flight.form = 'helicoid'"),
        _k("flight.thickness_basis", str, "normal", choices=("normal", "axial"),
           doc="how every thickness of the case and of its inspection files is read: normal to the "
               "carrying face (the sheet, as an ultrasonic gauge reads it) or axial (the carrying face's "
               "height above the underside along the screw axis)"),
        _k("flight.form", str, "sectional", choices=("sectional", "helicoid"),
           doc="sectional: pressed from flat annular blanks, constant thickness; helicoid: continuous "
               "cold-rolled flight, flight.thickness_m at the root tapering linearly in radius to "
               "flight.edge_thickness_m at the outer edge"),
        _k("flight.edge_thickness_m", float, optional=True, lo=0.0, hi=0.05, lo_open=True,
           doc="thickness at the outer edge of a helicoid flight (flight.form = 'helicoid' only); default: "
               "volume constancy of the rolled strip, flight.thickness_m x l(r_i) / l(r_a), l(r) = "
               "sqrt((2 pi r)^2 + H^2) the helix length per turn (r_i / r_a read axially; cases.input.rolled)"),
        _k("flight.handedness", str, "right", choices=("right", "left")),
        _k("flight.length_m", float, 3.0, lo=0.0, hi=100.0, lo_open=True,
           doc="length of the vertical screw"),
        # ---- flight material --------------------------------------------------
        _k("material.youngs_modulus_pa", float, 2.06e11, lo=1e9, hi=1e12),
        _k("material.poisson_ratio", float, 0.3, lo=0.0, hi=0.5, hi_open=True),
        _k("material.density_kg_per_m3", float, 7800.0, lo=500.0, hi=25000.0),
        _k("material.yield_strength_pa", float, 235e6, lo=1e6, hi=5e9),
        # ---- operating point (rated) -----------------------------------------
        _k("operation.speed_rpm", float, lo=0.0, hi=3000.0),
        _k("operation.fill", float, lo=0.0, hi=1.0, lo_open=True),
        # ---- bulk material -----------------------------------------------------
        _k("bulk.density_kg_per_m3", float, 1500.0, lo=10.0, hi=10000.0),
        _k("bulk.particle_diameter_m", float, 0.016, lo=0.0, hi=0.5, lo_open=True),
        _k("bulk.flight_friction_angle_deg", float, 21.77, lo=0.0, hi=80.0, lo_open=True,
           doc="friction angle beta between bulk and flight (mu_p = tan beta, Eq. 4)"),
        _k("bulk.shell_friction", float, 0.4, lo=0.0, hi=3.0, lo_open=True,
           doc="mu_g, bulk on the conveyor shell"),
        _k("bulk.internal_friction", float, 0.6, lo=0.0, hi=3.0,
           doc="mu_s, sliding friction between particles (Eq. 9)"),
        # ---- wear (Archard, Eqs. 1-2) -----------------------------------------
        _k("wear.coefficient", float, optional=True, lo=0.0, hi=1.0, lo_open=True,
           doc="dimensionless Archard coefficient K; default: the K calibrated for the model.kinematics "
               "preset (cases.input.calibrated: paper 3.685e-4, Table 2; gabler 7.305e-4 and granular 4.909e-4, "
               "fitted on all of Table 7)"),
        _k("wear.hardness_pa", float, 2.33e9, lo=5e7, hi=5e10,
           doc="Vickers hardness H_v of the flight's base metal, in Pa"),
        # ---- hardfacing layer on the carrying face -----------------------------
        _k("hardfacing.enabled", bool, False),
        _k("hardfacing.thickness_m", float, 0.003, lo=0.0, hi=0.05, lo_open=True,
           doc="overlay thickness of the new flight, in flight.thickness_basis (normal to the face by default)"),
        _k("hardfacing.hardness_pa", float, 6.9e9, lo=5e7, hi=5e10),
        # ---- model choices -------------------------------------------------------
        _k("model.helix_angle", str, "local", choices=("local", "constant"),
           doc="local: atan(H / 2 pi r); constant: the paper's fixed alpha"),
        _k("model.helix_angle_deg", float, 13.4, lo=0.0, hi=89.0, lo_open=True,
           doc="used when model.helix_angle = 'constant' (Table 2)"),
        _k("model.kinematics", str, "granular", choices=("paper", "gabler", "granular"),
           doc="bulk kinematics preset (docs/wear-model.md): paper = the paper's Eqs. 3-17 made consistent "
               "(particle limit per radius, screw free surface, no fluctuations, Eq. 9's pressure); gabler = "
               "attempt D (ring, bulk free surface, Janssen shell pressure, Eq. 9's pressure); granular "
               "(default) = the ring with the granular velocity fluctuations of wear.fluctuation and the "
               "balanced bulk (model.pressure = 'balance', issue 22). The keys below override single "
               "choices of the preset; each preset has its own calibrated K (cases.input.calibrated)"),
        _preset_override("bulk_rotation", ("particle", "ring"),
                         "particle: the paper's single-particle lifting limit per radius (Eqs. 3-5); "
                         "ring: the bulk turns as one body (Gabler 1981), see docs/wear-model.md"),
        _preset_override("free_surface", ("screw", "bulk"), "angular speed shaping Eq. 11's paraboloid: "
                         "the screw's (as printed) or the bulk's own (ring only)"),
        _preset_override("shell_pressure", ("centrifugal", "janssen"),
                         "ring only: janssen adds the lateral pressure of the weight, K0 = 1 - sin(atan mu_s)"),
        _preset_override("fluctuation", ("none", "shear"), "shear: grains fluctuate about the mean slip, "
                         "sigma = D_p omega r_a / (r_a - r_i) (wear.fluctuation); none: mean slip only"),
        _preset_override("pressure", ("eq9", "balance"), "the flight pressure: eq9, the paper's Eq. 9 "
                         "(errata reading) beside the ring's torque balance (the bulk is not in equilibrium); "
                         "balance (ring, local helix angle only), one steady bulk whose axial force and moment "
                         "balances both close (wear.bulk_balance, docs/wear-model.md)"),
        # ---- failure criteria (issue 5) ------------------------------------------
        _k("failure.safety_factor", float, 1.5, lo=1.0, hi=100.0,
           doc="allowable stress = material.yield_strength_pa / safety_factor"),
        _k("failure.min_thickness_fraction", float, 0.5, lo=0.0, hi=1.0, lo_open=True, hi_open=True,
           doc="replace when the local thickness (flight.thickness_basis) falls below this fraction of "
               "the new flight's there"),
        _k("failure.max_edge_recession_m", float, optional=True, lo=0.0, hi=1.0, lo_open=True,
           doc="worn-through outer edge may recede this far; default: one particle diameter"),
        _k("failure.max_tip_deflection_m", float, 0.002, lo=0.0, hi=1.0, lo_open=True,
           doc="outer-edge deflection limit (a fraction of the flight-to-shell clearance)"),
        # ---- life loop (issue 5) ---------------------------------------------------
        _k("life.max_thickness_step_fraction", float, 0.1, lo=1e-4, hi=0.5,
           doc="largest change of the thinnest point per step, as a fraction of nominal"),
        _k("life.tolerance_hours", float, 0.05, lo=1e-6, hi=1e3, lo_open=True,
           doc="root-finding tolerance on every criterion's trip time"),
        _k("life.max_hours", float, 2e5, lo=1.0, hi=1e8,
           doc="horizon: criteria not tripped by then are reported as not reached"),
        _k("life.horizon_factor", float, 3.0, lo=1.0, hi=1000.0,
           doc="with life.locate_all_trips: after the governing trip, run on to this multiple of its time "
               "for the other criteria"),
        _k("life.locate_all_trips", bool, False,
           doc="locate every criterion's trip (run on after the governing one, life.horizon_factor); false: "
               "the run ends at the governing trip (the life, a first event) and every other criterion is "
               "reported as not tripped before the hour reached (cases.life.loop)"),
        _k("life.radial_points", int, 41, lo=5, hi=2001,
           doc="radial stations of the wear state (the thickness profile handed to the mesh)"),
        _k("life.uniform_wear_rate_m_per_s", float, optional=True, lo=0.0, hi=1e-3, lo_open=True,
           doc="verification only: a uniform depth rate replaces the Archard field everywhere"),
        _k("life.screening", bool, True,
           doc="solve the structure only where a structural margin could trip within a step, at every "
               "trip and at the end (cases.scenes.screening); false: at every step"),
        # ---- mesh (issue 3; mesh.build_flight) -------------------------------------
        _k("mesh.kind", str, "hex", choices=("hex", "tet"),
           doc="structured trilinear hexahedra, or each hexahedron split into six tetrahedra"),
        _k("mesh.radial_elements", int, 10, lo=1, hi=2000),
        _k("mesh.circumferential_elements", int, optional=True, lo=1, hi=100000,
           doc="over the whole extent; default: at most 3 degrees per element"),
        _k("mesh.thickness_layers", int, 2, lo=1, hi=100, doc="element layers through the base plate"),
        _k("mesh.hardfacing_layers", int, 1, lo=1, hi=100, doc="element layers through the hardfacing"),
        _k("mesh.radial_grading", float, 1.2, lo=0.1, hi=10.0,
           doc="width ratio of neighbouring radial elements; > 1 is finer toward the shaft"),
        _k("mesh.sector_deg", float, optional=True, lo=0.0, hi=360000.0, lo_open=True,
           doc="angular extent of the meshed flight; default: mesh.turns"),
        _k("mesh.turns", float, 1.0, lo=0.0, hi=1000.0, lo_open=True,
           doc="extent in turns when mesh.sector_deg is not given"),
        _k("mesh.thickness_floor_m", float, optional=True, lo=0.0, hi=0.05, lo_open=True,
           doc="a worn edge thinner than this is cut off (wear-through), in every mesh of mesh, stress and "
               "life (cases.input.adapters.thickness_floor_m); default: 5 % of the new flight's thinnest thickness; "
               "refused at or above that thinnest thickness (it would cut the new flight itself)"),
        # ---- loads on the flight (issue 4; fem.Loads, docs/fem.md) ------------------
        _k("loads.uniform_pressure_pa", float, optional=True, lo=0.0, hi=1e8, lo_open=True,
           doc="verification: a uniform normal pressure on the carrying face replaces the wear traction"),
        _k("loads.load_factor", float, 1.0, lo=0.0, hi=100.0, lo_open=True,
           doc="design load case: every operating load times this factor"),
        _k("loads.drive_torque_nm", float, optional=True, lo=0.0, hi=1e7, lo_open=True,
           doc="design load from the drive torque: traction scaled so one turn resists torque * pitch / length"),
        _k("loads.centrifugal", bool, True, doc="include the flight's own rho omega^2 r"),
        _k("loads.gravity", bool, True, doc="include the flight's own weight"),
        # ---- finite-element model (issue 4; fem.solve) -----------------------------
        _k("fem.element", str, "HexS2", choices=("HexS2", "Hex2", "TetP2"),
           doc="quadratic elements only: linear tetrahedra lock (14 % stiff)"),
        _k("fem.model", str, "sector", choices=("sector", "turn", "turns", "plate"),
           doc="helical-periodic sector, translation-periodic turn, fem.turns open turns, closed-form plate"),
        _k("fem.turns", int, 3, lo=1, hi=100, doc="number of open-ended turns for fem.model = 'turns'"),
        _k("fem.sector_deg", float, 2.0, lo=0.0, hi=360.0, lo_open=True,
           doc="angle of the helical-periodic sector"),
        _k("fem.solver", str, "auto", choices=("auto", "pardiso", "cholmod", "scipy"),
           doc="auto: pypardiso if installed, then scikit-sparse CHOLMOD, else scipy SuperLU"),
        # ---- inspections (issue 12; cases.uncertainty.update) -------------------------
        _k("inspection.gauge_sigma_m", float, 5e-5, lo=0.0, hi=0.01, lo_open=True,
           doc="standard deviation of one thickness reading (the likelihood of an inspection); "
               "assumption: 0.05 mm, an ultrasonic gauge's +-0.1 mm on a worn face taken as 2 sigma"),
        _k("inspection.max_rate_factor", float, optional=True, lo=1.0, hi=1e3, lo_open=True,
           doc="readings whose fitted wear rate differs from the case's by more than this factor either way "
               "are warned, with the likely cause (issue 26: hours in seconds, hours not counted from new); "
               "default: 4 sd of the [uncertainty] prior of the rate key (2.05 for the default K's factor 1.42 "
               "at 95 %), 10 without one (cases.uncertainty.update.rate_factor_limit)"),
        # ---- the replacement and inspection plan (issue 23; cases.life.plan) ---------------
        _k("plan.risk", float, 0.01, lo=0.0, hi=0.5, lo_open=True, hi_open=True,
           doc="P(failure before the replacement): the replace-by hour is the life's quantile at this risk"),
        _k("plan.hours_per_week", float, optional=True, lo=0.0, hi=168.0, lo_open=True,
           doc="operating hours per calendar week: the plan's dates from the last inspection's date"),
        _k("plan.max_interval_hours", float, 2000.0, lo=0.0, hi=1e6, lo_open=True,
           doc="the longest interval between inspections, in operating hours (the cap of the half-life rule, "
               "API 510 / 570); assumption: 2,000 h, about a year of single-shift service"),
        _k("plan.start_date", str, optional=True,
           doc="ISO date YYYY-MM-DD the flight entered service: the plan's dates without a dated inspection"),
        # ---- drive and jam (issue 11; cases.scenes.drive, docs/fem.md "The jam scene") -------
        _k("drive.torque_limit_nm", float, optional=True, lo=0.0, hi=1e7, lo_open=True,
           doc="torque limiter or slip-coupling setting at the screw; NOT in the paper; default: "
               "drive.torque_limit_factor x the operating torque; must not be below the operating torque"),
        _k("drive.torque_limit_factor", float, 2.0, lo=1.0, hi=20.0,
           doc="torque limit / operating torque when drive.torque_limit_nm is absent. NOT in the paper: "
               "2.0, a limiter must not slip at the motor's starting peak, about twice the running torque "
               "(Brunel Corp., torque-limiting clutch selection guide)"),
        _k("drive.progress_resistance", float, 6.0, lo=0.0, hi=50.0, lo_open=True,
           doc="DIN 15262 / CEMA progress-resistance coefficient lambda of the standard's power estimate "
               "P = m_dot g (lambda L + H) reported beside the model's (wear.standard; not used by the model). "
               "6.0: the middle of 4-8 for vertical screws on CE Schneckenfluegel's sheet 'Calculations for "
               "conveying screws' (docs/wear-model.md)"),
        _k("jam.lump_size_m", float, 0.016, lo=0.0, hi=1.0, lo_open=True,
           doc="size of the lump wedged between the outer edge and the casing. NOT in the paper: the paper's "
               "coal particle D_p = 16 mm (Table 4) taken as the lump; must exceed casing.clearance_m (to "
               "wedge) and not exceed flight.pitch_m (to fit between the flights)"),
        _k("jam.enabled", bool, True,
           doc="run the jam scene in the life loop and in stress --scene jam (a lump at the torque limit "
               "on the worn edge; a helicoid only: a flat flight, pitch 0, has none); its open turn costs "
               "about 25x the sector per solve, solved only where one of its margins could trip"),
        _k("jam.radial_elements", int, 8, lo=2, hi=200, doc="jam model (one open turn): radial elements"),
        _k("jam.thickness_layers", int, 2, lo=1, hi=32, doc="jam model: element layers through the plate"),
        _k("jam.patch_steps", int, 3, lo=1, hi=64,
           doc="jam model: circumferential elements per patch half-width near the patch"),
        _k("casing.clearance_m", float, 0.005, lo=0.0, hi=0.5, lo_open=True,
           doc="radial gap between the new flight's outer edge and the casing. NOT in the paper: 5 mm, the "
               "low end of the 5-10 mm quoted for a 150 mm screw (Garlway, screw conveyor gap design, citing "
               "CEMA); a tubular vertical casing is tight"),
        # ---- resources (issue 26; cases.scenes.budget) -------------------------------------
        _k("resources.memory_budget_mb", float, 4000.0, lo=1.0, hi=1e7,
           doc="a structural model (either scene) whose estimated peak memory (cases.scenes.budget: 67 MB + 7.66 kB "
               "per DOF, from its mesh keys) exceeds this is refused before it is built; default 4,000 MB "
               "(every model the accuracy ladders build fits: the largest, an open turn 40x8, 3.9 GB)"),
        _k("resources.solve_budget_s", float, 5.0, lo=0.0, hi=1e7, lo_open=True,
           doc="a structural model whose estimated time per solve (cases.scenes.budget) exceeds this runs after a "
               "one-line warning before it is built; default 5 s (a life solves each scene 5-20 times: "
               "about 2 min of solves; the default models take 0.01-0.3 s)"),
        # ---- accuracy (issue 7; cases.scenes.selection) ------------------------------------
        _k("accuracy.target", float, optional=True, lo=0.0, hi=0.5, lo_open=True,
           doc="relative error allowed on the weld stress and tip deflection; when set, life and "
               "stress pick the cheapest model and mesh whose two-level estimate meets it"),
    )
}
# fmt: on

#: Keys of each entry of the optional ``[[duty]]`` array (a duty schedule).
# a hand-aligned data table (one key a line or two, its range and doc together): not formatted
# fmt: off
DUTY_KEYS: dict[str, Key] = {
    k.name: k
    for k in (
        _k("speed_rpm", float, lo=0.0, hi=3000.0),
        _k("fill", float, lo=0.0, hi=1.0, lo_open=True),
        _k("share", float, lo=0.0, hi=1.0, lo_open=True,
           doc="fraction of operating time; the shares sum to 1"),
    )
}
# fmt: on

#: Keys of the optional ``[requirements]`` table (issue 25; ``cases.input.requirements``): a design
#: check's limits, each with its unit in the name and its sense (``_min`` / ``_max``), and the
#: settings of the quantities they compare. Sources of the shipped values:
#: ``cases/sweep_design_check.toml``.
# a hand-aligned data table (one key a line or two, its range and doc together): not formatted
# fmt: off
REQUIREMENT_KEYS: dict[str, Key] = {
    k.name: k
    for k in (
        _k("mass_flow_t_per_h_min", float, optional=True, lo=0.0, hi=1e5, lo_open=True,
           doc="the conveyed mass flow (cases.sweep.throughput) at least this, in t/h"),
        _k("life_hours_min", float, optional=True, lo=0.0, hi=1e8, lo_open=True,
           doc="the flight's life at requirements.life_quantile of the [uncertainty] prior (the nominal "
               "life without a quantile) at least this"),
        _k("power_kw_max", float, optional=True, lo=0.0, hi=1e5, lo_open=True,
           doc="the drive power at the flight (cases.scenes.drive: the wear model's traction, no losses) at most this"),
        _k("motor_power_kw", float, optional=True, lo=0.0, hi=1e5, lo_open=True,
           doc="the installed motor: the standard's estimate of the drive power (DIN 15262 with "
               "drive.progress_resistance, cases.scenes.drive) / drive_efficiency at most this"),
        _k("torque_nm_max", float, optional=True, lo=0.0, hi=1e7, lo_open=True,
           doc="the operating torque at the screw (cases.scenes.drive; the gearbox's rating) at most this"),
        _k("jam_margin_min", float, optional=True, lo=-1.0, hi=1.0, hi_open=True,
           doc="the new flight's jam margin, 1 - largest jam stress / allowable (cases.scenes.jam_model), at least this"),
        _k("flight_mass_kg_max", float, optional=True, lo=0.0, hi=1e6, lo_open=True,
           doc="the new flight's steel mass (material.density_kg_per_m3 x the sheet's volume) at most this"),
        _k("life_quantile", float, optional=True, lo=0.0, hi=1.0, lo_open=True, hi_open=True,
           doc="the quantile of the life over the [uncertainty] prior that life_hours_min applies to, "
               "e.g. 0.05: 95 % of flights last at least life_hours_min"),
        _k("life_quantile_keys", list, optional=True,
           doc="the keys of the [uncertainty] prior the quantile is taken over (default: all of them)"),
        _k("life_samples", int, 8, lo=2, hi=1024,
           doc="samples of the prior's keys that do not only scale the wear rates (one life each); the "
               "rate keys are integrated exactly by time scaling (cases.uncertainty.quantile)"),
        _k("drive_efficiency", float, 1.0, lo=0.0, hi=1.0, lo_open=True,
           doc="motor to screw shaft (gearbox, couplings): the motor must deliver the standard's shaft "
               "power / drive_efficiency; 1: the motor's rating at the shaft"),
        _k("objective", str, "flight_mass_kg",
           choices=("flight_mass_kg", "power_kw", "power_standard_kw", "torque_nm", "life_hours",
                    "mass_flow_t_per_h", "jam_margin"),
           doc="what ranks the passing designs: the smallest mass, power or torque, the longest life "
               "(at the quantile), the largest mass flow or jam margin first"),
    )
}
# fmt: on

SECTIONS: tuple[str, ...] = tuple(sorted({name.split(".")[0] for name in KEYS}))
