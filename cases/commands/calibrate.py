"""``flightlife calibrate CASE DATA.csv``: fit the one wear coefficient K to observed rates.

DATA.csv has the columns ``speed_rpm, fill, pitch_m, wear_rate_m_per_s``
(extra columns are ignored; lines starting with ``#`` are comments). Each row
is the case with those three values overridden; the model's average depth
rate (area weighted over one pitch by default, what EDEM reports) is
proportional to K, so the fit is closed-form: K minimises the sum of squared
RELATIVE errors over the calibration rows (``--on``, default all rows),
K = K_case * sum(s_i) / sum(s_i^2) with s_i = predicted_i / observed_i.
Only K is fitted; nothing else is tuned to the data.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import wear

from ..input import adapters
from ..input.errors import CaseError
from ..input.loader import Case
from ..input.paths import read_text
from .common import add_case_arguments, case_from_args, print_json

HELP = "fit the wear coefficient K to observed average wear rates (CSV) and print observed vs predicted"

COLUMNS = ("speed_rpm", "fill", "pitch_m", "wear_rate_m_per_s")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument(
        "data",
        metavar="DATA.csv",
        help="observed rates: columns speed_rpm, fill, pitch_m, wear_rate_m_per_s (e.g. cases/edem_table7.csv)",
    )
    parser.add_argument(
        "--on",
        default="",
        metavar="ROWS",
        help="calibrate on these data rows only (1-based, comma separated, e.g. --on 3); default: all rows",
    )
    parser.add_argument(
        "--average",
        choices=("area", "line1"),
        default="area",
        help="which model average to compare: area weighted over one pitch (default, "
        "what EDEM averages) or the paper's radial Line-1 mean",
    )
    parser.add_argument(
        "--loo",
        action="store_true",
        help="validate instead of fit: leave-one-out over the distinct runs (rows with equal "
        "speed, fill and pitch are one run) and every single run as the calibration point",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")


def read_data(path: str | Path) -> list[dict]:
    """Rows of DATA.csv as dicts of floats; every problem is one CaseError line."""
    p = Path(path)
    if not p.is_file():
        raise CaseError(f"data file = {str(p)!r}: allowed an existing .csv file")
    lines = [
        (i + 1, ln)
        for i, ln in enumerate(read_text(p, "data file").splitlines())
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    if not lines:
        raise CaseError(f"data file = {str(p)!r}: allowed a header line and at least one row; it is empty")
    reader = csv.reader([ln for _, ln in lines])
    header = [h.strip() for h in next(reader)]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise CaseError(
            f"{p.name}: columns {header!r}: allowed a header with {', '.join(COLUMNS)} (missing {', '.join(missing)})"
        )
    rows = []
    for (lineno, _), fields in zip(lines[1:], reader):
        if len(fields) != len(header):
            raise CaseError(f"{p.name} line {lineno}: {len(fields)} fields: allowed {len(header)} (as in the header)")
        row = {}
        for c in COLUMNS:
            raw = fields[header.index(c)].strip()
            try:
                v = float(raw)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise CaseError(f"{p.name} line {lineno}: {c} = {raw!r}: allowed a finite number")
            row[c] = v
        if row["wear_rate_m_per_s"] <= 0 or row["wear_rate_m_per_s"] > 1e-3:
            raise CaseError(
                f"{p.name} line {lineno}: wear_rate_m_per_s = {row['wear_rate_m_per_s']!r}: "
                "allowed (0, 1e-3] m/s (a depth per second)"
            )
        row["line"] = lineno
        rows.append(row)
    if not rows:
        raise CaseError(f"data file = {str(p)!r}: allowed at least one data row after the header")
    return rows


def _parse_on(text: str, n: int) -> list[int]:
    if not text.strip():
        return list(range(n))
    out = []
    for part in text.split(","):
        try:
            i = int(part)
        except ValueError:
            raise CaseError(f"--on = {text!r}: allowed data row numbers 1..{n}, comma separated") from None
        if not 1 <= i <= n:
            raise CaseError(f"--on = {text!r}: allowed data row numbers 1..{n}, comma separated")
        out.append(i - 1)
    return out


def predict(case: Case, rows: list[dict], average: str = "area") -> list[float]:
    """Model average depth rate (m/s) for each row, with the case's K."""
    out = []
    for row in rows:
        c = case.with_overrides(
            {"operation.speed_rpm": row["speed_rpm"], "operation.fill": row["fill"], "flight.pitch_m": row["pitch_m"]}
        )
        wc = adapters.wear_case(c)
        avg = wear.average_rates(wc.flight, wc.bulk, wc.rated, wc.archard, wc.kinematics)
        out.append(avg.area_weighted_m_per_s if average == "area" else avg.line1_m_per_s)
    return out


