"""``flightlife sweep SWEEP.toml --out DIR``: batch life predictions (see docs/sweep.md)."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys

HELP = "run a sweep of designs (grid, list or Latin hypercube) on all cores or a Dask cluster"

#: exit status when the run finished but some designs failed (their rows say why)
EXIT_DESIGNS_FAILED = 3

EPILOG = (
    "exit status: 0 every design ran; 2 bad input (one line on stderr, nothing run); "
    f"{EXIT_DESIGNS_FAILED} some designs failed (the count is printed, also with -q; their rows in "
    "results.sqlite hold the error; --resume --retry-errors runs them again); 130 interrupted."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EPILOG
    _add_inputs(parser)
    _add_execution(parser)
    _add_outputs(parser)


def _add_inputs(parser: argparse.ArgumentParser) -> None:
    """The sweep file, its overrides, the design cap and the results folder."""
    from ..sweep.estimate import DEFAULT_MAX_DESIGNS

    parser.add_argument("sweep", metavar="SWEEP", help="sweep file (.toml), e.g. cases/sweep_design_check.toml")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key of the base case for every design, e.g. --set operation.fill=0.6 (repeatable)",
    )
    parser.add_argument(
        "--max-designs",
        type=int,
        default=DEFAULT_MAX_DESIGNS,
        metavar="N",
        help=f"refuse a sweep of more designs, before building any (default {DEFAULT_MAX_DESIGNS:,})",
    )
    parser.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="results folder: DIR/results.sqlite, results.csv and the PNG plots; with [requirements] "
        "also ranked.csv, design_check.json, design_check.png (required unless --dry-run)",
    )


def _add_execution(parser: argparse.ArgumentParser) -> None:
    """Where and how the designs run: workers, scheduler, executor, resume, runner."""
    parser.add_argument(
        "--workers", type=int, default=None, metavar="N", help="local worker processes (default: all cores)"
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="run on this Dask scheduler instead of local workers",
    )
    parser.add_argument(
        "--executor",
        choices=("dask", "processes", "serial"),
        default=None,
        help="processes: a local process pool (default); dask: a Dask LocalCluster, or "
        "--scheduler (the default with --scheduler); serial: this process, one design "
        "after the other",
    )
    parser.add_argument("--resume", action="store_true", help="continue the store in DIR: skip designs already done")
    parser.add_argument("--retry-errors", action="store_true", help="with --resume: run the designs that errored again")
    parser.add_argument(
        "--runner",
        default=None,
        metavar="MODULE:FUNCTION",
        help="function Case -> row (default: cases.life:run_design)",
    )
    parser.add_argument(
        "--connect-timeout-s",
        type=float,
        default=5.0,
        metavar="S",
        help="give up on --scheduler after this many seconds (default 5)",
    )


def _add_outputs(parser: argparse.ArgumentParser) -> None:
    """What is written and shown: the heat map's keys, plots, a dry run, quiet."""
    parser.add_argument(
        "--map",
        default=None,
        metavar="KEY1,KEY2",
        help="the two swept keys of the life heat map (default: the first two)",
    )
    parser.add_argument("--no-plots", action="store_true", help="write the store only")
    parser.add_argument("--dry-run", action="store_true", help="validate the sweep and list its designs; run nothing")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")


def run(args: argparse.Namespace) -> int:
    from ..input.errors import CaseError
    from ..input.paths import check_output_dir
    from ..sweep import Backend, load_sweep, run_sweep
    from ..sweep.execute import DEFAULT_RUNNER

    if args.max_designs < 1:
        raise CaseError(f"--max-designs = {args.max_designs!r}: allowed a whole number >= 1")
    # local sweeps default to the process pool (docs/sweep.md: measured faster than a LocalCluster)
    executor = args.executor or ("dask" if args.scheduler else "processes")
    backend = Backend(
        kind=executor, workers=args.workers, scheduler=args.scheduler, connect_timeout_s=args.connect_timeout_s
    )
    sweep = load_sweep(args.sweep, args.overrides, max_designs=args.max_designs, workers=backend.n_workers)
    if args.dry_run:
        return _dry_run(args, sweep, backend)
    if args.out is None:
        raise CaseError("--out: missing; allowed a results folder, e.g. --out runs/design_check")
    check_output_dir(args.out, "--out")
    map_keys = _map_keys(args, sweep)
    if args.retry_errors and not args.resume:
        raise CaseError("--retry-errors: allowed only with --resume")
    with _term_as_interrupt():
        result = run_sweep(
            sweep,
            args.out,
            backend=backend,
            runner=args.runner or DEFAULT_RUNNER,
            resume=args.resume,
            retry_errors=args.retry_errors,
            progress=not args.quiet,
        )
    written = _write_outputs(args, sweep, result, map_keys)
    return _report(args, result, written)


