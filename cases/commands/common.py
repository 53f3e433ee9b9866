"""Arguments and helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ..loader import Case, load_case


def add_case_arguments(parser: argparse.ArgumentParser) -> None:
    """``CASE`` and repeatable ``--set key=value``."""
    parser.add_argument("case", metavar="CASE", help="case file (.toml), e.g. cases/lx200.toml")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
        help="override a case key, e.g. --set operation.speed_rpm=200 (repeatable)")


def case_from_args(args: argparse.Namespace) -> Case:
    return load_case(args.case, args.overrides)


def _jsonable(obj: Any) -> Any:
    try:
        import numpy as np
    except ImportError:  # pragma: no cover - numpy is a hard dependency
        np = None
    if np is not None and isinstance(obj, np.ndarray):
        return [_jsonable(x) for x in obj.tolist()]
    if np is not None and isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    return obj


def print_json(obj: Any) -> None:
    """One JSON object on stdout; numpy arrays become lists, inf/nan become null."""
    json.dump(_jsonable(obj), sys.stdout, indent=1)
    sys.stdout.write("\n")
