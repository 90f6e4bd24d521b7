"""The `character` component: a skinned model playing clips, and the per-step job that
turns its playback into a pose (sample -> edit hooks -> local-to-world -> palettes). The
model it plays is loaded by engine/assets/character_models.py."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from engine.animation.local_to_world import world_matrices
from engine.animation.palette import palette
from engine.animation.playback import Playback, evaluate
from engine.animation.sampling import CompiledClip, rest_pose
from engine.core import find_file

RENDER_MODES = ("skin", "bones", "skin+bones")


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
    dump_joints: bool = True    # --dump-state lists its joints (crowds turn it off)
    precision: Literal["float64", "float32"] = "float64"   # of its pool's pose arrays
    tint: tuple[float, float, float] | None = None   # multiplies the model's colours
    morphs: dict[str, float] = field(default_factory=dict)   # morph target weights by name (override the clip's)
    root_motion: bool = False   # the root's travel moves the entity (engine/animation/root_motion.py)
    asset: Any = field(default=None, init=False, repr=False)
    compiled: list[CompiledClip] = field(default_factory=list, init=False, repr=False)
    playback: Any = field(default_factory=Playback, init=False, repr=False)  # or a PlaybackView
    pool: Any = field(default=None, init=False, repr=False)   # the Pool it is member `index` of
    index: int = field(default=-1, init=False, repr=False)
    _pose: Any = field(default=None, init=False, repr=False)        # local (T, R, S), (N, dim) each
    _world: np.ndarray | None = field(default=None, init=False, repr=False)  # (N, 4, 4) model space
    _palettes: list[np.ndarray] = field(default_factory=list, init=False, repr=False)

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

    @property
    def pose(self):
        """Local (T, R, S), (N, 3 / 4 / 3): in a pool, views of its arrays (edit in place)."""
        return self._pose if self.pool is None else self.pool.pose_of(self.index)

    @pose.setter
    def pose(self, value) -> None:
        if self.pool is None:
            self._pose = value
            return
        for dst, src in zip(self.pool.pose_of(self.index), value, strict=True):  # into its column
            dst[...] = src

    @property
    def world(self) -> np.ndarray | None:
        """(N, 4, 4) model-space matrices of every node."""
        return self._world if self.pool is None else self.pool.world[:, self.index]

    @world.setter
    def world(self, value) -> None:
        self._world = value

    @property
    def palettes(self) -> list[np.ndarray]:
        """One (J, 4, 4) skin-matrix palette per skin."""
        return self._palettes if self.pool is None else [p[:, self.index] for p in self.pool.palettes]

    @palettes.setter
    def palettes(self, value) -> None:
        self._palettes = value

    def clip_index(self, ref: str) -> int:
        """A clip index by name or number; KeyError lists the clips."""
        return self.asset.clip_index(ref)

    def joint_world(self, name: str, model_matrix: np.ndarray) -> np.ndarray:
        """World 4x4 of a joint, given the entity's model matrix."""
        return model_matrix @ self.world[self.asset.skeleton.index(name)]


def resolve_asset(name: str, scene_path: str) -> Path:
    """An asset path: relative to the scene's folder, the working folder, or the project
    (engine/core/find_file.py, the rule jobs files follow too)."""
    return find_file.find(name, scene_path)


def update_pose(ch: Character) -> None:
    """Sample the playback into the local pose (before any edits)."""
    sk = ch.asset.skeleton
    if ch.playback.rest or not ch.compiled:
        ch.pose = rest_pose(sk)
    else:
        ch.pose = evaluate(ch.playback, ch.compiled, sk)


def finish_pose(ch: Character) -> None:
    """Local pose -> world matrices (model space) -> one palette per skin."""
    ch.world, ch.palettes = pose_matrices(ch.asset, *ch.pose)


def pose_matrices(asset, T, R, S) -> tuple[np.ndarray, list[np.ndarray]]:
    """World matrices (N, 4, 4) of a local pose and one palette per skin of `asset`."""
    world = world_matrices(asset.skeleton, T, R, S)
    return world, [palette(world, skin) for skin in asset.skins]
