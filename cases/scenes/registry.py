"""The registry of scenes: each scene registered by name, in order (``cases.scenes`` registers the
shipped ones). It imports no scene, so any module may read it."""

from __future__ import annotations

from .base import Criterion, Scene

_REGISTRY: dict[str, Scene] = {}
#: criterion name -> (its scene's name, the criterion), rebuilt on every (un)registration: the life loop
#: asks ``scene_of`` and ``criterion`` hundreds of times per life (issue 24)
_BY_CRITERION: dict[str, tuple[str, Criterion]] = {}


def _index() -> None:
    _BY_CRITERION.clear()
    _BY_CRITERION.update({c.name: (s.name, c) for s in _REGISTRY.values() for c in s.criteria})


def register(scene: Scene) -> Scene:
    """Add ``scene`` (after those registered so far: the criteria's order in every output)."""
    if scene.name in _REGISTRY:
        raise ValueError(f"scene {scene.name!r} is registered already")
    taken = {c.name for s in _REGISTRY.values() for c in s.criteria}
    clash = [c.name for c in scene.criteria if c.name in taken]
    if clash:
        raise ValueError(f"scene {scene.name!r}: criterion {clash[0]!r} belongs to another scene")
    _REGISTRY[scene.name] = scene
    _index()
    return scene


def unregister(name: str) -> None:
    """Remove the scene ``name`` (a test's own scene, once the test is done)."""
    del _REGISTRY[name]
    _index()


def registered() -> tuple[Scene, ...]:
    """Every registered scene, in registration order."""
    return tuple(_REGISTRY.values())


def names() -> tuple[str, ...]:
    return tuple(_REGISTRY)


def get(name: str) -> Scene:
    """The scene ``name``; a one-line user error naming the registered ones for any other."""
    if name not in _REGISTRY:
        from ..input.errors import CaseError

        raise CaseError(f"--scene = {name!r}: allowed one of {', '.join(_REGISTRY)}")
    return _REGISTRY[name]


def choose_scene(case, scene: str, pinned=None):
    """The model of one scene (its ``choose``): ``operating`` by ``cases.scenes.selection.choose``, ``jam`` by
    ``cases.scenes.jam`` (never a sector; a pinned model is refused there)."""
    return get(scene).choose(case, pinned)


def primary() -> Scene:
    """The first scene: always on, the one ``--model`` pins and the prediction's ``model`` names."""
    return next(iter(_REGISTRY.values()))


def active(case) -> tuple[Scene, ...]:
    """The scenes the case runs."""
    return tuple(s for s in _REGISTRY.values() if s.enabled(case))


def scene_of(criterion: str) -> str | None:
    """The name of the scene the criterion belongs to (None: no registered scene's)."""
    hit = _BY_CRITERION.get(criterion)
    return hit[0] if hit is not None else None


def criterion(name: str) -> Criterion:
    """The registered criterion ``name`` (KeyError: none of that name)."""
    return _BY_CRITERION[name][1]