def calibrate(case: Case, rows: list[dict], on: list[int], average: str = "area") -> dict:
    """Fit K on rows ``on`` (0-based); return the fit and the full comparison."""
    k0 = case["wear.coefficient"]
    pred0 = predict(case, rows, average)
    s = [pred0[i] / rows[i]["wear_rate_m_per_s"] for i in on]
    if sum(x * x for x in s) == 0.0:
        raise CaseError(
            "calibration rows "
            + ", ".join(str(i + 1) for i in on)
            + ": the model predicts no wear there (below the critical speed); allowed rows with sliding"
        )
    k = k0 * sum(s) / sum(x * x for x in s)
    table = []
    for i, (row, p) in enumerate(zip(rows, pred0)):
        pk = p * k / k0
        table.append(
            {
                "row": i + 1,
                "speed_rpm": row["speed_rpm"],
                "fill": row["fill"],
                "pitch_m": row["pitch_m"],
                "observed_m_per_s": row["wear_rate_m_per_s"],
                "predicted_m_per_s": pk,
                "relative_error": pk / row["wear_rate_m_per_s"] - 1.0,
                "calibration": i in on,
            }
        )
    errs = [abs(r["relative_error"]) for r in table]
    return {
        "coefficient": k,
        "coefficient_case": k0,
        "average": average,
        "calibration_rows": [i + 1 for i in on],
        "rows": table,
        "max_abs_relative_error": max(errs),
        "rows_within_20_percent": sum(e <= 0.20 for e in errs),
    }


def distinct_runs(rows: list[dict]) -> list[list[int]]:
    """0-based row indices grouped by run: rows with equal speed, fill and pitch are one run (Table 7's 3, 8, 9)."""
    runs: dict[tuple, list[int]] = {}
    for i, r in enumerate(rows):
        runs.setdefault((r["speed_rpm"], r["fill"], r["pitch_m"]), []).append(i)
    return list(runs.values())


def _fit(s: list[float], idx: list[int]) -> float:
    """K / K_case minimising the squared relative errors over rows ``idx``: sum(s) / sum(s^2)."""
    den = sum(s[i] * s[i] for i in idx)
    return sum(s[i] for i in idx) / den if den > 0 else math.nan


def validate(case: Case, rows: list[dict], average: str = "area") -> dict:
    """K on all rows; leave-one-out over the distinct runs; each run alone as the calibration point.

    Leave-one-out: K fitted (relative least squares) on every row outside the run, the run's error
    with it. Single run: K fitted on that run alone, the worst error on the other runs. The errors
    are relative, predicted / observed - 1; RMS and worst over the distinct runs.
    """
    k0 = case["wear.coefficient"]
    pred = predict(case, rows, average)
    obs = [r["wear_rate_m_per_s"] for r in rows]
    s = [p / o for p, o in zip(pred, obs)]
    runs = distinct_runs(rows)
    everything = list(range(len(rows)))
    k_all = _fit(s, everything)
    table = []
    for run in runs:
        i = run[0]
        rest = [j for j in everything if j not in run]
        k_loo, k_one = _fit(s, rest), _fit(s, run)
        others = [abs(s[j] * k_one - 1.0) for j in rest]
        table.append(
            {
                "rows": [j + 1 for j in run],
                "speed_rpm": rows[i]["speed_rpm"],
                "fill": rows[i]["fill"],
                "pitch_m": rows[i]["pitch_m"],
                "observed_m_per_s": obs[i],
                "error_all": s[i] * k_all - 1.0,
                "coefficient_loo": k0 * k_loo,
                "error_loo": s[i] * k_loo - 1.0,
                "coefficient_single": k0 * k_one,
                "worst_other_error_single": max(others) if others else math.nan,
            }
        )
    loo = [t["error_loo"] for t in table]
    return {
        "coefficient_all": k0 * k_all,
        "coefficient_case": k0,
        "average": average,
        "runs": table,
        "loo_worst_abs_error": max(abs(e) for e in loo),
        "loo_rms_error": math.sqrt(sum(e * e for e in loo) / len(loo)),
        "all_worst_abs_error": max(abs(t["error_all"]) for t in table),
        # a run where the model predicts no wear cannot calibrate K alone: counted as an infinite error
        "single_run_worst_abs_error": max(
            math.inf if math.isnan(t["worst_other_error_single"]) else t["worst_other_error_single"] for t in table
        ),
    }


