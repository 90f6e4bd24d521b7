"""The model a character plays, loaded once per process: the file (found as
`character.resolve_asset` finds it), its `clips` retargeted from motion files, its clips
compiled per precision, and `attach`, which gives a Character its model and playback."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from engine.animation.character import Character, finish_pose, resolve_asset, update_pose
from engine.animation.playback import Playback
from engine.animation.sampling import CompiledClip, compile_clip
from engine.assets import load_model


@cache
def load_cached(path: str):
    """Load a model once per process (characters sharing it share its arrays)."""
    return load_model(path)


@cache
def with_retargeted(path: str, sources: tuple[tuple[str, str, str | None, str], ...]):
    """The model at `path` with clips retargeted from (name, motion file, map, feet),
    made once per process (engine/animation/retarget.py)."""
    from engine.assets.retarget_files import retarget_files  # only for scenes that retarget

    model = load_cached(path)
    for name, source, jmap, feet in sources:
        model = retarget_files(source, path, jmap, name, feet, target=model)[0]
    return model


def clip_sources(ch: Character, path: Path, scene_path: str | None = None) -> tuple:
    """The character's `clips` as (name, motion file, map, feet), files found as
    `resolve_asset` does from `scene_path` (or the model's own path)."""
    base = scene_path or str(path)
    return tuple((name, str(resolve_asset(spec["from"], base)),
                  str(resolve_asset(spec["map"], base)) if spec.get("map") else None,
                  spec.get("feet", "free")) for name, spec in ch.clips.items())


def model_for(path: str, sources: tuple = ()):
    """The model a character plays: the file's, with its retargeted clips if any."""
    return with_retargeted(path, sources) if sources else load_cached(path)


def compiled_clips(path: str, precision: str = "float64", sources: tuple = ()) -> tuple[CompiledClip, ...]:
    """A model's clips (with retargeted `sources`) compiled once per process and precision
    (read-only, shared by its characters). A plain wrapper, so that a call with the
    defaults left out finds the same cache entry as one that spells them out."""
    return _compiled(path, precision, sources)


@cache
def _compiled(path: str, precision: str, sources: tuple) -> tuple[CompiledClip, ...]:
    return tuple(compile_clip(c, np.dtype(precision).type) for c in model_for(path, sources).clips)


def attach(ch: Character, path: Path, scene_path: str | None = None, pose: bool = True) -> None:
    """Load the model (with its `clips` retargeted) and set up playback (and, unless `pose`
    is False, the first pose); KeyError for an unknown clip."""
    sources = clip_sources(ch, path, scene_path)
    ch.asset = model_for(str(path), sources)
    ch.compiled = list(compiled_clips(str(path), ch.precision, sources))
    ch.playback = Playback(speed=ch.speed, loop=ch.loop, rest=ch.clip == "" or not ch.compiled)
    if ch.clip != "" and ch.compiled:
        ch.playback.clip = ch.clip_index(ch.clip)
    if pose:
        update_pose(ch)
        finish_pose(ch)
