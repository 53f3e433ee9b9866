"""The library's entries, the answer the CLI gives: ``life.run_life`` (``cases.run_life``: model choice
and error estimate, restart from inspections, design check, plan, warnings; ``LifeResult.summary()`` is
``flightlife life --json``) and ``samples.run_life_samples`` (``cases.run_life_samples``, the same for
``--samples``). Above the life loop, the sweeps and the uncertainty, which they call; below the reports
and the commands.
"""
