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
