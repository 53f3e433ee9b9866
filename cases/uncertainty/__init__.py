"""Life as a distribution: uncertain inputs, QMC samples, statistics, Sobol indices and
Bayesian updating from inspections. See ``docs/uncertainty.md``.

Modules (imported where used; the ``[uncertainty]`` table's distributions are read with the case, in
``cases.input.distributions``; the figures are ``cases.report.samples_plots``):

- ``sampling``: the seeded scrambled Sobol' design (the sample and the Saltelli matrices);
- ``scaling``: the exact time scaling of a life by the wear-rate keys, and the grouping of
  samples that share a geometry;
- ``run``: the groups as sweep designs on the sweep executors, resumable;
- ``wear_trips``: every sample's wear and geometric trip times, exactly, without a solve;
- ``surrogate``: the structural trip times fitted over the geometry keys from full lives at anchors,
  its errors measured; ``lives``: which of the two a distribution runs (every group's life, or the fit);
- ``statistics``: quantiles, P(fail by H), governing shares, Sobol indices;
- ``update``: inspections, the gauge likelihood, the posterior, the remaining life;
- ``quantile``: the life at a quantile of the prior (a design check's life);
- ``readings``, ``posterior``, ``analysis``: the readings' likelihood, the posterior, the distribution
  in one call.

A room of rank ``sweep``'s (``tests/test_imports.py``): below the entries, reports and commands.
"""
