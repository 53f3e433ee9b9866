"""Issue 22, item 1: the steady bulk in equilibrium (``wear.bulk_balance``, checked by ``wear.equilibrium``).

The check sums the forces on the bulk in one pitch from the traction field itself (pressure and
friction integrated over the face, the casing's wall pressure from the bulk's own rotation), a
different path from the solver's (lifting demand and closure); both balances must close to 1e-6.
"""

import itertools
import math

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from wear import Bulk, FlightGeometry, InputError, Kinematics, OperatingPoint, G
from wear.bulk_balance import balanced_bulk, self_locking
from wear.drive import torque_per_turn_nm
from wear.equilibrium import equilibrium
from wear.traction import ring_critical_rpm

# the LX-200 (cases/lx200.toml: Tables 2 and 4)
BULK = Bulk(density_kg_per_m3=1500.0, flight_friction_angle_deg=21.77, shell_friction=0.4,
            internal_friction=0.6, particle_diameter_m=0.016)


def flight(pitch_m=0.15):
    return FlightGeometry(inner_radius_m=0.02, outer_radius_m=0.1, pitch_m=pitch_m, thickness_m=0.008)


#: every steady ring option (free surface x shell pressure x fluctuations), with the balanced pressure
RING_OPTIONS = [Kinematics(bulk_rotation="ring", free_surface=s, shell_pressure=p, fluctuation=f, pressure="balance")
                for s, p, f in itertools.product(("screw", "bulk"), ("centrifugal", "janssen"), ("none", "shear"))]


def test_lx200_bulk_matches_the_case_file():
    from cases.input import adapters
    from cases import load_case

    assert adapters.bulk(load_case("cases/lx200.toml")) == BULK


@settings(max_examples=60, deadline=None)
@given(option=st.sampled_from(RING_OPTIONS), speed_rpm=st.floats(20.0, 600.0), fill=st.floats(0.05, 1.0),
       pitch_m=st.floats(0.10, 0.45))  # above 0.315 m the columns at the shaft cannot be lifted (stuck)
# found by hypothesis: near self-locking the balanced pressure's pole (r = mu c) lies 0.04 r_i inside the
# shaft; the moment residual was 1.24e-6 until the panels were graded towards it (wear.quadrature.pole_breaks)
@example(option=RING_OPTIONS[0], speed_rpm=165.0, fill=1.0, pitch_m=0.3125)
def test_both_balances_close_for_every_steady_option(option, speed_rpm, fill, pitch_m):
    f, op = flight(pitch_m), OperatingPoint(speed_rpm=speed_rpm, fill=fill)
    b = balanced_bulk(f, BULK, op, option)
    e = equilibrium(f, BULK, op, option)
    if self_locking(f, BULK):  # pitch >= 0.315 m: the columns at the shaft self-lock, the balance is not resolved
        assert not b.balanced
        return
    if not b.balanced:  # no steady lift exists (a bulk sliding back down a near-stopped screw): said so
        assert not b.lifting and abs(e.moment_residual) > 1e-6
        return
    assert abs(e.axial_residual) < 1e-6 and abs(e.moment_residual) < 1e-6
    # the weight is the bulk in one pitch, phi pi (r_a^2 - r_i^2) H (Eqs. 11-14's volume constancy)
    volume = fill * math.pi * (0.1 ** 2 - 0.02 ** 2) * pitch_m
    assert e.weight_n == pytest.approx(BULK.density_kg_per_m3 * G * volume, rel=1e-7)
    # the flight torque is wear.drive's (the FE load vector's moment, tests/test_drive_torque.py)
    assert e.flight_torque_nm == pytest.approx(sum(torque_per_turn_nm(f, BULK, op, option)), rel=1e-7)


@pytest.mark.parametrize("option", RING_OPTIONS, ids=lambda k: f"{k.free_surface}-{k.shell_pressure}-{k.fluctuation}")
def test_below_and_above_the_critical_speed(option):
    f = flight()
    crit = ring_critical_rpm(f, BULK, 0.8, option)
    points = [(0.5 * crit, False), (0.97 * crit, False), (1.03 * crit, True), (3.0 * crit, True)]
    if option.fluctuation == "shear" and option.shell_pressure == "janssen":
        # Janssen's drag alone exceeds the frictionless push (the mean friction vanishes at zero slip):
        # the mean flow slips at every speed, no critical speed
        assert crit == 0.0
        points = [(5.0, True), (60.0, True), (400.0, True)]
    else:
        assert 30.0 < crit < 200.0
    for speed, lifting in points:
        op = OperatingPoint(speed_rpm=speed, fill=0.8)
        b = balanced_bulk(f, BULK, op, option)
        assert b.lifting is lifting and b.balanced
        e = equilibrium(f, BULK, op, option)
        assert abs(e.axial_residual) < 1e-6 and abs(e.moment_residual) < 1e-6
        if lifting:  # the casing pulls the rising bulk down: the flight carries more than its weight
            assert 0.0 < b.omega_rad_per_s < op.omega_rad_per_s and e.support_ratio > 1.0
        else:  # co-rotating: no lift, no axial casing friction, the static friction inside the cone
            assert e.casing_axial_n == 0.0 and e.support_ratio == pytest.approx(1.0, rel=1e-9)
            assert abs(b.static_friction) <= BULK.flight_friction


def test_the_paper_and_eq9_models_do_not_balance_by_the_issue_numbers():
    # issue 22, computed by its author from `flightlife wear --json` profiles: the flight's axial support
    # per turn over the weight per turn is 0.88 (default granular), 1.17 (paper), 0.79 (400 rpm, fill 0.9,
    # pitch 0.24 m, granular)
    granular = Kinematics(bulk_rotation="ring", free_surface="bulk", shell_pressure="janssen", fluctuation="shear")
    rated = OperatingPoint(speed_rpm=280.0, fill=0.8)
    assert round(equilibrium(flight(), BULK, rated, granular).support_ratio, 2) == 0.88
    assert round(equilibrium(flight(), BULK, rated, Kinematics()).support_ratio, 2) == 1.17
    fast = OperatingPoint(speed_rpm=400.0, fill=0.9)
    assert round(equilibrium(flight(0.24), BULK, fast, granular).support_ratio, 2) == 0.79
    # and their moment does not balance either: the paper's flight torque is 0.63 of its casing drag
    e = equilibrium(flight(), BULK, rated, Kinematics())
    assert e.moment_residual < -0.3


def test_self_locking_starts_where_alpha_plus_beta_reaches_90_degrees_at_the_shaft():
    # tan(alpha(r_i)) = H / (2 pi r_i) = cot(beta): H* = 2 pi r_i / tan(beta) = 0.3147 m for the LX-200
    h_star = 2 * math.pi * 0.02 / math.tan(math.radians(21.77))
    assert not self_locking(flight(0.999 * h_star), BULK) and self_locking(flight(1.001 * h_star), BULK)
    op = OperatingPoint(speed_rpm=280.0, fill=0.8)
    assert balanced_bulk(flight(0.999 * h_star), BULK, op, RING_OPTIONS[-1]).balanced
    assert not balanced_bulk(flight(0.4), BULK, op, RING_OPTIONS[-1]).balanced


def test_balance_is_refused_outside_the_ring_with_local_angles():
    for bad in (dict(bulk_rotation="particle"), dict(bulk_rotation="ring", helix_angle="constant")):
        with pytest.raises(InputError, match="pressure") as err:
            Kinematics(pressure="balance", **bad)
        assert "\n" not in str(err.value)
