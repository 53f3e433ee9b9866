"""Sweep throughput: designs per second serially, with local processes and with Dask.

Prints one JSON line per backend, then one summary line::

    python bench/bench_sweep.py                       # real runner, 16 designs of the design check
    python bench/bench_sweep.py --designs 96          # the whole design check
    python bench/bench_sweep.py --runner trivial --designs 400   # per-design overhead only

Fields: ``startup_s`` (cluster or pool start, before the first design is
submitted), ``run_s`` (first submission to last row written), ``designs_per_s``
(= designs / run_s), ``total_s`` (= startup + run), ``speedup`` (serial
run_s / this run_s), ``busy`` (sum of the runner's own wall time over the
workers' capacity: 1 means the workers never waited), and for the real runner
the share of runner time in each ``seconds.<phase>``. Every backend runs the
same designs in a fresh folder; the BLAS pools are pinned to one thread in
every process (this one too), so serial and parallel compare like with like.
"""

from __future__ import annotations

import os

for _k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[_k] = "1"

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))


def trivial(case) -> dict:
    """A runner that does (almost) nothing: isolates the machinery's per-design cost."""
    return {"life_hours": 1e6 * case["flight.thickness_m"] / case["flight.pitch_m"],
            "governing_criterion": "thickness"}


def subset(sweep, n: int):
    """``n`` designs spread evenly over the sweep (all of them if n >= its size)."""
    ds = sweep.designs
    if n >= len(ds):
        return sweep
    step = len(ds) / n
    return dataclasses.replace(sweep, designs=tuple(ds[int(i * step)] for i in range(n)))


def measure(sweep, kind: str, workers: int, runner: str, tmp: Path) -> dict:
    from cases.sweep import Backend, read_results, run_sweep
    from cases.sweep.backends import connect_client

    backend = Backend(kind, workers=workers)
    t0 = time.perf_counter()
    client = cluster = None
    if kind == "dask":  # started here so that its start-up is timed apart from the run
        client, cluster = connect_client(backend)
    startup = time.perf_counter() - t0
    try:
        res = run_sweep(sweep, tmp / f"{kind}{workers}", backend=backend, runner=runner,
                        progress=False, client=client)
    finally:
        if client is not None:
            client.close()
            cluster.close()
    df = read_results(res.store_path)
    n_proc = 1 if kind == "serial" else workers
    out = {"bench": "sweep", "backend": kind, "workers": n_proc,
           "designs": res.n_run, "ok": res.n_ok, "errors": res.n_error,
           "startup_s": round(startup, 3), "run_s": round(res.wall_s, 3),
           "total_s": round(startup + res.wall_s, 3), "designs_per_s": round(res.designs_per_s, 3),
           "busy": round(float(df["wall_s"].sum()) / (n_proc * res.wall_s), 3),
           "runner_s_per_design": round(float(df["wall_s"].mean()), 4)}
    # each worker's first design pays the imports and builds the caches (cold start)
    order = df.sort_values(["worker", "finished_utc"])
    is_first = ~order["worker"].duplicated()
    out["first_design_s"] = round(float(order.loc[is_first, "wall_s"].mean()), 3)
    if (~is_first).any():
        out["warm_design_s"] = round(float(order.loc[~is_first, "wall_s"].median()), 3)
    phases = [c for c in df.columns if c.startswith("seconds.")]
    if phases:
        tot = float(df["wall_s"].sum())
        out["phase_share"] = {c[8:]: round(float(df[c].sum()) / tot, 3) for c in phases}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", default=str(ROOT / "cases" / "sweep_design_check.toml"))
    ap.add_argument("--designs", type=int, default=16, help="evenly spaced subset of the sweep")
    ap.add_argument("--runner", default="cases.life:run_design", help="module:function, or 'trivial'")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--backends", default="serial,processes,dask")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)  # one measurement, in a fresh process
    ap.add_argument("--repeat", type=int, default=1,
                    help="rounds; each round runs every backend once, interleaved (noisy shared machines)")
    args = ap.parse_args()

    from cases.sweep import load_sweep

    runner = args.runner
    if runner == "trivial":
        os.environ["PYTHONPATH"] = str(HERE) + os.pathsep + os.environ.get("PYTHONPATH", "")
        sys.path.insert(0, str(HERE))
        runner = "bench_sweep:trivial"
    sweep = subset(load_sweep(args.sweep), args.designs)
    if args.child:
        with tempfile.TemporaryDirectory() as tmp:
            print(json.dumps(measure(sweep, args.child, args.workers, runner, Path(tmp))), flush=True)
        return
    rows = []
    for rnd in range(args.repeat):
        for kind in args.backends.split(","):
            # every measurement in a fresh process: all backends start cold, as a real run does
            cmd = [sys.executable, __file__, "--child", kind, "--sweep", args.sweep, "--designs",
                   str(args.designs), "--runner", args.runner, "--workers", str(args.workers)]
            load_before = os.getloadavg()[0]
            res = subprocess.run(cmd, check=True, capture_output=True, text=True)
            row = json.loads(res.stdout.strip().splitlines()[-1])
            # other users of the machine: a 1-min load average above ~1 on 2 cores means they
            # hold a core, and 2 workers then share what is left
            row.update(loadavg_1min_before=round(load_before, 2),
                       loadavg_1min_after=round(os.getloadavg()[0], 2))
            row.update(round=rnd, runner=args.runner, sweep=Path(args.sweep).name,
                       machine=platform.node(), cores=os.cpu_count())
            rows.append(row)
            print(json.dumps(row), flush=True)
    kinds = list(dict.fromkeys(r["backend"] for r in rows))
    med = {k: statistics.median(r["run_s"] for r in rows if r["backend"] == k) for k in kinds}
    best = {k: min(r["run_s"] for r in rows if r["backend"] == k) for k in kinds}
    n = rows[0]["designs"]
    summary = {"bench": "sweep_summary", "runner": args.runner, "designs": n, "rounds": args.repeat,
               "median_designs_per_s": {k: round(n / v, 3) for k, v in med.items()},
               "best_designs_per_s": {k: round(n / v, 3) for k, v in best.items()}}
    if "serial" in med:
        summary["median_speedup"] = {k: round(med["serial"] / v, 3) for k, v in med.items()}
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
