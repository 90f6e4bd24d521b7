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
        self._alive: set[int] = set()

    def create(self, name: str | None = None, *components: Any) -> int:
        """A new entity with the given components; `name` must be unique if given."""
        entity = self._next
        self._next += 1
        self._alive.add(entity)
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
        if entity not in self._alive:
            raise KeyError(f"entity {entity} does not exist (destroyed?)")
        self._components.setdefault(type(component), {})[entity] = component
        return component

    def remove(self, entity: int, cls: type) -> None:
        self._components.get(cls, {}).pop(entity, None)

    def destroy(self, entity: int) -> bool:
        """Remove an entity, all its components and its name (False if it did not exist).

        It takes effect at once, and is safe inside `query`: a query walks a snapshot of
        ids and skips an entity destroyed since, so the loop never sees it again, while
        components the loop already holds stay valid objects. Ids are never reused."""
        if entity not in self._alive:
            return False
        self._alive.discard(entity)
        for store in self._components.values():
            store.pop(entity, None)
        name = self._entity_names.pop(entity, None)
        if name is not None:
            del self._names[name]
        return True

    def exists(self, entity: int) -> bool:
        return entity in self._alive

    def stores(self) -> list[tuple[type, dict[int, Any]]]:
        """(component type, {entity: component}) pairs: the state check walks these."""
        return list(self._components.items())

    def store(self, cls: type[T]) -> dict[int, T]:
        """{entity: component} of one type (empty where none has it), to read many at the
        cost of one lookup each (a ragdoll's bodies every frame); change it with `add`
        and `remove`, never in place."""
        return self._components.get(cls) or {}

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
        """The entity named `name`, or None (`by_name` raises KeyError instead)."""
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
        self.current = "engine"  # the plugin whose register_components is running

    def component(self, name: str, cls: type, owner: str | None = None) -> None:
        """Make `name:` in an entity build a `cls` (a dataclass)."""
        self._claim(name, cls, owner, self.components, "component", name)

    def section(self, name: str, cls: type, owner: str | None = None) -> None:
        """Make a top-level `name:` in a scene build a `cls`: a dataclass (a mapping), or a
        type such as `list[SomeDataclass]` (a list of mappings)."""
        self._claim(name, cls, owner, self.sections, "scene section", "section:" + name)

    def _claim(self, name: str, cls: type, owner: str | None, table: dict, what: str, key: str) -> None:
        owner = owner or self.current
        if isinstance(cls, type):
            from engine.core.fields import plain_values

            plain_values(cls)  # lists become the declared arrays in plugin code too
        if name in table and table[name] is not cls:
            import sys

            from engine.core.plugin_checks import short
            from engine.errors import EngineError

            caller = sys._getframe(2)  # the plugin's registry.component(...) line
            raise EngineError(f"{what} '{name}' is registered twice: by plugin '{self.owners[key]}' and "
                              f"by plugin '{owner}'", short(caller.f_code.co_filename), caller.f_lineno)
        table[name] = cls
        self.owners[key] = owner
