"""Read and validate a sweep file; expand it into designs.

A sweep file is TOML::

    base = "lx200.toml"                 # relative to the sweep file

    [set]                                # optional: constants for every design
    "operation.fill" = 0.6

    [grid]                               # cartesian product of the lists
    "operation.speed_rpm" = [200, 280]
    "flight.pitch_m" = [0.15, 0.2]

    [[design]]                           # explicit designs (optional label)
    label = "1"
    "operation.speed_rpm" = 120

    [lhs]                                # Latin hypercube over float keys
    samples = 20
    seed = 1
    [lhs.ranges]
    "flight.thickness_m" = [0.006, 0.010]

    [requirements]                       # optional: a design check (cases.input.requirements)
    life_hours_min = 500.0

The parts present (grid, design list, hypercube) are crossed with each other:
the designs are their cartesian product, in that order, with the grid's last
key varying fastest. A key may appear in one part only. Every design is
validated through :meth:`cases.Case.with_overrides` before anything runs.

A ``[requirements]`` table makes the sweep a design check: it replaces the base case's
own (if any) for every design, and every design's row carries its verdict. Its life
quantile may not be taken over a key the sweep varies (the prior is centred on the base
case's value, not on each design's).

Designs whose resolved cases are identical (the paper's Table 6 repeats its
reference row) are one design; their labels are joined with ``/``.

``--set key=value`` overrides (the CLI's, as for every command) change the base case
of every design; a key the sweep file itself sets is refused there. A sweep of more
than ``max_designs`` designs is refused from its file alone, before any design is
built (``cases.sweep.estimate``).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..input.errors import CaseError
from ..input.loader import Case, load_case, read_toml, validate
from ..input.schema import KEYS
from .estimate import DEFAULT_MAX_DESIGNS, count_designs, describe
from .ids import design_id

TOP_KEYS = ("base", "set", "grid", "design", "lhs", "requirements")
LHS_KEYS = ("samples", "seed", "ranges")


@dataclass(frozen=True)
class Design:
    """One point of a sweep: its id, position, optional label and resolved case."""

    design_id: str
    seq: int
    label: str | None
    overrides: tuple[tuple[str, Any], ...]
    case: Case


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep: the base case, the varied keys and every design."""

    path: str
    base_path: str
    base: Case
    input_keys: tuple[str, ...]  # keys of [set], [grid], [[design]], [lhs.ranges], in file order
    swept_keys: tuple[str, ...]  # the keys that take more than one value
    designs: tuple[Design, ...]

    @property
    def requirements(self):
        """The design check's :class:`cases.input.requirements.Requirements`, or None."""
        from ..input.requirements import parse_requirements

        return (
            parse_requirements(dict(self.base.requirements), self.base.uncertainty) if self.base.requirements else None
        )


def _err(where: str, msg: str) -> CaseError:
    return CaseError(f"{where}: {msg}")


def _check_key(where: str, key: str, value: Any) -> None:
    if key not in KEYS:
        raise _err(where, f'"{key}" = {value!r}: unknown key; allowed keys: {", ".join(sorted(KEYS))}')


def _table(where: str, name: str, raw: Any) -> Mapping[str, Any]:
    if not isinstance(raw, Mapping):
        raise _err(where, f"{name} = {raw!r}: allowed a table [{name}]")
    return raw


def _parse_set(where: str, raw: Any) -> list[dict[str, Any]]:
    table = _table(where, "set", raw)
    for k, v in table.items():
        _check_key(where, k, v)
    return [dict(table)]


def _parse_grid(where: str, raw: Any) -> list[dict[str, Any]]:
    table = _table(where, "grid", raw)
    if not table:
        raise _err(where, "[grid] = {}: allowed at least one key with a list of values")
    axes = []
    for k, values in table.items():
        _check_key(where, k, values)
        if not isinstance(values, list) or not values:
            raise _err(where, f'grid."{k}" = {values!r}: allowed a non-empty list of values')
        if len({repr(v) for v in values}) != len(values):
            raise _err(where, f'grid."{k}" = {values!r}: allowed distinct values')
        axes.append([(k, v) for v in values])
    return [dict(combo) for combo in itertools.product(*axes)]


