"""What a design check adds to a design's life: the cost of each quantity of ``[requirements]``.

Prints one JSON line per quantity (median of ``--rounds`` warm calls, in this process, BLAS on
one thread as in a sweep worker), for the rated LX-200 and its hardfaced variant::

    python bench/bench_design_check.py [--rounds 5]

Fields: ``what``, ``case``, ``median_s``, ``min_s``, ``rounds``, and ``life_s`` (the design's own
nominal life, the reference) so that ``median_s / life_s`` is the check's overhead in lives.
"""

from __future__ import annotations

import os

for _k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[_k] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _time(fn, rounds: int) -> tuple[float, float]:
    fn()  # warm: imports, caches
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()

    from cases.sweep import design_metrics as dm
    from cases.life import run_design
    from cases.uncertainty.quantile import life_at_quantile
    from cases.input.loader import load_case

    keys = ("wear.coefficient", "wear.hardness_pa")
    for name, overrides in (("lx200", {}), ("lx200 hardfaced", {"hardfacing.enabled": True})):
        case = load_case(ROOT / "cases" / "lx200.toml").with_overrides(overrides)
        row = run_design(case)
        life_s, _ = _time(lambda: run_design(case), args.rounds)
        jobs = {
            "flight_mass_kg": lambda: dm.flight_mass_kg(case),
            "mass_flow_t_per_h": lambda: dm.mass_flow_t_per_h(case),
            "power_kw (cases.scenes.drive)": lambda: dm.power_kw(case),
            "jam_margin (one open-turn solve)": lambda: dm.jam_margin(case),
            "life at P5 over K, H_v": lambda: life_at_quantile(case, row, 0.05, keys, 8),
        }
        for what, fn in jobs.items():
            med, lo = _time(fn, args.rounds)
            print(json.dumps({"what": what, "case": name, "median_s": round(med, 5), "min_s": round(lo, 5),
                              "rounds": args.rounds, "life_s": round(life_s, 5)}))


if __name__ == "__main__":
    main()
