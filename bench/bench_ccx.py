"""Cold full-turn solves side by side: CalculiX on the exported deck, fem.solve, stock skfem, the limit.

One JSON line per (mesh, round, contender); rounds interleave the contenders (A B C A B C),
so their ratios hold while the shared machine's speed drifts. Every contender runs in a
fresh process with one thread (``OMP_NUM_THREADS``, ``MKL_NUM_THREADS``,
``OPENBLAS_NUM_THREADS``, ``CCX_NPROC_EQUATION_SOLVER`` = 1), and ``fem.store`` off
(``FLIGHTLIFE_CACHE_DIR=off``: a cold solve builds its topology, as before the store):

- ``ccx``: ``ccx -i`` on the deck of ``fem.inp.write_inp`` (open turn, clamped shaft, 5 kPa),
  the whole process (read, assemble, SPOOLES, stresses, write .dat/.frd); run twice in a row
  (``ccx_cold`` and ``ccx_warm``: the second with the deck in the page cache);
- ``fem``: ``fem.solve`` on the same mesh, first call of the process (``cold``: the topology is
  built) and the second (``warm``), with its phase seconds, the peak resident memory of the
  process over the one after imports and meshing (``peak_bytes_per_dof``, the memory guard's
  figure), and the ``limit``: the direct solve of the reduced system alone (one factorisation
  and back-substitution, ``seconds.solve`` of the cold call); ``process_s``: the whole child
  process (Python start, imports, meshing, the cold solve) less its warm solve;
- ``skfem``: stock scikit-fem (``asm(linear_elasticity)`` on an ``ElementVector`` basis,
  ``condense``, ``solve``), on the smaller meshes only (``--stock-max-dofs``);
- ``fem_other`` (with ``--other DIR``, a checkout of other code, e.g. ``git worktree add --detach
  /tmp/base main``): the same ``fem`` child run on that checkout, in the same rounds.

The last line per mesh (``bench: "summary"``) gives the medians over the rounds of
``fem.solve`` cold / ``ccx`` cold of the same round (and of the other checkout's).

    python bench/bench_ccx.py [--rounds 2] [--mesh 10x2x30 ...] [--other DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "CCX_NPROC_EQUATION_SOLVER": "1", "CCX_NPROC_STIFFNESS": "1", "CCX_NPROC_RESULTS": "1",
              # cold means the topology is built: fem.store (an open turn's topology on disk) off
              "FLIGHTLIFE_CACHE_DIR": "off"}
MESHES = ("10x2x30", "10x2x60", "10x2x120", "20x4x120")

CHILD = r"""
import json, resource, sys, time
import numpy as np
import fem, mesh
nr, nl, nc = (int(x) for x in sys.argv[1].split("x"))
what = sys.argv[2]
g = mesh.FlightGeometry(0.02, 0.10, 0.15)
fm = mesh.build_flight(g, mesh.ThicknessProfile.constant(0.008), turns=1, radial_elements=nr,
                       circumferential_elements=nc, thickness_layers=nl, radial_grading=1.2)
mat = fem.Material(youngs_modulus_pa=206e9, poisson_ratio=0.3)
loads = fem.Loads(uniform_pressure_pa=5e3)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0
out = {}
if what == "fem":
    t0 = time.perf_counter(); r = fem.solve(fm, mat, loads, ends="open"); t1 = time.perf_counter()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0
    r2 = fem.solve(fm, mat, loads, ends="open"); t2 = time.perf_counter()
    out = dict(cold_s=t1 - t0, warm_s=t2 - t1, limit_s=r.seconds["solve"], dofs=r.dofs, solver=r.solver,
               phases={k: round(v, 4) for k, v in r.seconds.items()}, tip_m=r.tip_deflection_m,
               peak_bytes_per_dof=(peak - base) / r.dofs, base_bytes=base)
