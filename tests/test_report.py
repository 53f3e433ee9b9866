"""The HTML report's writing, without a browser (issue 23 item 4; the browser: test_report_browser.py)."""

from __future__ import annotations

import base64
import re

import numpy as np
import pytest

from cases.report.html import Figure, Para, Section, Table, inputs_table, render
from cases.report.trend_plot import _until_limit


def test_figures_are_inline_and_round_trip():
    png = bytes(range(256)) * 3
    page = render("t", "s", [Section("a", (Figure(png, "one"), Figure(b"\x89PNG", "two")))])
    srcs = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert [base64.b64decode(s) for s in srcs] == [png, b"\x89PNG"]
    assert not re.search(r"(src|href)=\"(https?:|//)", page)
    assert "@media print" in page and "break-inside: avoid" in page


def test_text_is_escaped_and_the_answer_comes_first():
    page = render("t", "replace by 2027-03-14 (1,180 h) at 1 % risk", [
        Section("inputs", (Para("<script>alert(1)</script>"), Table(("a", "b"), (("x<y", "1,234.5 h"),))))])
    assert "<script>alert(1)</script>" not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert page.index("replace by 2027-03-14") < page.index("<h2>inputs</h2>")
    assert '<td class="num">1,234.5 h</td>' in page and "<td>x&lt;y</td>" in page


def test_inputs_name_their_source():
    case = {"operation": {"speed_rpm": 300.0, "fill": 0.8}, "flight": {"pitch_m": 0.15}}
    rows = {r[0]: r for r in inputs_table(case, ["operation.speed_rpm=300"]).rows}
    assert rows["operation.speed_rpm"][2] == "--set"
    assert rows["operation.fill"][1] == "0.8"
    assert rows["flight.pitch_m"][2] in ("case file", "schema default")


def test_trend_curves_stop_at_the_limit():
    """A linear thinning 8 -> 0 mm over 1,000 h reaches a 4 mm limit at 500 h exactly: the curve
    ends there, at the limit, and draws nothing after it."""
    h = np.linspace(0.0, 1000.0, 7)
    hh, tt = _until_limit(h, 8.0 - 8.0 * h / 1000.0, 4.0)
    assert hh[-1] == pytest.approx(500.0) and tt[-1] == 4.0 and np.all(hh <= 500.0 + 1e-12)
    h0, t0 = _until_limit(h, np.full(7, 6.0), 4.0)  # never reaches it: the whole curve
    assert h0.size == 7 and t0[-1] == 6.0


def test_a_criterion_not_located_reads_not_before_the_hour_the_run_reached():
    """Issue 24: a run ends at its life; a criterion it did not see trip is a bound, not 'not reached'."""
    from cases.report.html import criteria_table

    crit = {"jam_patch_stress": {"trip_hours": 634.89, "not_before_hours": None, "final_margin": -0.034,
                                 "limit": "a", "scene": "jam"},
            "thickness": {"trip_hours": None, "not_before_hours": 663.098, "final_margin": 0.2, "limit": "b",
                          "scene": "operating"},
            "old_row": {"trip_hours": None, "final_margin": 0.5, "limit": "c"}}  # a summary from before issue 24
    rows = {r[0]: r[2] for r in criteria_table({"criteria": crit}).rows}
    assert rows == {"jam_patch_stress": "634.9 h", "thickness": "not before 663.1 h", "old_row": "not reached"}
