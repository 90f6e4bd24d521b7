"""Scene files: YAML with `plugins`, `settings`, `entities` and plugin sections, checked
against the registered component types; `--set` overrides by dotted path.

    plugins: [hw1]                # entry-point names, module paths or .py files
    settings: {dt: 0.0166667}
    entities:
      - name: box
        transform: {position: [0, 0.5, 0]}
        shape: {kind: box}
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from engine.core.objects import Registry
from engine.core.schema import Lines, build, coerce, dotted
from engine.errors import EngineError
from engine.scene import yaml_lines

TOP_LEVEL = ("name", "description", "plugins", "settings", "entities")


@dataclass
class EntitySpec:
    """One entity of the scene: its name and built components by component name."""

    name: str | None
    components: dict[str, Any]


@dataclass
class Scene:
    """A checked scene: what `App` builds the world from."""

    path: str
    name: str
    plugins: list[str]
    settings: Any
    sections: dict[str, Any]
    entities: list[EntitySpec]
    data: dict = field(repr=False, default_factory=dict)
    lines: Lines | None = field(repr=False, default=None)


def parse(path: str, overrides: list[str] = ()) -> tuple[dict, Lines]:
    """Read the scene YAML and apply `--set KEY=VALUE` overrides to the raw data."""
    data, lines = yaml_lines.load_file(path, "scene")
    if data is None:
        raise EngineError("the scene is empty (give at least `entities: []`)", path, 1)
    if not isinstance(data, dict):
        raise lines.error((), "a scene must be a mapping (plugins, settings, entities, ...)")
    for item in overrides:
        apply_override(data, lines, item)
    plugins = data.get("plugins", [])
    if not isinstance(plugins, list) or not all(isinstance(p, str) for p in plugins):
        raise lines.error(("plugins",), "plugins: expected a list of plugin names")
    return data, lines


def apply_override(data: dict, lines: Lines, item: str) -> None:
    """Set one dotted path (entities are addressed by name) to a YAML-parsed value."""
    if "=" not in item:
        raise EngineError(f"--set {item}: expected KEY=VALUE", lines.file)
    key, _, text = item.partition("=")
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        raise EngineError(f"--set {key}: cannot parse value {text!r} as YAML", lines.file) from None
    parts = key.split(".")
    if not key or any(not p for p in parts):
        raise EngineError(f"--set {key}: empty part in the path", lines.file)
    node: Any = data
    path: tuple = ()
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            index = _list_index(node, part, path, key, lines)
            if last:
                node[index] = value
                return
            node, path = node[index], path + (index,)
            continue
        if not isinstance(node, dict):
            raise lines.error(path, f"--set {key}: '{dotted(path)}' is not a mapping or list")
        if last:
            node[part] = value
            return
        if part not in node:
            if path == () and part != "settings":
                raise lines.error(path, f"--set {key}: the scene has no '{part}' section")
            node[part] = {}
        node, path = node[part], path + (part,)


def _list_index(node: list, part: str, path: tuple, key: str, lines: Lines) -> int:
    for i, item in enumerate(node):
        if isinstance(item, dict) and item.get("name") == part:
            return i
    if part.isdigit() and int(part) < len(node):
        return int(part)
    names = [str(it.get("name")) for it in node if isinstance(it, dict) and "name" in it]
    raise lines.error(path, f"--set {key}: no item named '{part}' in {dotted(path)} "
                            f"(names: {', '.join(names) or 'none'})")


def check(path: str, data: dict, lines: Lines, registry: Registry) -> Scene:
    """Build every section and entity with the registered types."""
    for key in data:
        if key not in TOP_LEVEL and key not in registry.sections:
            known = ", ".join(list(TOP_LEVEL) + sorted(k for k in registry.sections if k != "settings"))
            raise lines.error((key,), f"unknown top-level key '{key}' (known: {known})")
    name = data.get("name", Path(path).stem)
    if not isinstance(name, str):
        raise lines.error(("name",), "name: expected a string")
    sections = {  # a section's type is a dataclass or, say, list[SomeDataclass]
        key: coerce(data.get(key), cls, (key,), lines) if key in data else build(cls, None, (key,), lines)
        for key, cls in registry.sections.items()
        if key in data or key == "settings"
    }
    settings = sections.pop("settings")
    raw_entities = data.get("entities", [])
    if not isinstance(raw_entities, list):
        raise lines.error(("entities",), "entities: expected a list of entities")
    entities: list[EntitySpec] = []
    seen: set[str] = set()
    by_entity: dict[tuple, list[tuple]] = {}   # each entity's line entries, indexed once (not rescanned per name)
    for p in lines.table:
        if len(p) >= 2 and p[0] == "entities":
            by_entity.setdefault(p[:2], []).append(p)
    for i, raw in enumerate(raw_entities):
        where = ("entities", i)
        if not isinstance(raw, dict):
            raise lines.error(where, f"entities.{i}: expected a mapping of components")
        ename = raw.get("name")
        if ename is not None and not isinstance(ename, str):
            raise lines.error(where + ("name",), f"entities.{i}.name: expected a string")
        if ename in seen:
            raise lines.error(where + ("name",), f"entities.{i}: a second entity named '{ename}'")
        if ename is not None:
            seen.add(ename)
        named = where
        if ename is not None:  # errors say entities.NAME.component, lines stay findable
            named = ("entities", ename)
            for p in by_entity.get(where, ()):
                lines.table[named + p[2:]] = lines.table[p]
        comps = {}
        for cname, cdata in raw.items():
            if cname == "name":
                continue
            cls = registry.components.get(cname)
            if cls is None:
                known = ", ".join(sorted(registry.components))
                label = ename or i
                raise lines.error(where + (cname,),
                                  f"entity '{label}': unknown component '{cname}' (known: {known})")
            comps[cname] = build(cls, cdata, named + (cname,), lines)
        entities.append(EntitySpec(ename, comps))
    return Scene(path=path, name=name, plugins=list(data.get("plugins", [])), settings=settings,
                 sections=sections, entities=entities, data=data, lines=lines)
