"""What a run leaves behind: ``outputs`` (an output folder complete or not at all, the JSON writer),
``plotting`` (the one matplotlib set-up), ``pareto`` (the one Pareto front), ``life`` (a life's summary,
history, ParaView files and plots: ``write_outputs``), ``html`` (the one self-contained ``report.html``
of a life, ``--samples`` or sweep run), ``trend_plot`` (the thickness trend with the readings),
``sweep_plots`` and ``samples_plots`` (a sweep's and a distribution's figures), ``design_check`` (a
design check's answer and files), ``study`` (error against cost of the model ladder) and ``study_outputs``
(its files).

Above the life loop, the sweeps, the uncertainty and the entries; below the commands. Before issue 21
item 5 ``cases.report`` was the HTML module: its names still resolve here, with a DeprecationWarning
naming ``cases.report.html``.
"""


def __getattr__(name: str):
    """An old ``cases.report.<name>`` of the HTML module: ``cases.report.html.<name>``, with a warning."""
    import importlib
    import warnings

    html = None if name.startswith("_") else importlib.import_module("cases.report.html")
    if html is None or not hasattr(html, name):
        raise AttributeError(f"module 'cases.report' has no attribute {name!r}")
    warnings.warn(f"cases.report.{name} moved to cases.report.html.{name}", DeprecationWarning, stacklevel=2)
    return getattr(html, name)
