"""``flightlife life CASE --samples N``: the life as a distribution (``cases.uncertainty``).

Without ``--inspection``: the life distribution of the case's ``[uncertainty]`` (P5, P50,
P95, mean, P(fail by H) for each ``--by H``, governing shares) and the Sobol' indices.
With ``--inspection F.csv``: the posterior of every uncertain key given the file's
inspections, and the remaining-life distribution from the latest one.

Outputs in ``--out DIR`` (default ``out/<case name>-samples``): ``results.sqlite`` (one row
per life run, resumable with ``--resume``; ``remaining-*/results.sqlite`` after an
inspection), then ``uncertainty.json``, ``samples.csv``, ``life_cdf.png`` (or
``remaining_cdf.png``) and ``sensitivity.png``.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
import tempfile
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("life as a distribution (docs/uncertainty.md)")
    g.add_argument(
        "--samples",
        type=int,
        default=None,
        metavar="N",
        help="quasi-Monte Carlo samples of the case's [uncertainty] (N >= 2)",
    )
    g.add_argument(
        "--by",
        type=float,
        action="append",
        default=[],
        metavar="H",
        help="report the probability of failure by H operating hours since new (the clock of the "
        "inspection file's operating_hours; with --inspection, H minus the last inspection's "
        "hours remain) (repeatable)",
    )
    g.add_argument("--seed", type=int, default=0, help="seed of the scrambled Sobol' sample (default 0)")
    g.add_argument(
        "--sobol-samples",
        type=int,
        default=None,
        metavar="M",
        help="points of the Sobol'-index design (a power of 2; default N / (2 + geometry keys))",
    )
    g.add_argument(
        "--lives",
        choices=("auto", "every", "fitted", "fit-only"),
        default="auto",
        help="auto (default): full lives at a few anchors and every sample's wear, the structural trips fitted "
        "where that runs fewer lives, and full lives for the samples the fit cannot place about each quantile "
        "(P1 or plan.risk, P5, P50, P95: the full lives' own, the bound in the output); fitted: that always; "
        "fit-only: no band lives (the fit's measured error in the output); every: each geometry's full life",
    )
    g.add_argument(
        "--executor",
        choices=("processes", "dask", "serial"),
        default="processes",
        help="where the lives run (default: a local process pool)",
    )
    g.add_argument("--workers", type=int, default=None, metavar="N", help="local workers (default: all cores)")
    g.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="a Dask scheduler to run on")
    g.add_argument("--resume", action="store_true", help="continue the results store in --out")


def run(args: argparse.Namespace, case) -> int:
    """Parse, call ``cases.entry.samples.run_life_samples``, draw, write and print."""
    from ..entry.samples import check_options, run_life_samples
    from ..input.errors import CaseError
    from ..input.paths import check_output_dir
    from ..scenes.comfort import warn
    from ..sweep import Backend

    check_options(args.samples, args.by, args.seed, args.sobol_samples)
    if args.model:
        raise CaseError(
            f"--model = {args.model!r}: not with --samples; allowed: set the case's fem.* keys "
            "(--set fem.model=...) for every sample"
        )
    backend = Backend(kind="dask" if args.scheduler else args.executor, workers=args.workers, scheduler=args.scheduler)
    default = Path("out") / f"{Path(args.case).stem}-samples"
    out = None if args.no_output else check_output_dir(default if args.out is None else args.out, "--out")
    work = Path(tempfile.mkdtemp(prefix="flightlife-samples-")) if out is None else out
    progress = not (args.quiet or args.json) and sys.stderr.isatty()
    try:
        result = run_life_samples(
            args.case,
            args.overrides,
            samples=args.samples,
            inspection=args.inspection,
            by=args.by,
            seed=args.seed,
            sobol_samples=args.sobol_samples,
            lives=args.lives,
            work_dir=work,
            backend=backend,
            resume=args.resume,
            progress=progress,
        )
        warn(result.warnings)
        if out is not None:
            (_write_update if result.data is not None else _write_distribution)(result, args, work)
    finally:
        if out is None:
            shutil.rmtree(work, ignore_errors=True)
    body = result.summary()
    if args.json:
        from .common import print_json

        print_json(body)
    else:
        (_print_update if result.data is not None else _print_distribution)(body)
        _print_plan(body)
        if out is not None:
            print(f"results in {out}/")
    return 0


def _write_distribution(result, args, work: Path) -> None:
    from ..report import samples_plots as plots
    from ..report.html import samples_report  # issue 23: one self-contained HTML page
    from ..report.outputs import json_text

    dist, body, name = result.dist, result.body, Path(args.case).stem
    plots.life_cdf(
        dist.lives(),
        work / "life_cdf.png",
        nominal_h=dist.nominal.get("life_hours"),
        quantiles=dist.statistics.get("quantiles", {}),
        title=f"{name}: life of {dist.design.n} samples",
    )
    if dist.sensitivity:
        plots.sensitivity(dist.sensitivity, work / "sensitivity.png", f"{name}: what the life depends on")
    _samples_csv(work / "samples.csv", dist.design.keys, dist.design.a, dist.rows)
    (work / "uncertainty.json").write_text(json_text(body), encoding="utf-8")
    samples_report(body, work)


def _write_update(result, args, work: Path) -> None:
    import numpy as np

    from ..report import samples_plots as plots
    from ..report.html import samples_report  # issue 23: one self-contained HTML page
    from ..report.outputs import json_text

    body, data, rows, nominal = result.body, result.data, result.rows, result.nominal
    rem_h = np.array([np.inf if r.get("remaining_hours") is None else r["remaining_hours"] for r in rows])
    q = {k: {"hours": v} for k, v in body["remaining"]["remaining"].items()}
    plots.life_cdf(
        rem_h,
        work / "remaining_cdf.png",
        nominal_h=nominal.get("remaining_hours"),
        quantiles=q,
        title=f"remaining life after {data.last.operating_hours:,.0f} h ({len(data.items)} inspections)",
        xlabel="remaining life after the latest inspection (h)",
    )
    (work / "uncertainty.json").write_text(json_text(body), encoding="utf-8")
    _trend(result.case, data, result.fit, body["plan"], work)
    samples_report(body, work)


def _trend(case, data, fit, plan: dict, work) -> None:
    """``trend.png`` of an update from inspections (issue 23 items 4-5): the readings on the model at the
    rate fitted to every campaign, its band from the fit's spread, up to the limit, with the plan's hours
    (one restarted life for the limit and the radius that decides it; ``cases.report.trend_plot``)."""
    import math

    from ..life import predict_life
    from ..report.trend_plot import plot_trend
    from ..uncertainty.update import restart_inspection

    fitted, insp = restart_inspection(case.deterministic(), fit, data.last)
    band = fit.sd_log if math.isfinite(fit.sd_log) else None
    plot_trend(
        predict_life(fitted, inspection=insp),
        work / "trend.png",
        fitted,
        data.items,
        {**plan, "rate_sd_ln": band, "rate_centre_ln": 0.0},
    )


def _print_plan(b: dict) -> None:
    print("\n".join(b["plan"]["lines"]))


def _samples_csv(path: Path, keys, values, rows) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["sample", *keys, "life_hours", "governing_criterion", "status"])
        for i, (v, r) in enumerate(zip(values, rows)):
            w.writerow(
                [i, *(f"{x:.10g}" for x in v), r.get("life_hours"), r.get("governing_criterion"), r.get("status")]
            )


def _h(v) -> str:
    return "> life.max_hours" if v is None else f"{v:,.1f} h"


def _print_distribution(b: dict) -> None:
    st, cost = b["statistics"], b["cost"]
    print(
        f"life distribution of {b['samples']} samples (seed {b['seed']}; {len(b['uncertain'])} uncertain keys; "
        f"{cost['lives_run']} lives run, {cost['lives_skipped']} resumed, {cost['samples_total']} samples "
        f"incl. the Sobol' design; {cost['seconds']:.1f} s)"
    )
    print(f"deterministic life {_h(b['nominal_life_hours'])} ({b['nominal_governing']})")
    if "quantiles" in st:
        print(
            "  ".join(
                f"{k} {_h(q['hours'])} [{_h(q['ci95'][0])}, {_h(q['ci95'][1])}]" for k, q in st["quantiles"].items()
            )
            + "   (95 % order-statistic intervals)"
        )
        print(
            f"mean {_h(st['mean_capped'])} (capped at life.max_hours; {st['not_reached']} not reached); "
            f"errors {st['n_error']}"
        )
        for h, p in st["p_fail_by"].items():
            lo, hi = st["p_fail_by_ci95"][h]
            print(f"P(fail by {float(h):,.0f} h) = {p:.3f} [{lo:.3f}, {hi:.3f}]")
        print("governing: " + ", ".join(f"{g} {s:.1%}" for g, s in st["governing_share"].items()))
    s = b["sensitivity"]
    if b.get("sensitivity_skipped"):
        print(f"Sobol' indices skipped: {b['sensitivity_skipped']}")
    if s:
        print(
            f"Sobol' indices of the life ({s['n']} points, {round(100 * s['level'])} % bootstrap CI; "
            f"sum of first order {s['sum_first']:.3f}):"
        )
        for k, v in s["indices"].items():
            print(
                f"  {k:28s} first {v['first']:6.3f} [{v['first_ci'][0]:6.3f}, {v['first_ci'][1]:6.3f}]  "
                f"total {v['total']:6.3f} [{v['total_ci'][0]:6.3f}, {v['total_ci'][1]:6.3f}]"
            )


def _print_update(b: dict) -> None:
    m = len(b["inspections_hours"])
    print(
        f"posterior from {m} inspection{'s' if m != 1 else ''} at "
        f"{', '.join(f'{h:g}' for h in b['inspections_hours'])} h (gauge sigma {b['gauge_sigma_m'] * 1e3:g} mm; "
        f"importance sample of {b.get('posterior_points', '?')} points, effective sample size "
        f"{b['posterior_ess']:.0f}; the remaining life from {b['remaining']['n']} posterior draws)"
    )
    for k, v in b["posterior"].items():
        pr, po = v["prior"], v["posterior"]
        print(
            f"  {k:28s} prior P50 {pr['P50']:.4g} [{pr['P5']:.4g}, {pr['P95']:.4g}]  ->  "
            f"posterior P50 {po['P50']:.4g} [{po['P5']:.4g}, {po['P95']:.4g}]"
        )
    r = b["remaining"]
    q = r.get("remaining", {})
    print(
        f"remaining life after {b['inspections_hours'][-1]:g} h: P5 {_h(q.get('P5'))}, P50 {_h(q.get('P50'))}, "
        f"P95 {_h(q.get('P95'))}  (nominal inputs: {_h(b['nominal_remaining_hours'])}; "
        f"{r['cost']['lives_run']} lives run)"
    )
    last = b["inspections_hours"][-1]
    for h, p in r.get("p_fail_by", {}).items():  # --by counts operating hours since new (issue 23)
        print(
            f"P(fail by {float(h):,.0f} h of operation since new, {max(0.0, float(h) - last):,.0f} h after the "
            f"last inspection) = {p:.3f}"
        )