def print_validation(out: dict, case: Case) -> None:
    m = adapters.kinematics(case)
    print(
        f"flightlife calibrate --loo: {case.source}; kinematics {case['model.kinematics']}, pressure {m.pressure}; "
        f"K on all rows = {out['coefficient_all']:.4g} (case: {out['coefficient_case']:.4g})"
    )
    print()
    print(
        f"  {'rows':>8} {'rpm':>5} {'fill':>5} {'pitch [mm]':>10} {'all rows':>9} {'leave-one-out':>14} "
        f"{'K alone':>10} {'worst other':>12}"
    )
    for t in out["runs"]:
        print(
            f"  {','.join(map(str, t['rows'])):>8} {t['speed_rpm']:5g} {t['fill']:5g} {t['pitch_m'] * 1000:10g} "
            f"{t['error_all'] * 100:+8.1f}% {t['error_loo'] * 100:+13.1f}% {t['coefficient_single']:10.3e} "
            f"{t['worst_other_error_single'] * 100:11.1f}%"
        )
    print()
    print(
        f"  leave-one-out over {len(out['runs'])} runs: worst {out['loo_worst_abs_error'] * 100:.1f} %, "
        f"RMS {out['loo_rms_error'] * 100:.1f} %; K on one run alone: worst error on the others "
        f"{out['single_run_worst_abs_error'] * 100:.1f} %"
    )


def print_table(out: dict, case: Case) -> None:
    m = adapters.kinematics(case)
    print(
        f"flightlife calibrate: {case.source}; model: helix angle {m.helix_angle}, bulk rotation "
        f"{m.bulk_rotation}, free surface {m.free_surface}"
        + (f", shell pressure {m.shell_pressure}" if m.bulk_rotation == "ring" else "")
        + f", fluctuation {m.fluctuation}"
    )
    avg = "area weighted over one pitch" if out["average"] == "area" else "radial Line-1 mean"
    print(
        f"  K fitted on row(s) {', '.join(map(str, out['calibration_rows']))} ({avg}): "
        f"K = {out['coefficient']:.4g} (case: {out['coefficient_case']:.4g})"
    )
    print()
    print(
        f"  {'row':>3} {'rpm':>5} {'fill':>5} {'pitch [mm]':>10} {'observed [m/s]':>15} {'model [m/s]':>12} "
        f"{'error':>8}"
    )
    for r in out["rows"]:
        mark = "  *" if r["calibration"] else ""
        print(
            f"  {r['row']:3d} {r['speed_rpm']:5g} {r['fill']:5g} {r['pitch_m'] * 1000:10g} "
            f"{r['observed_m_per_s']:15.3e} {r['predicted_m_per_s']:12.3e} {r['relative_error'] * 100:+7.1f}%{mark}"
        )
    print()
    n = len(out["rows"])
    print(
        f"  * calibration row. Within +-20 %: {out['rows_within_20_percent']} of {n} rows; "
        f"largest |error| {out['max_abs_relative_error'] * 100:.1f} %"
    )


def run(args: argparse.Namespace) -> int:
    case = case_from_args(args)
    rows = read_data(args.data)
    if args.loo:
        out = validate(case, rows, args.average)
        print_json(out) if args.json else print_validation(out, case)
        return 0
    out = calibrate(case, rows, _parse_on(args.on, len(rows)), args.average)
    if args.json:
        print_json(out)
    else:
        print_table(out, case)
    return 0
