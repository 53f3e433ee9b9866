"""Old module paths keep working (issue 21 item 5): ``cases/`` went into rooms (``input``, ``scenes``,
``life``, ``sweep``, ``uncertainty``, ``entry``, ``report``, ``commands``). Importing a module by its
old dotted path (``cases.life_step``, ``cases.loader``, ``cases.uncertainty.distributions``, ...) gives
the module at its new path, the same object, with a DeprecationWarning naming that path.
``cases.life`` and ``cases.report`` are packages now: ``cases.life`` re-exports the loop's names,
``cases.report`` the old HTML module's (``cases.report.html``) with a warning.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings

#: old dotted module -> its new one
MOVED = {
    "cases.adapters": "cases.input.adapters",
    "cases.budget": "cases.scenes.budget",
    "cases.calibrated": "cases.input.calibrated",
    "cases.comfort": "cases.scenes.comfort",
    "cases.design_metrics": "cases.sweep.design_metrics",
    "cases.drive": "cases.scenes.drive",
    "cases.errors": "cases.input.errors",
    "cases.inspection": "cases.input.inspection",
    "cases.jam": "cases.scenes.jam_model",
    "cases.life_entry": "cases.entry.life",
    "cases.life_quantile": "cases.uncertainty.quantile",
    "cases.life_report": "cases.report.life",
    "cases.life_results": "cases.life.results",
    "cases.life_samples_entry": "cases.entry.samples",
    "cases.life_step": "cases.life.step",
    "cases.limits": "cases.scenes.limits",
    "cases.loader": "cases.input.loader",
    "cases.models": "cases.scenes.models",
    "cases.outputs": "cases.report.outputs",
    "cases.pareto": "cases.report.pareto",
    "cases.paths": "cases.input.paths",
    "cases.plan": "cases.life.plan",
    "cases.plotting": "cases.report.plotting",
    "cases.process": "cases.commands.process",
    "cases.requirements": "cases.input.requirements",
    "cases.rolled": "cases.input.rolled",
    "cases.schema": "cases.input.schema",
    "cases.screening": "cases.scenes.screening",
    "cases.selection": "cases.scenes.selection",
    "cases.study": "cases.report.study",
    "cases.sweep.design_check": "cases.report.design_check",
    "cases.sweep.plots": "cases.report.sweep_plots",
    "cases.trend_plot": "cases.report.trend_plot",
    "cases.uncertainty.distributions": "cases.input.distributions",
    "cases.uncertainty.plots": "cases.report.samples_plots",
}


class AliasLoader(importlib.abc.Loader):
    """Loads an old path as the module at its new one (the very object in ``sys.modules``)."""

    def __init__(self, new: str):
        self.new = new
        self.spec = None

    def create_module(self, spec):
        warnings.warn(f"{spec.name} moved to {self.new}: import {self.new}", DeprecationWarning, stacklevel=2)
        module = importlib.import_module(self.new)
        self.spec = module.__spec__
        return module

    def exec_module(self, module) -> None:
        """Nothing to run (the new module ran when it was imported): its own spec back, which the import
        system set to the old name's."""
        module.__spec__ = self.spec


class MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the old paths of :data:`MOVED` only; every other name is left to the next finder."""

    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        return None if new is None else importlib.machinery.ModuleSpec(fullname, AliasLoader(new))


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, MovedFinder())
