"""Direct solvers side by side on helical sectors of growing extent (fem.solvers.SMALL_DOFS).

One JSON line per (sector, solver, repeat): DOFs and the solve phase's seconds. The two
solvers alternate in one run, so their ratio holds while the machine's speed drifts.

    python bench/bench_solvers.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import sys


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import fem
    import mesh
    from fem.solvers import available

    g = mesh.FlightGeometry(0.02, 0.1, 0.15)
    mat = fem.Material(2.06e11, 0.3, 7800.0)
    loads = fem.Loads(uniform_pressure_pa=5e3)
    solvers = [s for s in ("pardiso", "scipy") if s in available()]
    for deg, nc in [(2, 1), (12, 4), (30, 10), (90, 30), (180, 60)]:
        fm = mesh.build_flight(g, mesh.ThicknessProfile.constant(0.008), extent_deg=deg,
                               circumferential_elements=nc, radial_elements=10, thickness_layers=2)
        fem.solve(fm, mat, loads, ends="helical", solver=solvers[0])  # warm the caches
        for i in range(args.repeat):
            for s in solvers:
                r = fem.solve(fm, mat, loads, ends="helical", solver=s)
                print(json.dumps({"sector_deg": deg, "solver": s, "repeat": i, "dofs": r.dofs,
                                  "solve_s": r.seconds["solve"], "tip_deflection_m": r.tip_deflection_m}))
                sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
