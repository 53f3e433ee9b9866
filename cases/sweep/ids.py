"""Stable design ids: a hash of the resolved case.

The id is the first 16 hex digits of the SHA-256 of the resolved case as
canonical JSON (sorted keys, no whitespace; the base values, the overrides and
the duty schedule, after validation). The same physical inputs give the same
id on any machine and in any run, so ``--resume`` can tell done from not done;
editing the base case changes the ids of the designs it affects.
"""

from __future__ import annotations

import hashlib
import json

from ..input.loader import Case


def canonical_json(case: Case) -> str:
    """The resolved case as canonical JSON (what the id hashes). The ``[requirements]`` table
    is left out: it does not change the design, only its verdict (the store keeps the
    requirements it was checked against, ``cases.sweep.run``)."""
    d = case.to_dict()
    d.pop("requirements", None)
    return json.dumps(d, sort_keys=True, separators=(",", ":"), allow_nan=False)


def design_id(case: Case) -> str:
    """16 hex digits identifying the resolved case."""
    return hashlib.sha256(canonical_json(case).encode("utf-8")).hexdigest()[:16]
