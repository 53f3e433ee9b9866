"""``flightlife wear CASE``: the wear model at the case's operating point.

Prints the fill case, the critical speed, the radial profiles (r, k, p_n,
shear, v_slide, hdot) and both average depth rates; ``--json`` prints one JSON
object instead. The profile and the top-level rates are for the rated point
``[operation]``; with a ``[[duty]]`` schedule the ``duty`` entry has the
time-share-mixed rates, and the wear-through time uses the schedule and the
hardfacing layer.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import wear

from ..input import adapters
from ..input.errors import CaseError
from .common import add_case_arguments, case_from_args, print_json

HELP = "wear model at the case's operating point: fill case, critical speed, radial profiles, average rates"

SECONDS_PER_HOUR = 3600.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument(
        "--points",
        type=int,
        default=17,
        metavar="N",
        help="radial stations in the profile, r_i to r_a (default 17; 2-10001)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")


def summary(case, points: int = 17) -> dict:
    """Everything the command prints, as a plain dict (also used by tests)."""
    if not (2 <= points <= 10001):
        raise CaseError(f"--points = {points!r}: allowed [2, 10001]")
    wc = adapters.wear_case(case)
    f, b, op, kin = wc.flight, wc.bulk, wc.rated, wc.kinematics
    r = np.linspace(f.inner_radius_m, f.outer_radius_m, points)
    t = wear.carrying_face_traction(r, f, b, op, kin)
    h = wear.depth_rate(r, f, b, op, wc.archard, kin)
    avg = wear.average_rates(f, b, op, wc.archard, kin)
    omega = op.omega_rad_per_s
    surface = wear.ring_bulk_omega(f, b, op, kin)[0] if kin.bulk_rotation == "ring" else omega
    out = {
        "case": case.source,
        "speed_rpm": op.speed_rpm,
        "fill": op.fill,
        "pitch_m": f.pitch_m,
        "model": {
            "helix_angle": kin.helix_angle,
            "bulk_rotation": kin.bulk_rotation,
            "free_surface": kin.free_surface,
            "shell_pressure": kin.shell_pressure,
            "fluctuation": kin.fluctuation,
        },
        "fill_case": wear.fill_case(f, op.fill, surface),
        "fill_parameter_q": wear.fill_parameter(surface, f),
        "critical_rpm_outer": float(wear.critical_speed_rpm(np.array([f.outer_radius_m]), f, b, kin)[0]),
        "critical_rpm_inner": float(wear.critical_speed_rpm(np.array([f.inner_radius_m]), f, b, kin)[0]),
        "sliding_from_radius_m": wear.critical_radius(omega, f, b, kin),
        "wear_rate_avg_m_per_s": avg.area_weighted_m_per_s,
        "wear_rate_line1_m_per_s": avg.line1_m_per_s,
        "profile": {
            "r_m": r,
            "fill_height_m": t.fill_height_m,
            "pressure_pa": t.pressure_pa,
            "shear_pa": t.shear_pa,
            "sliding_speed_m_per_s": t.sliding_speed_m_per_s,
            "archard_speed_m_per_s": t.archard_speed_m_per_s,
            "depth_rate_m_per_s": h,
            "axial_thinning_rate_m_per_s": wear.axial_thinning_rate(h, r, f.pitch_m),
            "regime": [str(x) for x in t.regime],
        },
    }
    if kin.bulk_rotation == "ring":
        _, ring, lifting = wear.ring_bulk_omega(f, b, op, kin)
        out["critical_rpm_ring"] = wear.ring_critical_rpm(f, b, op.fill, kin)
        out["bulk_speed_ratio"] = ring / omega if omega > 0 else 1.0
        out["sliding_from_radius_m"] = f.inner_radius_m if lifting else f.outer_radius_m
    out["fluctuation_speed_m_per_s"] = wear.fluctuation_speed(f, b, omega) if kin.fluctuation == "shear" else 0.0
    out["duty"] = _duty(wc, r)
    out.update(_wear_through(case))
    out["drive"] = drive_summary(case)
    out["hardfacing"] = (
        {"thickness_m": wc.layers.hardfacing.thickness_m, "hardness_pa": wc.layers.hardfacing.hardness_pa}
        if wc.layers.hardfacing is not None
        else None
    )
    return out


def _duty(wc, r) -> dict:
    """The duty schedule's points and its average and local wear rates."""
    f, b, kin = wc.flight, wc.bulk, wc.kinematics
    davg = wear.average_rates(f, b, wc.duty, wc.archard, kin)
    return {
        "points": [
            {"speed_rpm": p.speed_rpm, "fill": p.fill, "share": s} for p, s in zip(wc.duty.points, wc.duty.shares)
        ],
        "wear_rate_avg_m_per_s": davg.area_weighted_m_per_s,
        "wear_rate_line1_m_per_s": davg.line1_m_per_s,
        "depth_rate_m_per_s": wear.depth_rate(r, f, b, wc.duty, wc.archard, kin),
    }