else:  # stock skfem
    from skfem import Basis, ElementVector, asm, condense, solve
    from skfem.models.elasticity import linear_elasticity
    from skfem.helpers import dot
    from skfem import FacetBasis, LinearForm
    spec = fem.element_spec("HexS2")
    t0 = time.perf_counter()
    vb = Basis(fm.mesh, ElementVector(spec.make()), intorder=spec.intorder)
    k = asm(linear_elasticity(mat.lame_lambda_pa, mat.shear_modulus_pa), vb)
    fb = FacetBasis(fm.mesh, ElementVector(spec.make()), facets=fm.mesh.boundaries["carrying"], intorder=spec.intorder)
    @LinearForm
    def press(v, w):
        return -5e3 * dot(w.n, v)
    f = asm(press, fb)
    d = vb.get_dofs(fm.mesh.boundaries["shaft"]).all()
    u = solve(*condense(k, f, D=d))
    t1 = time.perf_counter()
    uo = u.reshape(-1, 3)[np.unique(vb.get_dofs(fm.mesh.boundaries["outer"]).all() // 3)]
    out = dict(cold_s=t1 - t0, dofs=int(k.shape[0] - d.size), tip_m=float(np.linalg.norm(uo, axis=1).max()))
print(json.dumps(out))
"""


def emit(**kw):
    kw.setdefault("machine", f"{platform.machine()} {os.cpu_count()} cpu, load {os.getloadavg()[0]:.1f}")
    print(json.dumps(kw), flush=True)


def child(mesh_name: str, what: str, root: Path = ROOT) -> dict:
    """One fresh process; ``process_s``: its whole wall time (start, imports, meshing, the cold
    solve, exit) less the warm solve, for ``fem``: what the comparable ``ccx`` process does."""
    env = dict(os.environ, **ONE_THREAD, PYTHONPATH=str(root))
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", CHILD, mesh_name, what], capture_output=True, text=True, env=env,
                         cwd=root, check=True)
    wall = time.perf_counter() - t0
    r = json.loads(out.stdout.strip().splitlines()[-1])
    r["process_s"] = wall - r.get("warm_s", 0.0)
    return r


def write_deck(mesh_name: str, folder: Path) -> Path:
    import fem
    import fem.inp
    import mesh

    nr, nl, nc = (int(x) for x in mesh_name.split("x"))
    fm = mesh.build_flight(mesh.FlightGeometry(0.02, 0.10, 0.15), mesh.ThicknessProfile.constant(0.008), turns=1,
                           radial_elements=nr, circumferential_elements=nc, thickness_layers=nl, radial_grading=1.2)
    deck = folder / f"turn_{mesh_name}.inp"
    fem.inp.write_inp(deck, fm, fem.Material(youngs_modulus_pa=206e9, poisson_ratio=0.3),
                      fem.Loads(uniform_pressure_pa=5e3), element="HexS2", ends="open")
    return deck


def run_ccx(deck: Path) -> float:
    env = dict(os.environ, **ONE_THREAD)
    t0 = time.perf_counter()
    out = subprocess.run([shutil.which("ccx"), "-i", deck.stem], cwd=deck.parent, capture_output=True, text=True,
                         env=env)
    dt = time.perf_counter() - t0
    if out.returncode != 0 or "Job finished" not in out.stdout:
        raise RuntimeError(f"ccx failed: {out.stdout[-500:]}")
    return dt


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--mesh", action="append", default=None, help="radial x layers x circumferential")
    ap.add_argument("--stock-max-dofs", type=int, default=25_000)
    ap.add_argument("--other", default=None, help="another checkout whose fem.solve runs in the same rounds")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    other = Path(args.other).resolve() if args.other else None
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.mesh or MESHES:
            deck = write_deck(name, Path(tmp))
            ratios = {"fem": [], "fem_other": []}
            for rnd in range(args.rounds):
                cold = run_ccx(deck)
                warm = run_ccx(deck)
                emit(bench="ccx", mesh=name, round=rnd, ccx_cold_s=cold, ccx_warm_s=warm)
                # the process right after ccx runs slower (measured: 0.69 s -> 1.2 s for the same
                # topology): with --other the two checkouts take turns in that place
                trees = [("fem", ROOT), ("fem_other", other)] if other is not None else [("fem", ROOT)]
                for what, root in (trees if rnd % 2 == 0 else trees[::-1]):
                    r = child(name, "fem", root)
                    emit(bench=what, mesh=name, round=rnd, **({"other": str(root)} if root != ROOT else {}), **r)
                    ratios[what].append(r["cold_s"] / cold)
                if r["dofs"] <= args.stock_max_dofs:
                    emit(bench="skfem", mesh=name, round=rnd, **child(name, "skfem"))
            emit(bench="summary", mesh=name, rounds=args.rounds,
                 **{f"{k}_cold_over_ccx_cold": statistics.median(v) for k, v in ratios.items() if v})
    return 0


if __name__ == "__main__":
    sys.exit(main())
