"""The one matplotlib set-up of every plot the package writes: the file-only Agg backend
(no display needed, also on a cluster worker), imported only when a plot is drawn.

:func:`figure` is the cheaper of the two (docs/benchmarks.md): a ``matplotlib.figure.Figure`` that
``savefig`` renders with Agg, without ``matplotlib.pyplot`` (its backend machinery and figure manager)
and without a layout engine (each plot places its axes once, ``fig.subplots_adjust``). The life run's
plots use it."""

from __future__ import annotations

from collections.abc import Callable
from functools import wraps
from typing import Any

#: rcParams every plot of :func:`figure` is drawn under: a title at the top of its axes (``axes.titley``
#: set, so matplotlib does not measure every tick label of the axes and their twins to lift it above
#: top ticks, which these plots have none of).
RC = {"axes.titley": 1.0}


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure(figsize: tuple[float, float], **kw) -> Any:
    """A ``matplotlib.figure.Figure`` of ``figsize`` inches, drawn by Agg on ``savefig`` (no pyplot, no
    layout engine: place its axes with ``subplots_adjust``)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, **kw)


def drawn(plot: Callable) -> Callable:
    """``plot`` (a function that builds and saves a :func:`figure`) run under :data:`RC`."""

    @wraps(plot)
    def under_rc(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context(RC):
            return plot(*args, **kwargs)

    return under_rc


def preload() -> None:
    """Import what :func:`figure` and its ``savefig`` to PNG need (before a fork shares it: ``cases.beside``)."""
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401


def colormap(name: str) -> Any:
    """The registered colour map ``name`` (``matplotlib.colormaps``; no pyplot)."""
    import matplotlib

    return matplotlib.colormaps[name]
