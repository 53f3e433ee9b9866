"""Calibration of ``cases.scenes.budget``: DOFs, peak memory and time of one structural solve against
the mesh keys (issue 26, item 4). Each size runs in a fresh process (its peak RSS is its own),
with the topology store off (a cold build, as a first run sees it).

    python bench/bench_budget.py jam 8 16 32      # jam.radial_elements values
    python bench/bench_budget.py turns 10 20 40   # mesh.radial_elements of fem.model = "turns"

Prints one JSON line per size: the estimate (``cases.scenes.budget``) next to the measurement.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def child(scene: str, n: int) -> dict:
    import numpy as np

    from cases.input import loader
    from cases.scenes.jam_model import JamModel, jam_estimate
    from cases.scenes.models import ModelChoice, load_cases, make_model, model_estimate

    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    if scene == "jam":
        case = loader.load_case(ROOT / "cases/lx200.toml", [f"jam.radial_elements={n}", "jam.enabled=true",
                                                             "resources.memory_budget_mb=1e6"])
        est = jam_estimate(case)
        t0 = time.perf_counter()
        model = JamModel(case)
    else:
        case = loader.load_case(ROOT / "cases/lx200.toml", [f"mesh.radial_elements={n}", "fem.model=turns",
                                                             "fem.turns=1", "resources.memory_budget_mb=1e6"])
        choice = ModelChoice.from_case(case)
        est = model_estimate(case, choice)
        t0 = time.perf_counter()
        model = make_model(case, load_cases(case), choice)
    r = np.linspace(case["flight.inner_radius_m"], case["flight.outer_radius_m"], 41)
    t = np.full_like(r, case["flight.thickness_m"])
    t1 = time.perf_counter()
    out = model.evaluate(r, t)
    t2 = time.perf_counter()
    dofs = getattr(out, "dofs", None)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"scene": scene, "n": n, "dofs_estimated": est.dofs, "dofs": dofs,
            "peak_mb": peak / 1e6, "start_mb": base / 1e6, "memory_mb_estimated": est.memory_bytes / 1e6,
            "build_s": t1 - t0, "solve_s": t2 - t1, "seconds_estimated": est.seconds}


def main(argv: list[str]) -> int:
    if argv and argv[0] == "--child":
        print(json.dumps(child(argv[1], int(argv[2]))))
        return 0
    scene, sizes = argv[0], [int(a) for a in argv[1:]]
    env = dict(os.environ, FLIGHTLIFE_CACHE_DIR="off")
    for n in sizes:
        res = subprocess.run([sys.executable, __file__, "--child", scene, str(n)], env=env, capture_output=True,
                             text=True)
        sys.stdout.write(res.stdout if res.returncode == 0 else json.dumps({"n": n, "error": res.stderr[-400:]}) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
