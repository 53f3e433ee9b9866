"""Old module paths keep working (issue 21 item 5): every module that moved into a room of ``cases/``
resolves by its old dotted path to the very module at its new one, with a DeprecationWarning naming the
new path (``cases.moved``); the library's names stay where users found them."""

from __future__ import annotations

import importlib
import sys
import warnings
from pathlib import Path

import pytest

from cases.moved import MOVED

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("old,new", sorted(MOVED.items()))
def test_an_old_path_is_the_new_module_with_a_warning_naming_it(old, new):
    module = importlib.import_module(new)
    sys.modules.pop(old, None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert importlib.import_module(old) is module
    messages = [str(w.message) for w in caught if issubclass(w.category, DeprecationWarning)]
    assert messages == [f"{old} moved to {new}: import {new}"]
    assert module.__name__ == module.__spec__.name == new  # the module keeps its own name
    assert not (ROOT / (old.replace(".", "/") + ".py")).exists()  # the old file is gone, not duplicated


def test_from_imports_of_old_modules_and_the_library_names():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from cases import life_step, loader  # the old modules, as names of the package

    import cases.input.loader
    import cases.life.loop
    import cases.life.step

    assert loader is cases.input.loader and life_step is cases.life.step
    from cases import Case, CaseError, load_case, predict_life, run_life

    assert (Case, load_case) == (cases.input.loader.Case, cases.input.loader.load_case)
    assert CaseError is cases.input.errors.CaseError and predict_life is cases.life.loop.predict_life
    assert run_life is importlib.import_module("cases.entry.life").run_life


def test_the_life_and_report_packages_keep_the_old_modules_names():
    import cases.life
    import cases.life.loop
    import cases.life.results
    import cases.report.html

    for name in ("predict_life", "LifeRun", "LifePrediction", "run_design", "SECONDS_PER_HOUR", "CRITERIA"):
        assert getattr(cases.life, name) is getattr(cases.life.loop, name)
    assert cases.life.LifePrediction is cases.life.results.LifePrediction
    with pytest.warns(DeprecationWarning, match=r"cases\.report\.render moved to cases\.report\.html\.render"):
        from cases.report import render
    assert render is cases.report.html.render
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = cases.report.no_such_name
