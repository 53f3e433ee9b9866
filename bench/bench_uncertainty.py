"""Cost of a life distribution: N samples of the default case on the sweep executors.

Prints one JSON line per measured run::

    python bench/bench_uncertainty.py                      # 1,000 samples of cases/lx200.toml, 2 processes
    python bench/bench_uncertainty.py --samples 64 --workers 1
    python bench/bench_uncertainty.py --k-only             # only K uncertain: one life for every sample

Fields: ``samples`` (the distribution, A), ``samples_total`` (with the Saltelli design
and the nominal case), ``groups`` and ``lives_run`` (the lives that actually ran: samples
sharing their geometry keys share one life, ``cases.uncertainty.scaling``), ``wall_s``
(the whole ``life_distribution`` call: planning, lives, statistics, Sobol' bootstrap),
``lives_s`` (first submission to last row), ``s_per_life`` (lives_s x workers / lives_run)
and ``target_met`` (wall_s <= 60). The BLAS pools are pinned to one thread in every process.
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "lx200.toml"))
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--executor", default="processes", choices=("processes", "dask", "serial"))
    ap.add_argument("--runner", default="cases.life:run_design")
    ap.add_argument("--k-only", action="store_true", help="only wear.coefficient uncertain")
    a = ap.parse_args()

    from cases.input.loader import load_case
    from cases.sweep import Backend
    from cases.uncertainty.analysis import life_distribution

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(a.case)
        if a.k_only:
            path = Path(tmp) / "k_only.toml"
            path.write_text(f'base = "{Path(a.case).resolve().as_posix()}"\n{K_ONLY}', encoding="utf-8")
        case = load_case(path)
        t0 = time.perf_counter()
        dist = life_distribution(case, a.samples, out_dir=Path(tmp) / "run", runner=a.runner,
                                 backend=Backend(a.executor, workers=a.workers))
        wall = time.perf_counter() - t0
    c = dist.cost
    q = dist.statistics["quantiles"]
    print(json.dumps({
        "bench": "uncertainty", "case": Path(a.case).name, "k_only": a.k_only, "runner": a.runner,
        "executor": a.executor, "workers": a.workers, "samples": a.samples,
        "samples_total": c["samples_total"], "groups": c["groups"], "lives_run": c["lives_run"],
        "wall_s": round(wall, 2), "lives_s": round(c["seconds"], 2),
        "s_per_life": round(c["seconds"] * a.workers / max(c["lives_run"], 1), 4),
        "P5_h": q["P5"]["hours"], "P50_h": q["P50"]["hours"], "P95_h": q["P95"]["hours"],
        "target_met": wall <= 60.0, "python": platform.python_version(), "machine": platform.machine(),
        "load_avg_1min": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
