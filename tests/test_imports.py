"""The packages' imports point one way (docs/architecture.md), and no module imports itself
back round a circle.

Every ``import`` and ``from ... import`` in wear/, mesh/, fem/ and cases/ is read with
``ast`` (module level and inside functions alike, since a deferred import still ties
the modules together) and resolved to the project module it names. The rules:

- ``wear`` and ``mesh`` import nothing of the project but themselves;
- ``fem`` imports no ``wear`` and no ``cases`` (the traction arrives as a callable);
- nothing outside ``cases`` imports ``cases``, and inside it only the command layer
  (``cases.cli``, ``cases.commands``) imports the command layer;
- inside ``cases`` the rooms have an order (issue 21 item 5, :data:`ROOMS`): ``input`` < ``scenes`` <
  ``life`` < ``sweep`` = ``uncertainty`` < ``entry`` < ``report`` < ``commands`` = ``cli`` < the package
  itself (``cases/__init__.py``, ``cases/moved.py``); no module imports a higher room (the two rooms
  of one rank may import each other: a sample distribution runs as a sweep, a sweep's design check
  takes a life quantile; the module graph still has no cycle), and every module is in a room;
- the module graph has no cycle (a package's ``__init__`` importing its own submodules is
  the one edge that a submodule may not close: it would be a cycle too).

Imports under ``if TYPE_CHECKING:`` run only for a type checker; they count for the
direction rules but not for cycles.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("wear", "mesh", "fem", "cases")
ALLOWED = {"wear": {"wear"}, "mesh": {"mesh"}, "fem": {"fem", "mesh"}, "cases": set(PACKAGES)}
COMMAND_LAYER = ("cases.cli", "cases.commands")
#: the rooms of ``cases`` and their rank: an import goes to the same rank or lower (docs/architecture.md)
ROOMS = {"input": 0, "scenes": 1, "life": 2, "sweep": 3, "uncertainty": 3, "entry": 4, "report": 5,
         "commands": 6, "cli": 6, "": 7, "moved": 7}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def project_modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST, typing_only: bool = False):
    """(ast node, typing_only) for every import in ``tree``, at any depth."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node, typing_only
        inner = typing_only or (isinstance(node, ast.If) and _is_type_checking(node))
        yield from _imports(node, inner)


def _resolve(name: str, node, modules: dict[str, Path]) -> list[str]:
    """The project modules an import statement in module ``name`` loads (empty: not ours)."""
    is_pkg = modules[name].name == "__init__.py"
    if isinstance(node, ast.Import):
        targets = [a.name for a in node.names]
        return [t for t in targets if t.split(".")[0] in PACKAGES]
    if node.level:
        base = name.split(".") if is_pkg else name.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        mod = ".".join(base + ([node.module] if node.module else []))
    else:
        mod = node.module or ""
    if mod.split(".")[0] not in PACKAGES:
        return []
    out = []
    for alias in node.names:
        sub = f"{mod}.{alias.name}"
        out.append(sub if sub in modules else mod)
    return out


def import_graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(all edges, run-time edges): module -> the project modules it imports."""
    modules = project_modules()
    every, runtime = {}, {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        every[name], runtime[name] = set(), set()
        for node, typing_only in _imports(tree):
            for target in _resolve(name, node, modules):
                if target != name:
                    every[name].add(target)
                    if not typing_only:
                        runtime[name].add(target)
    return every, runtime


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a list of modules (first == last), or None."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_the_walk_sees_deferred_imports():
    """The walk must see imports inside functions (most of cases/ imports that way)."""
    every, _ = import_graph()
    assert "cases.entry.life" in every["cases.commands.life"]  # inside run()
    assert "fem" in every["cases.scenes.models"]                    # module level
    assert "cases.life" in every["cases.report.life"]        # under TYPE_CHECKING
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_imports_point_one_way():
    every, _ = import_graph()
    bad = sorted(f"{src} imports {dst}" for src, dsts in every.items() for dst in dsts
                 if dst.split(".")[0] not in ALLOWED[src.split(".")[0]]
                 or (dst.startswith(COMMAND_LAYER) and not src.startswith(COMMAND_LAYER)))
    assert bad == []


def room(module: str) -> str | None:
    """The room of a ``cases`` module (``""``: the package itself), None for a module in none."""
    parts = module.split(".")
    name = parts[1] if len(parts) > 1 else ""
    return name if name in ROOMS else None


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """Every import inside ``cases`` to a higher room, and every ``cases`` module in no room."""
    bad = [f"{src}: in no room of {sorted(ROOMS)}" for src in graph
           if src.split(".")[0] == "cases" and room(src) is None]
    for src, dsts in graph.items():
        if src.split(".")[0] != "cases" or room(src) is None:
            continue
        for dst in dsts:
            if dst.split(".")[0] == "cases" and room(dst) is not None and ROOMS[room(dst)] > ROOMS[room(src)]:
                bad.append(f"{src} ({room(src)}) imports {dst} ({room(dst)}), a higher room")
    return sorted(bad)


def test_the_room_check_sees_an_upward_import():
    """The check itself, on a synthetic graph: a planted upward import and a stray module fail."""
    graph = {"cases.input.loader": {"cases.input.schema", "wear"}, "cases.life.loop": {"cases.scenes.models"},
             "cases.sweep.run": {"cases.uncertainty.sampling"}, "cases.commands.life": {"cases.entry.life"}}
    assert upward_imports(graph) == []
    graph["cases.input.loader"].add("cases.uncertainty.distributions")  # the loader's old import back up
    graph["cases.stray"] = set()
    assert upward_imports(graph) == [
        "cases.input.loader (input) imports cases.uncertainty.distributions (uncertainty), a higher room",
        f"cases.stray: in no room of {sorted(ROOMS)}"]


def test_rooms_point_down():
    every, _ = import_graph()
    assert upward_imports(every) == []


def test_no_import_cycle():
    _, runtime = import_graph()
    assert find_cycle(runtime) is None


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def test_no_private_name_is_used_across_modules():
    """``from x import _name`` or ``module._name`` ties a module to another's internals
    (benchmarks included); so does ``obj._field`` on anything but ``self`` / ``cls``."""
    bad = []
    for path in sorted(p for d in (*PACKAGES, "bench") for p in (ROOT / d).rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node, _ in _imports(tree):
            if isinstance(node, ast.ImportFrom) and node.module != "__future__":
                bad += [f"{path.relative_to(ROOT)}: {a.name}" for a in node.names if _private(a.name)]
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _private(node.attr):
                owner = node.value.id if isinstance(node.value, ast.Name) else None
                # args: the CLI's own argparse namespace; os._exit, sys._getframe: the standard library's
                if owner not in ("self", "cls", "args", "os", "sys"):
                    bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: .{node.attr}")
    assert bad == []