def _parse_designs(where: str, raw: Any) -> list[dict[str, Any]]:
    if not isinstance(raw, list) or not raw or not all(isinstance(d, Mapping) for d in raw):
        raise _err(where, f"design = {raw!r}: allowed a non-empty array of tables [[design]]")
    out = []
    for i, entry in enumerate(raw):
        for k, v in entry.items():
            if k == "label":
                if not isinstance(v, (str, int)):
                    raise _err(where, f"design[{i}].label = {v!r}: allowed a string")
                continue
            _check_key(where, k, v)
        if not any(k != "label" for k in entry):
            raise _err(where, f"design[{i}] = {dict(entry)!r}: allowed at least one case key")
        out.append(dict(entry))
    return out


def _parse_lhs(where: str, raw: Any) -> list[dict[str, Any]]:
    from .lhs import latin_hypercube

    table = _table(where, "lhs", raw)
    for k in table:
        if k not in LHS_KEYS:
            raise _err(where, f"lhs.{k}: unknown key; allowed: {', '.join(LHS_KEYS)}")
    n = table.get("samples")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise _err(where, f"lhs.samples = {n!r}: allowed a whole number >= 1")
    seed = table.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err(where, f"lhs.seed = {seed!r}: allowed a whole number >= 0 (the same seed gives the same designs)")
    ranges = _table(where, "lhs.ranges", table.get("ranges"))
    if not ranges:
        raise _err(where, "lhs.ranges = {}: allowed at least one key with [lo, hi]")
    bounds = []
    for k, r in ranges.items():
        _check_key(where, k, r)
        if KEYS[k].kind is not float:
            raise _err(
                where, f'lhs.ranges."{k}" = {r!r}: allowed only number keys; put {KEYS[k].kind.__name__} keys in [grid]'
            )
        ok = (
            isinstance(r, list)
            and len(r) == 2
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in r)
        )
        if not ok:
            raise _err(where, f'lhs.ranges."{k}" = {r!r}: allowed [lo, hi], two numbers')
        if not r[0] < r[1]:
            raise _err(where, f'lhs.ranges."{k}" = {r!r}: an empty range; allowed [lo, hi] with lo < hi')
        bounds.append((k, float(r[0]), float(r[1])))
    return latin_hypercube(bounds, n, seed)


def _with_requirements(where: str, base: Case, raw: Any) -> Case:
    """The base case with the sweep file's ``[requirements]`` in place of its own."""
    nested = base.to_dict()
    nested["requirements"] = _table(where, "requirements", raw)
    try:
        return validate(nested, source=base.source)
    except CaseError as exc:
        raise _err(where, str(exc)) from None


def _check_quantile_keys(where: str, base: Case, varied: set[str]) -> None:
    """A life quantile over a key the sweep sets would sample the base case's prior, not the design's."""
    req = base.requirements
    if not req or req.get("life_quantile") is None:
        return
    keys = list(req.get("life_quantile_keys") or base.uncertainty)
    clash = [k for k in keys if k in varied]
    if clash:
        raise _err(
            where,
            f"requirements.life_quantile_keys = {keys!r}: {', '.join(clash)} is set by the sweep "
            "(the prior is centred on the base case's value, not each design's); allowed keys the "
            "sweep does not set: list life_quantile_keys without them",
        )


