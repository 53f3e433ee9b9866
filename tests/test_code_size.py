"""No class over 200 lines, no function over 60, no module over 400 in the four packages (issue 21,
item 2): measured with ``ast`` on the source (a definition's lines from its ``def`` / ``class`` line,
decorators excluded, to its last statement; a module's lines as the file has them)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("wear", "mesh", "fem", "cases")
LIMITS = {"module": 400, "class": 200, "function": 60}


def sizes(root: Path = ROOT) -> list[tuple[str, str, int]]:
    """(kind, where, lines) of every module, class and function of the packages."""
    out = []
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            text = path.read_text()
            rel = str(path.relative_to(root))
            out.append(("module", rel, len(text.splitlines())))
            for node in ast.walk(ast.parse(text, filename=rel)):
                if isinstance(node, ast.ClassDef):
                    out.append(("class", f"{rel}:{node.name}", node.end_lineno - node.lineno + 1))
                elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    out.append(("function", f"{rel}:{node.name}", node.end_lineno - node.lineno + 1))
    return out


def test_the_measure_counts_lines_of_a_known_source(tmp_path):
    """The measure itself, on a source whose sizes are known by construction."""
    (tmp_path / "cases").mkdir()
    body = "\n".join(f"    x{i} = {i}" for i in range(61))
    (tmp_path / "cases" / "m.py").write_text(f"class A:\n    def f(self):\n{body.replace('    x', '        x')}\n"
                                               f"\n\ndef g():\n{body}\n")
    got = {(k, w.split(":")[-1]): n for k, w, n in sizes(tmp_path)}
    assert got[("function", "f")] == 62 and got[("class", "A")] == 63
    assert got[("function", "g")] == 62 and got[("module", "cases/m.py")] == 63 + 2 + 62



#: issue 21 item 6: what ``ruff format`` pushed past the limits when it was adopted, with its size then
#: ("kind path:name": lines). Paid by the owners this session (split by named steps, then take the line
#: off); the list must reach zero. The test fails on anything over its limit that is not listed, on a
#: listed item that grew beyond its recorded size, and on a listed item back within its limit (stale).
FORMAT_DEBT: dict[str, int] = {}


def over_limits(measured: list[tuple[str, str, int]], debt: dict[str, int]) -> list[str]:
    """What breaks the size rule: over a limit and not in ``debt``, grown past its debt, or a stale debt."""
    seen = {f"{kind} {where}": n for kind, where, n in measured}
    bad = []
    for key, n in seen.items():
        limit = LIMITS[key.split(" ")[0]]
        if n > limit and key not in debt:
            bad.append(f"{key}: {n} lines (limit {limit})")
        elif key in debt and n > debt[key]:
            bad.append(f"{key}: {n} lines, grew past its format debt of {debt[key]} (limit {limit})")
    for key in debt:
        if key not in seen:
            bad.append(f"{key}: in FORMAT_DEBT but no longer there: take it off")
        elif seen[key] <= LIMITS[key.split(" ")[0]]:
            bad.append(f"{key}: {seen[key]} lines, within its limit: take it off FORMAT_DEBT")
    return sorted(bad)


def test_the_debt_check_fails_on_new_grown_and_stale_items():
    """The check itself, on synthetic sizes: each of the three ways to break it, and a clean list."""
    debt = {"function a.py:f": 70, "module b.py": 450, "class c.py:C": 210}
    ok = [("function", "a.py:f", 70), ("module", "b.py", 420), ("class", "c.py:C", 201), ("function", "d.py:g", 60)]
    assert over_limits(ok, debt) == []
    bad = [("function", "a.py:f", 71), ("module", "b.py", 400), ("function", "d.py:g", 61)]
    assert over_limits(bad, debt) == [
        "class c.py:C: in FORMAT_DEBT but no longer there: take it off",
        "function a.py:f: 71 lines, grew past its format debt of 70 (limit 60)",
        "function d.py:g: 61 lines (limit 60)",
        "module b.py: 400 lines, within its limit: take it off FORMAT_DEBT",
    ]


def test_no_definition_exceeds_its_limit():
    assert over_limits(sizes(), FORMAT_DEBT) == []
