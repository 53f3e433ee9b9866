"""What turns files into a validated :class:`cases.Case`: the schema (``schema``: every key, its range
and default), the loader (``loader``: TOML, ``base =`` variants, ``--set`` overrides), the one place a
case becomes the parameter objects of ``wear``, ``mesh`` and ``fem`` (``adapters``), the input files
and output paths (``paths``), the user error (``errors.CaseError``), the calibrated constants
(``calibrated``, ``rolled``), the ``[requirements]`` and ``[uncertainty]`` tables (``requirements``,
``distributions``) and the gauge readings of an inspection (``inspection``).

The lowest room of ``cases``: it imports no other room (``tests/test_imports.py``).
"""
