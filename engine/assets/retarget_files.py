"""Retargeting from files: load the source and target, read or choose the joint map,
retarget the source's first clip and add it to the target (for `engine retarget` and
scene clips retargeted at load)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from engine.animation import joint_maps
from engine.animation.retarget import Retargeted, retarget
from engine.assets import load_model
from engine.assets.model import Model
from engine.errors import EngineError


def retarget_files(source_path: str, target_path: str, map_path: str | None = None, name: str | None = None,
                   feet: str = "free", target: Model | None = None) -> tuple[Model, Retargeted]:
    """Load both models (`target` if given is the loaded target), pick or read the joint
    map, retarget: (the target with the clip, the result)."""
    source = load_model(source_path)
    if not source.clips:
        raise EngineError("the source has no motion to retarget", source_path)
    if target is None:
        target = load_model(target_path)
    jmap = joint_maps.load(map_path) if map_path else joint_maps.choose(source.skeleton.names, source_path)
    clip_name = name or Path(source_path).stem
    result = retarget(source, source.clips[0], target, jmap, clip_name, feet)
    clips = [c for c in target.clips if c.name != clip_name] + [result.clip]
    return replace(target, clips=clips), result
