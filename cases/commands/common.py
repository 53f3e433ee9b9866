"""Arguments and helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..input.loader import Case, load_case
from ..report.outputs import json_text


def add_case_arguments(parser: argparse.ArgumentParser) -> None:
    """``CASE`` and repeatable ``--set key=value``."""
    parser.add_argument("case", metavar="CASE", help="case file (.toml), e.g. cases/lx200.toml")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a case key, e.g. --set operation.speed_rpm=200 (repeatable)",
    )


def case_from_args(args: argparse.Namespace) -> Case:
    return load_case(args.case, args.overrides)


def print_json(obj: Any) -> None:
    """One JSON object on stdout; numpy arrays become lists, inf/nan become null."""
    sys.stdout.write(json_text(obj))
