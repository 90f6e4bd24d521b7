"""Typed building of dataclasses from YAML data: unknown keys, wrong types and missing
fields become one-line EngineErrors that name the field path and the scene line.

Supported field types: bool, int, float, str, Literal[...], tuple[float, ...] of fixed
length (stored as numpy arrays), list[T], dict[str, T], T | None and nested dataclasses.
"""

from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from typing import Any, Literal, get_args, get_origin

from engine.errors import EngineError


class Lines:
    """Where each value came from: a scene file and a line lookup by field path."""

    def __init__(self, file: str, table: dict[tuple, int] | None = None):
        self.file = file
        self.table = table or {}

    def line(self, path: tuple) -> int | None:
        """The line of `path`, or of its nearest ancestor that has one."""
        path = tuple(path)
        while path:
            if path in self.table:
                return self.table[path]
            path = path[:-1]
        return self.table.get((), None)

    def error(self, path: tuple, message: str) -> EngineError:
        return EngineError(message, self.file, self.line(path))


def dotted(path: tuple) -> str:
    """`('entities', 'box', 'transform')` -> `entities.box.transform`."""
    return ".".join(str(p) for p in path) or "<scene>"


def _type_name(tp: Any) -> str:
    if isinstance(tp, type):
        return tp.__name__
    return str(tp).replace("typing.", "")


def _hints(cls: type) -> dict[str, Any]:
    cache = cls.__dict__.get("__schema_hints__")
    if cache is None:
        cache = typing.get_type_hints(cls)
        cls.__schema_hints__ = cache
    return cache


def build(cls: type, data: Any, path: tuple, lines: Lines) -> Any:
    """Make a `cls` dataclass from a mapping, checking every key and value."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise lines.error(path, f"{dotted(path)}: expected a mapping, got {_describe(data)}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    hints = _hints(cls)
    unknown = [k for k in data if k not in fields]
    if unknown:
        known = ", ".join(fields) or "none"
        raise lines.error(
            path + (unknown[0],),
            f"{dotted(path)}: unknown key '{unknown[0]}' (known: {known})",
        )
    kwargs = {}
    for name, f in fields.items():
        if name in data:
            kwargs[name] = coerce(data[name], hints[name], path + (name,), lines)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise lines.error(path, f"{dotted(path)}: missing required key '{name}'")
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:  # __post_init__ checks; "FIELD ..." points at FIELD
        first = str(exc).replace(":", " ").split(" ", 1)[0]
        where = path + (first,) if first in data else path
        raise lines.error(where, f"{dotted(path)}: {exc}") from None


def _describe(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return f"{type(value).__name__} {value!r}"


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def coerce(value: Any, tp: Any, path: tuple, lines: Lines) -> Any:
    """Check `value` against the type hint `tp`, converting where YAML is looser."""
    origin = get_origin(tp)
    where = dotted(path)
    if origin in (typing.Union, types.UnionType):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        rest = [a for a in args if a is not type(None)]
        if len(rest) == 1:
            return coerce(value, rest[0], path, lines)
        for a in rest:
            try:
                return coerce(value, a, path, lines)
            except EngineError:
                continue
        raise lines.error(path, f"{where}: expected {_type_name(tp)}, got {_describe(value)}")
    if tp is Any:
        return value
    if dataclasses.is_dataclass(tp):
        return build(tp, value, path, lines)
    if origin is Literal:
        choices = get_args(tp)
        if value not in choices:
            opts = ", ".join(repr(c) for c in choices)
            raise lines.error(path, f"{where}: expected one of {opts}, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise lines.error(path, f"{where}: expected true or false, got {_describe(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise lines.error(path, f"{where}: expected an integer, got {_describe(value)}")
        return value
    if tp is float:
        if isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
            value = float(value)  # YAML 1.1 reads 1e-10 (no dot) as a string
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise lines.error(path, f"{where}: expected a number, got {_describe(value)}")
        if not math.isfinite(value):
            raise lines.error(path, f"{where}: expected a finite number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise lines.error(path, f"{where}: expected a string, got {_describe(value)}")
        return value
    if origin is tuple:
        import numpy as np

        args = get_args(tp)
        n = len(args)
        if not isinstance(value, list) or len(value) != n:
            raise lines.error(path, f"{where}: expected a list of {n} numbers, got {_describe(value)}")
        items = [coerce(v, float, path + (i,), lines) for i, v in enumerate(value)]
        return np.array(items, dtype=np.float64)
    if origin is list:
        (item,) = get_args(tp)
        if not isinstance(value, list):
            raise lines.error(path, f"{where}: expected a list, got {_describe(value)}")
        return [coerce(v, item, path + (i,), lines) for i, v in enumerate(value)]
    if origin is dict:
        _, item = get_args(tp)
        if not isinstance(value, dict):
            raise lines.error(path, f"{where}: expected a mapping, got {_describe(value)}")
        return {str(k): coerce(v, item, path + (k,), lines) for k, v in value.items()}
    raise TypeError(f"schema: unsupported field type {tp!r} at {where}")