def _wear_through(case) -> dict:
    """When the flight first wears through somewhere (the wear model alone, on a 161-point grid)."""
    f = adapters.wear_case(case).flight
    grid = np.linspace(f.inner_radius_m, f.outer_radius_m, 161)
    model, state = adapters.wear_setup(case, grid)
    life = model.time_to_thickness(state, 0.0)
    return {
        "thickness_basis": state.thickness_basis,  # how flight.thickness_m and the hardfacing are read
        "wear_through_s": life,
        "wear_through_h": life / SECONDS_PER_HOUR,
    }


def drive_summary(case) -> dict:
    """Operating torque and power over the screw length, and the torque limit (``cases.scenes.drive``)."""
    from ..scenes.drive import drive

    return drive(case).summary()


def drive_line(d: dict) -> str:
    """One line: operating torque and drive power at the flight, and the torque limit."""
    return (
        f"operating torque {d['operating_torque_nm']:.4g} N m over {d['turns']:.4g} turns "
        f"({d['torque_per_turn_nm']:.4g} N m per turn: pressure {d['pressure_torque_per_turn_nm']:.4g}, "
        f"friction {d['friction_torque_per_turn_nm']:.4g}), drive power {d['power_kw']:.4g} kW at "
        f"{d['speed_rpm']:g} rpm (at the flight, no losses); torque limit {d['torque_limit_nm']:.4g} N m "
        f"({d['torque_limit_source']})"
    )


def standard_line(d: dict) -> str:
    """One line: the mass flow, DIN 15262 / CEMA's power for it and the ratio; the bulk's balance."""
    b = d.get("bulk_balance") or {}
    return (
        f"mass flow {d['mass_flow_t_per_h']:.4g} t/h; DIN 15262 / CEMA for it {d['din15262_power_kw']:.4g} kW "
        f"(lambda {d['din15262_progress_resistance']:g}, L = H; no no-load power, no efficiency): model / "
        f"standard {d['power_ratio_to_din15262']:.3g}, equivalent lambda {d['equivalent_progress_resistance']:.3g}; "
        f"bulk balance ({b.get('pressure_model')}): flight support / weight {b.get('support_ratio', float('nan')):.4g}, "
        f"axial residual {b.get('axial_residual', float('nan')):+.2e}, moment residual "
        f"{b.get('moment_residual', float('nan')):+.2e}"
    )


def _fmt_time(s: float) -> str:
    if not math.isfinite(s):
        return "never (no sliding anywhere)"
    return f"{s / SECONDS_PER_HOUR:.4g} h ({s / SECONDS_PER_HOUR / 8760:.3g} years of continuous operation)"


def print_table(out: dict) -> None:
    """The :func:`summary` as text: the operating point, the radial profiles, the average rates."""
    _print_operating_point(out)
    print()
    _print_profiles(out["profile"])
    print()
    _print_rates(out)


