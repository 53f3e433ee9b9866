"""The model ladder study: Richardson and the Pareto front on model problems, and the
``flightlife study --quick`` run end to end (CSV, chart, the automatic choice on the front)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from cases.cli import main
from cases.report.study import COLUMNS, pareto_front, richardson

CASES = Path(__file__).resolve().parents[1] / "cases"


@pytest.mark.parametrize("p", [1.0, 1.5, 2.0, 3.0])
def test_richardson_recovers_limit_and_order(p):
    f, c = 4.2, -0.7
    seq = [f + c * h**p for h in (0.4, 0.2, 0.1)]
    ext, order, used = richardson(seq)
    assert used and order == pytest.approx(p, rel=1e-10) and ext == pytest.approx(f, rel=1e-12)


def test_richardson_declines_a_non_monotone_sequence():
    ext, order, used = richardson([1.0, 1.2, 1.1])
    assert not used and ext == 1.1 and math.isnan(order)


def test_pareto_front_of_a_known_set():
    cost = [1, 2, 3, 4, 5, 2.5]
    err = [0.5, 0.3, 0.35, 0.1, 0.1, 0.2]
    # 3 is beaten by 2 (cheaper and better) and by 6; 5 is beaten by 4 (same error, cheaper)
    assert pareto_front(cost, err) == [0, 1, 5, 3]
    assert pareto_front([1, 1], [0.2, 0.2]) == [0, 1]  # ties are kept
    assert pareto_front([1, np.nan], [0.1, 0.0]) == [0]


@pytest.mark.slow
def test_quick_study_end_to_end(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["study", str(CASES / "lx200.toml"), "--out", str(out), "--quick"]) == 0
    log = capsys.readouterr().err
    assert "{" not in log and "reference: weld" in log  # text, not a Python dict (issue 15)
    rows = list(csv.DictReader(open(out / "study.csv", encoding="utf-8")))
    assert tuple(rows[0]) == COLUMNS
    assert (out / "study.png").stat().st_size > 20_000
    info = json.loads((out / "study.json").read_text())
    by = {(r["model"], r["element"], r["mesh"]): r for r in rows}
    f = lambda r, k: float(r[k])  # noqa: E731
    # every point has its error and time
    assert all(math.isfinite(f(r, "error")) and f(r, "wall_s") >= 0.0 for r in rows)
    # every model and element of the issue is there
    assert {r["model"] for r in rows} >= {"plate", "sector", "turn", "turns:1", "turns:2"}
    assert {r["element"] for r in rows} >= {"TetP1", "TetP2", "HexS2", "Hex2"}
    # the reference is a justified Richardson extrapolation (observed orders near 2)
    ref = info["reference"]
    assert 1.2 < ref["order_weld"] < 2.8 and 1.2 < ref["order_tip"] < 2.8
    assert abs(ref["spread"]["TetP2"]["tip"]) < 1e-3 and abs(ref["spread"]["Hex2"]["tip"]) < 1e-3
    # the automatic choice meets the target (whether it lies on the front depends on wall times:
    # measured in bench/bench_study.py, never asserted in a test)
    chosen = [r for r in rows if r["chosen"] == "True"]
    assert len(chosen) == 1 and f(chosen[0], "error") <= info["target"]
    assert sum(r["on_front"] == "True" for r in rows) >= 3
    # models the tool refuses (TetP1) or that are outside their validity (the plate on this helicoid)
    # are measured and marked, never on the front (issue 15)
    for r in rows:
        if r["element"] == "TetP1" or r["model"] == "plate":
            assert r["on_front"] == "False" and "not a choice" in r["note"], r
    # consistency: the translation-periodic turn equals the helical sector of the same cross-section
    turn, sec = by[("turn", "HexS2", "5x1")], by[("sector", "HexS2", "5x1")]
    assert abs(f(turn, "weld_stress_pa") / f(sec, "weld_stress_pa") - 1) < 2e-3
    assert abs(f(turn, "tip_deflection_m") / f(sec, "tip_deflection_m") - 1) < 2e-3
    # TetP1 locks on every mesh; quadratic elements converge
    assert all(f(r, "tip_error") > 0.2 for r in rows if r["element"] == "TetP1")
    assert f(by[("sector", "HexS2", "40x8")], "error") < 1e-3
    # the governing criterion is geometric: every FE model predicts the same life
    lives = [f(r, "life_error") for r in rows if r["life_h"] not in ("", "nan")]
    assert lives and max(lives) < 1e-4
    # the tip-governed variant: the finest model trips close to the reference time
    assert f(by[("sector", "HexS2", "40x8")], "life_tip_error") < 0.02
