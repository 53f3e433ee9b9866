"""``flightlife`` command line: dispatch to ``cases.commands.<name>``.

User errors (any exception whose class sets ``user_error = True``) print one
line, ``flightlife: error: ...``, and exit with code 2. A model result that cannot
be a number (``internal_error = True``: a NaN margin, ``cases.life.results.MarginError``)
prints one line, ``flightlife: internal error: ...``, and exits 1. Anything else is a
bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import TYPE_CHECKING, Protocol, cast

#: subcommand -> module under cases.commands. Add one line per command.
COMMANDS: dict[str, str] = {
    "wear": "wear",
    "calibrate": "calibrate",
    "mesh": "mesh",
    "stress": "stress",
    "life": "life",
    "sweep": "sweep",
    "study": "study",
    "cache": "cache",
}


class Command(Protocol):
    """What a module under ``cases.commands`` offers (CONTRIBUTING.md, "A command")."""

    HELP: str

    def add_arguments(self, parser: argparse.ArgumentParser) -> None: ...

    def run(self, args: argparse.Namespace) -> int: ...


if TYPE_CHECKING:  # mypy checks every command module against the protocol; a run imports only its own
    from .commands import cache, calibrate, life, mesh, stress, study, sweep, wear

    _CHECKED: tuple[Command, ...] = (wear, calibrate, mesh, stress, life, sweep, study, cache)


def _available(only: str | None = None) -> dict[str, Command]:
    """The command modules: just ``only``'s when it names one (a run imports nothing of the
    others: the sweep command's sqlite3 and multiprocessing stay out of ``flightlife life``), else
    all of them (for --help)."""
    names = [only] if only in COMMANDS else list(COMMANDS)
    mods: dict[str, Command] = {}
    for name in names:
        modname = COMMANDS[name]
        try:  # cast: the module meets the protocol (checked above)
            mods[name] = cast(Command, importlib.import_module(f"cases.commands.{modname}"))
        except ModuleNotFoundError as exc:
            if exc.name != f"cases.commands.{modname}":
                raise
    return mods


def package_version() -> str:
    """The installed distribution's version (``pyproject.toml``), or 'unknown' when not installed."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("flightlife")
    except PackageNotFoundError:
        return "unknown"


class _Version(argparse.Action):
    """``--version``, looked up only when asked (importlib.metadata costs 0.01 s a start)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"flightlife {package_version()}")
        parser.exit()


def _command_in(argv: list[str]) -> str | None:
    """The subcommand named by ``argv`` (its first word that is not an option), if any."""
    for word in argv:
        if not word.startswith("-"):
            return word
    return None


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser; with ``argv`` naming a command, only that command's module is imported."""
    parser = argparse.ArgumentParser(
        prog="flightlife", description="Predict when the screw flight of a vertical screw conveyor must be replaced."
    )
    parser.add_argument("--version", action=_Version, help="show the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    only = _command_in(sys.argv[1:] if argv is None else argv)
    for name, mod in _available(only).items():
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    from .commands.process import keep_freed_memory

    keep_freed_memory()  # freed large arrays reused by the next solve (cases.commands.process: measured)
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        print("flightlife: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - user errors become one line
        if getattr(type(exc), "user_error", False):
            print(f"flightlife: error: {exc}", file=sys.stderr)
            return 2
        if getattr(type(exc), "internal_error", False):  # a model's result that cannot be a number
            print(f"flightlife: internal error: {exc}", file=sys.stderr)
            return 1
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
