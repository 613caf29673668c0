"""Layering of the Python package: no import cycles among wheelrail's modules.

Every ``import`` in every module of the installed package counts, including the ones inside
functions (a lazy import hides a cycle from the interpreter, not from a reader).
"""

from __future__ import annotations

import ast
import os

import wheelrail

ROOT = os.path.dirname(wheelrail.__file__)


def _modules() -> dict[str, str]:
    return {
        name[:-3]: os.path.join(ROOT, name)
        for name in sorted(os.listdir(ROOT))
        if name.endswith(".py") and name not in ("__init__.py", "__main__.py")
    }


def import_graph() -> dict[str, set[str]]:
    """``{module: modules of wheelrail it imports}`` from the source's ``ast``."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        with open(path, encoding="utf-8") as handle:
            tree = ast.parse(handle.read(), path)
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.ImportFrom):
                if node.level == 1 and node.module is None:  # from . import x, y
                    targets = [a.name for a in node.names]
                elif node.level == 1:  # from .x import y
                    targets = [node.module.split(".")[0]]
                elif node.level == 0 and (node.module or "").startswith("wheelrail."):
                    targets = [node.module.split(".")[1]]
            elif isinstance(node, ast.Import):
                targets = [
                    a.name.split(".")[1] for a in node.names if a.name.startswith("wheelrail.")
                ]
            graph[name].update(t for t in targets if t in modules and t != name)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle ``[a, b, ..., a]`` of ``graph``, or None (depth-first search, three colours)."""
    state = dict.fromkeys(graph, 0)  # 0 new, 1 on the current path, 2 done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state[nxt] == 1:
                return path[path.index(nxt) :] + [nxt]
            if state[nxt] == 0:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if state[node] == 0:
            found = visit(node)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_cycles():
    # the checker itself, on graphs with a known answer
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"b2"}, "b2": {"b"}}) == ["b", "b2", "b"]


def test_the_graph_sees_lazy_imports():
    graph = import_graph()
    # reproduce imports figures inside reproduce(), only when figures are asked for
    assert "figures" in graph["reproduce"]
    assert {"validation", "paper"} <= graph["simulation"] | graph["validation"]


def test_no_import_cycles_among_wheelrail_modules():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])
