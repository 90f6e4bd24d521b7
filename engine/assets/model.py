"""A loaded model as plain data (no behaviour): its skeleton, skins and clips (animation
types, engine/animation/skeleton.py and clip.py, named here too for the loaders) and its
skinned or static mesh primitives. Quaternions are [x, y, z, w]; matrices are row-major
numpy (column vectors)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from engine.animation.clip import Channel, Clip
from engine.animation.skeleton import Skeleton, Skin

__all__ = ["Channel", "Clip", "Model", "Primitive", "Skeleton", "Skin"]


@dataclass
class Primitive:
    """One drawable primitive. Skinned ones carry K >= 4 joints (skin-local) and weights
    per vertex (every influence the file gives; the loaders order them heaviest first),
    weights normalised to sum 1, unused ones 0; static ones hang on `node`."""

    name: str
    node: int
    positions: np.ndarray         # (V, 3)
    normals: np.ndarray           # (V, 3)
    indices: np.ndarray           # (T*3,) uint32
    uvs: np.ndarray | None = None
    joints: np.ndarray | None = None    # (V, K) uint16, K >= 4
    weights: np.ndarray | None = None   # (V, K) float32
    skin: int | None = None
    color: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    texture: np.ndarray | None = None   # (H, W, 4) uint8, top row first
    morph_positions: np.ndarray | None = None  # (M, V, 3) POSITION deltas of its morph targets
    morph_normals: np.ndarray | None = None    # (M, V, 3) NORMAL deltas (zeros where absent)
    morph_weights: np.ndarray | None = None    # (M,) the mesh's default weights
    morph_names: list[str] = field(default_factory=list)  # extras.targetNames, else target_<m>


@dataclass
class Model:
    path: str
    skeleton: Skeleton
    skins: list[Skin]
    primitives: list[Primitive]
    clips: list[Clip]

    def clip(self, name_or_index: str | int) -> Clip:
        """A clip by name or index; KeyError lists the clips there are."""
        return self.clips[self.clip_index(name_or_index)]

    def clip_index(self, name_or_index: str | int) -> int:
        """A clip's index by its name or index, in one pass over the clips; KeyError lists
        the clips there are."""
        if isinstance(name_or_index, int) or str(name_or_index).isdigit():
            i = int(name_or_index)
            if 0 <= i < len(self.clips):
                return i
        for i, c in enumerate(self.clips):
            if c.name == name_or_index:
                return i
        names = ", ".join(f"{i}: {c.name}" for i, c in enumerate(self.clips)) or "none"
        raise KeyError(f"no clip '{name_or_index}' (clips: {names})")
