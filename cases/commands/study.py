"""``flightlife study``: error against wall time of the structural model ladder.

Every model (closed-form plate, helical-periodic sector coarse to fine, periodic full
turn, open turns) and element (TetP1, TetP2, HexS2, Hex2) is evaluated on the case's worn
flight at failure and compared with a Richardson-extrapolated reference (``cases.report.study``).
Writes ``study.csv`` (every point: model, element, mesh, DOFs, wall seconds, errors of the
weld stress, tip deflection and predicted life), ``study.json`` (reference, observed
orders, Pareto front, the automatic choice) and ``study.png`` (error against wall time,
log-log, the Pareto front drawn and the automatic choice marked). See docs/study.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..input.paths import check_output_dir
from ..report.outputs import json_text
from .common import add_case_arguments, case_from_args

HELP = "speed against accuracy of the structural model ladder (study.csv, study.png)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument("--out", default=None, metavar="DIR", help="output folder (default: out/study-<case name>)")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="the CI ladder: 3 mesh levels, fewer turns, life only where cheap (under a minute)",
    )
    parser.add_argument(
        "--target",
        type=float,
        default=None,
        metavar="REL",
        help="accuracy target of the automatic choice marked (default: accuracy.target or 0.01)",
    )
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress lines")


def run(args: argparse.Namespace) -> int:
    from ..input.errors import CaseError
    from ..report.outputs import staged_output
    from ..report.study import run_study
    from ..report.study_outputs import plot, summary, write_csv

    # the operating scene's model ladder, every trip located (its lives read the thickness and tip trips); the
    # jam scene, on by default since issue 24, has its own model and choice (cases.scenes.jam)
    case = case_from_args(args).with_overrides({"jam.enabled": False, "life.locate_all_trips": True})
    if args.target is not None and not 0.0 < args.target <= 0.5:
        raise CaseError(f"--target = {args.target!r}: allowed (0, 0.5]")
    out_dir = check_output_dir(Path("out") / f"study-{Path(args.case).stem}" if args.out is None else args.out, "--out")
    log = None if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    res = run_study(case, quick=args.quick, target=args.target, log=log)
    body = summary(res)
    with staged_output(out_dir) as d:
        write_csv(res, d / "study.csv")
        plot(res, d / "study.png")
        (d / "study.json").write_text(json_text(body), encoding="utf-8")
    print(
        f"automatic choice at target {res.target:g}: {body['chosen']} (error {body['chosen_error']:.3g}, "
        f"{body['chosen_wall_s'] * 1e3:.1f} ms per evaluation, "
        f"{'on' if body['chosen_on_front'] else 'NOT on'} the Pareto front)"
    )
    print("Pareto front: " + ", ".join(body["front"]))
    print(f"{len(res.points)} points in {res.seconds:.1f} s; results in {out_dir}/")
    return 0
