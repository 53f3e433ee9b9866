"""Speed and accuracy of the default model, side by side in one run (JSON lines on stdout).

On the LX-200 flight worn to its governing failure (1,529 h): every sector rung of the
selection's elements (HexS2, Hex2, TetP2; 5x1 .. 40x8) is timed (median of --repeats
evaluations, topology cached) and compared with the Richardson reference of the HexS2
family (80x16 finest); then the case's fem.* model and the automatic choice at
accuracy.target = 0.01 run the whole life loop, alternately, --repeats times each.

    python bench/bench_study.py [--repeats 7] [--case cases/lx200.toml]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

from cases import load_case
from cases.life import predict_life
from cases.scenes.models import ModelChoice, load_cases, make_model
from cases.scenes.ladder import LEVELS, Rung, rung_of
from cases.scenes.selection import select
from cases.report.pareto import pareto_front
from cases.report.study import richardson


def emit(**kw):
    print(json.dumps(kw), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="cases/lx200.toml")
    ap.add_argument("--repeats", type=int, default=7)
    a = ap.parse_args()
    case = load_case(a.case)
    base = predict_life(case)
    fail = base.history[base.failure_index()]
    r, t = base.radius_m, fail.thickness_m
    lcs = load_cases(case)
    t0 = time.perf_counter()
    est = select(case, 0.01)
    sel_s = time.perf_counter() - t0
    auto, default = rung_of(est.choice), rung_of(ModelChoice.from_case(case))
    rows = []
    for el in ("HexS2", "Hex2", "TetP2"):
        for nr, nl in LEVELS if el == "HexS2" else LEVELS[:4]:
            rung = Rung("sector", el, nr, nl)
            m = make_model(case, lcs, rung.choice(case))
            s = m.evaluate(r, t, keep_fields=True)
            times = []
            for _ in range(a.repeats):
                t1 = time.perf_counter()
                m.evaluate(r, t)
                times.append(time.perf_counter() - t1)
            rows.append((rung, int(s.fields[1].dofs), statistics.median(times), s.weld_stress_pa, s.tip_deflection_m))
    fam = [x for x in rows if x[0].element == "HexS2"]
    w_ref, p_w, _ = richardson([x[3] for x in fam])
    t_ref, p_t, _ = richardson([x[4] for x in fam])
    errs = [max(abs(x[3] / w_ref - 1), abs(x[4] / t_ref - 1)) for x in rows]
    front = pareto_front([x[2] for x in rows], errs)
    emit(kind="reference", weld_stress_pa=w_ref, tip_deflection_m=t_ref, order_weld=p_w, order_tip=p_t,
         state_hours=fail.hours, machine=platform.machine(), python=platform.python_version())
    for i, (rung, dofs, wall, w, tip) in enumerate(rows):
        emit(kind="rung", rung=rung.label, dofs=dofs, wall_s=wall, weld_error=abs(w / w_ref - 1),
             tip_error=abs(tip / t_ref - 1), on_front=i in front, default=rung == default, automatic=rung == auto)
    # the life loop, default against automatic, alternately in the same run
    life = {default.label: [], auto.label: []}
    res = {}
    for _ in range(max(3, a.repeats // 2)):
        for rung in (default, auto):
            t1 = time.perf_counter()
            pred = predict_life(case, choice=rung.choice(case))
            life[rung.label].append(time.perf_counter() - t1)
            res[rung.label] = (pred.life_hours, pred.evaluations)
    for rung in (default, auto):
        i = next(j for j, x in enumerate(rows) if x[0] == rung)
        emit(kind="life", rung=rung.label, role="default (fem.*)" if rung == default else "automatic (0.01)",
             life_wall_s=statistics.median(life[rung.label]), life_hours=res[rung.label][0],
             evaluations=res[rung.label][1], eval_wall_s=rows[i][2], error=errs[i], on_front=i in front,
             estimated_error=est.relative_error if rung == auto else None)
    emit(kind="selection", seconds=sel_s, chosen=est.choice.label, estimated_error=est.relative_error)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