def _describe(overrides: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={v!r}" for k, v in overrides.items())


def load_sweep(
    path: str | Path, overrides: Iterable[str] = (), max_designs: int | None = DEFAULT_MAX_DESIGNS, workers: int = 1
) -> Sweep:
    """Parse a sweep file and validate every design; raise :class:`CaseError` on any problem.

    ``overrides``: ``key=value`` texts applied to the base case (``--set``).
    ``max_designs``: refuse a sweep of more designs (None: no limit); ``workers`` only
    sizes the time estimate in that message."""
    p = Path(path)
    where = p.name
    raw = read_toml(p, "sweep file")
    for k in raw:
        if k not in TOP_KEYS:
            raise _err(where, f"{k}: unknown key; allowed: {', '.join(TOP_KEYS)}")
    n = count_designs(raw)
    if max_designs is not None and n > max_designs:
        raise _err(
            where,
            f"{n:,} designs ({describe(n, workers)}): allowed at most --max-designs = "
            f"{max_designs:,}; sweep fewer values or raise --max-designs",
        )
    base_name = raw.get("base")
    if not isinstance(base_name, str) or not base_name:
        raise _err(where, f"base = {base_name!r}: allowed the path of a case file, relative to the sweep file")
    base_path = (p.parent / base_name).resolve()
    if not base_path.is_file():
        raise _err(
            where,
            f"base = {base_name!r}: no such file {str(base_path)!r}; allowed a case file relative to the sweep file",
        )
    overrides = tuple(overrides)
    base = load_case(base_path, overrides)
    if "requirements" in raw:
        base = _with_requirements(where, base, raw["requirements"])

    factors = _factors(where, raw)
    owner, input_keys = _owners(where, factors)
    for text in overrides:
        key = text.split("=", 1)[0].strip()
        if key in owner:
            raise CaseError(
                f"--set {text!r}: {key} is set by {where} itself; allowed --set keys the sweep file does not set"
            )

    designs = _designs(where, base, factors, input_keys)
    swept = tuple(k for k in input_keys if len({repr(dict(d.overrides).get(k)) for d in designs}) > 1)
    _check_quantile_keys(where, base, set(input_keys))
    return Sweep(
        path=str(p),
        base_path=str(base_path),
        base=base,
        input_keys=tuple(input_keys),
        swept_keys=swept,
        designs=tuple(designs),
    )


def _factors(where: str, raw: dict) -> list[list[dict[str, Any]]]:
    """The sweep's parts ([set], [grid], [[design]], [lhs]), each a list of key sets; at least one design part."""
    factors: list[list[dict[str, Any]]] = []
    if "set" in raw:
        factors.append(_parse_set(where, raw["set"]))
    parsers = {"grid": _parse_grid, "design": _parse_designs, "lhs": _parse_lhs}
    present = [name for name in parsers if name in raw]
    if not present:
        raise _err(where, "no designs; allowed at least one of [grid], [[design]], [lhs]")
    for name in present:
        factors.append(parsers[name](where, raw[name]))

    return factors


def _owners(where: str, factors: list) -> tuple[dict[str, int], list[str]]:
    """Which part varies each key (a key may be varied in one place only), and the keys in order."""
    owner: dict[str, int] = {}
    input_keys: list[str] = []
    for i, factor in enumerate(factors):
        for entry in factor:
            for k in entry:
                if k == "label":
                    continue
                if owner.setdefault(k, i) != i:
                    raise _err(
                        where,
                        f'"{k}": set in two parts of the sweep; allowed in one of [set], [grid], [[design]], [lhs] only',
                    )
                if k not in input_keys:
                    input_keys.append(k)

    return owner, input_keys


def _designs(where: str, base, factors: list, input_keys: list[str]) -> list[Design]:
    """Every combination of the parts as a validated design; combinations giving the same case are one
    design (their labels joined)."""
    designs: list[Design] = []
    by_id: dict[str, int] = {}
    combos = list(itertools.product(*factors))
    for combo in combos:
        merged: dict[str, Any] = {}
        label = None
        for entry in combo:
            for k, v in entry.items():
                if k == "label":
                    label = str(v)
                else:
                    merged[k] = v
        try:
            case = base.with_overrides(merged)
        except CaseError as exc:
            raise _err(where, f"design {len(designs) + 1} ({_describe(merged)}): {exc}") from None
        resolved = tuple((k, case[k]) for k in input_keys if k in merged)
        did = design_id(case)
        if did in by_id:
            j = by_id[did]
            old = designs[j]
            if label is not None:
                joined = label if old.label is None else f"{old.label}/{label}"
                designs[j] = Design(old.design_id, old.seq, joined, old.overrides, old.case)
            continue
        by_id[did] = len(designs)
        designs.append(Design(did, len(designs), label, resolved, case))

    return designs
