"""Issue 24 item 2: a 1,000-design sweep from an empty topology store, against the import floor.

Runs ``flightlife sweep SWEEP --out DIR --no-plots -q`` (the default executor: local processes on
all cores) in a fresh process with ``FLIGHTLIFE_CACHE_DIR`` a new, empty folder, and the bare
imports ``python -c "import numpy, scipy.sparse, skfem"`` (the floor, fastest of three) before and
after it. Prints one JSON line per round and one summary line::

    python bench/bench_sweep_grid.py                                  # bench/sweep_grid_1000.toml
    python bench/bench_sweep_grid.py --set jam.enabled=true --rounds 2
    python bench/bench_sweep_grid.py --sweep bench/sweep_design_check_1000.toml

Fields: ``wall_s`` (the sweep's whole process), ``floor_s`` (the smaller of the floors before and
after), ``ratio`` (= wall_s / floor_s; issue 24's target: <= 100), ``designs``, ``ok``, ``errors``,
the load average before and after, and ``lives_digest`` (a hash of every design's life hours and
governing criterion to 1e-9 relative: equal digests, equal results).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FLOOR = [sys.executable, "-c", "import numpy, scipy.sparse, skfem"]


def floor_s(runs: int = 3) -> float:
    """The fastest of ``runs`` bare-import processes."""
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(FLOOR, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def lives_digest(store: Path) -> tuple[str, int, int]:
    """A hash of (design, life to 1e-9 relative, criterion) over the store; its ok and error counts."""
    con = sqlite3.connect(store)
    try:
        cols = {r[1] for r in con.execute("PRAGMA table_info(designs)")}
        crit = "governing_criterion" if "governing_criterion" in cols else "NULL"
        rows = con.execute(f"SELECT design_id, status, life_hours, {crit} FROM designs ORDER BY design_id").fetchall()
    finally:
        con.close()
    h = hashlib.sha256()
    for did, status, life, gov in rows:
        life_txt = "none" if life is None else f"{float(life):.9e}"
        h.update(f"{did}|{status}|{life_txt}|{gov}\n".encode())
    return h.hexdigest()[:16], sum(r[1] == "ok" for r in rows), sum(r[1] == "error" for r in rows)


def one_round(args, tmp: Path, rnd: int) -> dict:
    before = floor_s()
    load0 = os.getloadavg()[0]
    cache = tmp / f"cache{rnd}"
    out = tmp / f"out{rnd}"
    cmd = [sys.executable, "-m", "cases.cli", "sweep", args.sweep, "--out", str(out), "--no-plots", "-q"]
    for s in args.set:
        cmd += ["--set", s]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    env = dict(os.environ, FLIGHTLIFE_CACHE_DIR=str(cache))  # empty: every topology is built
    t0 = time.perf_counter()
    res = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if res.returncode not in (0, 3):
        sys.stderr.write(res.stderr)
        raise SystemExit(f"sweep failed with exit status {res.returncode}")
    load1 = os.getloadavg()[0]
    after = floor_s()
    digest, n_ok, n_err = lives_digest(out / "results.sqlite")
    floor = min(before, after)
    return {"bench": "sweep_grid", "round": rnd, "sweep": Path(args.sweep).name, "set": args.set,
            "designs": n_ok + n_err, "ok": n_ok, "errors": n_err, "wall_s": round(wall, 2),
            "floor_s": round(floor, 3), "floor_before_s": round(before, 3), "floor_after_s": round(after, 3),
            "ratio": round(wall / floor, 1), "loadavg_1min_before": round(load0, 2),
            "loadavg_1min_after": round(load1, 2), "lives_digest": digest, "machine": platform.node(),
            "cores": os.cpu_count()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", default=str(ROOT / "bench" / "sweep_grid_1000.toml"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--rounds", type=int, default=1)
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for rnd in range(args.rounds):
            row = one_round(args, Path(tmp), rnd)
            rows.append(row)
            print(json.dumps(row), flush=True)
    print(json.dumps({"bench": "sweep_grid_summary", "rounds": args.rounds, "set": args.set,
                      "median_wall_s": round(statistics.median(r["wall_s"] for r in rows), 2),
                      "median_ratio": round(statistics.median(r["ratio"] for r in rows), 1),
                      "digests": sorted({r["lives_digest"] for r in rows})}))


if __name__ == "__main__":
    main()
