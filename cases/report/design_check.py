"""The answer of a design check: the passing designs ranked, the failures counted, the files.

A sweep with ``[requirements]`` (``cases.input.requirements``) stores every design's verdict in
its row (``verdict``, ``failing_requirement``, ``req.<key>.value`` / ``.margin`` /
``.margin_fraction`` / ``.pass``). From the store this module writes, next to it:

- ``results.csv``: every row of the store (every design, also without requirements);
- ``ranked.csv``: the passing designs, best first by the requirements' ``objective``;
- ``design_check.json``: the requirements, the counts, the failures per requirement (designs
  that miss it, and those whose first failing requirement it is), the ranked designs;
- ``design_check.png`` (``cases.report.sweep_plots.design_check``): the life the requirement applies
  to against the mass flow and the power, failing designs grey, the front of the passing
  designs marked.

Each file is written to a temporary name and moved into place: it is complete or absent.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..input.requirements import Requirements, ranked

#: designs printed by :func:`report_lines` (all are in ranked.csv)
SHOWN = 10


@dataclass(frozen=True)
class DesignCheck:
    n_designs: int
    n_pass: int
    n_fail: int
    n_not_run: int  # error or pending: no verdict
    missed: dict[str, int]  # requirement -> designs missing it
    first: dict[str, int]  # requirement -> designs for which it fails first
    ranked: Any  # DataFrame of the passing designs, best first

    def summary(self, reqs: Requirements, keys: Sequence[str]) -> dict[str, Any]:
        cols = ["design_id", "label", *keys, reqs.objective_quantity, *_quantities(self.ranked, reqs)]
        rows = self.ranked[[c for c in dict.fromkeys(cols) if c in self.ranked.columns]]
        return {
            "requirements": reqs.as_dict(),
            "objective": reqs.objective_label(),
            "n_designs": self.n_designs,
            "n_pass": self.n_pass,
            "n_fail": self.n_fail,
            "n_not_run": self.n_not_run,
            "missed_by_requirement": self.missed,
            "first_failing_by_requirement": self.first,
            "ranked": json.loads(rows.to_json(orient="records")),
        }


def _quantities(df, reqs: Requirements) -> list[str]:
    return [q for q in reqs.quantities if q in df.columns]


def evaluate(df, reqs: Requirements) -> DesignCheck:
    """Counts and ranking from a results DataFrame (``cases.sweep.store.read_results``)."""
    done = df[(df["status"] == "ok") & df["verdict"].notna()] if "verdict" in df.columns else df.iloc[0:0]
    missed = {
        r.key: int((done[f"req.{r.key}.pass"] == 0).sum()) if f"req.{r.key}.pass" in done else 0 for r in reqs.items
    }
    first = {r.key: int((done["failing_requirement"] == r.key).sum()) if len(done) else 0 for r in reqs.items}
    n_pass = int((done["verdict"] == "pass").sum()) if len(done) else 0
    return DesignCheck(
        n_designs=len(df),
        n_pass=n_pass,
        n_fail=len(done) - n_pass,
        n_not_run=len(df) - len(done),
        missed=missed,
        first=first,
        ranked=ranked(done, reqs),
    )


def _atomic_write(path: Path, write) -> Path:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_results_csv(df, out_dir: str | Path) -> Path:
    """``results.csv``: the store's rows as they are (sweep order)."""
    return _atomic_write(Path(out_dir) / "results.csv", lambda p: df.to_csv(p, index=False))


def write_design_check(
    df, reqs: Requirements, keys: Sequence[str], out_dir: str | Path, plots: bool = True
) -> tuple[DesignCheck, list[Path]]:
    """Write ``ranked.csv``, ``design_check.json`` and (``plots``) ``design_check.png``."""
    out = Path(out_dir)
    dc = evaluate(df, reqs)
    written = [
        _atomic_write(out / "ranked.csv", lambda p: dc.ranked.to_csv(p, index=False)),
        _atomic_write(
            out / "design_check.json", lambda p: p.write_text(json.dumps(dc.summary(reqs, keys), indent=2) + "\n")
        ),
    ]
    if plots:
        from .sweep_plots import design_check

        path = design_check(df, reqs, out / "design_check.png")
        if path is not None:
            written.append(path)
    return dc, written


def _fmt(v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:,.4g}" if abs(v) < 1e4 else f"{v:,.0f}"
    return str(v)


def _short(column: str) -> str:
    """A column's header: the key's name (``flight.pitch_m`` -> ``pitch_m``; ``hardfacing.enabled`` ->
    ``hardfacing``)."""
    sec, _, name = column.rpartition(".")
    return sec.rpartition(".")[2] if name == "enabled" else name


def report_lines(dc: DesignCheck, reqs: Requirements, keys: Sequence[str], shown: int = SHOWN) -> list[str]:
    """The design check's answer as text: counts, failures per requirement, the ranked designs."""
    lines = [
        f"design check: {dc.n_designs} designs, {dc.n_pass} pass, {dc.n_fail} fail"
        + (f", {dc.n_not_run} without a verdict (did not run)" if dc.n_not_run else ""),
        "requirements: " + "; ".join(r.describe() for r in reqs.items),
    ]
    lines.append(f"{'requirement':24s} {'designs missing it':>18s} {'fails first':>12s}")
    for r in reqs.items:
        lines.append(f"{r.key:24s} {dc.missed[r.key]:18d} {dc.first[r.key]:12d}")
    if dc.ranked.empty:
        lines.append("no design meets every requirement")
        return lines
    lines.append(
        f"passing designs ranked by {reqs.objective_label()}"
        + (f"; the best {shown} of {len(dc.ranked)} (all in ranked.csv)" if len(dc.ranked) > shown else "")
    )
    qty = [q for q in _quantities(dc.ranked, reqs)]
    cols = [*keys, *qty]
    head = ["rank", "design", *[_short(c) for c in cols], "tightest"]
    body = []
    for i, (_, row) in enumerate(dc.ranked.head(shown).iterrows(), start=1):
        fr = [row[f"req.{r.key}.margin_fraction"] for r in reqs.items if f"req.{r.key}.margin_fraction" in row]
        j = min(range(len(fr)), key=lambda k: fr[k]) if fr else None
        tight = f"{reqs.items[j].key} {fr[j]:+.0%}" if j is not None else "-"
        body.append([str(i), str(row["design_id"])[:8], *[_fmt(row[c]) for c in cols], tight])
    widths = [max(len(h), *(len(b[k]) for b in body)) for k, h in enumerate(head)]
    lines.append("  ".join(h.rjust(w) for h, w in zip(head, widths)))
    lines.extend("  ".join(v.rjust(w) for v, w in zip(b, widths)) for b in body)
    return lines
