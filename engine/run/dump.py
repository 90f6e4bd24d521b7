"""`--dump-state`: one JSON object a frame with every named entity's transform, what
plugins add (joints, velocities) and their metrics. Format in docs/design.md."""

from __future__ import annotations

import json
import math
from typing import Any

from engine.components import Camera, Transform
from engine.core import camera as cam_math
from engine.errors import StateError


def _plain(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def state(app) -> dict:
    """The state of the current frame as plain data."""
    entities: dict[str, Any] = {}
    world = app.world
    for entity, tr in world.query(Transform):
        name = world.name_of(entity)
        if name is None:
            continue
        item = {"position": tr.position.tolist(), "rotation": tr.rotation.tolist()}
        for extra in app.plugins.call("dump_entity", app=app, entity=entity, name=name):
            if extra:
                item.update(_plain(extra))
        entities[name] = item
    for entity, cam in world.query(Camera):
        name = world.name_of(entity)
        if name is not None and name not in entities:
            entities[name] = {"position": cam_math.eye(cam).tolist(),
                              "rotation": cam_math.orientation(cam).tolist(),
                              "camera": {"target": cam.target.tolist(), "distance": cam.distance,
                                         "yaw": cam.yaw, "pitch": cam.pitch,
                                         "frozen": cam.frozen}}
    metrics: dict[str, Any] = {}
    for m in app.plugins.call("dump_metrics", app=app):
        if m:
            metrics.update(_plain(m))
    return {"frame": app.frame, "t": app.time, "entities": entities, "metrics": metrics}


def line(app) -> str:
    """One JSON line; a NaN or infinity in the state stops the run with a StateError that
    names the entity field or the metric, and a value a plugin returned that JSON cannot
    hold names the plugin, its hook and the field."""
    try:
        s = state(app)
    except (TypeError, AttributeError, ValueError):  # dict.update of what is not a mapping, say
        raise StateError(f"frame {app.frame}: {_bad_return(app)}", app.scene.path) from None
    try:
        text = json.dumps(s, allow_nan=False)
    except TypeError:
        raise StateError(f"frame {app.frame}: {_bad_return(app)}", app.scene.path) from None
    except ValueError:
        raise StateError(f"frame {app.frame}: {_non_finite(s)}; the run stops here",
                         app.scene.path) from None
    return text


def _bad_return(app) -> str:
    """Call each dump hook alone to find which plugin returned what JSON cannot write."""
    calls = [("dump_metrics", {"app": app}, "metrics")]
    for entity, _ in app.world.query(Transform):
        name = app.world.name_of(entity)
        if name is not None:
            calls.append(("dump_entity", {"app": app, "entity": entity, "name": name}, f"entity '{name}'"))
    for hook, kwargs, what in calls:
        for impl in getattr(app.plugins.pm.hook, hook).get_hookimpls():
            got = impl.function(**{a: kwargs[a] for a in impl.argnames})
            if got is not None and not isinstance(got, dict):
                return (f"plugin '{impl.plugin_name}' returned {type(got).__name__} from {hook} for {what}, "
                        f"not a dict (or None)")
            for key, value in (got or {}).items():
                try:
                    json.dumps(_plain(value))
                except (TypeError, ValueError) as exc:
                    if isinstance(exc, ValueError):
                        continue  # non-finite: reported by name where it is written
                    return (f"plugin '{impl.plugin_name}' returned {type(value).__name__} for '{key}' from {hook} "
                            f"for {what}, which the dump cannot write (numbers, strings, lists, dicts, arrays)")
    return "a component's transform is not numpy arrays (see docs/plugins.md, Components and sections)"


def _non_finite(s: dict) -> str:
    """Where the first NaN or infinity of a dumped state is, in words."""
    def find(node, path):
        if isinstance(node, float) and not math.isfinite(node):
            return path, node
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for k, v in items:
            hit = find(v, path + (str(k),))
            if hit:
                return hit
        return None

    for name, item in s["entities"].items():
        hit = find(item, ())
        if hit:
            return f"entity '{name}': dumped field {'.'.join(hit[0])} is {hit[1]!r}"
    hit = find(s["metrics"], ())
    if hit:
        return f"metric '{hit[0][0]}' is {hit[1]!r}" + (f" (at {'.'.join(hit[0][1:])})" if hit[0][1:] else "")
    return "the state holds a non-finite number"


def history(app, frames: int, feed=None, progress: str | None = None, take=state) -> list:
    """Run `frames` fixed steps (replaying `feed` if given) and return `take(app)` (the
    state, by default) of every frame, frame 0 first; the app is shut down afterwards,
    however the run ends. `progress` names a bar drawn on a terminal's stderr."""
    from engine.run.progress import bar

    states = [take(app)]
    try:
        with bar(frames, progress) as b:
            for _ in range(frames):
                if feed is not None:
                    feed.apply(app)
                app.step()
                states.append(take(app))
                b.update()
    finally:
        app.shutdown()
    return states


def state_value(state: dict, path: str) -> Any:
    """The value at a dotted path of a dumped state (`entities.bob.position.1`: list items
    by index); KeyError naming the part that is not there."""
    node: Any = state
    for part in path.split("."):
        if isinstance(node, list) and part.lstrip("-").isdigit() and -len(node) <= int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            raise KeyError(f"no '{part}' in state path '{path}'")
    return node
