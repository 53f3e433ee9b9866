"""How big a sweep is before anything runs: its design count, time and driver memory.

The count is the product of the parts' sizes (grid list lengths, ``[[design]]`` entries,
``lhs.samples``), known from the file alone, so a sweep above ``--max-designs`` is refused
before a single design is built.

The figures are measured on the project's 2-core VM (docs/benchmarks.md, the 1,000-design sweep
and a model's memory and time):

- :data:`SECONDS_PER_DESIGN`: one ``cases.life:run_design`` in one worker, 0.1 s, worker
  start-up, planning and store included, from the 1,000-design
  ``bench/sweep_design_check_1000.toml`` on 2 workers of an idle machine. A machine loaded by
  other jobs takes several times longer.
- :data:`PLAN_SECONDS_PER_DESIGN`: validating a design and planning its store row in the driver,
  3 ms (the 1,000 designs of ``bench/sweep_grid_1000.toml``: 2.9 s at load 7.9, 2026-12-23; it was
  14 ms while the driver also computed each throughput estimate, which the workers now do, issue 24).
- :data:`BYTES_PER_DESIGN`: the driver's memory per design (validated case, planned store
  row, task), 45 kB (``tracemalloc`` over a 1,000-design grid: 5.6 kB loading, 39 kB
  planning).

Every scene a design enables is counted, per design, from its case (:func:`design_seconds`):

- :data:`JAM_SECONDS_PER_DESIGN`: the jam scene adds 0.85 s of worker time to one design at its
  default mesh (10,752 DOFs): the 96-design ``cases/sweep_design_check.toml`` on 2 workers with
  ``jam.enabled = true`` against without. A finer jam mesh scales it by the solve-time law of
  ``cases.scenes.budget`` (DOFs^1.07).
- a finer operating mesh than the default sector adds :data:`LIFE_SOLVES` x the extra time of one
  solve (``cases.scenes.budget``'s fit: the default life solves the operating scene 5 times).

A design check (``[requirements]``, ``cases.input.requirements``) costs more than its life
(:func:`requirement_seconds`):

- :data:`JAM_MARGIN_SECONDS`: ``jam_margin`` builds the jam turn and solves it once on the new
  flight, about 0.2 s, a little more than the default life (docs/benchmarks.md, a design check's
  cost), scaled by the jam mesh like the scene;
- ``life_hours_min`` at a quantile over prior keys that are not pure rate keys
  (``cases.uncertainty.quantile.sampled_keys``: a hardfaced design's H_v, the fill ...) runs
  ``life_samples`` more lives of the design.

Estimates, not limits: a custom ``--runner``, an ``accuracy.target`` (its model selection runs a
ladder per design) or a loaded machine takes its own time.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import lru_cache
from typing import Any

#: the default cap on the designs of one sweep (about 10 min on 2 workers, 450 MB in the driver)
DEFAULT_MAX_DESIGNS = 10_000

SECONDS_PER_DESIGN = 0.1
PLAN_SECONDS_PER_DESIGN = 0.003
BYTES_PER_DESIGN = 45_000
JAM_SECONDS_PER_DESIGN = 0.85
#: the jam mesh JAM_SECONDS_PER_DESIGN was measured on (the default 8 x 2, 3 per patch half-width)
JAM_REFERENCE_DOFS = 10_752
#: one jam solve of the new flight with the jam turn's build, for a design check's ``jam_margin`` (module doc)
JAM_MARGIN_SECONDS = 0.2
#: structural solves of the operating scene in one default life (README: "5 structural evaluations")
LIFE_SOLVES = 5


def count_designs(raw: Mapping[str, Any]) -> int:
    """Designs a parsed sweep file expands to (before duplicates merge), from the file alone.

    Malformed parts count as one; the parsers refuse them afterwards."""
    n = 1
    grid = raw.get("grid")
    if isinstance(grid, Mapping):
        for values in grid.values():
            if isinstance(values, list) and values:
                n *= len(values)
    designs = raw.get("design")
    if isinstance(designs, list) and designs:
        n *= len(designs)
    lhs = raw.get("lhs")
    if isinstance(lhs, Mapping):
        samples = lhs.get("samples")
        if isinstance(samples, int) and not isinstance(samples, bool) and samples > 0:
            n *= samples
    return n


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:,.0f} days"


def _size(nbytes: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6)):
        if nbytes >= scale:
            return f"{nbytes / scale:,.1f} {unit}"
    return f"{nbytes / 1e3:.0f} kB"


@lru_cache(maxsize=256)
def _jam_factor(
    radial: int, layers: int, steps: int, lump_m: float, clearance_m: float, ri_m: float, ra_m: float
) -> float:
    """The jam scene's cost against the default mesh's (the solve-time law of ``cases.scenes.budget``); the
    patch's width depends on the geometry only (no drive torque needed: a design costs microseconds)."""
    from ..scenes import budget
    from ..scenes.jam_model import JamSetup, focus_nodes

    setup = JamSetup(
        torque_limit_nm=1.0,
        lump_size_m=lump_m,
        clearance_m=clearance_m,
        friction=0.0,
        inner_radius_m=ri_m,
        outer_radius_m=ra_m,
    )
    patch = setup.patch(ra_m)
    nc = focus_nodes(patch.half_angle_rad, steps).size - 1 if patch is not None else 1
    dofs = budget.structured_dofs(radial, nc, layers, "HexS2", "open")
    return budget.Estimate("", (), dofs).seconds / budget.Estimate("", (), JAM_REFERENCE_DOFS).seconds


