"""Life as a distribution: uncertain inputs, QMC samples, statistics, Sobol indices and
Bayesian updating from inspections. See ``docs/uncertainty.md``.

Modules (imported where used; the ``[uncertainty]`` table's distributions are read with the case, in
``cases.input.distributions``; the figures are ``cases.report.samples_plots``):

- ``sampling``: the seeded scrambled Sobol' design (the sample and the Saltelli matrices);
- ``scaling``: the exact time scaling of a life by the wear-rate keys, and the grouping of
  samples that share a geometry;
- ``run``: the groups as sweep designs on the sweep executors, resumable;
- ``statistics``: quantiles, P(fail by H), governing shares, Sobol indices;
- ``update``: inspections, the gauge likelihood, the posterior, the remaining life;
- ``quantile``: the life at a quantile of the prior (a design check's life);
- ``readings``, ``posterior``, ``analysis``, ``runners``: the readings' likelihood, the posterior, the
  distribution as a sweep, the runners of its designs.

A room of rank ``sweep``'s (``tests/test_imports.py``): below the entries, reports and commands.
"""
