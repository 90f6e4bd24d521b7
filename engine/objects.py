"""ObjectManager: a tiny esper-style world of entities (ints) and components (plain
dataclasses), with queries by component type. The camera is an entity too.

    >>> from engine.components import Transform
    >>> world = World()
    >>> box = world.create("box", Transform())
    >>> [name for name, (e, t) in zip(["box"], world.query(Transform))]
    ['box']
    >>> world.get(world.by_name("box"), Transform) is world.get(box, Transform)
    True
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, TypeVar

T = TypeVar("T")


class World:
    """Entities, their components, and names; nothing else."""

    def __init__(self) -> None:
        self._next = 0
        self._components: dict[type, dict[int, Any]] = {}
        self._names: dict[str, int] = {}
        self._entity_names: dict[int, str] = {}

    def create(self, name: str | None = None, *components: Any) -> int:
        """A new entity with the given components; `name` must be unique if given."""
        entity = self._next
        self._next += 1
        if name is not None:
            if name in self._names:
                raise ValueError(f"an entity named '{name}' exists already")
            self._names[name] = entity
            self._entity_names[entity] = name
        for c in components:
            self.add(entity, c)
        return entity

    def add(self, entity: int, component: Any) -> Any:
        """Attach (or replace) a component; one component per type per entity."""
        self._components.setdefault(type(component), {})[entity] = component
        return component

    def remove(self, entity: int, cls: type) -> None:
        self._components.get(cls, {}).pop(entity, None)

    def get(self, entity: int, cls: type[T]) -> T:
        return self._components[cls][entity]

    def try_get(self, entity: int, cls: type[T]) -> T | None:
        return self._components.get(cls, {}).get(entity)

    def has(self, entity: int, cls: type) -> bool:
        return entity in self._components.get(cls, {})

    def components(self, entity: int) -> list[Any]:
        return [store[entity] for store in self._components.values() if entity in store]

    def query(self, *classes: type) -> Iterator[tuple]:
        """Yield `(entity, c1, c2, ...)` for entities that have all `classes`, in id order."""
        stores = [self._components.get(c, {}) for c in classes]
        if not stores:
            return
        smallest = min(stores, key=len)
        for entity in sorted(smallest):
            if all(entity in s for s in stores):
                yield (entity, *(s[entity] for s in stores))

    def by_name(self, name: str) -> int:
        return self._names[name]

    def find(self, name: str) -> int | None:
        return self._names.get(name)

    def name_of(self, entity: int) -> str | None:
        return self._entity_names.get(entity)

    @property
    def names(self) -> dict[str, int]:
        return dict(self._names)


class Registry:
    """Component and scene-section types by the names scene files use for them."""

    def __init__(self) -> None:
        self.components: dict[str, type] = {}
        self.sections: dict[str, type] = {}
        self.owners: dict[str, str] = {}

    def component(self, name: str, cls: type, owner: str = "engine") -> None:
        """Make `name:` in an entity build a `cls` (a dataclass)."""
        if name in self.components and self.components[name] is not cls:
            raise ValueError(f"component '{name}' is registered twice ({self.owners[name]}, {owner})")
        self.components[name] = cls
        self.owners[name] = owner

    def section(self, name: str, cls: type, owner: str = "engine") -> None:
        """Make a top-level `name:` in a scene build a `cls`: a dataclass (a mapping), or a
        type such as `list[SomeDataclass]` (a list of mappings)."""
        key = "section:" + name
        if name in self.sections and self.sections[name] is not cls:
            raise ValueError(f"scene section '{name}' is registered twice ({self.owners[key]}, {owner})")
        self.sections[name] = cls
        self.owners[key] = owner