def design_seconds(case) -> float:
    """Worker seconds of one default-runner design (a life) of ``case``, every scene it enables."""
    from ..scenes.models import ModelChoice, model_estimate

    seconds = SECONDS_PER_DESIGN
    choice = ModelChoice.from_case(case)
    est = model_estimate(case, choice)
    if est is not None:
        default = model_estimate(case, ModelChoice(circumferential_elements=1))
        seconds += LIFE_SOLVES * max(0.0, est.seconds - default.seconds)
    jam = _jam_factor(
        case["jam.radial_elements"],
        case["jam.thickness_layers"],
        case["jam.patch_steps"],
        case["jam.lump_size_m"],
        case["casing.clearance_m"],
        case["flight.inner_radius_m"],
        case["flight.outer_radius_m"],
    )
    if case["jam.enabled"]:
        seconds += JAM_SECONDS_PER_DESIGN * jam
    return seconds + requirement_seconds(case, seconds, jam)


def requirement_seconds(case, life_seconds: float, jam_factor: float = 1.0) -> float:
    """Worker seconds a design check adds to one design's life of ``life_seconds`` (module doc): its
    jam margin's solve, and the lives of a life quantile over keys that do not only scale time."""
    if not case.requirements:
        return 0.0
    from ..input.requirements import parse_requirements
    from ..uncertainty.quantile import sampled_keys

    reqs = parse_requirements(dict(case.requirements), tuple(case.uncertainty))
    if reqs is None:
        return 0.0
    extra = JAM_MARGIN_SECONDS * jam_factor if "jam_margin" in reqs.quantities else 0.0
    if (
        "design_life_hours" in reqs.quantities
        and reqs.life_quantile is not None
        and sampled_keys(case, reqs.life_quantile_keys)
    ):
        extra += reqs.life_samples * life_seconds
    return extra


def describe(n_designs: int, workers: int, default_runner: bool = True, cases: Iterable | None = None) -> str:
    """``about 4 min on 2 workers, 4.3 MB in the driver`` for ``n_designs`` to run; ``cases``: the
    designs' cases, each timed with every scene it enables (:func:`design_seconds`); without them
    each design is a default life (the count alone, before the designs are built)."""
    mem = f"{_size(n_designs * BYTES_PER_DESIGN)} in the driver"
    if not default_runner:
        return f"{mem}; time depends on the runner"
    work = n_designs * SECONDS_PER_DESIGN
    jam = 0
    if cases is not None:
        cases = list(cases)
        work = sum(design_seconds(c) for c in cases)
        jam = sum(1 for c in cases if c["jam.enabled"])
    seconds = n_designs * PLAN_SECONDS_PER_DESIGN + work / max(1, workers)
    scenes = f" ({jam:,} with the jam scene)" if jam else ""
    return f"about {_duration(seconds)} on {workers} worker{'s' if workers != 1 else ''}{scenes}, {mem}"
