"""Parameter objects of the wear model: frozen dataclasses, SI units.

Every field carries its unit in the name where it has one. The objects check
their own values on construction and raise :class:`InputError` (a
``ValueError`` with ``user_error = True``, so the CLI prints one line and
exits 2) when a value is outside its physical range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

#: Standard gravity, m/s^2 (the paper's g).
G = 9.80665


def rpm_to_rad_per_s(speed_rpm):
    """Angular speed (rad/s) of ``speed_rpm`` revolutions per minute: 2 pi n / 60."""
    return speed_rpm * 2.0 * math.pi / 60.0


def rad_per_s_to_rpm(omega_rad_per_s):
    """Revolutions per minute of an angular speed ``omega_rad_per_s`` (rad/s): 60 omega / (2 pi)."""
    return omega_rad_per_s * (60.0 / (2.0 * math.pi))


class InputError(ValueError):
    """A wear-model parameter is outside its allowed range (one line)."""

    user_error = True


def _require(cond: bool, name: str, value, allowed: str) -> None:
    if not cond:
        raise InputError(f"{name} = {value!r}: allowed {allowed}")


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class FlightGeometry:
    """Helicoid flight between the shaft radius r_i and the outer radius r_a.

    ``pitch_m`` is H (axial advance per turn). ``thickness_m`` is the nominal
    plate thickness of the new flight, read in ``thickness_basis``: "normal" (the
    sheet, along the face normal) or "axial"; both are only needed by
    :mod:`wear.evolution`.
    """

    inner_radius_m: float
    outer_radius_m: float
    pitch_m: float
    thickness_m: float = 0.008
    thickness_basis: str = "normal"

    def __post_init__(self):
        _require(
            _finite(self.inner_radius_m) and self.inner_radius_m > 0,
            "inner_radius_m",
            self.inner_radius_m,
            "(0, outer_radius_m)",
        )
        _require(
            _finite(self.outer_radius_m) and self.outer_radius_m > self.inner_radius_m,
            "outer_radius_m",
            self.outer_radius_m,
            f"> inner_radius_m = {self.inner_radius_m}",
        )
        _require(
            _finite(self.pitch_m) and self.pitch_m > 0,
            "pitch_m",
            self.pitch_m,
            "(0, inf) (the wear model needs a helicoid)",
        )
        _require(_finite(self.thickness_m) and self.thickness_m > 0, "thickness_m", self.thickness_m, "(0, inf)")
        _require(
            self.thickness_basis in ("normal", "axial"),
            "thickness_basis",
            self.thickness_basis,
            "one of 'normal', 'axial'",
        )

    @property
    def lead_per_rad_m(self) -> float:
        """c = H / (2 pi): axial rise of the helicoid per radian, z = c theta (the name
        ``mesh.FlightGeometry`` and ``fem.meshlike`` use)."""
        return self.pitch_m / (2.0 * math.pi)


@dataclass(frozen=True)
class Bulk:
    """Bulk material (coal in the paper; text under Table 4, Table 2)."""

    density_kg_per_m3: float = 1500.0
    flight_friction_angle_deg: float = 21.77  # beta; mu_p = tan(beta) (Eq. 4)
    shell_friction: float = 0.4  # mu_g
    internal_friction: float = 0.6  # mu_s (Eq. 9)
    particle_diameter_m: float = 0.016  # D_p: cancels in the consistent Eq. 9-10 (pressure)

    def __post_init__(self):
        _require(
            _finite(self.density_kg_per_m3) and self.density_kg_per_m3 > 0,
            "density_kg_per_m3",
            self.density_kg_per_m3,
            "(0, inf)",
        )
        _require(
            _finite(self.flight_friction_angle_deg) and 0 < self.flight_friction_angle_deg < 90,
            "flight_friction_angle_deg",
            self.flight_friction_angle_deg,
            "(0, 90)",
        )
        _require(
            _finite(self.shell_friction) and self.shell_friction > 0, "shell_friction", self.shell_friction, "(0, inf)"
        )
        _require(
            _finite(self.internal_friction) and self.internal_friction >= 0,
            "internal_friction",
            self.internal_friction,
            "[0, inf)",
        )
        _require(
            _finite(self.particle_diameter_m) and self.particle_diameter_m > 0,
            "particle_diameter_m",
            self.particle_diameter_m,
            "(0, inf)",
        )

    @property
    def flight_friction(self) -> float:
        """mu_p = tan(beta), Eq. 4."""
        return math.tan(math.radians(self.flight_friction_angle_deg))

    @property
    def friction_angle_rad(self) -> float:
        return math.radians(self.flight_friction_angle_deg)


@dataclass(frozen=True)
class OperatingPoint:
    """Screw speed and filling rate phi (Eq. 13)."""

    speed_rpm: float
    fill: float

    def __post_init__(self):
        _require(_finite(self.speed_rpm) and self.speed_rpm >= 0, "speed_rpm", self.speed_rpm, "[0, inf)")
        _require(_finite(self.fill) and 0 < self.fill <= 1, "fill", self.fill, "(0, 1]")

    @property
    def omega_rad_per_s(self) -> float:
        return rpm_to_rad_per_s(self.speed_rpm)


@dataclass(frozen=True)
class DutySchedule:
    """Several operating points, each with its share of the operating time.

    Wear rates mix linearly by time share (Archard wear is additive in sliding
    work); this is exact as long as the schedule cycles fast compared with the
    time over which the thickness changes.
    """

    points: tuple[OperatingPoint, ...]
    shares: tuple[float, ...]

    def __post_init__(self):
        _require(
            len(self.points) >= 1 and len(self.points) == len(self.shares),
            "duty",
            len(self.points),
            "one share per operating point, at least one point",
        )
        for s in self.shares:
            _require(_finite(s) and 0 < s <= 1, "duty share", s, "(0, 1]")
        total = sum(self.shares)
        _require(abs(total - 1.0) <= 1e-6, "duty shares (sum)", total, "1")

    @classmethod
    def single(cls, op: OperatingPoint) -> DutySchedule:
        return cls(points=(op,), shares=(1.0,))


@dataclass(frozen=True)
class Archard:
    """Archard's law (Eqs. 1-2): volume rate = K / H_v * normal force * sliding speed.

    ``hardness_pa`` is the Vickers hardness in Pa (HRC 20 -> 2.33e9 Pa, see
    :func:`wear.hardness.hrc_to_pa`).
    """

    coefficient: float = 3.685e-4
    hardness_pa: float = 2.33e9

    def __post_init__(self):
        _require(_finite(self.coefficient) and self.coefficient > 0, "coefficient", self.coefficient, "(0, inf)")
        _require(_finite(self.hardness_pa) and self.hardness_pa > 0, "hardness_pa", self.hardness_pa, "(0, inf)")

    @property
    def wear_factor_per_pa(self) -> float:
        """W = K / H_v (Eq. 2), 1/Pa."""
        return self.coefficient / self.hardness_pa


@dataclass(frozen=True)
class Layer:
    """A hardfacing layer on the carrying face: thickness (in the flight's thickness basis) and hardness."""

    thickness_m: float
    hardness_pa: float

    def __post_init__(self):
        _require(
            _finite(self.thickness_m) and self.thickness_m > 0, "hardfacing thickness_m", self.thickness_m, "(0, inf)"
        )
        _require(
            _finite(self.hardness_pa) and self.hardness_pa > 0, "hardfacing hardness_pa", self.hardness_pa, "(0, inf)"
        )


@dataclass(frozen=True)
class LayeredHardness:
    """Hardness through the plate: an optional hardfacing over the base metal.

    Thicknesses are in the flight's thickness basis, like ``FlightGeometry.thickness_m``;
    the evolution converts axial ones to depths normal to the face with
    :func:`wear.face_normal_z`.
    """

    base_hardness_pa: float
    hardfacing: Layer | None = None

    def __post_init__(self):
        _require(
            _finite(self.base_hardness_pa) and self.base_hardness_pa > 0,
            "base_hardness_pa",
            self.base_hardness_pa,
            "(0, inf)",
        )


#: How the helix angle alpha enters the kinematics and the pressure.
HELIX_ANGLE = ("local", "constant")
#: How fast the bulk rotates (see ``wear.kinematics``).
BULK_ROTATION = ("particle", "ring")
#: Which angular speed shapes the free surface of Eq. 11.
FREE_SURFACE = ("screw", "bulk")
#: What presses the bulk on the shell in the ring model.
SHELL_PRESSURE = ("centrifugal", "janssen")
#: Granular velocity fluctuations at the face (``wear.fluctuation``).
FLUCTUATION = ("none", "shear")
#: ``Kinematics.pressure``: the paper's Eq. 9 (errata reading), or the balanced bulk (``wear.bulk_balance``).
PRESSURE = ("eq9", "balance")


@dataclass(frozen=True)
class Kinematics:
    """Model options.

    - ``helix_angle``: ``"local"`` uses alpha(r) = atan(H / (2 pi r)) at every
      radius (errata, Table 2); ``"constant"`` uses the paper's fixed
      ``helix_angle_deg`` (13.4 deg, which is atan(H / 2 pi r_a) for H = 0.15 m only).
    - ``bulk_rotation``: ``"particle"`` is the paper's single-particle lifting
      limit (Eqs. 3-5), applied radius by radius: the bulk moves
      circumferentially at v_k(r) where omega r > v_k(r) and co-rotates with the
      flight elsewhere. ``"ring"`` treats the bulk in one pitch as one body
      turning at one angular speed Omega (Gabler 1981's rigidly rotating bulk,
      the same assumption as Eq. 11's paraboloid), fixed by the torque balance
      of shell drag (kinetic friction on the centrifugal wall pressure of the
      whole bulk annulus) against the lifting demand of Eq. 3 at every radius.
    - ``free_surface``: ``"screw"`` shapes the paraboloid of Eq. 11 with the
      screw's omega (as printed); ``"bulk"`` with the bulk's own angular speed
      (only with ``bulk_rotation = "ring"``, where the bulk has one).
    - ``shell_pressure`` (ring model only): ``"centrifugal"`` presses the bulk
      on the shell by its centrifugal force alone (as Eq. 3); ``"janssen"``
      adds the lateral pressure of the bulk's own weight, K0 rho g (depth),
      K0 = 1 - sin(phi_i) (Jaky's at-rest coefficient, the silo pressure
      ratio of Janssen's theory; phi_i = atan(mu_s)): a granular bulk presses
      on a wall even when it does not rotate.
    - ``fluctuation``: ``"none"``, the mean slip only (rigid-body Coulomb,
      as the paper); ``"shear"``, grains fluctuate about the mean flow with
      sigma = D_p omega r_a / (r_a - r_i) per in-plane component: Archard's
      sliding speed is the mean of the instantaneous slip speed, and the
      ring model's torque balance uses the mean Coulomb friction
      (``wear.fluctuation``; no hard lifting threshold in the wear rate).
    - ``pressure``: ``"eq9"``, the flight pressure of Eq. 9 (errata reading) beside the
      ring's own torque balance (the bulk is not in equilibrium,
      ``wear.equilibrium`` says by how much); ``"balance"`` (ring, local helix angle only),
      one steady bulk whose axial force and moment balances both close
      (``wear.bulk_balance``: pressure from the axial balance, casing friction along the
      bulk's velocity, Omega from the moment balance).
    """

    helix_angle: str = "local"
    helix_angle_deg: float = 13.4
    bulk_rotation: str = "particle"
    free_surface: str = "screw"
    shell_pressure: str = "centrifugal"
    fluctuation: str = "none"
    pressure: str = "eq9"

    def __post_init__(self):
        _require(self.helix_angle in HELIX_ANGLE, "helix_angle", self.helix_angle, "one of " + ", ".join(HELIX_ANGLE))
        _require(
            _finite(self.helix_angle_deg) and 0 < self.helix_angle_deg < 90,
            "helix_angle_deg",
            self.helix_angle_deg,
            "(0, 90)",
        )
        _require(
            self.bulk_rotation in BULK_ROTATION,
            "bulk_rotation",
            self.bulk_rotation,
            "one of " + ", ".join(BULK_ROTATION),
        )
        _require(
            self.free_surface in FREE_SURFACE, "free_surface", self.free_surface, "one of " + ", ".join(FREE_SURFACE)
        )
        _require(
            self.shell_pressure in SHELL_PRESSURE,
            "shell_pressure",
            self.shell_pressure,
            "one of " + ", ".join(SHELL_PRESSURE),
        )
        _require(self.fluctuation in FLUCTUATION, "fluctuation", self.fluctuation, "one of " + ", ".join(FLUCTUATION))
        _require(
            not (self.shell_pressure == "janssen" and self.bulk_rotation != "ring"),
            "shell_pressure",
            self.shell_pressure,
            "'janssen' only with bulk_rotation = 'ring'",
        )
        _require(self.pressure in PRESSURE, "pressure", self.pressure, "one of " + ", ".join(PRESSURE))
        _require(
            not (self.pressure == "balance" and (self.bulk_rotation != "ring" or self.helix_angle != "local")),
            "pressure",
            self.pressure,
            "'balance' only with bulk_rotation = 'ring' and helix_angle = 'local'",
        )
        _require(
            not (self.free_surface == "bulk" and self.bulk_rotation != "ring"),
            "free_surface",
            self.free_surface,
            "'bulk' only with bulk_rotation = 'ring'",
        )


@dataclass(frozen=True)
class WearCase:
    """Everything the wear model needs, bundled (what ``cases.input.adapters`` builds)."""

    flight: FlightGeometry
    bulk: Bulk
    rated: OperatingPoint
    duty: DutySchedule
    archard: Archard
    layers: LayeredHardness
    kinematics: Kinematics = field(default_factory=Kinematics)
