"""What a structural model will cost before it is built: DOFs, memory and time of one solve.

Every finite-element model of ``life`` and ``stress`` (the operating
scene's sector, turn or turns, and the jam scene's open turn) is sized here from its mesh keys
alone, before any mesh exists (``cases.scenes.models.model_estimate``, ``cases.scenes.jam_model.jam_estimate``), and
checked against the case's budget (:func:`check`):

- ``resources.memory_budget_mb``: a model estimated above it is refused (one line naming the
  mesh keys, the estimate and the budget; exit 2): memory that is not there ends in swapping or
  the kernel's OOM killer, not in a result.
- ``resources.solve_budget_s``: a model estimated above it runs, after a one-line warning on
  stderr (:func:`warn_once`) saying how long one solve will take.

**DOFs** (exact for the structured meshes of ``mesh.build_flight``): n_r radial, n_c
circumferential elements and n_l layers have (n_r+1)(n_c+1)(n_l+1) vertices and
n_r(n_c+1)(n_l+1) + (n_r+1)n_c(n_l+1) + (n_r+1)(n_c+1)n_l edges; HexS2 carries a node on each
vertex and edge; Hex2 and TetP2 (six tetrahedra per hexahedron: one diagonal per quadrilateral
face and one through each cell) also on each face and cell. Three DOFs a node, less the clamped
shaft face's nodes, less one end face's where the ends are periodic (sector, turn). Checked
against ``fem.solve``'s ``dofs``: equal for the jam scene at 8, 16, 32 radial elements and the
operating models (tests/test_budget.py).

**Memory and time** of one solve, fitted as power laws of the DOFs to cold solves in a fresh
process (``bench/bench_budget.py``; peak RSS, PARDISO, topology store off; docs/benchmarks.md,
a model's memory and time): see :data:`MEMORY_FIT` (:data:`SUPERLU_MEMORY_FIT` where the
case's solver is SuperLU) and :data:`SECONDS_FIT`. The estimate is a planning figure, stated as
such: a loaded machine takes longer, SuperLU too.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

from ..input.errors import CaseError

#: Peak resident memory of a process that solves n DOFs: base + a * n ** p (bytes). Least squares over
#: 9 solves (jam scene at 8, 16, 32, 48, 96, 200 radial elements: 10,752-268,800 DOFs, 159-2,128 MB;
#: one open turn of the operating scene at 10, 20, 30: 39,840-119,520 DOFs, 359-983 MB): 67 MB +
#: 7.66 kB per DOF, every point within -4 % / +6 % of it (the jam's 200: 2,128 MB measured, 2,126 fitted).
MEMORY_FIT = (67e6, 7.66e3, 1.0)
#: The same with scipy's SuperLU (``fem.solver = "scipy"``, or "auto" without pypardiso; also taken
#: for CHOLMOD, not measured): 3 jam solves at 8, 16, 32 radial elements, 214-745 MB (``/usr/bin/time``
#: of ``flightlife stress --scene jam``): 37 MB + 16.5 kB per DOF, within 3 %.
SUPERLU_MEMORY_FIT = (37e6, 16.5e3, 1.0)
#: Seconds of one cold solve (mesh, topology, assembly, factorisation, recovery): a * n ** p, fitted in
#: log-log to the same 9 solves (0.31 s at 10,752 DOFs ... 8.1 s at 268,800): p = 1.07, every point
#: within 0.67x-1.61x of it (the machine was shared by five engineers: time is the noisier figure).
SECONDS_FIT = (1.51e-5, 1.07)

_WARNED: set[str] = set()


@dataclass(frozen=True)
class Estimate:
    """One model's size before it is built."""

    what: str  # "jam scene (open turn)", "operating scene (sector ...)"
    keys: tuple[tuple[str, object], ...]  # the case keys that set its size, with their values
    dofs: int
    solver: str = "pardiso"  # fem.solvers.choose's answer for the case and the DOFs

    @property
    def memory_bytes(self) -> float:
        base, a, p = MEMORY_FIT if self.solver == "pardiso" else SUPERLU_MEMORY_FIT
        return base + a * self.dofs**p

    @property
    def seconds(self) -> float:
        a, p = SECONDS_FIT
        return a * self.dofs**p

    def describe(self) -> str:
        keys = ", ".join(f"{k} = {v!r}" for k, v in self.keys)
        return (
            f"{self.what} of {keys}: {self.dofs:,} DOFs, about {self.memory_bytes / 1e6:,.0f} MB and "
            f"{self.seconds:,.1f} s a solve ({self.solver})"
        )


def structured_dofs(radial: int, circumferential: int, layers: int, element: str, ends: str) -> int:
    """DOFs of ``fem.solve`` on a structured flight mesh (see the module docstring)."""
    a, b, c = int(radial), int(circumferential), int(layers)
    vertices = (a + 1) * (b + 1) * (c + 1)
    edges = a * (b + 1) * (c + 1) + (a + 1) * b * (c + 1) + (a + 1) * (b + 1) * c
    nodes = vertices + edges
    # the clamped shaft face (r = r_i): its vertices and edges; an end face (theta = const)
    shaft = (b + 1) * (c + 1) + b * (c + 1) + (b + 1) * c
    end = (a + 1) * (c + 1) + a * (c + 1) + (a + 1) * c
    if element != "HexS2":  # Hex2, TetP2: a node on every face and cell too
        nodes += a * b * (c + 1) + a * (b + 1) * c + (a + 1) * b * c + a * b * c
        shaft += b * c
        end += a * c
    n = nodes - shaft
    if ends in ("helical", "translation"):  # the end face's nodes are the start face's
        n -= end - (2 * c + 1)  # less its nodes on the clamped shaft line (c + 1 vertices, c edges)
    return 3 * n


def check(case, estimate: Estimate | None) -> None:
    """Refuse a model above ``resources.memory_budget_mb``; warn once above ``resources.solve_budget_s``."""
    if estimate is None:
        return
    budget_mb = case["resources.memory_budget_mb"]
    if estimate.memory_bytes > budget_mb * 1e6:
        raise CaseError(
            f"{estimate.describe()}: above resources.memory_budget_mb = {budget_mb:g}; allowed a model "
            f"within the budget (coarsen the mesh keys, or raise resources.memory_budget_mb)"
        )
    budget_s = case["resources.solve_budget_s"]
    if estimate.seconds > budget_s:
        warn_once(
            f"{estimate.describe()}: above resources.solve_budget_s = {budget_s:g} (a life solves each "
            "scene 5-20 times); it runs, coarsen the mesh keys to go faster"
        )


def warn_once(message: str) -> None:
    """One line on stderr, once per process (a sweep's or a ladder's models repeat it)."""
    if message not in _WARNED:
        _WARNED.add(message)
        print(f"flightlife: warning: {message}", file=sys.stderr)
