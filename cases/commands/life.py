"""``flightlife life``: when does this flight fail, and why.

The wear model thins the flight step by step under the case's duty schedule; the worn
geometry is morphed and re-solved for every load case; every failure criterion is
tracked as a margin and its trip time found by root finding (``cases.life``).

Outputs (``--out DIR``, default ``out/<case name>``), written complete or not at all:
``summary.json``, ``history.csv``, ``flight.pvd`` with ``steps/*.vtu`` (ParaView), and
the plots ``thickness.png``, ``margins.png``, ``flight_3d.png``.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..input.paths import check_output_dir
from .common import add_case_arguments, case_from_args, print_json

HELP = "predict the remaining life of the flight and the governing failure criterion"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="output folder (default: out/<case name>); an existing one is kept as DIR.old-*",
    )
    parser.add_argument("--no-output", action="store_true", help="write nothing; print the result only")
    parser.add_argument(
        "--inspection",
        default=None,
        metavar="FILE.csv",
        help="start from a measured profile (radius_m, thickness_m, operating_hours)",
    )
    parser.add_argument(
        "--model",
        default=None,
        metavar="MODEL",
        help="structural model: sector | turn | turns:N | plate (default: fem.model)",
    )
    parser.add_argument("--json", action="store_true", help="print summary.json to stdout")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar (batch use)")
    from . import life_samples

    life_samples.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Parse, call ``cases.run_life``, print and write."""
    from .. import scenes
    from ..entry.life import run_life
    from ..scenes.comfort import warn

    if args.samples is not None:  # the life as a distribution (issue 12)
        from . import life_samples

        return life_samples.run(args, case_from_args(args))
    out_dir = None
    if not args.no_output:  # checked before any work; '' is refused, not replaced by the default
        out_dir = check_output_dir(Path("out") / Path(args.case).stem if args.out is None else args.out, "--out")
    case = case_from_args(args)
    if any(s.blas_one_thread for s in scenes.active(case)):  # PARDISO next to numpy's BLAS (cases.commands.process)
        from .process import one_blas_thread

        one_blas_thread()
    result = run_life(
        args.case,
        args.overrides,
        inspection=args.inspection,
        model=args.model,
        keep_fields=out_dir is not None,
        progress=not (args.quiet or args.json) and sys.stderr.isatty(),
    )
    body = result.summary()
    if out_dir is not None:
        _write(result, body, out_dir)
    warn(result.warnings)
    if args.json:
        print_json(body)
    else:
        _print_all(result, body, out_dir)
    return 0


def _write(result, body: dict, out_dir) -> None:
    """Every output file (``cases.report.life.write_outputs``); the summary gains their seconds and folder."""
    from ..report.life import write_outputs

    pred, restart = result.prediction, result.restart
    own = pred.summary()
    extra = {k: v for k, v in body.items() if k not in own}
    body["seconds"] = extra["seconds"] = dict(pred.seconds)
    body["seconds"]["outputs"] = write_outputs(  # issue 23: the trend and report.html with the readings
        pred,
        out_dir,
        extra,
        run_case=restart.case if restart is not None else result.case.deterministic(),
        inspections=restart.items if restart is not None else (),
        warnings=restart.warnings if restart is not None else (),
    )
    body["out"] = extra["out"] = str(out_dir)


def _print_all(result, body: dict, out_dir) -> None:
    pred = result.prediction
    if result.restart is not None:
        print(result.restart.fit.describe())
    _print(pred, out_dir)
    print("\n".join(result.plan.lines()))
    if result.drive is not None:
        from .wear import drive_line

        print(drive_line(result.drive))
    skipped = result.model_error_skipped
    print(result.model_error.describe() if skipped is None else f"model error estimate skipped: {skipped}")
    le = body["model_error"]["life_relative_error"]
    if _fails_at_start(pred):
        print(
            "estimated life error from the model: not defined (no life to err on: the flight fails "
            "at the start; see the governing margin above)"
        )
    elif le is not None and math.isfinite(le):
        print(
            f"estimated life error from the model: {le:.2%}"
            + (
                " (geometric criterion: independent of the structural model)"
                if le == 0.0
                else " (first order: model error / (life x |d margin / dt|))"
            )
        )
    if result.requirements is not None:  # issue 25: the design check's verdict lines
        print("\n".join(result.requirements["lines"]))


def _fails_at_start(pred) -> bool:
    """A criterion trips at the first state of the run (new, or as inspected)."""
    return pred.life_hours is not None and pred.life_hours <= pred.start_hours


def _not_before(c) -> str:
    """A criterion the run did not see trip: the hour it had not tripped by (the run ends at the life)."""
    return "not reached" if c.not_before_hours is None else f"> {c.not_before_hours:,.1f}"


def _print(pred, out_dir) -> None:
    if pred.life_hours is None:
        print(f"no criterion trips within the run ({pred.stop_reason})")
    elif _fails_at_start(pred):
        gov = pred.governing_criterion
        when = "when new" if not pred.start_hours else f"as inspected, at {pred.start_hours:,.1f} h"
        print(
            f"fails {when}: {gov} margin {pred.history[0].margins[gov]:.3f} (below 0 fails; "
            f"limit {pred.criteria[gov].limit})  (model {pred.model})"
        )
    else:
        head = f"life {pred.life_hours:,.1f} h"
        if pred.start_hours:
            head += f" ({pred.remaining_hours:,.1f} h remaining after {pred.start_hours:,.1f} h)"
        print(
            f"{head}, governed by {pred.governing_criterion}  (model {pred.model}, "
            f"tolerance {pred.tolerance_hours:g} h)"
        )
    print(f"{'criterion':16s} {'trips at (h)':>14s} {'final margin':>13s}  limit")
    for c in pred.criteria.values():
        trip = f"{c.trip_hours:14,.1f}" if c.trip_hours is not None else f"{_not_before(c):>14s}"
        if c.trip_hours is not None and c.trip_hours <= pred.start_hours:
            trip = f"{'at start':>14s}"
        print(f"{c.name:16s} {trip} {c.final_margin:13.3f}  {c.limit}")
    if any(c.trip_hours is None for c in pred.criteria.values()) and pred.life_hours is not None:
        print("> H: not tripped by H h, where the run ended (not located; life.locate_all_trips = true locates it)")
    sec = pred.seconds
    print(
        "seconds: "
        + ", ".join(f"{k} {v:.3f}" for k, v in sec.items())
        + f"; {pred.evaluations} structural evaluations"
        + (" (" + ", ".join(f"{k} {v}" for k, v in pred.solves.items()) + ")" if pred.solves else "")
        + _scene_solves(pred.scene_solves)
        + f"; stopped: {pred.stop_reason}"
    )
    if out_dir is not None:
        print(f"results in {out_dir}/")


def _scene_solves(counts: dict) -> str:
    """With more than one scene: how often each was solved."""
    if len(counts) < 2:
        return ""
    (first, n), *rest = counts.items()
    return (
        f", the {first} scene solved at {n}, "
        + ", ".join(f"the {sc} scene at {m}" for sc, m in rest)
        + " (each only where its margins could trip; a lump that passes the gap needs no solve)"
    )
