"""The scenes a life tracks, one registry: each scene a module, registered here by name.

``operating`` (the bulk's traction under the case's duty, ``cases.scenes.operating``) and ``jam`` (a
lump at the drive's torque limit on the worn edge, ``cases.scenes.jam``). A new scene is one module
with a :class:`Scene` and one :func:`register` call; the life loop, the model choice, the screening,
the results and ``flightlife stress --scene`` read the scenes from here and name none.

What the scenes are built of lives here too: ``models`` (the structural model ladder), ``ladder`` (its
rungs and levels), ``jam_model`` (the jam's open turn), ``drive`` (the torque limit, the jam's load),
``selection`` (the model choice), ``screening`` (the bounds), ``limits``, ``budget`` (a model's cost before
it is built) and ``comfort``.
"""

from __future__ import annotations

from . import jam as _jam  # noqa: E402  (registration order: operating first)
from . import operating as _operating  # noqa: E402
from .base import Criterion, Scene, SceneModel, WearView
from .registry import active, choose_scene, criterion, get, names, primary, register, registered, scene_of, unregister

register(_operating.SCENE)
register(_jam.SCENE)

__all__ = [
    "Criterion",
    "Scene",
    "SceneModel",
    "WearView",
    "active",
    "choose_scene",
    "criterion",
    "get",
    "names",
    "primary",
    "register",
    "registered",
    "scene_of",
    "unregister",
]
