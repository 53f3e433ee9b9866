"""One self-contained HTML report per run: ``report.html`` in the output folder.

The answer in one sentence at the top (the plan's: replace-by date and hour at the risk, the next
inspection), then the inputs and their sources, the governing criterion and the margins over time,
the thickness trend with the readings and the band up to the limit, the inspection fit, the plan,
the life distribution and the sensitivity (``--samples``), the design check where the case has
one, the 3-D view. Figures are the run's own PNGs, inline as ``data:`` URIs: the file needs no
network and no other file, and prints to PDF from a browser (``@media print``: no page break
inside a figure or table).

The page itself (its blocks, style and check script) is ``cases.report.page``.

Pure writing: the builders take the results as they were written (a ``LifePrediction``, the
summary's extra dict, the run's folder); nothing here computes physics.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Sequence
from pathlib import Path

from .page import CHECK_SCRIPT, STYLE, Figure, Para, Section, Table, render, write  # noqa: F401  (their old place)

REPORT_NAME = "report.html"


# ---------------------------------------------------------------- content helpers
def _h(v) -> str:
    return "not reached" if v is None else f"{v:,.1f} h"


def _fig(folder: Path, name: str, caption: str) -> list[Figure]:
    p = Path(folder) / name
    return [Figure(p.read_bytes(), caption)] if p.is_file() else []


#: sections of the case shown as inputs (a section only where the case enables it)
INPUT_SECTIONS = (
    "flight",
    "operation",
    "bulk",
    "wear",
    "hardfacing",
    "failure",
    "loads",
    "jam",
    "life",
    "inspection",
    "plan",
)


def inputs_table(case_dict: dict, overrides: Sequence[str]) -> Table:
    """Every input key of the shown sections, its value and its source (``--set``, the schema's
    default, or the case file)."""
    from ..input.schema import KEYS

    over = {o.split("=", 1)[0].strip() for o in overrides}
    rows = []
    for sec in INPUT_SECTIONS:
        vals = case_dict.get(sec, {})
        if not isinstance(vals, dict):
            continue
        if sec in ("hardfacing", "jam") and not vals.get("enabled"):
            rows.append((f"{sec}.enabled", "false", "case file or default"))
            continue
        for name, v in vals.items():
            key = f"{sec}.{name}"
            if v is None or key not in KEYS:
                continue
            src = "--set" if key in over else ("schema default" if KEYS[key].default == v else "case file")
            rows.append((key, f"{v:.6g}" if isinstance(v, float) else str(v), src))
    return Table(
        ("key (unit in the name)", "value", "source"),
        tuple(rows),
        "A case value equal to the schema's default is listed as the default; every key's range and "
        "source note: cases/input/schema.py and the case file's comments.",
    )


def criteria_table(summary: dict) -> Table:
    rows = []
    for name, c in summary["criteria"].items():
        bound = c.get("not_before_hours")  # not located: the run ended at the life with it not tripped
        trip = _h(c["trip_hours"]) if bound is None else f"not before {_h(bound)}"
        rows.append((name, c.get("scene", ""), trip, f"{c['final_margin']:.3f}", c["limit"]))
    return Table(
        ("criterion", "scene", "trips at", "final margin", "limit"),
        tuple(rows),
        "Margin = 1 - demand / limit: 1 new, 0 fails. A margin below 0 at the start is a demand already "
        "beyond its limit on the new flight. 'not before H': the run ended at the life (its first trip) with "
        "the criterion not tripped by H; life.locate_all_trips = true locates it.",
    )


def plan_blocks(plan: dict | None) -> list:
    if not plan:
        return [Para("No plan: the run has no life to plan on.")]
    rows = [
        ("replace-by hour (operating hours since new)", _h(plan["replace_by_hours"])),
        ("replace-by date", plan.get("replace_by_date") or "not given (plan.hours_per_week and a date)"),
        ("risk: P(failure before the replacement)", f"{100 * plan['risk']:.3g} %"),
        ("last inspection (hours since new)", f"{plan['last_inspection_hours']:,.1f} h"),
        ("remaining hours to the replace-by hour", _h(plan.get("remaining_hours"))),
        ("median life", _h(plan.get("median_life_hours"))),
        ("next inspection", _h(plan.get("next_inspection_hours"))),
        ("next inspection date", plan.get("next_inspection_date") or "not given"),
        ("next inspection rule", plan["next_inspection_rule"]),
        ("quantile from", plan["basis"]),
    ]
    nw = plan.get("narrowing")
    if nw:
        rows.append(
            (
                "expected value of the next inspection",
                f"{nw['survey']}: the rate's 90 % interval x/{nw['factor90_now']:.3g} -> x/{nw['factor90_after']:.3g}; "
                f"replace-by hour {nw['replace_by_after_hours']:,.1f} h if the rate is as estimated",
            )
        )
    rows += [("note", n) for n in plan.get("notes", [])]
    return [Table(("", ""), tuple(rows))]


def fit_blocks(fit: dict | None, warnings: Sequence[str] = ()) -> list:
    if not fit:
        return []
    lo, hi = fit["interval90"]
    rows = [
        ("method", fit["method"] + (f" (prior {fit['prior']})" if fit.get("prior") else "")),
        ("fitted", f"{fit['key']} = {fit['fitted']:.4g} ({fit['factor']:.3g}x the case's {fit['nominal']:.4g})"),
        ("90 % interval", f"[{lo:.4g}, {hi:.4g}]" if lo is not None else "none (no wear to learn from)"),
        (
            "readings",
            f"{fit['readings']} in {len(fit['campaigns_hours'])} campaigns at "
            + ", ".join(f"{h:,.0f}" for h in fit["campaigns_hours"])
            + " h",
        ),
        ("residual rms", f"{fit['rms_residual_m'] * 1e3:.3f} mm (gauge sigma {fit['gauge_sigma_m'] * 1e3:.3g} mm)"),
        (
            "worst reading",
            f"{fit['worst_residual']['residual_m'] * 1e3:+.3f} mm at radius "
            f"{fit['worst_residual']['radius_m'] * 1e3:.1f} mm after "
            f"{fit['worst_residual']['operating_hours']:,.0f} h",
        ),
    ]
    rows += [("warning", w) for w in warnings]
    return [Table(("", ""), tuple(rows), "The wear rate that best explains every campaign (docs/uncertainty.md).")]


def design_blocks(req: dict | None) -> list:
    if not req:
        return []
    lines = req.get("lines") or [str(req.get("skipped", ""))]
    return [Table(("design check ([requirements])",), tuple((ln,) for ln in lines if ln))]


def life_report(pred, extra: dict, folder: Path, warnings: Sequence[str] = ()) -> Path:
    """``report.html`` of a ``flightlife life`` run, from its written figures in ``folder``: the answer, the
    inputs, the margins, the thickness, the inspections and the design check where there are any, the
    flight at failure."""
    head, sentence, meta = _life_heading(pred, extra)
    sections = [
        Section("The answer", (Para(head + "."), *plan_blocks(extra.get("plan")))),
        _inputs_section(extra),
        _margins_section(pred, folder),
        _thickness_section(folder),
    ]
    fb = fit_blocks(extra.get("inspection_fit"), warnings)
    if fb:
        sections.append(Section("Inspections: the wear rate they imply", tuple(fb)))
    db = design_blocks(extra.get("requirements"))
    if db:
        sections.append(Section("Design check", tuple(db)))
    shown = _fig(folder, "flight_3d.png", "The worn flight at the governing trip (3-D view), as its scene solved it.")
    sections.append(Section("The flight at failure", tuple(shown)))
    name = Path(str(extra.get("case_file", "case"))).stem
    return write(Path(folder) / REPORT_NAME, f"flightlife report: {name}", sentence, sections, meta)


def _life_heading(pred, extra: dict) -> tuple[str, str, str]:
    """The life's one line, the page's sentence (the plan's, else that line) and its meta line."""
    plan = extra.get("plan")
    head = (
        f"life {pred.life_hours:,.1f} h, governed by {pred.governing_criterion}"
        if pred.life_hours is not None
        else f"no criterion trips within the run ({pred.stop_reason})"
    )
    if pred.start_hours and pred.remaining_hours is not None:
        head += f" ({pred.remaining_hours:,.1f} h remaining after {pred.start_hours:,.1f} h)"
    sentence = plan["sentence"][0].upper() + plan["sentence"][1:] + "." if plan else head + "."
    meta = (
        f"flightlife {extra.get('version') or ''}; case {extra.get('case_file')}; "
        + (f"inspection {extra['inspection']}; " if extra.get("inspection") else "")
        + f"model {pred.model}; written {dt.datetime.now().astimezone().isoformat(timespec='seconds')}"
    )
    return head, sentence, meta


def _inputs_section(extra: dict) -> Section:
    overrides = ", ".join(extra.get("overrides") or []) or "none"
    text = (
        f"Case file {extra.get('case_file')}; overrides: {overrides}; "
        f"inspection file: {extra.get('inspection') or 'none'}."
    )
    return Section(
        "Inputs and their sources", (Para(text), inputs_table(extra.get("case", {}), extra.get("overrides") or []))
    )


def _margins_section(pred, folder: Path) -> Section:
    margins = (
        "The operating scene's stresses, tip deflection and margins over time: the structural values at "
        "the states the loop solved (markers), the thickness and geometric margins at every step."
    )
    jam = "The jam scene: a lump at the drive's torque limit on the worn edge."
    return Section(
        "Governing criterion and margins over time",
        (
            criteria_table(pred.summary()),
            *_fig(folder, "margins.png", margins),
            *_fig(folder, "margins_jam.png", jam),
        ),
    )


def _thickness_section(folder: Path) -> Section:
    trend = (
        "The thinnest radius's thickness over time with its band, the readings at "
        "their radii on the model's curves, the limit and the plan's hours."
    )
    return Section(
        "Thickness: the trend, the readings and the limit",
        (
            *_fig(folder, "trend.png", trend),
            *_fig(folder, "thickness.png", "The thickness profile from new to the life."),
        ),
    )


def samples_report(body: dict, folder: Path) -> Path:
    """``report.html`` of a ``flightlife life --samples`` run (the distribution, or the update from
    inspections), from ``uncertainty.json``'s body and the figures in ``folder``."""
    plan = body.get("plan")
    name = Path(str(body.get("case_file", "case"))).stem
    sentence = plan["sentence"][0].upper() + plan["sentence"][1:] + "." if plan else "No plan."
    sections = [Section("The answer", tuple(plan_blocks(plan)))]
    if "posterior" in body:
        sections.append(_update_section(body, folder))
    else:
        sections += _distribution_sections(body, folder)
    overrides = ", ".join(body.get("overrides") or []) or "none"
    sections.append(Section("Inputs", (Para(f"Case file {body.get('case_file')}; overrides: {overrides}."),)))
    return write(Path(folder) / REPORT_NAME, f"flightlife report: {name} (distribution)", sentence, sections)


def _update_section(body: dict, folder: Path) -> Section:
    """The update from inspections: the campaigns, the remaining life, each key's prior and posterior."""
    q = body["remaining"].get("remaining", {})

    def band(d: dict) -> str:
        return f"{d['P50']:.4g} [{d['P5']:.4g}, {d['P95']:.4g}]"

    rows = [(k, band(v["prior"]), band(v["posterior"])) for k, v in body["posterior"].items()]
    hours = ", ".join(f"{h:,.0f}" for h in body["inspections_hours"])
    text = (
        f"{len(body['inspections_hours'])} inspection(s) at {hours} h; remaining life after the last: "
        f"P5 {_h(q.get('P5'))}, P50 {_h(q.get('P50'))}, P95 {_h(q.get('P95'))}."
    )
    trend = (
        "Thickness trend: the readings on the model at the rate fitted to every "
        "campaign, its 90 % band, up to the limit, with the plan's hours."
    )
    return Section(
        "Inspections and the updated inputs",
        (
            Para(text),
            Table(("key", "prior P50 [P5, P95]", "posterior P50 [P5, P95]"), tuple(rows)),
            *_fig(folder, "trend.png", trend),
            *_fig(folder, "remaining_cdf.png", "The remaining-life distribution after the latest inspection."),
        ),
    )


def _distribution_sections(body: dict, folder: Path) -> list[Section]:
    """The life distribution (quantiles and their intervals, the CDF) and what it depends on (Sobol')."""
    st = body.get("statistics", {})
    rows = tuple(
        (k, _h(v["hours"]), f"[{_h(v['ci95'][0])}, {_h(v['ci95'][1])}]") for k, v in st.get("quantiles", {}).items()
    )
    cdf = _fig(folder, "life_cdf.png", "The life's distribution over the case's [uncertainty].")
    sens = _fig(folder, "sensitivity.png", "First-order and total Sobol' indices of the life.")
    skipped = body.get("sensitivity_skipped")
    why = (Para(f"Sobol' indices not computed{': ' + skipped if skipped else ''}."),)
    return [
        Section("The life distribution", (Table(("quantile", "life", "95 % interval"), rows), *cdf)),
        Section("What the life depends on", tuple(sens) or why),
    ]


def sweep_report(
    folder: Path, sweep, df, pngs: Sequence[Path], check_lines: Sequence[str] | None, shown: int = 20
) -> Path:
    """``report.html`` of a ``flightlife sweep`` run (``df``: the results store's rows): the counts
    (or the design check's answer) first, the ``shown`` longest-lived designs, the design check's
    lines, the figures written (``pngs``)."""
    name = Path(str(getattr(sweep, "path", "sweep"))).stem
    keys = tuple(sweep.swept_keys)
    ok = df[df["status"] == "ok"] if "status" in df else df
    n_err = int((df["status"] == "error").sum()) if "status" in df else 0
    counts = f"{len(df)} designs in the store: {len(ok)} ok, {n_err} errors"
    sentence = check_lines[0] if check_lines else counts
    best = None
    if "life_hours" in ok and len(ok) and ok["life_hours"].notna().any():
        b = ok.loc[ok["life_hours"].idxmax()]
        best = (
            f"longest life {b['life_hours']:,.1f} h ("
            + ", ".join(f"{k} = {b[k]:g}" for k in keys if k in b)
            + f"; {b.get('governing_criterion')})"
        )
    if best and not check_lines:
        sentence = f"{counts}; {best}"
    cols = [c for c in ("design_id", *keys, "life_hours", "governing_criterion", "status") if c in df]
    top = (ok.sort_values("life_hours", ascending=False, na_position="last") if "life_hours" in ok else ok).head(shown)
    rows = tuple(
        tuple(
            (
                "not reached"
                if (c == "life_hours" and v != v)
                else (f"{v:,.1f} h" if c == "life_hours" else (f"{v:g}" if isinstance(v, float) else str(v)))
            )
            for c, v in zip(cols, r)
        )
        for r in top[cols].itertuples(index=False)
    )
    sections = [
        Section(
            "The sweep",
            (
                Para(f"{counts}; swept: {', '.join(keys) or '-'}; base case {getattr(sweep, 'base_path', '')}."),
                *(Table((ln,), ()) for ln in ([] if not check_lines else check_lines[:1])),
            ),
        ),
        Section(f"The {len(top)} longest-lived designs that ran", (Table(tuple(cols), rows),)),
    ]
    if check_lines:
        sections.append(Section("Design check", (Table(("design check",), tuple((ln,) for ln in check_lines)),)))
    figs = tuple(Figure(Path(p).read_bytes(), Path(p).stem.replace("_", " ")) for p in pngs if Path(p).is_file())
    if figs:
        sections.append(Section("Figures", figs))
    return write(Path(folder) / REPORT_NAME, f"flightlife report: {name} (sweep)", sentence, sections)
