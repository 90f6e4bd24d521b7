"""`--dump-state`: one JSON object a frame with every named entity's transform, what
plugins add (joints, velocities) and their metrics. Format in DESIGN.md."""

from __future__ import annotations

import json
from typing import Any

from engine import camera as cam_math
from engine.components import Camera, Transform
from engine.errors import EngineError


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
    """One JSON line; a NaN or infinity in the state stops the run with a clear error."""
    try:
        return json.dumps(state(app), allow_nan=False)
    except ValueError:
        raise EngineError(f"frame {app.frame}: the state holds a non-finite number (NaN or "
                          f"infinity); the run stops here", app.scene.path) from None


def history(app, frames: int, feed=None, progress: str | None = None) -> list[dict]:
    """Run `frames` fixed steps (replaying `feed` if given) and return the state of every
    frame, frame 0 first; the app is shut down afterwards, however the run ends.
    `progress` names a bar drawn on a terminal's stderr."""
    from engine.progress import bar

    states = [state(app)]
    try:
        with bar(frames, progress) as b:
            for _ in range(frames):
                if feed is not None:
                    feed.apply(app)
                app.step()
                states.append(state(app))
                b.update()
    finally:
        app.shutdown()
    return states
