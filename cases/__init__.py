"""Cases and their scenes: case files, their schema and validation, the life loop over the case's
scenes (``cases.scenes``), and the library entries the commands call.

``cases.run_life(case, overrides)`` gives the answer ``flightlife life`` prints (its ``summary()`` is the
``--json`` dict), ``cases.run_life_samples`` the same for ``--samples``, ``cases.predict_life`` the bare
prediction. ``cases`` is the top of the import graph: it wires ``wear`` (physics), ``mesh`` (geometry) and
``fem`` (elasticity) together. Nothing below imports it.

Rooms, each importing only those before it (docs/architecture.md, ``tests/test_imports.py``): ``input``
(files to a validated ``Case``), ``scenes``, ``life`` (the loop), ``sweep`` and ``uncertainty``, ``entry``
(``run_life``, ``run_life_samples``), ``report``, ``commands`` and ``cli``. The module paths before the
rooms (``cases.loader``, ``cases.life_step``, ...) still import, with a warning naming the new path
(``cases.moved``).
"""

from . import moved
from .input.errors import CaseError
from .input.loader import Case, DutyPoint, load_case

moved.install()  # the old module paths (cases.loader, cases.life_step, ...) resolve, with a warning


def __getattr__(name: str):
    """The library's entries, imported when first used (a bare ``import cases`` stays light)."""
    if name in ("run_life", "LifeResult"):
        from .entry import life as life_entry

        return getattr(life_entry, name)
    if name in ("run_life_samples", "SamplesResult"):
        from .entry import samples as life_samples_entry

        return getattr(life_samples_entry, name)
    if name == "predict_life":
        from .life import predict_life

        return predict_life
    if f"cases.{name}" in moved.MOVED:  # an old module as an attribute: cases.loader, cases.life_step, ...
        import importlib

        return importlib.import_module(f"cases.{name}")
    raise AttributeError(f"module 'cases' has no attribute {name!r}")


__all__ = [
    "Case",
    "CaseError",
    "DutyPoint",
    "LifeResult",
    "load_case",
    "SamplesResult",
    "predict_life",
    "run_life",
    "run_life_samples",
]
