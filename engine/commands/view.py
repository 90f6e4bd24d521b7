"""`engine view MODEL`: look at any glTF, .x or BVH model with the character keys
(engine/builtins/character_keys.py), in a scene
made on the fly with the camera framing the model (a model with no mesh, as BVH, is
framed by its joints over its first clip and drawn as bones)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from engine.core.schema import Lines


def view_scene(model_path: str, clip: str | None = None, skinning: str = "linear") -> dict:
    """Scene data for one character showing `model_path`, framed by the camera, skinned
    by `skinning` ('linear' or 'dqs')."""
    from engine.assets.character_models import load_cached
    from engine.commands.pose import pose_report

    model = load_cached(str(Path(model_path).resolve()))
    report = pose_report(model, None, [0.0])
    pts = [np.asarray(m["positions"]) for m in report["frames"][0]["meshes"] if m["positions"]]
    if not pts and model.clips:  # no mesh: the joints over the clip
        times = np.linspace(0.0, model.clips[0].duration, 60).tolist()
        frames = pose_report(model, "0", times)["frames"]
        pts = [np.array([m[12:15] for f in frames for m in f["joints"].values()])]
    if pts:
        allp = np.concatenate(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
    else:
        lo, hi = -np.ones(3), np.ones(3)
    center = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
    fov = 50.0
    distance = radius / math.tan(math.radians(fov) / 2) * 1.15
    lift = -float(lo[1]) if lo[1] < 0 else 0.0  # stand it on the floor
    clip_ref = clip if clip is not None else ("0" if model.clips else "")
    return {
        "name": f"view {Path(model_path).name}",
        "plugins": ["engine.builtins.character_keys"],
        "settings": {"title": f"engine view: {Path(model_path).name}",
                     "grid_size": float(max(20.0, radius * 8)), "grid_step": float(_grid_step(radius))},
        "entities": [
            {"name": "camera",
             "camera": {"target": [float(center[0]), float(center[1] + lift), float(center[2])],
                        "distance": float(distance), "yaw": 0.5, "pitch": 0.25, "near": float(radius / 100),
                        "far": float(radius * 200), "move_speed": float(radius)}},
            {"name": "model", "transform": {"position": [0.0, lift, 0.0]},
             "character": {"model": str(Path(model_path).resolve()), "clip": clip_ref,
                           "skinning": skinning,
                           "render": "skin" if model.primitives else "bones"}},
        ],
    }


def _grid_step(radius: float) -> float:
    step = 0.5
    while radius / step > 8:
        step *= 10
    return step


def view_lines(model_path: str) -> Lines:
    return Lines(model_path, {})
