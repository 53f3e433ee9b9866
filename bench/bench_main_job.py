"""The main job as a newcomer runs it, as a whole process: ``flightlife life CASE`` with every output.

Runs, interleaved round by round (job, floor, job, floor, ...), each in a fresh process:

- ``job``: ``python -m cases.cli life CASE --out <new folder> -q`` (summary.json, history.csv, the
  ParaView files, the plots, report.html), its wall time, and from its summary.json the solves
  (``scene_solves``, ``structural_solves``), the life's compute and the outputs' seconds;
- ``floor``: ``python -c "import numpy, scipy.sparse, skfem"``.

One JSON line per run, then a summary line with the medians and the job's multiple of the floor
(issue 24 item 4: at most 5x on a quiet 2-core machine). ``--bytecode`` runs every process with
Python's bytecode cache (``__pycache__``, written by a warm-up run), as an installed tool runs (this
sandbox sets PYTHONDONTWRITEBYTECODE=1, so without it every start compiles the project's sources).
``--set KEY=VALUE`` (repeatable) overrides a case key (e.g. ``--set jam.enabled=false``). ``--readme``
prints, last, the README's sentence on the main job from the summary (scripts/regenerate-docs.sh).

    python bench/bench_main_job.py [--rounds 5] [--case cases/lx200.toml] [--bytecode] [--set KEY=VALUE ...]
                                   [--readme]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLOOR = ["-c", "import numpy, scipy.sparse, skfem"]


def _run(args: list[str], bytecode: bool) -> float:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0


def job_row(args: argparse.Namespace, folder: Path, rnd: int) -> dict:
    """One run of the main job into ``folder`` (new), its wall time and what its summary.json says."""
    out = folder / f"job{rnd}"
    cli = [
        "-m",
        "cases.cli",
        "life",
        args.case,
        "--out",
        str(out),
        "-q",
        *(a for kv in args.set for a in ("--set", kv)),
    ]
    wall = _run(cli, args.bytecode)
    summary = json.loads((out / "summary.json").read_text())
    sec = summary["seconds"]
    return {
        "what": "job",
        "round": rnd,
        "wall_s": wall,
        "life_total_s": sec.get("total"),
        "outputs_s": sec.get("outputs"),
        "scene_solves": summary["scene_solves"],
        "structural_evaluations": summary["structural_evaluations"],
        "structural_solves": summary["structural_solves"],
        "life_hours": summary["life_hours"],
        "governing": summary["governing_criterion"],
        "files": sorted(p.name for p in out.iterdir()),
    }


def readme_sentence(s: dict) -> str:
    """The README's sentence on the main job, from a summary line."""
    solves = ", ".join(f"the {sc} scene {n} times" for sc, n in s["scene_solves"].items())
    return (
        f"The main job, `flightlife life {s['case']}` with every output, takes {s['job_over_floor']:.1f}x the "
        f'time of `python -c "import numpy, scipy.sparse, skfem"` as a whole process (median of {s["rounds"]} '
        f"runs on {os.cpu_count()} cores at load {s['load_1min']:.1f}; its life {s['life_total_s']:.2f} s, its outputs "
        f"{s['outputs_s']:.2f} s) "
        f"and solves the structure {s['structural_evaluations']} times ({solves}): only where a structural "
        "margin could trip, with its outputs as without."
    )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--case", default="cases/lx200.toml")
    ap.add_argument("--bytecode", action="store_true", help="with Python's bytecode cache (warmed first)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a case override (repeatable)")
    ap.add_argument("--readme", action="store_true", help="print the README's sentence last")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="main-job-") as tmp:
        job_row(args, Path(tmp), -1)  # warm-up (the topology store, the bytecode cache with --bytecode)
        for rnd in range(args.rounds):
            for row in (
                job_row(args, Path(tmp), rnd),
                {"what": "floor", "round": rnd, "wall_s": _run(FLOOR, args.bytecode)},
            ):
                row["load_1min"] = round(os.getloadavg()[0], 2)
                rows.append(row)
                print(json.dumps(row), flush=True)
    jobs = [r for r in rows if r["what"] == "job"]
    floor = statistics.median(r["wall_s"] for r in rows if r["what"] == "floor")
    summary = {
        "what": "summary",
        "rounds": args.rounds,
        "case": args.case,
        "set": args.set,
        "bytecode": args.bytecode,
        "floor_s": floor,
        "job_s": statistics.median(r["wall_s"] for r in jobs),
        "load_1min": statistics.median(r["load_1min"] for r in rows),
        "life_total_s": statistics.median(r["life_total_s"] for r in jobs),
        "outputs_s": statistics.median(r["outputs_s"] for r in jobs),
        "job_over_floor": statistics.median(
            j["wall_s"] / f["wall_s"] for j, f in zip(jobs, [r for r in rows if r["what"] == "floor"])
        ),
        "scene_solves": jobs[-1]["scene_solves"],
        "structural_evaluations": jobs[-1]["structural_evaluations"],
        "structural_solves": jobs[-1]["structural_solves"],
    }
    print(json.dumps(summary))
    if args.readme:
        print(readme_sentence(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
