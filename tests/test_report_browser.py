"""The HTML report in a real headless browser (issue 23 item 4): Debian's ``chromium``.

The page loads with no console message at all (the report logs nothing; any message is an error
or a warning: a negative control shows that one is caught), every figure decodes with a width (the
report's own load check, ``data-figures="n/n"``; a negative control with a broken image shows
``no``), and the key numbers of ``summary.json`` are in the page's text. Without Chromium the test
skips on a workstation and fails in CI (``CI=true``), where scripts/install-system-deps.sh
installs it.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cases.input import adapters
from cases.cli import main
from cases.input.loader import load_case
from cases.report.html import Figure, Para, Section, write

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000", "--dump-dom"]


def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("chromium is not installed (scripts/install-system-deps.sh installs it); the report test "
                        "must run in CI")
        pytest.skip("chromium is not installed (bash scripts/install-system-deps.sh)")
    return exe


def load(page: Path, tmp_path: Path) -> tuple[str, list[str]]:
    """(the DOM after load, the console lines) of ``page`` in headless Chromium."""
    profile = tmp_path / f"profile-{page.stem}"
    profile.mkdir()
    run = subprocess.run([chromium(), *FLAGS, f"--user-data-dir={profile}", page.resolve().as_uri()],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout, [ln for ln in run.stderr.splitlines() if ":CONSOLE" in ln]


def text_of(dom: str) -> str:
    body = re.sub(r"<(script|style)\b.*?</\1>", " ", dom, flags=re.S)
    return html.unescape(re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", body)))


@pytest.fixture(scope="module")
def inspected_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    case = load_case(LX200)
    c = case.deterministic().with_overrides({"wear.coefficient": 1.3 * case["wear.coefficient"]})
    radii = np.linspace(0.025, 0.090, 6)
    wm, st = adapters.wear_setup(c, radii)
    lines = ["radius_mm,thickness_mm,operating_hours,date"]
    for h, day in ((150.0, "2026-10-05"), (300.0, "2027-01-11")):
        lines += [f"{r * 1e3:.1f},{t * 1e3:.4f},{h:g},{day}" for r, t in zip(radii, wm.advance(st, h * 3600).thickness_left_m)]
    insp = tmp / "survey.csv"
    insp.write_text("\n".join(lines) + "\n")
    out = tmp / "run"
    assert main(["life", str(LX200), "--inspection", str(insp), "--out", str(out), "--quiet",
                 "--set", "plan.hours_per_week=60"]) == 0
    return out


def test_life_report_renders_in_chromium(inspected_run, tmp_path):
    page = inspected_run / "report.html"
    dom, console = load(page, tmp_path)
    assert console == []
    n_img = len(re.findall(r"<img\b", dom))
    assert n_img >= 4  # margins, trend, thickness profile, 3-D view: every one drawn
    assert f'data-figures="{n_img}/{n_img}"' in dom
    assert 'data-rendered="no"' not in dom
    summary = json.loads((inspected_run / "summary.json").read_text())
    plan = summary["plan"]
    text = text_of(dom)
    assert text.index("Replace by") < text.index("Inputs and their sources")  # the answer first
    assert plan["replace_by_date"] in text and plan["next_inspection_date"] in text
    assert f"{plan['replace_by_hours']:,.1f} h" in text
    assert f"life {summary['life_hours']:,.1f} h, governed by {summary['governing_criterion']}" in text
    assert f"{summary['inspection_fit']['fitted']:.4g}" in text
    # self-contained: nothing is fetched from anywhere
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page.read_text())


def test_samples_report_renders_in_chromium(tmp_path):
    case = tmp_path / "k.toml"
    case.write_text(f'base = "{LX200.as_posix()}"\n[uncertainty]\n'
                    '"wear.coefficient" = { dist = "lognormal", median = 4.909e-4, factor_95 = 1.42 }\n')
    out = tmp_path / "dist"
    assert main(["life", str(case), "--samples", "32", "--out", str(out), "--executor", "serial", "--quiet",
                 "--json"]) == 0
    dom, console = load(out / "report.html", tmp_path)
    assert console == []
    n_img = len(re.findall(r"<img\b", dom))
    assert n_img >= 1 and f'data-figures="{n_img}/{n_img}"' in dom
    body = json.loads((out / "uncertainty.json").read_text())
    text = text_of(dom)
    assert f"{body['statistics']['quantiles']['P50']['hours']:,.1f} h" in text
    assert f"{body['plan']['replace_by_hours']:,.1f} h" in text


def test_the_check_catches_a_console_error_and_a_broken_figure(tmp_path):
    """Negative control: the same detectors fail on a page with a console error and a broken PNG."""
    page = write(tmp_path / "bad.html", "bad", "a sentence",
                 [Section("s", (Para("x"), Figure(b"not a png", "broken")))])
    page.write_text(page.read_text().replace("</body>", "<script>console.error('boom')</script></body>"))
    dom, console = load(page, tmp_path)
    assert any("boom" in ln for ln in console)
    assert 'data-rendered="no"' in dom and 'data-figures="0/1"' in dom


def test_sweep_report_renders_in_chromium(tmp_path):
    """A 2 x 2 sweep on the thickness runner (``tests/uncertainty_runners.py``, exact where thickness
    governs): the report names the longest-lived design and shows its life as the store holds it."""
    import sqlite3

    sf = tmp_path / "s.toml"
    sf.write_text(f'base = "{LX200.as_posix()}"\n[grid]\n"operation.speed_rpm" = [200.0, 280.0]\n'
                  '"flight.thickness_m" = [0.008, 0.010]\n')
    out = tmp_path / "sweep"
    assert main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "--quiet",
                 "--runner", "uncertainty_runners:thickness_life"]) == 0
    dom, console = load(out / "report.html", tmp_path)
    assert console == []
    n_img = len(re.findall(r"<img\b", dom))
    assert f'data-figures="{n_img}/{n_img}"' in dom
    with sqlite3.connect(out / "results.sqlite") as conn:
        best = max(v for (v,) in conn.execute("SELECT life_hours FROM designs WHERE status = 'ok'"))
    text = text_of(dom)
    assert "4 designs in the store: 4 ok, 0 errors" in text and f"longest life {best:,.1f} h" in text


def test_update_report_shows_the_trend_with_the_readings(inspected_run, tmp_path):
    """``--samples`` with inspections: the report carries the thickness trend (the readings on the model
    at the fitted rate, its band, the plan's hours) beside the remaining-life distribution, every figure
    drawn in Chromium, and the remaining life's P50 of uncertainty.json in the text."""
    out = tmp_path / "upd"
    assert main(["life", str(LX200), "--inspection", str(inspected_run.parent / "survey.csv"), "--samples", "16",
                 "--out", str(out), "--executor", "serial", "--quiet", "--json"]) == 0
    assert (out / "trend.png").is_file()
    dom, console = load(out / "report.html", tmp_path)
    assert console == []
    n_img = len(re.findall(r"<img\b", dom))
    assert n_img >= 2 and f'data-figures="{n_img}/{n_img}"' in dom
    assert "Thickness trend: the readings on the model" in text_of(dom)
    body = json.loads((out / "uncertainty.json").read_text())
    assert f"P50 {body['remaining']['remaining']['P50']:,.1f} h" in text_of(dom)