def _print_operating_point(out: dict) -> None:
    """The operating point, the model's choices, the fill case, the critical speeds, where it slides."""
    print(f"flightlife wear: {out['case']}")
    print(f"  operating point: {out['speed_rpm']:g} rpm, fill {out['fill']:g}, pitch {out['pitch_m'] * 1000:g} mm")
    m = out["model"]
    print(
        f"  model: helix angle {m['helix_angle']}, bulk rotation {m['bulk_rotation']}, "
        f"free surface {m['free_surface']}"
        + (f", shell pressure {m['shell_pressure']}" if m["bulk_rotation"] == "ring" else "")
        + (
            f", granular fluctuations sigma = {out['fluctuation_speed_m_per_s']:.3g} m/s"
            if m["fluctuation"] == "shear"
            else ", no fluctuations"
        )
    )
    print(f"  fill case {out['fill_case']} (corrected Table 1; q = {out['fill_parameter_q']:.4g})")
    print(
        f"  critical speed (single particle): {out['critical_rpm_outer']:.1f} rpm at r_a, "
        f"{out['critical_rpm_inner']:.1f} rpm at r_i"
    )
    if "critical_rpm_ring" in out:
        print(
            f"  critical speed (ring model): {out['critical_rpm_ring']:.1f} rpm; "
            f"bulk turns at {out['bulk_speed_ratio']:.3f} of the screw speed"
        )
    rs = out["sliding_from_radius_m"]
    ra = out["profile"]["r_m"][-1]
    print("  sliding: " + ("none (below the critical speed everywhere)" if rs >= ra else f"r > {rs * 1000:.1f} mm"))


def _print_profiles(p: dict) -> None:
    """The radial profiles, a row per radius."""
    print(
        f"  {'r [mm]':>7} {'k [mm]':>8} {'p_n [Pa]':>10} {'shear [Pa]':>11} {'v_slide [m/s]':>14} "
        f"{'hdot [m/s]':>11}  regime"
    )
    for i in range(len(p["r_m"])):
        print(
            f"  {p['r_m'][i] * 1000:7.2f} {p['fill_height_m'][i] * 1000:8.2f} {p['pressure_pa'][i]:10.1f} "
            f"{p['shear_pa'][i]:11.1f} {p['sliding_speed_m_per_s'][i]:14.4f} {p['depth_rate_m_per_s'][i]:11.3e}  "
            f"{p['regime'][i]}"
        )


def _print_rates(out: dict) -> None:
    """The average depth rates (and the duty schedule's), the first wear-through and the drive's lines."""
    yr = 8760 * SECONDS_PER_HOUR * 1000
    print(
        f"  average depth rate, area weighted over one pitch: {out['wear_rate_avg_m_per_s']:.4e} m/s "
        f"({out['wear_rate_avg_m_per_s'] * yr:.3g} mm per 8760 h)"
    )
    print(
        f"  average depth rate, radial Line-1 mean:            {out['wear_rate_line1_m_per_s']:.4e} m/s "
        f"({out['wear_rate_line1_m_per_s'] * yr:.3g} mm per 8760 h)"
    )
    d = out["duty"]
    if len(d["points"]) > 1:
        pts = ", ".join(f"{x['speed_rpm']:g} rpm / {x['fill']:g} x {x['share']:g}" for x in d["points"])
        print(
            f"  duty schedule ({pts}): area weighted {d['wear_rate_avg_m_per_s']:.4e} m/s, "
            f"Line-1 {d['wear_rate_line1_m_per_s']:.4e} m/s"
        )
    hf = out["hardfacing"]
    extra = f" (hardfacing {hf['thickness_m'] * 1000:g} mm at {hf['hardness_pa']:.3g} Pa)" if hf else ""
    basis = "sheet, normal to the face" if out["thickness_basis"] == "normal" else "axial thickness"
    print(f"  first wear-through of the plate ({basis}){extra}: {_fmt_time(out['wear_through_s'])}")
    print("  " + drive_line(out["drive"]))
    print("  " + standard_line(out["drive"]))


def run(args: argparse.Namespace) -> int:
    case = case_from_args(args)
    out = summary(case, args.points)
    if args.json:
        print_json(out)
    else:
        print_table(out)
    return 0
