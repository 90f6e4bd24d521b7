"""Safe YAML loading that remembers the line of every mapping key and list item, so
errors can say `FILE:LINE`. Only plain data (yaml.safe_load's types) is built."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from engine.core.schema import Lines
from engine.errors import EngineError

_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MAX_NODES = 100_000  # values a file may expand to: aliases nested nine deep make 9**9


class _Budget:
    """Counts the values built, so an alias bomb stops in well under a second."""

    def __init__(self, file: str, limit: int):
        self.file, self.left, self.limit = file, limit, limit

    def take(self, node: yaml.Node) -> None:
        self.left -= 1
        if self.left < 0:
            raise EngineError(f"the file expands to more than {self.limit:,} values (YAML aliases "
                              f"repeating one another?); refusing to build it", self.file,
                              node.start_mark.line + 1)


def load(text: str, file: str, max_nodes: int = MAX_NODES) -> tuple[Any, Lines]:
    """Parse YAML text into plain data and a line table keyed by field path (at most
    `max_nodes` values, aliases expanded)."""
    table: dict[tuple, int] = {}
    try:
        node = yaml.compose(text, Loader=_Base)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        line = mark.line + 1 if mark else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise EngineError(f"YAML syntax error: {problem}", file, line) from None
    if node is None:
        return None, Lines(file, table)
    loader = _Base("")
    try:
        data = _build(node, (), table, loader, _Budget(file, max_nodes))
    finally:
        loader.dispose()
    return data, Lines(file, table)


def load_file(path: str | Path, what: str = "file") -> tuple[Any, Lines]:
    """Read and parse a YAML file; a missing or unreadable file is an EngineError."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise EngineError(f"{what} not found", str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise EngineError(f"cannot read {what}: {exc}", str(path)) from None
    return load(text, str(path))


def _build(node: yaml.Node, path: tuple, table: dict, loader, budget: _Budget) -> Any:
    budget.take(node)
    file = budget.file
    table[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        try:
            loader.flatten_mapping(node)  # `<<: *defaults` merge keys
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None) or node.start_mark
            raise EngineError(f"bad merge key: {exc.problem}", file, mark.line + 1) from None
        out: dict = {}
        for key_node, value_node in node.value:
            key = _build(key_node, path + ("<key>",), {}, loader, budget)
            if isinstance(key, list | dict):
                raise EngineError("a mapping key must be a plain value", file,
                                  key_node.start_mark.line + 1)
            if key in out:
                raise EngineError(f"duplicate key '{key}'", file, key_node.start_mark.line + 1)
            out[key] = _build(value_node, path + (key,), table, loader, budget)
            table[path + (key,)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(n, path + (i,), table, loader, budget) for i, n in enumerate(node.value)]
    try:
        return loader.construct_object(node, deep=True)
    except yaml.YAMLError as exc:  # its text goes on to a second line, `in "<unicode string>", ...`
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise EngineError(f"bad value: {problem}", file, node.start_mark.line + 1) from None
    except (ValueError, TypeError, AttributeError, OverflowError, IndexError, KeyError) as exc:  # `!!int x`, `!!float`
        tag = node.tag.rsplit(":", 1)[-1]
        raise EngineError(f"bad value: {node.value!r} is not a valid {tag} ({type(exc).__name__})", file,
                          node.start_mark.line + 1) from None
