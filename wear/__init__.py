"""The paper's wear physics in plain numpy: fill height, kinematics, traction, Archard wear.

No mesh, no FEM: this package imports only numpy and scipy (``scipy.optimize`` only inside the
calls that need it). Docstrings cite the paper's equation numbers and the errata decision taken;
docs/wear-model.md collects them.

Modules and main entry points
- ``params``: :class:`FlightGeometry`, :class:`Bulk`, :class:`OperatingPoint`,
  :class:`DutySchedule`, :class:`Archard`, :class:`Layer`, :class:`LayeredHardness`,
  :class:`Kinematics` (the kinematics options and the pressure model), :class:`WearCase`
- ``fill``: :func:`fill_height`, :func:`fill_case`, :func:`eq17_printed` (Eqs. 11-14, 17, Table 1)
- ``kinematics``: :func:`helix_angle`, :func:`limit_speed`, :func:`critical_speed_rpm`,
  :func:`sliding_speed` (Eqs. 3-8)
- ``traction``: :func:`bulk_motion`, :func:`carrying_face_traction`, :func:`traction_function`
  (Eqs. 9-10; the FEM load), :func:`ring_bulk_omega` (the ring bulk rotation)
- ``fluctuation``: granular velocity fluctuations (Archard speed, mean friction)
- ``bulk_balance``: the steady bulk whose axial force and moment balances both close
  (``Kinematics.pressure = "balance"``, the default preset's); ``equilibrium``: both balances
  measured for any model
- ``archard``: :func:`depth_rate`, :func:`average_rates`, :func:`axial_thinning_rate` (Eqs. 1-2,
  15-16, 23); ``hardness``: HRC to HV to Pa
- ``evolution``: the thickness profile in time, layers, duty schedule
- ``drive``: the operating torque and power from the traction; ``standard``:
  :func:`din15262_power_w`; ``mass_flow``: :func:`mass_flow_kg_per_s`
- ``quadrature`` (radial panels at the integrands' kinks and poles) and ``roots``
  (``bracketed_root``, the ring solve's and the life loop's root finder)
"""

from .archard import AverageRates, average_rates, axial_thinning_rate, depth_rate, wear_intensity
from .fill import clip_radii, eq17_printed, fill_case, fill_case_q, fill_height, fill_parameter
from .fluctuation import fluctuation_speed, mean_friction_fraction, mean_slip_speed
from .hardness import hrc_to_hv, hrc_to_pa, hv_to_pa
from .kinematics import (
    critical_omega,
    critical_radius,
    critical_speed_rpm,
    face_area_weight,
    face_normal_z,
    helix_angle,
    limit_speed,
    sliding_speed,
)
from .mass_flow import mass_flow_kg_per_s
from .params import (
    Archard,
    Bulk,
    DutySchedule,
    FlightGeometry,
    G,
    InputError,
    Kinematics,
    Layer,
    LayeredHardness,
    OperatingPoint,
    WearCase,
    rad_per_s_to_rpm,
    rpm_to_rad_per_s,
)
from .standard import din15262_power_w
from .traction import (
    EMPTY,
    SLIDING,
    STATIC,
    BulkMotion,
    Traction,
    bulk_motion,
    carrying_face_traction,
    ring_bulk_omega,
    ring_critical_rpm,
    traction_function,
)

__all__ = [
    "G",
    "Archard",
    "AverageRates",
    "Bulk",
    "BulkMotion",
    "DutySchedule",
    "EMPTY",
    "FlightGeometry",
    "InputError",
    "Kinematics",
    "Layer",
    "LayeredHardness",
    "OperatingPoint",
    "SLIDING",
    "STATIC",
    "Traction",
    "WearCase",
    "average_rates",
    "axial_thinning_rate",
    "bulk_motion",
    "carrying_face_traction",
    "clip_radii",
    "critical_omega",
    "critical_radius",
    "critical_speed_rpm",
    "depth_rate",
    "din15262_power_w",
    "eq17_printed",
    "face_area_weight",
    "face_normal_z",
    "fill_case",
    "fill_case_q",
    "fill_height",
    "fill_parameter",
    "fluctuation_speed",
    "mean_friction_fraction",
    "mean_slip_speed",
    "helix_angle",
    "hrc_to_hv",
    "hrc_to_pa",
    "hv_to_pa",
    "limit_speed",
    "mass_flow_kg_per_s",
    "rad_per_s_to_rpm",
    "ring_bulk_omega",
    "ring_critical_rpm",
    "rpm_to_rad_per_s",
    "sliding_speed",
    "traction_function",
    "wear_intensity",
]
