"""The jam scene: patch convergence over three levels, its cost, and a life with the jam scene.

    python bench/bench_jam.py [--levels 3] [--life | --life-only [--rounds N]]

Prints JSON lines: one per level (DOFs, stress under the lump and at the weld, seconds) on
the new flight and on the flight worn to the thickness limit, the observed orders
p = log2((f1 - f2) / (f2 - f3)) of the three levels, and with ``--life`` (or only it, ``--life-only
[--rounds N]``) the default LX-200 life with the jam scene screened and as the full loop, and
without the jam scene, per kinematics, interleaved in one run (compute, solve counts, trips).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cases import load_case  # noqa: E402
from cases.jam import JamModel  # noqa: E402
from cases.selection import jam_ladder, scene_states  # noqa: E402

LX200 = Path(__file__).resolve().parents[1] / "cases" / "lx200.toml"


def convergence(levels: int) -> None:
    case = load_case(LX200)
    states = scene_states(case)
    base = jam_ladder()[0]
    rungs = [base]
    while len(rungs) < levels:
        rungs.append(rungs[-1].finer())
    vals = {name: [] for name, _, _ in states}
    for ch in rungs:
        m = JamModel(case, choice=ch)
        for name, r, t in states:
            t0 = time.perf_counter()
            s = m.evaluate(r, t)
            sec = time.perf_counter() - t0
            vals[name].append((s.patch_stress_pa, s.weld_stress_pa))
            print(json.dumps({"bench": "jam_level", "state": name, "model": ch.label, "dofs": s.dofs,
                              "patch_stress_pa": s.patch_stress_pa, "weld_stress_pa": s.weld_stress_pa,
                              "seconds": sec}), flush=True)
    if levels >= 3:
        for name, v in vals.items():
            out = {"bench": "jam_order", "state": name}
            for k, q in enumerate(("patch_stress_pa", "weld_stress_pa")):
                f1, f2, f3 = (x[k] for x in v[-3:])
                out[q.replace("_pa", "_order")] = math.log2(abs(f1 - f2) / abs(f2 - f3)) if f2 != f3 else None
                out[q.replace("_pa", "_finest_two")] = (f2 - f3) / f3
            print(json.dumps(out), flush=True)


def life(rounds: int = 1, kinematics: tuple[str, ...] = ("granular", "paper")) -> None:
    """The default life with the jam scene, screened (``life.screening``, cases.screening) against
    the full loop (every step solved), interleaved in one process, per kinematics; and without the
    jam scene. Each line: compute (s), solve counts per reason and per scene, life and trips."""
    from cases.life import predict_life

    runs = [(k, jam, scr) for k in kinematics for jam, scr in ((True, True), (True, False), (False, True))]
    for _ in range(rounds):
        for kin, jam, scr in runs:
            case = load_case(LX200, [f"jam.enabled={str(jam).lower()}", f"model.kinematics=\"{kin}\"",
                                     f"life.screening={str(scr).lower()}"])
            t0 = time.perf_counter()
            pred = predict_life(case)
            print(json.dumps({"bench": "jam_life", "kinematics": kin, "jam": jam, "screening": scr,
                              "seconds": time.perf_counter() - t0, "life_hours": pred.life_hours,
                              "governing": pred.governing_criterion, "evaluations": pred.evaluations,
                              "solves": pred.solves, "scene_solves": pred.scene_solves,
                              "trips": {n: c.trip_hours for n, c in pred.criteria.items()},
                              "seconds_split": pred.seconds}), flush=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=3)
    ap.add_argument("--life", action="store_true", help="the jam life, screened against the full loop")
    ap.add_argument("--life-only", action="store_true", help="only the life (no convergence levels)")
    ap.add_argument("--rounds", type=int, default=1)
    a = ap.parse_args()
    if not a.life_only:
        convergence(a.levels)
    if a.life or a.life_only:
        life(a.rounds)
