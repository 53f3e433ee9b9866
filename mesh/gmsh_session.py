"""Gmsh's global state, owned by a context manager.

Gmsh is a process-wide singleton. :func:`gmsh_session` initialises it (quiet,
no config files, no SIGINT handler so it also works off the main thread's
signal machinery and in worker processes), adds a fresh model, and on exit
removes the model and finalises Gmsh, even when the body raises. If Gmsh was
already initialised by the caller, the session only adds and removes its own
model, makes the caller's model current again and leaves Gmsh initialised.
"""

from __future__ import annotations

import itertools
import threading
from contextlib import contextmanager

import gmsh

_LOCK = threading.RLock()  # one Gmsh user per process at a time
_COUNTER = itertools.count()


@contextmanager
def gmsh_session(name: str = "flight", threads: int = 1):
    """``with gmsh_session() as g:`` yields the ``gmsh`` module with a fresh current model."""
    with _LOCK:
        owner = not gmsh.isInitialized()
        if owner:
            gmsh.initialize([], readConfigFiles=False, run=False, interruptible=False)
        model = f"{name}-{next(_COUNTER)}"
        previous = None if owner else gmsh.model.getCurrent()
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.Verbosity", 1)
            gmsh.option.setNumber("General.NumThreads", threads)
            gmsh.model.add(model)
            yield gmsh
        finally:
            try:
                if model in gmsh.model.list():
                    gmsh.model.setCurrent(model)
                    gmsh.model.remove()
                if previous is not None and previous in gmsh.model.list():
                    gmsh.model.setCurrent(previous)
            finally:
                if owner:
                    gmsh.finalize()
