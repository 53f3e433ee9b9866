"""Whole process and life compute, side by side: this tree against another checkout, and the floor.

Runs, interleaved round by round (A B A B ...), each in a fresh process:

- ``process``: ``python -m cases.cli life CASE --no-output -q`` (wall time of the whole command);
- ``compute``: ``predict_life`` alone in a process that has imported everything (its own
  ``seconds.total``), with its structural evaluations and why they ran;
- ``floor``: ``python -c "import numpy, scipy.sparse, skfem"`` (the issue's goal: the command
  within 2x of it).

``--other DIR`` is a checkout of the code to compare with (e.g. ``git worktree add --detach
/tmp/base 5597b01``); without it only this tree is measured. ``--bytecode`` runs every
process with Python's bytecode cache (``__pycache__``, written by a warm-up run), as an
installed tool runs; without it the environment decides (this sandbox sets
PYTHONDONTWRITEBYTECODE=1, so every start compiles the project's sources). One JSON line per
run, then medians and ratios.

``--set KEY=VALUE`` (repeatable) overrides a case key in both (e.g. ``--set jam.enabled=true``).
``--threads one`` (the default) runs every process with one OpenMP / MKL / OpenBLAS thread, as the
default life's figures were taken; ``--threads cli`` leaves the environment as it is and gives the
``compute`` process the CLI's own process policy (``cases.commands.process``: the allocator, and OpenBLAS on one
thread where the jam scene runs, MKL on its default threads), as a ``flightlife life`` command runs.

    python bench/bench_process.py [--rounds 5] [--other /tmp/base] [--case cases/lx200.toml] [--bytecode]
                                  [--set KEY=VALUE ...] [--threads one|cli]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV1 = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}

COMPUTE = r"""
import json, sys
from cases import load_case
from cases.life import predict_life
case = load_case(sys.argv[2], sys.argv[3:])
if sys.argv[1] == "cli":                       # the CLI's own process policy (cases.cli, the life command)
    from cases import process
    process.keep_freed_memory()
    if case["jam.enabled"]:
        process.one_blas_thread()
pred = predict_life(case)                      # the first prediction of the process
print(json.dumps({"seconds": pred.seconds["total"], "evaluations": pred.evaluations,
                  "solves": getattr(pred, "solves", {}), "scene_solves": getattr(pred, "scene_solves", {}),
                  "life_hours": pred.life_hours,
                  "governing": pred.governing_criterion,
                  "trips": {n: c.trip_hours for n, c in pred.criteria.items()}}))
"""


BYTECODE = {"on": False}
THREADS = {"mode": "one"}


def _run(tree: Path, args: list[str]) -> tuple[float, str]:
    env = dict(os.environ, **(ENV1 if THREADS["mode"] == "one" else {}), PYTHONPATH=str(tree))
    if BYTECODE["on"]:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *args], cwd=tree, env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, out.stdout


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--other", default=None, help="another checkout to compare with")
    ap.add_argument("--case", default="cases/lx200.toml")
    ap.add_argument("--bytecode", action="store_true", help="with Python's bytecode cache (warmed first)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a case override (repeatable)")
    ap.add_argument("--threads", choices=("one", "cli"), default="one",
                    help="one thread per BLAS (default) or the CLI's own policy")
    args = ap.parse_args()
    BYTECODE["on"], THREADS["mode"] = args.bytecode, args.threads
    cli = ["-m", "cases.cli", "life", args.case, "--no-output", "-q", *(a for kv in args.set for a in ("--set", kv))]
    trees = {"this": ROOT}
    if args.other:
        trees["other"] = Path(args.other).resolve()
    if args.bytecode:  # one unmeasured run per tree writes its __pycache__
        for tree in trees.values():
            _run(tree, cli)
    rows = []
    for rnd in range(args.rounds):
        for name, tree in trees.items():
            wall, _ = _run(tree, cli)
            rows.append({"what": "process", "tree": name, "round": rnd, "wall_s": wall})
            _, out = _run(tree, ["-c", COMPUTE, args.threads, args.case, *args.set])
            rows.append({"what": "compute", "tree": name, "round": rnd, **json.loads(out.strip().splitlines()[-1])})
        wall, _ = _run(ROOT, ["-c", "import numpy, scipy.sparse, skfem"])
        rows.append({"what": "floor", "tree": "-", "round": rnd, "wall_s": wall})
        for r in rows[-(2 * len(trees) + 1):]:
            r["load_1min"] = round(os.getloadavg()[0], 2)
            print(json.dumps(r), flush=True)

    def med(what, tree, key):
        return statistics.median(r[key] for r in rows if r["what"] == what and r["tree"] == tree)

    summary = {"what": "summary", "rounds": args.rounds, "case": args.case, "set": args.set,
               "threads": args.threads, "bytecode": args.bytecode,
               "floor_s": med("floor", "-", "wall_s")}
    for name in trees:
        summary[f"process_{name}_s"] = med("process", name, "wall_s")
        summary[f"compute_{name}_s"] = med("compute", name, "seconds")
        summary[f"process_{name}_over_floor"] = summary[f"process_{name}_s"] / summary["floor_s"]
        summary[f"compute_{name}_over_floor"] = summary[f"compute_{name}_s"] / summary["floor_s"]
    if "other" in trees:
        summary["process_ratio_this_over_other"] = statistics.median(
            a["wall_s"] / b["wall_s"] for a, b in zip(
                [r for r in rows if r["what"] == "process" and r["tree"] == "this"],
                [r for r in rows if r["what"] == "process" and r["tree"] == "other"]))
        summary["compute_ratio_this_over_other"] = statistics.median(
            a["seconds"] / b["seconds"] for a, b in zip(
                [r for r in rows if r["what"] == "compute" and r["tree"] == "this"],
                [r for r in rows if r["what"] == "compute" and r["tree"] == "other"]))
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
