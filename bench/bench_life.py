"""Life prediction cost on the bundled cases: prediction only, and with every output.

Prints one JSON line per run: case, phase seconds (wear, mesh, fem, outputs), the number
of structural evaluations, the life and its governing criterion.

    python bench/bench_life.py [--repeat 5] [--outputs]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--outputs", action="store_true", help="also write every output (cases/commands/life.py)")
    ap.add_argument("--case", action="append", default=None)
    args = ap.parse_args()
    t_import = time.perf_counter()
    from cases import load_case
    from cases.report.life import write_outputs
    from cases.life import predict_life
    t_import = time.perf_counter() - t_import
    print(json.dumps({"what": "import", "seconds": t_import}))
    for name in args.case or ["lx200.toml", "lx200_hardfaced.toml", "lx200_duty.toml"]:
        case = load_case(ROOT / "cases" / name)
        for i in range(args.repeat):
            t0 = time.perf_counter()
            pred = predict_life(case, keep_fields=args.outputs)
            t1 = time.perf_counter()
            row = {"what": "life", "case": name, "run": i, "predict_s": t1 - t0,
                   "evaluations": pred.evaluations, "life_hours": pred.life_hours,
                   "governing": pred.governing_criterion, **{f"{k}_s": v for k, v in pred.seconds.items()}}
            if args.outputs:
                with tempfile.TemporaryDirectory() as d:
                    row["outputs_s"] = write_outputs(pred, Path(d) / "out", {})
                row["total_s"] = time.perf_counter() - t0
            print(json.dumps(row))
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
