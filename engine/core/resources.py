"""Resources: what the engine and its plugins keep for a run, one value per type (Bevy's
resources). A plugin inserts a value of its own type and looks it up by that type
(`app.resources[PickState]`, `app.resources.get(PickState)`) or by the type's name as an
attribute (`app.resources.picking`: the class's `resource_name`, else its name in
snake_case). A string finds a typed value by its name (`app.resources["physics"]`), and
values kept under a plain string key (`resources["mine"] = ...`) are found that way."""

from __future__ import annotations

import re
from typing import Any, TypeVar

T = TypeVar("T")
_MISSING = object()


def resource_name(kind: type) -> str:
    """A type's attribute name: its `resource_name`, else its class name in snake_case."""
    named = getattr(kind, "resource_name", None)
    return named if isinstance(named, str) else re.sub(r"(?<!^)(?=[A-Z])", "_", kind.__name__).lower()


class Resources:
    """One value per type (and, for now, values under plain string keys)."""

    def __init__(self) -> None:
        self._typed: dict[type, Any] = {}
        self._names: dict[str, type] = {}
        self._strings: dict[str, Any] = {}

    def insert(self, value: T) -> T:
        """Keep `value` as the resource of its type (replacing the one before); returns it."""
        kind = type(value)
        self._typed[kind] = value
        self._names[resource_name(kind)] = kind
        return value

    def remove(self, key: type | str, default: Any = _MISSING) -> Any:
        """Take out and return the resource of type (or name) `key`; KeyError if absent
        and no default is given."""
        kind = self._kind(key)
        if kind is not None and kind in self._typed:
            self._names.pop(resource_name(kind), None)
            return self._typed.pop(kind)
        if isinstance(key, str) and key in self._strings:
            return self._strings.pop(key)
        if default is _MISSING:
            raise KeyError(self._missing(key))
        return default

    pop = remove

    def get(self, key: type[T] | str, default: Any = None) -> T | Any:
        """The resource of type (or name) `key`, else `default`."""
        kind = self._kind(key)
        if kind is not None and kind in self._typed:
            return self._typed[kind]
        if isinstance(key, str):
            return self._strings.get(key, default)
        return default

    def __getitem__(self, key: type[T] | str) -> T | Any:
        value = self.get(key, _MISSING)
        if value is _MISSING:
            raise KeyError(self._missing(key))
        return value

    def __setitem__(self, key: str, value: Any) -> None:
        """A value under a plain string key (the older form)."""
        if not isinstance(key, str):
            raise TypeError("resources by type: use resources.insert(value)")
        self._strings[key] = value

    def setdefault(self, key: str, default: Any) -> Any:
        if key not in self:
            self[key] = default
        return self[key]

    def __contains__(self, key: object) -> bool:
        return self.get(key, _MISSING) is not _MISSING   # type: ignore[arg-type]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        kind = self.__dict__["_names"].get(name)
        if kind is None:
            raise AttributeError(f"no resource named '{name}' (there are: {', '.join(sorted(self._names)) or 'none'})")
        return self._typed[kind]

    def clear(self) -> None:
        """Forget every resource (their owner has released them)."""
        self._typed.clear()
        self._names.clear()
        self._strings.clear()

    def values(self) -> list[Any]:
        """Every resource, typed first, in the order inserted."""
        return [*self._typed.values(), *self._strings.values()]

    def _kind(self, key: type | str) -> type | None:
        return self._names.get(key) if isinstance(key, str) else key

    def _missing(self, key: type | str) -> str:
        what = f"type {key.__name__}" if isinstance(key, type) else f"'{key}'"
        have = [k.__name__ for k in self._typed] + [repr(k) for k in self._strings]
        return f"no resource of {what} (there are: {', '.join(have) or 'none'})"
