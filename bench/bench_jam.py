"""The jam scene: patch convergence over three levels, its cost, and a life with the jam scene.

    python bench/bench_jam.py [--levels 3] [--life | --life-only [--rounds N]]
    python bench/bench_jam.py --solve [--rounds 30]

Prints JSON lines: one per level (DOFs, stress under the lump and at the weld, seconds) on
the new flight and on the flight worn to the thickness limit, the observed orders
p = log2((f1 - f2) / (f2 - f3)) of the three levels, and with ``--life`` (or only it, ``--life-only
[--rounds N]``) the default LX-200 life with the jam scene screened and as the full loop, and
without the jam scene, per kinematics, interleaved in one run (compute, solve counts, trips).

``--solve``: the warm jam solve of the default case (the new flight thinned a little at every
round), with the element loops on one thread and on ``fem.threads.count()`` threads, interleaved
in one process; and the jam turn's topology built against read back from ``fem.store`` (a temporary
folder). One JSON line per round, then the medians and their ratios.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cases import load_case  # noqa: E402
from cases.scenes.jam_model import JamModel  # noqa: E402
from cases.scenes.jam import jam_ladder  # noqa: E402
from cases.scenes.selection import scene_states  # noqa: E402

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
    """The default life with the jam scene, screened (``life.screening``, cases.scenes.screening) against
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


def solve(rounds: int) -> None:
    import statistics
    import tempfile

    import numpy as np

    from cases.input import adapters
    from cases.commands import process
    from fem import analysis, store, threads

    process.keep_freed_memory()
    process.one_blas_thread()  # as the life command runs the jam scene
    case = load_case(LX200, ["jam.enabled=true"])
    model = JamModel(case)
    prof = adapters.new_flight_profile(case)
    r, t = np.asarray(prof.radius_m), np.asarray(prof.thickness_m)
    for k in range(3):
        model.evaluate(r, t * (1 - 0.01 * k))  # warm: topology, PARDISO's analysis, the allocator
    n = threads.count()
    fm = model.flight_mesh
    folder = tempfile.mkdtemp(prefix="flightlife-bench-store-")

    def topology_from(where: str) -> float:  # the jam turn's topology: built (store off) or read back
        os.environ[store.ENV] = where
        analysis.TOPOLOGIES.clear()
        t0 = time.perf_counter()
        analysis.topology(fm, "HexS2", "open")
        return time.perf_counter() - t0

    topology_from(folder)  # written once
    got = {"solve_1_thread_s": [], f"solve_{n}_threads_s": [], "topology_built_s": [], "topology_read_s": []}
    for i in range(rounds):
        row = {}
        for k in (1, n):
            threads.limit(k)
            t0 = time.perf_counter()
            model.evaluate(r, t * (0.97 - 0.001 * i))
            row[f"solve_{k}_thread{'s' if k > 1 else ''}_s"] = time.perf_counter() - t0
        threads.limit(None)
        row["topology_built_s"] = topology_from("off")
        row["topology_read_s"] = topology_from(folder)
        for key, v in row.items():
            got[key].append(v)
        print(json.dumps({"bench": "jam_solve", "round": i, **row}), flush=True)
    med = {k: statistics.median(v) for k, v in got.items()}
    print(json.dumps({"bench": "jam_solve_summary", "rounds": rounds, "threads": n, "dofs": model.evaluate(r, t).dofs,
                      **{f"median_{k}": v for k, v in med.items()},
                      "ratio_threads": med[f"solve_{n}_threads_s"] / med["solve_1_thread_s"],
                      "ratio_topology_read_over_built": med["topology_read_s"] / med["topology_built_s"]}), flush=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=3)
    ap.add_argument("--life", action="store_true", help="the jam life, screened against the full loop")
    ap.add_argument("--life-only", action="store_true", help="only the life (no convergence levels)")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--solve", action="store_true", help="the warm jam solve on 1 and n threads, the topology store")
    a = ap.parse_args()
    if a.solve:
        solve(max(a.rounds, 1))
        sys.exit(0)
    if not a.life_only:
        convergence(a.levels)
    if a.life or a.life_only:
        life(a.rounds)
