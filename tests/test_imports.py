"""The import graph of engine/, read with ast: no two packages import each other, even
through others (dependencies point one way, docs/design.md), and no module takes a
private name (`_x`) from another. Imports under `if TYPE_CHECKING:` are annotations only
and do not count; imports inside functions (lazy ones) do."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

ENGINE = Path(__file__).resolve().parents[1] / "engine"

# Package pairs that import each other today and whose modules another branch owns: the
# modules named still import engine.assets.model at run time only for their annotations.
# An entry that no longer closes a cycle fails the test, so it cannot outlive its cause.
KNOWN_CYCLES: dict[frozenset[str], str] = {}   # a pair allowed to import each other, with why


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ENGINE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_of(module: str) -> str | None:
    """engine.X for a module in the package engine/X/, None for the root's face."""
    parts = module.split(".")
    if len(parts) < 2 or not (ENGINE / parts[1]).is_dir():
        return None
    return ".".join(parts[:2])


def is_module(name: str) -> bool:
    path = ENGINE.parent.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def runtime_nodes(tree: ast.AST):
    """Every node except those under `if TYPE_CHECKING:`."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking(child):
                stack.extend(child.orelse)
            else:
                stack.append(child)


def imports(path: Path):
    """(line, target module, imported name or None, local alias) of each engine import."""
    module = module_name(path)
    here = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "engine":
                    yield node.lineno, a.name, None, a.asname
        elif isinstance(node, ast.ImportFrom):
            base = here[:len(here) - node.level + 1] if node.level else []
            target = ".".join(base + ([node.module] if node.module else []))
            if target.split(".")[0] == "engine":
                for a in node.names:
                    yield node.lineno, target, a.name, a.asname or a.name


def scan():
    """The package graph {package: {package: [where]}} and the private names taken."""
    graph: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
    private = []
    for path in sorted(ENGINE.rglob("*.py")):
        module, rel = module_name(path), path.relative_to(ENGINE.parent)
        aliases = {}
        for line, target, name, alias in imports(path):
            full = f"{target}.{name}" if name and is_module(f"{target}.{name}") else target
            if name and name.startswith("_") and not name.startswith("__"):
                private.append(f"{rel}:{line}: {name} from {target}")
            if name is None or full != target:
                aliases[alias or full] = full
            src, dst = package_of(module), package_of(full)
            if src and dst and src != dst:
                graph[src][dst].append(f"{rel}:{line} imports {full}")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and node.attr.startswith("_")
                    and not node.attr.startswith("__") and aliases[node.value.id] != module):
                private.append(f"{rel}:{node.lineno}: {node.value.id}.{node.attr}")
    return graph, private


def cycles(graph) -> list[list[str]]:
    """The strongly connected components of more than one package (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_scan_sees_the_engine_and_its_lazy_imports():
    graph, _ = scan()
    assert {"engine.run", "engine.graphics", "engine.animation", "engine.core"} <= set(graph)
    # runner opens its window lazily, inside a function: the scan still sees it
    assert any("engine/run/runner.py" in w for w in graph["engine.run"]["engine.graphics"])


def test_cycle_finder_finds_a_cycle_through_three_packages():
    graph = {"a": {"b": []}, "b": {"c": []}, "c": {"a": []}, "d": {"a": []}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b": []}, "b": {}}) == []


def test_no_package_cycle():
    graph, _ = scan()
    found = [c for c in cycles(graph) if frozenset(c) not in KNOWN_CYCLES]
    lines = []
    for comp in found:
        for a in comp:
            for b in comp:
                lines += graph[a].get(b, [])[:3]
    assert not found, "package cycles " + str(found) + ":\n" + "\n".join(lines)
    stale = [sorted(k) for k in KNOWN_CYCLES if not any(k <= set(c) for c in cycles(graph))]
    assert not stale, f"KNOWN_CYCLES lists pairs that no longer form a cycle: {stale}; delete them"


def test_no_private_name_imported_across_modules():
    _, private = scan()
    assert not private, "private names used across modules:\n" + "\n".join(private)


def module_graph(package: str) -> dict[str, dict[str, list[str]]]:
    """{module: {module: [where]}} inside one package (engine/<package>), lazy imports too."""
    graph: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted((ENGINE / package).glob("*.py")):
        module, rel = module_name(path), path.relative_to(ENGINE.parent)
        for line, target, name, _ in imports(path):
            full = f"{target}.{name}" if name and is_module(f"{target}.{name}") else target
            if full.startswith(f"engine.{package}.") and full != module:
                graph[module][full].append(f"{rel}:{line} imports {full}")
    return graph


def test_no_module_cycle_inside_physics():
    """engine/physics's modules import one way, lazily or not (issue 23: the solvers once
    imported each other)."""
    graph = module_graph("physics")
    assert "engine.physics.contacts" in graph["engine.physics.step"]   # the scan sees the lazy import
    found = cycles(graph)
    lines = [w for comp in found for a in comp for b in comp for w in graph[a].get(b, [])[:2]]
    assert not found, "module cycles in engine/physics " + str(found) + ":\n" + "\n".join(lines)
