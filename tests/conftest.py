"""The whole test session writes ``fem.store``'s files to a temporary folder, never the user's cache
(subprocesses of the CLI tests inherit the variable)."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(autouse=True, scope="session")
def _store_in_a_temporary_folder(tmp_path_factory):
    before = os.environ.get("FLIGHTLIFE_CACHE_DIR")
    os.environ["FLIGHTLIFE_CACHE_DIR"] = str(tmp_path_factory.mktemp("flightlife-store"))
    yield
    if before is None:
        os.environ.pop("FLIGHTLIFE_CACHE_DIR", None)
    else:
        os.environ["FLIGHTLIFE_CACHE_DIR"] = before


@pytest.fixture(scope="module")
def k_case(tmp_path_factory):
    """The LX-200 with K pinned at Table 2's 3.685e-4 (the shipped default's K moves with its kinematics
    since issue 22) and a lognormal prior of K centred there, factor 3 at 95 % (the inspection tests')."""
    from pathlib import Path

    from cases.input.loader import load_case

    lx200 = Path(__file__).resolve().parents[1] / "cases" / "lx200.toml"
    p = tmp_path_factory.mktemp("k") / "k.toml"
    p.write_text(f'base = "{lx200.as_posix()}"\n[wear]\ncoefficient = 3.685e-4\n[uncertainty]\n'
                 '"wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }\n')
    return load_case(p)
