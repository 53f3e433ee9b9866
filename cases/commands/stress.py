"""``flightlife stress``: deflection and stresses of the new flight of a case under one scene (scikit-fem).

``--scene`` (the registered scenes, ``cases.scenes``; default the operating load) runs that scene's
``stress`` (``cases.scenes.stress_operating``, ``cases.scenes.stress_jam``); this module parses,
calls and prints.

Models (``--model`` or ``fem.model``): ``sector`` (helical-periodic thin sector: the
interior of a long uniform flight; the default and the cheapest FE model), ``turn``
(translation-periodic full turn), ``turns:N`` (N turns with open ends: the end turns of
a real screw) and ``plate`` (closed-form annular plate at the mean pressure; warns when
the pitch puts it outside its validity).

The model, its load cases and its evaluation are the life loop's own, on the new flight.
"""

from __future__ import annotations

import argparse

from ..input.paths import check_output_file
from .common import add_case_arguments, case_from_args, print_json

HELP = "deflection and stresses of the flight under the bulk's load (scikit-fem)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .. import scenes

    add_case_arguments(parser)
    parser.add_argument(
        "--model",
        default=None,
        metavar="MODEL",
        help="sector | turn | turns:N | plate (default: fem.model of the case)",
    )
    parser.add_argument(
        "--element",
        default=None,
        choices=("HexS2", "Hex2", "TetP2", "TetP1"),
        help="finite element (default: fem.element; TetP1 is refused, it locks)",
    )
    parser.add_argument("--json", action="store_true", help="print a JSON summary")
    parser.add_argument(
        "--out",
        default=None,
        metavar="FILE.vtu",
        help="write the mesh with displacement and stresses (.vtu, .xdmf, .msh)",
    )
    parser.add_argument(
        "--inp", default=None, metavar="FILE.inp", help="write a CalculiX/Abaqus input deck of the model"
    )
    parser.add_argument(
        "--scene",
        default=scenes.primary().name,
        choices=scenes.names(),
        help="; ".join(f"{s.name}: {s.help}" for s in scenes.registered()),
    )


def run(args: argparse.Namespace) -> int:
    from .. import scenes
    from ..scenes.models import ModelChoice

    for opt, value in (("--out", args.out), ("--inp", args.inp)):
        if value is not None:  # both checked before any work: no file is left without the other
            check_output_file(value, opt)
    case = case_from_args(args)
    pinned = None
    if args.model or args.element:
        pinned = ModelChoice.from_case(case, model=args.model, element=args.element)
    summary, lines = scenes.get(args.scene).stress(case, pinned, out=args.out, inp=args.inp)
    if args.json:
        print_json(summary)
    else:
        print("\n".join(lines))
    return 0
