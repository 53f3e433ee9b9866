"""One module per ``flightlife`` subcommand.

Each module defines ``HELP`` (one line), ``add_arguments(parser)`` and
``run(args) -> int``. ``cases.cli.COMMANDS`` lists them; modules are imported
only when their command runs, so ``flightlife wear`` never loads gmsh or VTK. ``process``: the command
process's policy (memory, BLAS threads). The top room of ``cases``: the commands parse, call the library
(``cases.run_life``, ...), print and write.
"""
