"""The lives of every shipped case, with the jam scene off and on and with the paper's kinematics:
life, governing criterion, every criterion's trip hours, solve counts (issue 21, item 4).

    python scripts/golden_lives.py > tests/data/golden_lives.json        # pin the current results
    python scripts/golden_lives.py --compare tests/data/golden_lives.json  # before/after table

A refactor moves no number: ``tests/test_golden_lives.py`` compares a fresh run with the pinned
file to 1e-9 relative. A change that moves the physics on purpose regenerates the file and states
the before and after (``--compare`` prints them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("lx200.toml", "lx200_hardfaced.toml", "lx200_duty.toml", "lx200_gabler.toml")
#: the variants of each case: name -> --set overrides
VARIANTS = {
    "jam_off": ["jam.enabled=false"],
    "jam_on": ["jam.enabled=true"],
    "paper_jam_on": ["jam.enabled=true", "model.kinematics=paper"],
    # every criterion's trip located, as before issue 24 (the run goes on after the governing trip)
    "jam_on_all_trips": ["jam.enabled=true", "life.locate_all_trips=true"],
}


def record(case_file: str, overrides: list[str]) -> dict:
    """What the golden file pins of one life."""
    from cases import load_case
    from cases.life import predict_life

    pred = predict_life(load_case(str(ROOT / "cases" / case_file), overrides))
    return {"life_hours": pred.life_hours, "governing_criterion": pred.governing_criterion,
            "trip_hours": {n: c.trip_hours for n, c in pred.criteria.items()},
            "not_before_hours": {n: c.not_before_hours for n, c in pred.criteria.items()},
            "structural_evaluations": pred.evaluations, "scene_solves": dict(pred.scene_solves),
            "stop_reason": pred.stop_reason}


def all_records() -> dict:
    return {f"{c}:{v}": record(c, keys) for c in CASES for v, keys in VARIANTS.items()}


def _fmt(x) -> str:
    return "-" if x is None else f"{x:,.1f}"


def compare(old: dict, new: dict) -> list[str]:
    """One line per life and criterion whose trip or governing criterion moved (relative > 1e-9)."""
    lines = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if a is None or b is None:
            lines.append(f"{key}: {'added' if a is None else 'removed'}")
            continue
        if a["governing_criterion"] != b["governing_criterion"]:
            lines.append(f"{key}: governing {a['governing_criterion']} -> {b['governing_criterion']}")
        for n in sorted(set(a["trip_hours"]) | set(b["trip_hours"])):
            x, y = a["trip_hours"].get(n), b["trip_hours"].get(n)
            if (x is None) != (y is None) or (x is not None and not math.isclose(x, y, rel_tol=1e-9)):
                lines.append(f"{key}: {n} {_fmt(x)} -> {_fmt(y)} h")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--compare", type=Path, help="a pinned golden file: print what moved against it")
    args = ap.parse_args(argv)
    new = all_records()
    if args.compare:
        moved = compare(json.loads(args.compare.read_text()), new)
        print("\n".join(moved) if moved else "no life moved")
        return 0
    json.dump(new, sys.stdout, indent=1, sort_keys=True)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
