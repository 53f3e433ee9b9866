"""The one matplotlib set-up of every plot the package writes: the file-only Agg backend
(no display needed, also on a cluster worker), imported only when a plot is drawn."""

from __future__ import annotations


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
