"""Cost of a life distribution: N samples of the default case on the sweep executors.

Prints one JSON line per measured run::

    python bench/bench_uncertainty.py                      # 1,000 samples of cases/lx200.toml, 2 processes
    python bench/bench_uncertainty.py --verify             # ... and every sample's full life, compared
    python bench/bench_uncertainty.py --samples 100 --seed 1 --verify   # the jam-on default: bands against full lives
    python bench/bench_uncertainty.py --set jam.enabled=true --lives every
    python bench/bench_uncertainty.py --samples 64 --workers 1
    python bench/bench_uncertainty.py --k-only             # only K uncertain: one life for every sample

Fields: ``samples`` (the distribution, A), ``samples_total`` (with the Saltelli design
and the nominal case), ``groups`` and ``lives_run`` (the full lives that actually ran: the
surrogate's anchors and the nominal case, ``cases.uncertainty.lives``, or one per group of
samples sharing their geometry keys with ``--lives every``), ``wall_s`` (the whole
``life_distribution`` call: planning, lives, every sample's wear, the fit, statistics, Sobol'
bootstrap), ``lives_s``, ``s_per_life`` (lives_s x workers / lives_run), ``import_floor_s``
(the bare imports, fastest of three fresh processes, in the same run), ``floor_ratio`` and
``target_met`` (wall_s <= 100 x the floor, issue 24 item 3), ``surrogate_error_estimate_rel``
(the fit's error the output states), ``band_lives`` / ``band_rounds`` / ``bound_log`` / ``bound_rel_max`` /
``band_max_rel_error`` (the full lives about each quantile, ``cases.uncertainty.bands``). With
``--verify``: every sample of A's full life (``run_samples``, no fit) and the relative error of the
distribution's P(plan.risk) / P5 / P50 / P95 and of its worst life against it.
The BLAS pools are pinned to one thread in every process.
"""

from __future__ import annotations

import os

for _k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[_k] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

K_ONLY = '[uncertainty]\n"wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }\n'


def import_floor() -> float:
    """The bare imports' wall time, fastest of three fresh processes (the floor every ratio is to)."""
    import subprocess

    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numpy, scipy.sparse, skfem"], check=True)
        best = min(best, time.perf_counter() - t)
    return best


def verify(case, dist, a, out_dir: Path) -> dict:
    """The full life of every sample of A (lives='every', no Saltelli design): the quantiles' relative error."""
    import numpy as np

    from cases.sweep import Backend
    from cases.uncertainty.run import run_samples

    t0 = time.perf_counter()
    out = run_samples(case, dist.design.keys, dist.design.a, out_dir, backend=Backend(a.executor, workers=a.workers),
                      runner=a.runner)
    full = np.array([r["life_hours"] for r in out["rows"]], dtype=float)
    got = dist.lives()
    err = {f"P{round(100 * p)}_rel_error": abs(float(np.quantile(got, p, method="inverted_cdf"))
                                               / float(np.quantile(full, p, method="inverted_cdf")) - 1.0)
           for p in (case["plan.risk"], 0.05, 0.5, 0.95)}
    return {"verify_lives_run": out["run"], "verify_wall_s": round(time.perf_counter() - t0, 2),
            "verify_max_life_rel_error": float(np.max(np.abs(got / full - 1.0))), **err}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "lx200.toml"))
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--executor", default="processes", choices=("processes", "dask", "serial"))
    ap.add_argument("--runner", default="cases.life:run_design")
    ap.add_argument("--k-only", action="store_true", help="only wear.coefficient uncertain")
    ap.add_argument("--lives", default="auto", choices=("auto", "every", "fitted", "fit-only"),
                    help="cases.uncertainty.lives: every group's full life, or full lives at anchors and a fit")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="case overrides (jam.enabled=true)")
    ap.add_argument("--verify", action="store_true",
                    help="also run the full life of every sample of A (lives='every') and compare the quantiles")
    a = ap.parse_args()

    from cases.input.loader import load_case
    from cases.sweep import Backend
    from cases.uncertainty.analysis import life_distribution

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(a.case)
        if a.k_only:
            path = Path(tmp) / "k_only.toml"
            path.write_text(f'base = "{Path(a.case).resolve().as_posix()}"\n{K_ONLY}', encoding="utf-8")
        case = load_case(path, a.set)
        floor = import_floor()
        t0 = time.perf_counter()
        dist = life_distribution(case, a.samples, seed=a.seed, out_dir=Path(tmp) / "run", runner=a.runner,
                                 backend=Backend(a.executor, workers=a.workers), lives=a.lives)
        wall = time.perf_counter() - t0
        check = verify(case, dist, a, Path(tmp) / "every") if a.verify else {}
    c = dist.cost
    q = dist.statistics["quantiles"]
    band = (dist.surrogate or {}).get("exact_quantiles") or {}
    print(json.dumps({
        "bench": "uncertainty", "case": Path(a.case).name, "k_only": a.k_only, "runner": a.runner,
        "executor": a.executor, "workers": a.workers, "samples": a.samples, "seed": a.seed,
        "samples_total": c["samples_total"], "groups": c["groups"], "lives_run": c["lives_run"],
        "wall_s": round(wall, 2), "lives_s": round(c["seconds"], 2),
        "s_per_life": round(c["seconds"] * a.workers / max(c["lives_run"], 1), 4),
        "P5_h": q["P5"]["hours"], "P50_h": q["P50"]["hours"], "P95_h": q["P95"]["hours"],
        "import_floor_s": round(floor, 3), "floor_ratio": round(wall / floor, 1),
        "target_met": wall <= 100.0 * floor, "overrides": a.set,
        "surrogate_error_estimate_rel": (dist.surrogate or {}).get("life_error_estimate_rel"),
        "band_lives": band.get("band_lives"), "band_rounds": band.get("rounds"), "bound_rel_max": band.get("bound_rel_max"), "bound_log": band.get("bound_log"),
        "bound_widened_to_log": band.get("bound_widened_to_log"), "band_max_rel_error": band.get("band_max_rel_error"),
        **check,
        "python": platform.python_version(), "machine": platform.machine(),
        "load_avg_1min": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
