"""The `character` component: a skinned model playing clips, and the per-step job that
turns its playback into a pose (sample -> edit hooks -> local-to-world -> palettes)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, Literal

import numpy as np

from engine.animation.local_to_world import world_matrices
from engine.animation.palette import palette
from engine.animation.playback import Playback, evaluate
from engine.animation.sampling import CompiledClip, compile_clip, rest_pose

RENDER_MODES = ("skin", "bones", "skin+bones")
PROJECT_ROOT = Path(__file__).resolve().parents[2]


@dataclass
class Character:
    """A skinned model in the scene.

    `clip` is a clip name or index ('' holds the rest pose); `render` is one of the
    seed's modes: skin, bones only, or transparent skin with bones; `skinning` is linear
    blend or dual quaternions (engine/animation/dqs.py). `clips` adds clips retargeted at
    load from motion files: `{hop: {from: path/to/file.bvh, map: MAP.yaml, feet: lock}}`
    (`map` and `feet` optional, as for `engine retarget`)."""

    model: str
    clip: str = "0"
    speed: float = 1.0
    loop: bool = True
    fade: float = 0.25
    render: Literal["skin", "bones", "skin+bones"] = "skin"
    skinning: Literal["linear", "dqs"] = "linear"
    clips: dict[str, dict[str, str]] = field(default_factory=dict)
    asset: Any = field(default=None, init=False, repr=False)
    compiled: list[CompiledClip] = field(default_factory=list, init=False, repr=False)
    playback: Playback = field(default_factory=Playback, init=False, repr=False)
    pose: Any = field(default=None, init=False, repr=False)        # local (T, R, S), (N, dim) each
    world: np.ndarray | None = field(default=None, init=False, repr=False)  # (N, 4, 4) model space
    palettes: list[np.ndarray] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.fade < 0:
            raise ValueError("fade must be 0 or more seconds")
        for name, spec in self.clips.items():
            unknown = [k for k in spec if k not in ("from", "map", "feet")]
            if unknown or "from" not in spec:
                raise ValueError(f"clips: {name}: expected {{from: FILE, map: MAP.yaml, feet: free|lock}}"
                                 + (f", got key '{unknown[0]}'" if unknown else ", 'from' is missing"))
            if spec.get("feet", "free") not in ("free", "lock"):
                raise ValueError(f"clips: {name}: feet must be 'free' or 'lock', got {spec['feet']!r}")

    def clip_index(self, ref: str) -> int:
        """A clip index by name or number; KeyError lists the clips."""
        return self.asset.clips.index(self.asset.clip(ref))

    def joint_world(self, name: str, model_matrix: np.ndarray) -> np.ndarray:
        """World 4x4 of a joint, given the entity's model matrix."""
        return model_matrix @ self.world[self.asset.skeleton.index(name)]


def resolve_asset(name: str, scene_path: str) -> Path:
    """An asset path: relative to the scene's folder, the working folder, or the project."""
    p = Path(name)
    if p.is_absolute():
        return p
    for base in (Path(scene_path).resolve().parent, Path.cwd(), PROJECT_ROOT):
        if (base / p).exists():
            return base / p
    return Path(scene_path).resolve().parent / p


@cache
def load_cached(path: str):
    """Load a model once per process (characters sharing it share its arrays)."""
    from engine.assets import load_model

    return load_model(path)


@cache
def with_retargeted(path: str, sources: tuple[tuple[str, str, str | None, str], ...]):
    """The model at `path` with clips retargeted from (name, motion file, map, feet),
    made once per process (engine/animation/retarget.py)."""
    from dataclasses import replace

    from engine.animation.retarget_files import retarget_files

    model = load_cached(path)
    for name, source, jmap, feet in sources:
        clip = retarget_files(source, path, jmap, name, feet, target=model)[1].clip
        model = replace(model, clips=[c for c in model.clips if c.name != name] + [clip])
    return model


def attach(ch: Character, path: Path, scene_path: str | None = None) -> None:
    """Load the model (with its `clips` retargeted, files found as `resolve_asset` does
    from `scene_path`) and set up playback; KeyError for an unknown clip."""
    if ch.clips:
        base = scene_path or str(path)
        sources = tuple((name, str(resolve_asset(spec["from"], base)),
                         str(resolve_asset(spec["map"], base)) if spec.get("map") else None,
                         spec.get("feet", "free")) for name, spec in ch.clips.items())
        ch.asset = with_retargeted(str(path), sources)
    else:
        ch.asset = load_cached(str(path))
    ch.compiled = [compile_clip(c) for c in ch.asset.clips]
    ch.playback = Playback(speed=ch.speed, loop=ch.loop)
    if ch.clip != "" and ch.compiled:
        ch.playback.clip = ch.clip_index(ch.clip)
    update_pose(ch)
    finish_pose(ch)


def update_pose(ch: Character) -> None:
    """Sample the playback into the local pose (before any edits)."""
    sk = ch.asset.skeleton
    if ch.clip == "" or not ch.compiled:
        ch.pose = rest_pose(sk)
    else:
        ch.pose = evaluate(ch.playback, ch.compiled, sk)


def finish_pose(ch: Character) -> None:
    """Local pose -> world matrices (model space) -> one palette per skin."""
    T, R, S = ch.pose
    ch.world = world_matrices(ch.asset.skeleton, T, R, S)
    ch.palettes = [palette(ch.world, skin) for skin in ch.asset.skins]
