"""Mesh benchmarks: morph vs regenerate, 1,000 sector builds in one process, worker-process builds.

Prints one JSON object per line. Run: ``python bench/bench_mesh.py [--builds 1000]``.
Timings are wall-clock medians on a shared machine: compare ratios measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from mesh import FlightGeometry, ThicknessProfile, build_flight, morph
from mesh.geometry import axial_height_m

GEOM = FlightGeometry(0.02, 0.10, 0.15)
NEW = ThicknessProfile.constant(0.008)
R = np.linspace(0.02, 0.10, 81)


def worn(step: int) -> ThicknessProfile:
    return ThicknessProfile(R, 0.008 - 1e-4 * step * ((R - 0.02) / 0.08) ** 2)


def rss_mib() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def _median_time(fn, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def bench_morph(repeat: int) -> None:
    cases = {
        "sector_2deg_10x1x2": dict(extent_deg=2.0),
        "turn_10x120x2": dict(turns=1),
        "three_turns_10x360x2": dict(turns=3),
    }
    for name, ext in cases.items():
        for kind, basis in [(k, b) for k in ("hex", "tet") for b in ("normal", "axial")]:
            geom = FlightGeometry(0.02, 0.10, 0.15, thickness_basis=basis)
            fm = build_flight(geom, NEW, kind=kind, **ext)
            _ = fm.mesh.facets  # topology as a caller would have it after one solve
            k = iter(range(1, 10**6))
            t_morph = _median_time(lambda: morph(fm, worn(next(k) % 50 + 1)), repeat)
            t_gmsh = _median_time(lambda: build_flight(geom, worn(7), kind=kind, engine="gmsh", **ext), repeat)
            t_numpy = _median_time(lambda: build_flight(geom, worn(7), kind=kind, engine="numpy", **ext), repeat)
            print(json.dumps({"bench": "morph_vs_regenerate", "case": name, "kind": kind, "thickness_basis": basis,
                              "elements": int(fm.mesh.t.shape[1]), "morph_s": t_morph,
                              "regenerate_gmsh_s": t_gmsh, "regenerate_numpy_s": t_numpy,
                              "ratio_gmsh": t_gmsh / t_morph, "ratio_numpy": t_numpy / t_morph,
                              "repeat": repeat}), flush=True)


def bench_builds(n: int) -> None:
    for _ in range(10):  # warm-up: imports, Gmsh's first initialisation, allocator pools
        build_flight(GEOM, NEW, extent_deg=2.0)
    rss0 = rss_mib()
    ts = []
    marks = {}
    for b in range(n):
        t0 = time.perf_counter()
        fm = build_flight(GEOM, worn(b % 50), extent_deg=2.0)
        ts.append(time.perf_counter() - t0)
        if (b + 1) in (n // 10, n // 2, n):
            marks[str(b + 1)] = round(rss_mib(), 2)
    del fm
    print(json.dumps({"bench": "sector_builds_one_process", "builds": n, "engine": "gmsh",
                      "elements": 20, "mean_s": statistics.fmean(ts), "median_s": statistics.median(ts),
                      "max_s": max(ts), "rss_start_mib": round(rss0, 2), "rss_at_mib": marks,
                      "rss_growth_mib": round(marks[str(n)] - rss0, 2),
                      "rss_growth_last_half_mib": round(marks[str(n)] - marks[str(n // 2)], 2)}), flush=True)


def _worker(seed: int) -> tuple[int, float]:
    fm = build_flight(FlightGeometry(0.02, 0.10, 0.10 + 0.001 * (seed % 100)), NEW, extent_deg=2.0)
    return seed, float(fm.mesh.p[2].max())


def bench_workers(n: int, workers: int) -> None:
    import multiprocessing as mp

    for method in ("fork", "spawn"):
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context(method)) as pool:
            out = list(pool.map(_worker, range(n), chunksize=max(1, n // (4 * workers))))
        dt = time.perf_counter() - t0
        ok = all(z == _ref_z(s) for s, z in out[:5])
        print(json.dumps({"bench": "worker_process_builds", "start_method": method, "workers": workers,
                          "builds": n, "wall_s": dt, "per_build_s": dt / n, "results_ok": ok}), flush=True)


def _ref_z(seed: int) -> float:
    """The highest node: the carrying face over the shaft at the sector's end, the sheet (8 mm) normal
    to the face (the default basis) read axially (``mesh.geometry.axial_height_m``)."""
    h = 0.10 + 0.001 * (seed % 100)
    return h * math.radians(2.0) / (2 * math.pi) + float(axial_height_m(0.02, 0.008, h))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--builds", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", choices=("morph", "builds", "workers"), default=None)
    a = ap.parse_args()
    print(json.dumps({"bench": "machine", "python": platform.python_version(), "cpus": os.cpu_count(),
                      "node": platform.node(), "load_avg": os.getloadavg()}), flush=True)
    if a.only in (None, "morph"):
        bench_morph(a.repeat)
    if a.only in (None, "builds"):
        bench_builds(a.builds)
    if a.only in (None, "workers"):
        bench_workers(200, a.workers)


if __name__ == "__main__":
    main()