def _write_outputs(args, sweep, result, map_keys) -> list:
    """results.csv, the plots, a design check's files and report.html from the store; the plots written."""
    from ..report.design_check import write_results_csv
    from ..sweep.store import read_results

    df = read_results(result.store_path)
    write_results_csv(df, args.out)
    written = []
    if not args.no_plots:
        from ..report.sweep_plots import write_plots

        written = write_plots(df, sweep.swept_keys, args.out, map_keys)
    reqs = sweep.requirements
    lines = None
    if reqs is not None:  # a design check: the ranked passing designs, the failures, the chart
        from ..report.design_check import report_lines, write_design_check

        dc, files = write_design_check(df, reqs, sweep.swept_keys, args.out, plots=not args.no_plots)
        written += [f for f in files if f.suffix == ".png"]
        lines = report_lines(dc, reqs, sweep.swept_keys)
        if not args.quiet:
            print("\n".join(lines))
    from ..report.html import sweep_report  # issue 23: one self-contained HTML page of the sweep

    sweep_report(args.out, sweep, df, written, lines)
    return written


def _report(args, result, written: list) -> int:
    """The run's summary line on stderr (not with -q) and the failed designs' count (always); the exit status."""
    if not args.quiet:
        rate = f"{result.designs_per_s:.3g} designs/s" if result.n_run else "nothing to run"
        print(
            f"{result.n_designs} designs: {result.n_run} run ({result.n_ok} ok, {result.n_error} errors), "
            f"{result.n_skipped} already done; {result.wall_s:.1f} s, {rate}; "
            f"store {result.store_path}; {len(written)} plots",
            file=sys.stderr,
        )
    if result.n_failed:  # also with -q: a batch must not look clean when it is not
        print(
            f"flightlife sweep: {result.n_failed} of {result.n_designs} designs failed (status 'error' in "
            f"{result.store_path}; --resume --retry-errors runs them again)",
            file=sys.stderr,
        )
        return EXIT_DESIGNS_FAILED
    return 0


def _dry_run(args, sweep, backend) -> int:
    """``--dry-run``: every design's overrides, and the estimate of the run (``cases.sweep.estimate``)."""
    from ..sweep.estimate import describe
    from ..sweep.execute import DEFAULT_RUNNER

    for d in sweep.designs:
        label = f" [{d.label}]" if d.label else ""
        print(f"{d.design_id}{label} " + " ".join(f"{k}={v!r}" for k, v in d.overrides))
    print(
        f"{len(sweep.designs)} designs; swept: {', '.join(sweep.swept_keys) or '-'}; if run: "
        f"{describe(len(sweep.designs), backend.n_workers, args.runner in (None, DEFAULT_RUNNER), [d.case for d in sweep.designs])}",
        file=sys.stderr,
    )
    return 0


def _map_keys(args, sweep) -> tuple[str, str] | None:
    """``--map KEY1,KEY2``: two swept keys, or a one-line refusal."""
    from ..input.errors import CaseError

    if not args.map:
        return None
    keys = [s.strip() for s in args.map.split(",")]
    if len(keys) != 2 or any(k not in sweep.swept_keys for k in keys):
        raise CaseError(
            f"--map = {args.map!r}: allowed two swept keys KEY1,KEY2 of {', '.join(sweep.swept_keys) or '(none)'}"
        )
    return keys[0], keys[1]


def _interrupt(signum, frame):
    raise KeyboardInterrupt


@contextlib.contextmanager
def _term_as_interrupt():
    """SIGTERM (``kill PID``, a batch system's time limit) ends the run as Ctrl-C does: the
    workers stop and the store is checkpointed, instead of the driver dying on the spot with
    the newest rows only in ``results.sqlite-wal``."""
    import threading

    if threading.current_thread() is not threading.main_thread():  # signals are the main thread's
        yield
        return
    old = signal.signal(signal.SIGTERM, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
